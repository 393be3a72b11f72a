// The robustness table: conditions, the network's rows beside the PID's on the same seeds, the Markdown and
// JSON forms, and the condition syntax.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "snnpilot/common/error.hpp"
#include "snnpilot/expert/expert.hpp"
#include "snnpilot/expert/fallback.hpp"
#include "snnpilot/pipeline/flights.hpp"
#include "snnpilot/pipeline/robustness.hpp"
#include "snnpilot/sim/params.hpp"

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

TEST(Robustness, TheValidationConditionsAreOtherAirframesThanTheTests) {
  const auto v = validation_conditions();
  const auto t = default_conditions();
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(v[0].name, "nominal");
  for (std::size_t k = 1; k < v.size(); ++k) {
    ASSERT_EQ(v[k].sim_configs.size(), 1u);
    EXPECT_TRUE(std::filesystem::exists(v[k].sim_configs[0])) << v[k].sim_configs[0];
    for (const auto& c : t) {
      EXPECT_NE(v[k].name, c.name);
      for (const auto& f : c.sim_configs) EXPECT_NE(v[k].sim_configs[0], f);
    }
  }
}

TEST(Robustness, ThePidKeepsAMarginToTheSwitchOnEveryValidationCondition) {
  // GIVEN the model selection's conditions, 3 runs each on validation seeds
  expert::ExpertController e;
  RobustnessOptions o;
  o.conditions = validation_conditions();
  o.runs = 3;
  o.base_seed = 50001;
  o.progress = false;
  // WHEN the PID flies them
  const auto rows = run_robustness(e, "expert", o);
  // THEN it never crashes nor engages, and its longest stretch over the limit ends 2 steps or more before the
  // switch's engage_steps: a condition the reference itself hardly flies ranks networks by noise
  const int engage = expert::FallbackRule{}.engage_steps;
  for (const auto& r : rows) {
    if (r.controller != "PID") continue;
    EXPECT_EQ(r.crashes, 0) << r.condition;
    EXPECT_EQ(r.engagements, 0u) << r.condition;
    EXPECT_LE(r.longest_over_steps, engage - 2) << r.condition;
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

RobustnessRow row(const std::string& condition, const std::string& controller, double ratio, int crashes,
                  std::uint64_t engagements) {
  RobustnessRow r;
  r.condition = condition;
  r.controller = controller;
  r.ratio_to_pid = ratio;
  r.crashes = crashes;
  r.engagements = engagements;
  return r;
}

TEST(Robustness, TheValidationScoreRanksCrashesThenEngagementsBeyondThePidsThenTheRatio) {
  // GIVEN two conditions where the PID engages once on the second
  const std::vector<RobustnessRow> rows = {row("nominal", "a", 1.10, 0, 0), row("nominal", "PID", 1.0, 0, 0),
                                           row("light", "a", 1.30, 0, 3),   row("light", "PID", 1.0, 0, 1),
                                           row("nominal", "b", 1.20, 0, 0), row("light", "b", 1.20, 0, 1),
                                           row("nominal", "c", 1.00, 1, 0), row("light", "c", 1.00, 0, 0)};
  // WHEN each network is scored
  const ValidationScore a = validation_score(rows, "a"), b = validation_score(rows, "b"),
                        c = validation_score(rows, "c");
  // THEN engagements count only beyond the PID's, and the ratio is the mean over conditions
  EXPECT_EQ(a.excess_engagements, 2u);
  EXPECT_EQ(b.excess_engagements, 0u);
  EXPECT_DOUBLE_EQ(a.mean_ratio, 1.20);
  EXPECT_EQ(c.crashes, 1);
  // AND a crash outweighs engagements, engagements outweigh the ratio
  EXPECT_TRUE(b < a);
  EXPECT_TRUE(a < c);
  EXPECT_FALSE(a < b);
  // AND with equal counts the lower ratio wins
  const std::vector<RobustnessRow> tie = {row("nominal", "x", 1.05, 0, 0), row("nominal", "PID", 1, 0, 0),
                                          row("nominal", "y", 1.04, 0, 0)};
  EXPECT_TRUE(validation_score(tie, "y") < validation_score(tie, "x"));
}

TEST(Robustness, AValidationScoreNeedsTheNetworksRowsAndThePids) {
  const std::vector<RobustnessRow> rows = {row("nominal", "a", 1.1, 0, 0)};
  EXPECT_THROW(validation_score(rows, "a"), Error);  // no PID row for nominal
  EXPECT_THROW(validation_score(rows, "b"), Error);  // no rows of b
}

TEST(Robustness, TheTorqueStepMeasuresTheErrorThreeSecondsAfterTheTorqueStepsIn) {
  // GIVEN the expert and the torque step (config/airframes/offset.xml's torque from 2 s), 2 seeds
  expert::ExpertController e;
  TorqueStepOptions o = torque_step_options();
  o.sim.seed = 11;
  // (the torque the table's offset condition flies from the start)
  SimSetup offset;
  for (const auto& c : default_conditions())
    if (c.name == "offset") offset.configs = c.sim_configs;
  ASSERT_FALSE(offset.configs.empty());
  const auto sp = load_sim(offset);
  ASSERT_NE(sp.torque_offset_roll_nm, 0.0);
  EXPECT_EQ(o.roll_nm, sp.torque_offset_roll_nm);
  EXPECT_EQ(o.pitch_nm, sp.torque_offset_pitch_nm);
  // WHEN it flies, and again with the torque only after the window
  const auto s = run_torque_steps(e, "expert", o, 2);
  TorqueStepOptions late = o;
  late.onset_s = 10.0;
  late.after_s = -7.5;  // the same window of flight time, [5.0, 5.5] s, before this onset
  const TorqueStepResult calm = run_torque_step(e, late);
  const TorqueStepResult hit = [&] {
    TorqueStepOptions early = o;
    early.after_s = 0.1;  // 0.1 s after the onset: the integrals have not caught up yet
    return run_torque_step(e, early);
  }();
  // THEN both rows are the expert's, on the same seeds: equal; and its integrals bring the error under 0.5°
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].controller, "expert");
  EXPECT_EQ(s[1].controller, "PID");
  EXPECT_EQ(s[0].mean_deg, s[1].mean_deg);
  EXPECT_EQ(s[0].crashes, 0);
  EXPECT_LT(s[0].worst_deg, 0.5);
  EXPECT_LE(s[0].mean_deg, s[0].worst_deg);
  // AND the measurement sees the torque: right after the step the error is larger than without it
  EXPECT_FALSE(calm.crashed || hit.crashed);
  EXPECT_GT(hit.max_abs_deg(), calm.max_abs_deg());
  EXPECT_THAT(torque_step_markdown(s, o), HasSubstr("| hover | expert | 0/2 |"));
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
