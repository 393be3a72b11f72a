// The robustness table: conditions, the network's rows beside the PID's on the same seeds, the Markdown and
// JSON forms, and the condition syntax.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "snnpilot/common/error.hpp"
#include "snnpilot/expert/expert.hpp"
#include "snnpilot/pipeline/robustness.hpp"

namespace snnpilot::pipeline {
namespace {

using ::testing::HasSubstr;

TEST(Robustness, TheDefaultConditionsAreTheRepositorysAirframes) {
  const auto c = default_conditions();
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0].name, "nominal");
  EXPECT_TRUE(c[0].sim_configs.empty());
  for (std::size_t k = 1; k < c.size(); ++k) {
    ASSERT_EQ(c[k].sim_configs.size(), 1u);
    EXPECT_TRUE(std::filesystem::exists(c[k].sim_configs[0])) << c[k].sim_configs[0];
  }
}

TEST(Robustness, TheExpertAgainstItselfIsOneTimesThePidOnEveryCondition) {
  // GIVEN the expert as the "network", the nominal airframe and the constant-torque one, 2 runs each
  expert::ExpertController e;
  RobustnessOptions o;
  o.conditions = {default_conditions()[0], default_conditions()[4]};
  o.runs = 2;
  o.progress = false;
  // WHEN the table is flown
  const auto rows = run_robustness(e, "expert", o);
  // THEN each condition has the network's row and the PID's, on the same seeds: identical figures
  ASSERT_EQ(rows.size(), 4u);
  for (int k = 0; k < 2; ++k) {
    const auto& n = rows[2 * k];
    const auto& p = rows[2 * k + 1];
    EXPECT_EQ(n.controller, "expert");
    EXPECT_EQ(p.controller, "PID");
    EXPECT_EQ(n.condition, p.condition);
    EXPECT_DOUBLE_EQ(n.ratio_to_pid, 1.0);
    EXPECT_EQ(n.crashes, 0);
    EXPECT_EQ(n.engagements, 0u);
    EXPECT_EQ(n.plateau_per_hold_deg.size(), 3u);
    EXPECT_LT(n.plateau_max_abs_deg, 0.5);  // the PID rejects the torque: its holds settle
  }
  // AND the Markdown and JSON carry every row and the legend
  const std::string md = robustness_markdown(rows, o.conditions);
  EXPECT_THAT(md, HasSubstr("| offset | PID | "));
  EXPECT_THAT(md, HasSubstr("- `offset`: "));
  EXPECT_THAT(robustness_json(rows).str(), HasSubstr("\"ratio_to_pid\""));
}

TEST(Robustness, AConditionIsNameEqualsFiles) {
  const Condition c = parse_condition("windy=a.xml,b.xml");
  EXPECT_EQ(c.name, "windy");
  EXPECT_EQ(c.sim_configs, (std::vector<std::string>{"a.xml", "b.xml"}));
  for (const char* bad : {"windy", "=a.xml", "windy=", "windy=,"}) {
    try {
      parse_condition(bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("NAME=FILE")) << bad;
    }
  }
}

}  // namespace
}  // namespace snnpilot::pipeline
