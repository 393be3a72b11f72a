// paramgen, the generator of a parameter struct and its binding, run as a real process on schemas
// written here: what it makes of them, and that a bad schema is named by file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_cli.hpp"
#include "scratch.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/test/sample_params.hpp"

namespace {

namespace fs = std::filesystem;
using snnpilot::test::run_command;

class Paramgen : public ::testing::Test {
 protected:
  snnpilot::test::CliResult generate(const std::string& schema) {
    const fs::path p = dir_ / "s.xml";
    std::ofstream(p) << schema;
    fs::remove(dir_ / "o.hpp");
    return run_command(std::string(SNNPILOT_PARAMGEN) + " '" + p.string() + "' '" +
                       (dir_ / "o.hpp").string() + "' '" + (dir_ / "o.cpp").string() + "' x/o.hpp x/s.xml");
  }
  std::string read(const char* name) const {
    std::ifstream in(dir_ / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  const fs::path dir_ = snnpilot::test::scratch_dir("paramgen");
};

const char* kHead =
    "<params struct=\"P\" namespace=\"a::b\" binding=\"p_binding\" doc=\"Test parameters.\">\n";

TEST_F(Paramgen, TheStructCarriesTheDefaultsAndTheBindingTheDeclarations) {
  const auto r = generate(
      std::string(kHead) +
      "  <member name=\"g\" type=\"Gains\"/>\n"
      "  <group doc=\"first\">\n"
      "    <double name=\"x.mass\" member=\"mass\" default=\"0.5\" unit=\"kg\" min=\"0\" "
      "max=\"2\" doc=\"a &quot;mass&quot;\"/>\n"
      "    <int name=\"n\" member=\"n\" type=\"std::uint64_t\" default=\"3\" min=\"1\" doc=\"count\"/>\n"
      "  </group>\n"
      "  <double name=\"s1\" member=\"s[0]\" default=\"1\" doc=\"first scale\"/>\n"
      "  <double name=\"s2\" member=\"s[1]\" default=\"2\" doc=\"second scale\"/>\n"
      "  <double name=\"g.kp\" member=\"g.kp\" default=\"4\" doc=\"gain\"/>\n"
      "  <bool name=\"on\" member=\"on\" default=\"true\" doc=\"switch\"/>\n"
      "</params>\n");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string h = read("o.hpp"), c = read("o.cpp");
  EXPECT_NE(h.find("// first\n  double mass = 0.5;  ///< kg [0, 2]: a \"mass\""), std::string::npos) << h;
  EXPECT_NE(h.find("std::uint64_t n = 3;"), std::string::npos) << h;
  EXPECT_NE(h.find("std::array<double, 2> s = {1, 2};"), std::string::npos) << h;
  EXPECT_NE(h.find("Gains g = {.kp = 4};"), std::string::npos) << h;
  EXPECT_NE(h.find("bool on = true;"), std::string::npos) << h;
  EXPECT_NE(c.find("param_double(\"x.mass\", 0.5, \"kg\", 0, 2, \"a \\\"mass\\\"\")"), std::string::npos)
      << c;
  EXPECT_NE(c.find("param_int(\"n\", 3, \"\", 1, std::nullopt, \"count\")"), std::string::npos) << c;
  EXPECT_NE(c.find(".bind(&S::g, &Gains::kp,"), std::string::npos) << c;
  EXPECT_NE(c.find("s.s[1] ="), std::string::npos) << c;
}

TEST(ParamgenSample, RequiredConstantAndEnumDeclarationsCompileAndBind) {
  using snnpilot::test::Role;
  using snnpilot::test::SampleParams;
  // GIVEN the compiled sample schema (paramgen_sample.xml): a required string, a default from a constant,
  // an enum the schema declares
  const SampleParams d;
  EXPECT_EQ(d.retries, 3);
  EXPECT_EQ(d.role, Role::crazyflie);
  const auto& b = snnpilot::test::sample_binding();
  // WHEN it resolves values given by a user
  const snnpilot::RawParams raw = {{"device", {"/dev/tty0", {"p.xml", 4}}}, {"role", {"deck", {"p.xml", 5}}}};
  const SampleParams p = b.resolve(raw, "sample");
  // THEN each lands in its member, and the table says what the schema says
  EXPECT_EQ(p.device, "/dev/tty0");
  EXPECT_EQ(p.role, Role::deck);
  EXPECT_EQ(p.retries, 3);
  EXPECT_DOUBLE_EQ(p.gain, 0.5);
  ASSERT_EQ(b.table().size(), 4u);
  EXPECT_TRUE(b.table()[0].required);
  EXPECT_EQ(b.table()[2].choices, (std::vector<std::string>{"deck", "crazyflie"}));
  // AND a missing required value or an unknown name is refused with where it was written
  EXPECT_THROW(b.resolve({}, "sample"), snnpilot::Error);
  try {
    b.resolve({{"device", {"x", {"p.xml", 4}}}, {"role", {"ground", {"p.xml", 9}}}}, "sample");
    ADD_FAILURE() << "an unknown enum name was taken";
  } catch (const snnpilot::Error& e) {
    EXPECT_NE(std::string(e.what()).find("p.xml:9"), std::string::npos) << e.what();
  }
}

TEST_F(Paramgen, ABadSchemaIsNamedByFileAndLine) {
  const struct {
    std::string body;
    const char* says;
  } cases[] = {
      {"  <double name=\"m\" member=\"m\" default=\"3\" min=\"0\" max=\"2\" doc=\"d\"/>\n",
       "s.xml:2: `m`: default 3 lies outside [0, 2]"},
      {"  <double name=\"m\" member=\"m\" default=\"fast\" doc=\"d\"/>\n",
       "s.xml:2: `m`: `default` is `fast`, not a number"},
      {"  <int name=\"m\" member=\"m\" default=\"1.5\" doc=\"d\"/>\n", "`default` is `1.5`, not a number"},
      {"  <double name=\"m\" member=\"m\" default=\"1\" doc=\"d\" step=\"2\"/>\n",
       "s.xml:2: <double> has no attribute `step`"},
      {"  <double name=\"m\" member=\"m\" default=\"1\"/>\n", "s.xml:2: <double> needs `doc`"},
      {"  <float name=\"m\" member=\"m\" default=\"1\" doc=\"d\"/>\n", "s.xml:2: unknown element <float>"},
      {"  <bool name=\"m\" member=\"m\" default=\"yes\" doc=\"d\"/>\n",
       "`m`: default `yes` is not true or false"},
      {"  <double name=\"m\" member=\"m\" default=\"1\" doc=\"d\"/>\n  <double name=\"m\" member=\"k\" "
       "default=\"1\" "
       "doc=\"d\"/>\n",
       "s.xml:3: `m` is declared twice"},
      {"  <double name=\"m\" member=\"g.kp\" default=\"1\" doc=\"d\"/>\n",
       "s.xml:2: `g.kp` needs a <member name=\"g\""},
      {"  <double name=\"m\" member=\"s[1]\" default=\"1\" doc=\"d\"/>\n",
       "s.xml:2: `s[1]`: elements go in order"},
      {"  <string name=\"m\" member=\"m\" required=\"true\" default=\"x\" doc=\"d\"/>\n",
       "s.xml:2: `m` has required=\"true\" and a default"},
      {"  <string name=\"m\" member=\"m\" required=\"yes\" doc=\"d\"/>\n", "required is `yes`"},
      {"  <enum name=\"m\" member=\"m\" default=\"a\" doc=\"d\"/>\n", "s.xml:2: <enum> needs `type`"},
      {"  <enumtype name=\"E\" values=\"a|b c\" doc=\"d\"/>\n",
       "s.xml:2: enum value `b c` of `a|b c` is not a C++ name"},
      {"  <enumtype name=\"E\" values=\"a|b|a\" doc=\"d\"/>\n", "s.xml:2: enum value `a` is given twice"},
      {"  <enumtype name=\"E\" values=\"\" doc=\"d\"/>\n", "s.xml:2: enum value `` of `` is not a C++ name"},
      {"  <enumtype name=\"E\" values=\"a|default\" doc=\"d\"/>\n", "enum value `default` of `a|default`"},
      {"  <double name=\"m\" member=\"m\" required=\"true\" min=\"0\" doc=\"d\"/>\n",
       "s.xml:2: `m` is required: `min` would not be checked"},
      {"  <double name=\"m\" member=\"m\" default=\"1\" doc=\"d\">\n", "s.xml"},  // not well-formed
  };
  for (const auto& c : cases) {
    const auto r = generate(std::string(kHead) + c.body + "</params>\n");
    EXPECT_EQ(r.code, 1) << c.body;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << "wanted: " << c.says << "\ngot: " << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "o.hpp")) << "nothing is written from a schema it refused";
  }
}

}  // namespace
