// An enum's name table serves both directions, and says what it does not know.
#include "snnpilot/common/enum_names.hpp"

#include <gtest/gtest.h>

using namespace snnpilot;

namespace {
enum class Colour { red = 1, green = 2, blue = 4 };
constexpr EnumName<Colour> kColourNames[] = {
    {Colour::red, "red"}, {Colour::green, "green"}, {Colour::blue, "blue"}};
}  // namespace

TEST(EnumNames, NamesAndValuesGoBothWays) {
  for (const auto& n : kColourNames) {
    EXPECT_STREQ(name_of(kColourNames, n.value), n.name);
    EXPECT_EQ(value_of(kColourNames, n.name), n.value);
  }
  static_assert(name_of(kColourNames, Colour::green)[0] == 'g');  // usable at compile time
}

TEST(EnumNames, AnUnknownNameOrValueIsSaidSoAndTheNamesListed) {
  EXPECT_EQ(value_of(kColourNames, "Red"), std::nullopt);  // exact match only
  EXPECT_EQ(value_of(kColourNames, ""), std::nullopt);
  EXPECT_STREQ(name_of(kColourNames, static_cast<Colour>(3)), "?");
  EXPECT_STREQ(name_of(kColourNames, static_cast<Colour>(3), "none"), "none");
  EXPECT_EQ(names_joined(kColourNames), "red, green, blue");
  EXPECT_EQ(names_joined(kColourNames, "|"), "red|green|blue");
  EXPECT_EQ(names_list(kColourNames), (std::vector<std::string>{"red", "green", "blue"}));
}
