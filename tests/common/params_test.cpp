#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "scratch.hpp"
#include "snnpilot/common/params.hpp"
#include "snnpilot/common/xml.hpp"

using namespace snnpilot;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

namespace {
const ParamTable kTable = {
    param_double("mass_kg", 0.035, "kg", 0.01, 0.2, "take-off mass"),
    param_int("steps", 10, "", 1, 1000, "how many"),
    param_bool("verbose", false, "say more"),
    param_string("mode", "lockstep", "pacing", {"lockstep", "realtime"}),
    param_required("model", ParamType::String, "the .snnw file"),
};

RawParams raw(const std::vector<std::pair<std::string, std::string>>& kv) {
  RawParams r;
  int line = 1;
  for (auto& [k, v] : kv) r[k] = RawParam{v, {"p.xml", line++}};
  return r;
}
}  // namespace

TEST(Params, DefaultsAndGivenValuesAreTyped) {
  // GIVEN only the required parameter and one override
  auto set = resolve_params(kTable, raw({{"model", "m.snnw"}, {"steps", "42"}}), "test");
  // THEN defaults fill the rest and types are kept
  EXPECT_DOUBLE_EQ(set.get_double("mass_kg"), 0.035);
  EXPECT_EQ(set.get_int("steps"), 42);
  EXPECT_FALSE(set.get_bool("verbose"));
  EXPECT_EQ(set.get_string("mode"), "lockstep");
  EXPECT_TRUE(set.given("steps"));
  EXPECT_FALSE(set.given("mass_kg"));
  EXPECT_EQ(set.where("steps").line, 2);
}

TEST(Params, OutOfRangeNamesFileLineAndRange) {
  EXPECT_THAT(
      [&] {
        resolve_params(kTable, raw({{"model", "m"}, {"mass_kg", "5"}}), "component `bridge`");
      },
      ThrowsMessage<Error>(AllOf(HasSubstr("p.xml:2"), HasSubstr("mass_kg"), HasSubstr("[0.01, 0.2] kg"))));
}

TEST(Params, WrongTypeUnknownAndMissingAreErrors) {
  struct Case {
    std::vector<std::pair<std::string, std::string>> given;
    const char* error;
  };
  const Case cases[] = {
      {{{"model", "m"}, {"steps", "ten"}}, "expected an integer"},
      {{{"model", "m"}, {"stepz", "1"}}, "unknown parameter `stepz`"},
      {{}, "missing required parameter `model`"},
      {{{"model", "m"}, {"mode", "fast"}}, "expected one of: lockstep, realtime"},
      {{{"model", "m"}, {"mass_kg", "nan"}}, "mass_kg"},
  };
  for (const auto& c : cases)
    EXPECT_THAT([&] { resolve_params(kTable, raw(c.given), "c"); }, ThrowsMessage<Error>(HasSubstr(c.error)))
        << c.error;
}

TEST(Params, KeyValueFromCommandLine) {
  auto [k, v] = parse_key_value("steps=7", "command line");
  EXPECT_EQ(k, "steps");
  EXPECT_EQ(v.text, "7");
  EXPECT_THROW(parse_key_value("steps", "command line"), Error);
}

TEST(Xml, MalformedFileNamesLine) {
  const auto path = snnpilot::test::scratch_root() / "bad.xml";
  std::ofstream(path) << "<a>\n<b>\n</a>\n";
  try {
    xml::load(path.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().file, path.string());
    EXPECT_GT(e.where().line, 0);
    EXPECT_THAT(e.what(), HasSubstr("malformed XML"));
  }
  EXPECT_THAT([] { xml::load("/nonexistent/x.xml"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no such file")));
}

TEST(Xml, ReadParamsRejectsDuplicates) {
  const auto path = snnpilot::test::scratch_root() / "dup.xml";
  std::ofstream(path) << "<c>\n<param name=\"a\" value=\"1\"/>\n<param name=\"a\" value=\"2\"/>\n</c>\n";
  auto d = xml::load(path.string(), "c");
  EXPECT_THAT([&] { xml::read_params(d, d.root()); },
              ::testing::ThrowsMessage<Error>(HasSubstr(":3: parameter `a` given twice")));
}
