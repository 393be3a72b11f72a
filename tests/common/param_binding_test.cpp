// ParamBinding: each declaration stores its value into the member it names, defaults fill what is not
// given, bad values fail in resolve_params with their file and line, and a declaration whose type does not
// match its member is refused when the binding is built.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "snnpilot/common/param_binding.hpp"

using namespace snnpilot;
using ::testing::HasSubstr;

namespace {

enum class Layout { x, plus };
constexpr EnumName<Layout> kLayoutNames[] = {{Layout::x, "x"}, {Layout::plus, "plus"}};

struct Gains {
  float kp = -1;
};

struct Airframe {
  double mass_kg = -1;
  int motors = -1;
  std::uint64_t seed = 0;
  bool ground = false;
  std::string name;
  Layout layout = Layout::plus;
  Gains rate;
  double scale[2] = {-1, -1};
};

const ParamBinding<Airframe>& binding() {
  static const ParamBinding<Airframe> b =
      ParamBinding<Airframe>()
          .bind(&Airframe::mass_kg, param_double("mass_kg", 0.035, "kg", 0.01, 0.2, "take-off mass"))
          .bind(&Airframe::motors, param_int("motors", 4, "", 3, 8, "motor count"))
          .bind(&Airframe::seed, param_int("seed", 7, "", 0, 9.0e15, "seed"))
          .bind(&Airframe::ground, param_bool("ground", true, "a floor"))
          .bind(&Airframe::name, param_string("name", "cf", "what it is called"))
          .bind_enum(&Airframe::layout, param_string("layout", "x", "motor layout"), kLayoutNames)
          .bind(&Airframe::rate, &Gains::kp, param_double("rate.kp", 250, "", 0, 1000, "rate P gain"))
          .bind_with(param_double("scale_1", 1.0, "", 0.5, 1.5, "first scale"),
                     [](Airframe& a, const ParamValue& v) { a.scale[0] = std::get<double>(v); });
  return b;
}

struct Net {
  std::vector<int> layers = {-1};
  std::vector<std::int64_t> seeds = {-1};
  std::vector<double> taus = {-1};
  std::vector<float> gains = {-1};
  std::vector<std::string> freeze = {"?"};
};

const ParamBinding<Net>& net_binding() {
  static const ParamBinding<Net> b =
      ParamBinding<Net>()
          .bind(&Net::layers, param_int_list("layers", {200, 100}, "neurons", 1, 1000, "layer sizes"))
          .bind(&Net::seeds, param_int_list("seeds", {}, "", 0, {}, "seeds"))
          .bind(&Net::taus, param_double_list("taus", {4.0}, "ms", 4.0, 1e6, "time constants"))
          .bind(&Net::gains, param_double_list("gains", {0.5}, "", {}, {}, "gains"))
          .bind(&Net::freeze, param_string_list("freeze", {}, "tensors not trained"));
  return b;
}

}  // namespace

TEST(ParamBinding, ListMembersTakeListParameters) {
  // GIVEN no values THEN every list member holds its default (an empty default empties the member)
  const Net d = net_binding().resolve({}, "net");
  EXPECT_EQ(d.layers, (std::vector<int>{200, 100}));
  EXPECT_TRUE(d.seeds.empty());
  EXPECT_EQ(d.taus, (std::vector<double>{4.0}));
  EXPECT_EQ(d.gains, (std::vector<float>{0.5f}));
  EXPECT_TRUE(d.freeze.empty());
  // WHEN lists are given THEN they go to their members, converted to the member's element type
  const RawParams raw = {{"layers", {"20, 10, 5", {"n.xml", 2}}},
                         {"seeds", {"9000000000000", {"n.xml", 3}}},
                         {"taus", {"4, 3000", {"n.xml", 4}}},
                         {"gains", {"0.1", {"n.xml", 5}}},
                         {"freeze", {"readout.w, leak_i", {"n.xml", 6}}}};
  const Net n = net_binding().resolve(raw, "net");
  EXPECT_EQ(n.layers, (std::vector<int>{20, 10, 5}));
  EXPECT_EQ(n.seeds, (std::vector<std::int64_t>{9000000000000}));
  EXPECT_EQ(n.taus, (std::vector<double>{4.0, 3000.0}));
  EXPECT_EQ(n.gains, (std::vector<float>{0.1f}));
  EXPECT_EQ(n.freeze, (std::vector<std::string>{"readout.w", "leak_i"}));
  // AND a bad item fails in resolve with its file, line and position
  EXPECT_THAT(
      [] {
        net_binding().resolve({{"layers", {"20, 0", {"n.xml", 7}}}}, "net");
      },
      ::testing::ThrowsMessage<Error>(
          ::testing::AllOf(HasSubstr("n.xml:7"), HasSubstr("item 2 of 2, `0`"), HasSubstr("[1, 1000]"))));
}

