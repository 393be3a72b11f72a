// `security init`'s options: values that would break out of a certificate subject, an XML file or a
// profile name are refused before anything is made; an existing set-up is replaced only with force.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "scratch.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/framework/security.hpp"

namespace snnpilot::framework {
namespace {

std::string refusal(const SecurityInitOptions& o) {
  try {
    check_security_options(o);
    return "";
  } catch (const Error& e) {
    return e.what();
  }
}

TEST(SecurityOptions, ValuesThatWouldBreakOutOfSubjectsOrXmlAreRefusedNamingTheOption) {
  SecurityInitOptions o;
  o.out_dir = "unused";
  // GIVEN the defaults, a plain organisation and IPv4 / host-name peers THEN they are accepted
  EXPECT_EQ(refusal(o), "");
  o.organisation = "TU Delft MAVLab-2";
  o.peers = {"10.77.0.1", "air-1.local"};
  EXPECT_EQ(refusal(o), "");
  // GIVEN organisations with markup, subject separators or nothing THEN --org is named with its form
  for (const char* bad : {"Evil\"/><x a=\"", "a/CN=root", "O=x,C=US", "", " lead", "a\nb"}) {
    SecurityInitOptions b = o;
    b.organisation = bad;
    EXPECT_NE(refusal(b).find("--org"), std::string::npos) << bad;
    EXPECT_NE(refusal(b).find("1-64 letters, digits"), std::string::npos) << bad;
  }
  // GIVEN peers that are no address THEN --peers is named
  for (const char* bad : {"10.0.0.300", "a\"b", "</address><x>", "10.0.0", "-host", ""}) {
    SecurityInitOptions b = o;
    b.peers = {"10.77.0.1", bad};
    EXPECT_NE(refusal(b).find("--peers"), std::string::npos) << bad;
  }
  // GIVEN a profile suffix with markup THEN it is refused
  SecurityInitOptions b = o;
  b.profile_suffix = "x\"/>";
  EXPECT_NE(refusal(b).find("profile suffix"), std::string::npos);
}

TEST(SecurityOptions, AnExistingCaIsReplacedOnlyWithForce) {
  // GIVEN a folder that already holds a CA key
  const auto dir = snnpilot::test::scratch_dir("sec");
  std::ofstream(dir / "ca_key.pem") << "the old key";
  SecurityInitOptions o;
  o.out_dir = dir.string();
  // WHEN init runs without force THEN it refuses naming the key and --force, and the key is untouched
  try {
    security_init(o);
    ADD_FAILURE() << "the CA was replaced";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ca_key.pem exists"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  std::ifstream in(dir / "ca_key.pem");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "the old key");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace snnpilot::framework
