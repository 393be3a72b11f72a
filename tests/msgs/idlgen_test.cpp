// idlgen, the generator of the plain structs and their conversions, run as a real process on IDL files
// written here: what it makes of a type, and that what it cannot read is named by file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_cli.hpp"
#include "scratch.hpp"

namespace {

namespace fs = std::filesystem;
using snnpilot::test::run_command;

class Idlgen : public ::testing::Test {
 protected:
  std::string write_idl(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  snnpilot::test::CliResult plain(const std::string& idl) {
    fs::remove(dir_ / "out.hpp");
    return run_command(std::string(SNNPILOT_IDLGEN) + " plain '" + (dir_ / "out.hpp").string() + "' '" + idl +
                       "'");
  }
  std::string output() const {
    std::ifstream in(dir_ / "out.hpp");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  const fs::path dir_ = snnpilot::test::scratch_dir("idlgen");
};

TEST_F(Idlgen, APlainStructKeepsNumbersDefaultsAndCommentsAndLeavesStringsToDds) {
  const auto idl = write_idl("Thing.idl",
                             "// A thing.\n"
                             "module a { module b {\n"
                             "const unsigned long THING_FLAG_TWO = 2;  // bit 1\n"
                             "struct Thing {\n"
                             "  unsigned long long seq;  // step\n"
                             "  @default(1) double w;\n"
                             "  float x; float y;        // deg\n"
                             "  string<8> who;\n"
                             "  boolean on;\n"
                             "};\n"
                             "}; };\n");
  const auto r = plain(idl);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string h = output();
  EXPECT_NE(h.find("/// A thing.\n"), std::string::npos) << h;
  EXPECT_NE(h.find("inline constexpr std::uint32_t kThingFlagTwo = 2;  // bit 1"), std::string::npos) << h;
  EXPECT_NE(h.find("std::uint64_t seq = 0;  // step"), std::string::npos) << h;
  EXPECT_NE(h.find("double w = 1;"), std::string::npos) << h;
  EXPECT_NE(h.find("float x = 0; float y = 0;  // deg"), std::string::npos) << h;
  EXPECT_NE(h.find("bool on = false;"), std::string::npos) << h;
  EXPECT_EQ(h.find("who"), std::string::npos) << h;
}

TEST_F(Idlgen, WhatItCannotReadIsNamedByFileAndLine) {
  const struct {
    const char* idl;
    const char* says;
  } cases[] = {
      {"module m {\nstruct S {\n  sequence<octet> data;\n};\n};\n",
       "S.idl:3: member `data` of type `sequence<octet>`"},
      {"module m {\nstruct S {\n  @optional float x;\n};\n};\n", "S.idl:3: annotation @optional"},
      {"module m {\nstruct S {\n  float x\n};\n};\n", "S.idl:4: expected `;`, found `}`"},
      {"module m {\n/* open\nstruct S {};\n", "S.idl:2: unterminated /* comment"},
      {"module m {\nstruct S {\n  float x[3];\n};\n};\n", "S.idl:3: arrays are not read"},
      {"module m {\nstruct S {\n  float x;\n", "S.idl:3: unexpected end of file"},
      {"module m {\ntypedef float F;\n};\n",
       "S.idl:2: expected module, struct, const or enum, found `typedef`"},
  };
  for (const auto& c : cases) {
    const auto r = plain(write_idl("S.idl", c.idl));
    EXPECT_EQ(r.code, 1) << c.idl;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << "wanted: " << c.says << "\ngot: " << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "out.hpp")) << "nothing is written from a file it could not read";
  }
}

}  // namespace