TEST(ParamBinding, DefaultsFillEveryBoundMember) {
  const Airframe a = binding().resolve({}, "airframe");
  EXPECT_DOUBLE_EQ(a.mass_kg, 0.035);
  EXPECT_EQ(a.motors, 4);
  EXPECT_EQ(a.seed, 7u);
  EXPECT_TRUE(a.ground);
  EXPECT_EQ(a.name, "cf");
  EXPECT_EQ(a.layout, Layout::x);
  EXPECT_FLOAT_EQ(a.rate.kp, 250.f);
  EXPECT_DOUBLE_EQ(a.scale[0], 1.0);
  EXPECT_DOUBLE_EQ(a.scale[1], -1.0);  // not bound: untouched
  // AND the table lists each parameter once, in declaration order, the enum's names as its choices
  ASSERT_EQ(binding().table().size(), 8u);
  EXPECT_EQ(binding().table()[5].name, "layout");
  EXPECT_EQ(binding().table()[5].choices, (std::vector<std::string>{"x", "plus"}));
}

TEST(ParamBinding, GivenValuesGoToTheirMembers) {
  const RawParams raw = {{"mass_kg", {"0.05", {"a.xml", 3}}}, {"motors", {"6", {"a.xml", 4}}},
                         {"ground", {"false", {"a.xml", 5}}}, {"layout", {"plus", {"a.xml", 6}}},
                         {"rate.kp", {"120", {"a.xml", 7}}},  {"scale_1", {"0.75", {"a.xml", 8}}}};
  const Airframe a = binding().resolve(raw, "airframe");
  EXPECT_DOUBLE_EQ(a.mass_kg, 0.05);
  EXPECT_EQ(a.motors, 6);
  EXPECT_FALSE(a.ground);
  EXPECT_EQ(a.layout, Layout::plus);
  EXPECT_FLOAT_EQ(a.rate.kp, 120.f);
  EXPECT_DOUBLE_EQ(a.scale[0], 0.75);
}

TEST(ParamBinding, BadValuesFailWithFileLineAndRange) {
  try {
    binding().resolve({{"motors", {"9", {"a.xml", 12}}}}, "airframe");
    FAIL() << "motors=9 accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("a.xml:12"));
    EXPECT_THAT(e.what(), HasSubstr("[3, 8]"));
  }
  try {
    binding().resolve({{"layout", {"h", {"a.xml", 2}}}}, "airframe");
    FAIL() << "layout=h accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected one of: x, plus"));
  }
  EXPECT_THROW(binding().resolve({{"wheels", {"4", {"a.xml", 1}}}}, "airframe"), Error);
}

TEST(ParamBinding, ADeclarationOfAnotherTypeThanItsMemberIsRefused) {
  EXPECT_THROW(ParamBinding<Airframe>().bind(&Airframe::mass_kg, param_int("mass_kg", 1, "", 0, 2, "")),
               std::logic_error);
  EXPECT_THROW(ParamBinding<Airframe>().bind(&Airframe::name, param_bool("name", true, "")),
               std::logic_error);
  EXPECT_THROW(ParamBinding<Airframe>().bind_enum(&Airframe::layout, param_int("layout", 0, "", 0, 1, ""),
                                                  kLayoutNames),
               std::logic_error);
}

TEST(ParamBinding, AListDeclarationOfAnotherTypeThanItsMemberIsRefused) {
  // a list of another element type, a scalar for a list member and a list for a scalar member
  EXPECT_THROW(ParamBinding<Net>().bind(&Net::layers, param_double_list("layers", {}, "", {}, {}, "")),
               std::logic_error);
  EXPECT_THROW(ParamBinding<Net>().bind(&Net::taus, param_int_list("taus", {}, "", {}, {}, "")),
               std::logic_error);
  EXPECT_THROW(ParamBinding<Net>().bind(&Net::freeze, param_string("freeze", "", "")), std::logic_error);
  EXPECT_THROW(ParamBinding<Net>().bind(&Net::gains, param_string_list("gains", {}, "")), std::logic_error);
  EXPECT_THROW(
      ParamBinding<Airframe>().bind(&Airframe::mass_kg, param_double_list("mass_kg", {}, "", {}, {}, "")),
      std::logic_error);
  EXPECT_THROW(ParamBinding<Airframe>().bind(&Airframe::name, param_string_list("name", {}, "")),
               std::logic_error);
  // AND the message names both types
  try {
    ParamBinding<Net>().bind(&Net::layers, param_string_list("layers", {}, ""));
    FAIL() << "a string list bound to std::vector<int>";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("`layers` is declared string list but its member is int list"));
  }
}
