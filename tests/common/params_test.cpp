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

namespace {
const ParamTable kListTable = {
    param_int_list("layer_sizes", {20, 10}, "neurons", 1, 100, "neurons per layer"),
    param_double_list("taus", {}, "ms", 4.0, 1000.0, "time constants"),
    param_double_list("scales", {0.03, 5e-5}, "", {}, {}, "any numbers"),
    param_string_list("columns", {}, "column names"),
    param_string_list("axes", {"x"}, "axes", {"x", "y", "z"}),
};
}  // namespace

TEST(Params, ListsSplitAtCommasAndTrimEachItem) {
  // GIVEN list values with spaces, tabs and newlines around the items
  const auto set = resolve_params(kListTable,
                                  raw({{"layer_sizes", " 20 ,10\t"},
                                       {"taus", "4,  1e2 "},
                                       {"columns", " gyro.x ,\n    acc.y, 0.5 * b + c"}}),
                                  "test");
  // THEN each item is trimmed and parsed as the element type; the inner text of an item is kept
  EXPECT_EQ(set.get_int_list("layer_sizes"), (std::vector<std::int64_t>{20, 10}));
  EXPECT_EQ(set.get_double_list("taus"), (std::vector<double>{4.0, 100.0}));
  EXPECT_EQ(set.get_string_list("columns"), (std::vector<std::string>{"gyro.x", "acc.y", "0.5 * b + c"}));
  EXPECT_EQ(set.where("taus").line, 2);
  // AND what is not given keeps its default
  EXPECT_EQ(set.get_double_list("scales"), (std::vector<double>{0.03, 5e-5}));
  EXPECT_EQ(set.get_string_list("axes"), (std::vector<std::string>{"x"}));
  // AND an integer, alone or as an item, may carry a '+', as strtol reads it
  EXPECT_EQ(resolve_params(kTable, raw({{"model", "m"}, {"steps", "+7"}}), "t").get_int("steps"), 7);
  EXPECT_EQ(resolve_params(kListTable, raw({{"layer_sizes", "+5"}}), "t").get_int_list("layer_sizes"),
            (std::vector<std::int64_t>{5}));
}

TEST(Params, AnEmptyValueIsTheEmptyListAndStringListsKeepEmptyItems) {
  // GIVEN empty and blank values
  const auto set = resolve_params(
      kListTable, raw({{"layer_sizes", ""}, {"scales", "  \n "}, {"axes", ""}, {"columns", "a,,b"}}), "test");
  // THEN each is the empty list, not the default nor a list of one empty item
  EXPECT_TRUE(set.get_int_list("layer_sizes").empty());
  EXPECT_TRUE(set.get_double_list("scales").empty());
  EXPECT_TRUE(set.get_string_list("axes").empty());
  EXPECT_TRUE(set.given("layer_sizes"));
  // AND a string list keeps an empty item between commas, for the caller to give a meaning or refuse
  EXPECT_EQ(set.get_string_list("columns"), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(resolve_params(kListTable, raw({{"columns", ","}}), "t").get_string_list("columns"),
            (std::vector<std::string>{"", ""}));
}

TEST(Params, ABadListItemNamesItsPositionTextRangeAndLocation) {
  struct Case {
    const char* key;
    const char* text;
    std::vector<std::string> expected;
  };
  const Case cases[] = {
      // out of range: the item's position, its text and the allowed range of every item
      {"layer_sizes",
       "20, 0, 5",
       {"p.xml:1", "`layer_sizes`", "item 2 of 3, `0`", "out of range", "[1, 100] neurons"}},
      {"layer_sizes", "20, 101", {"item 2 of 2, `101`", "[1, 100] neurons"}},
      // not an integer, or an empty item in a number list
      {"layer_sizes", "20, 1.5", {"item 2 of 2, `1.5`", "expected an integer"}},
      {"layer_sizes", "20,,5", {"item 2 of 3, ``", "expected an integer"}},
      {"layer_sizes", "20,", {"item 2 of 2, ``"}},
      {"layer_sizes", "+-5", {"item 1 of 1, `+-5`", "expected an integer"}},
      // doubles: not a number, not finite, out of range
      {"taus", "4, x", {"`taus`", "item 2 of 2, `x`", "expected a number", "[4, 1000] ms"}},
      {"taus", "2, 100", {"item 1 of 2, `2`", "out of range", "[4, 1000] ms"}},
      {"scales", "1, inf", {"item 2 of 2, `inf`", "not a finite number"}},
      {"scales", "1, 2 3", {"item 2 of 2, `2 3`", "expected a number, allowed any double"}},
  };
  for (const auto& c : cases) {
    try {
      resolve_params(kListTable, raw({{c.key, c.text}}), "component `x`");
      ADD_FAILURE() << c.key << "=" << c.text << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.where().file, "p.xml") << c.text;
      EXPECT_EQ(e.where().line, 1) << c.text;
      EXPECT_THAT(e.what(), HasSubstr("component `x`"));
      for (const auto& part : c.expected) EXPECT_THAT(e.what(), HasSubstr(part)) << c.text;
    }
  }
}

TEST(Params, StringListItemsAreCheckedAgainstTheChoices) {
  EXPECT_EQ(resolve_params(kListTable, raw({{"axes", "z, x, z"}}), "t").get_string_list("axes"),
            (std::vector<std::string>{"z", "x", "z"}));
  EXPECT_THAT(
      [] {
        resolve_params(kListTable, raw({{"axes", "x, w"}}), "t");
      },
      ThrowsMessage<Error>(
          AllOf(HasSubstr("p.xml:1"), HasSubstr("item 2 of 2, `w`"), HasSubstr("expected one of: x, y, z"))));
  // AND an empty item is not a choice
  EXPECT_THAT(
      [] {
        resolve_params(kListTable, raw({{"axes", "x,,y"}}), "t");
      },
      ThrowsMessage<Error>(HasSubstr("item 2 of 3, ``: expected one of")));
}

TEST(Params, ListsFormatAsTypedAndReadBack) {
  // GIVEN lists of each type
  const std::vector<ParamValue> values = {std::vector<std::int64_t>{20, -3, 100000},
                                          std::vector<double>{0.03, 5e-05, 4000, -1.5},
                                          std::vector<std::string>{"gyro.x", "", "b"},
                                          std::vector<std::int64_t>{},
                                          std::vector<double>{},
                                          std::vector<std::string>{"0.5 * a + b"}};
  EXPECT_EQ(format_value(values[0]), "20, -3, 100000");
  EXPECT_EQ(format_value(values[1]), "0.03, 5e-05, 4000, -1.5");
  EXPECT_EQ(format_value(values[2]), "gyro.x, , b");
  EXPECT_EQ(format_value(values[3]), "");
  // WHEN each is formatted and parsed back as its type THEN it is the same value
  const ParamType types[] = {ParamType::IntList, ParamType::DoubleList, ParamType::StringList,
                             ParamType::IntList, ParamType::DoubleList, ParamType::StringList};
  for (std::size_t k = 0; k < values.size(); ++k) {
    const ParamTable table = {param_required("v", types[k], "a list")};
    const auto set = resolve_params(table, raw({{"v", format_value(values[k])}}), "t");
    EXPECT_EQ(set.value("v"), values[k]) << format_value(values[k]);
  }
  // AND describe_params shows the list types, defaults as typed and each item's range
  const std::string d = describe_params(kListTable);
  EXPECT_THAT(d, HasSubstr("int list"));
  EXPECT_THAT(d, HasSubstr("=20, 10"));
  EXPECT_THAT(d, HasSubstr("[1, 100] neurons"));
  EXPECT_THAT(d, HasSubstr("{x|y|z}"));
  EXPECT_STREQ(to_string(ParamType::StringList), "string list");
}

TEST(Params, ARequiredListHasNoDefault) {
  const ParamTable table = {param_required("sizes", ParamType::IntList, "layer sizes")};
  EXPECT_THAT([&] { resolve_params(table, {}, "t"); },
              ThrowsMessage<Error>(HasSubstr("missing required parameter `sizes` (int list")));
  EXPECT_EQ(resolve_params(table, raw({{"sizes", "3"}}), "t").get_int_list("sizes"),
            (std::vector<std::int64_t>{3}));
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
