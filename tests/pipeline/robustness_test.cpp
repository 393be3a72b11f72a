// The robustness table: conditions, the network's rows beside the PID's on the same seeds, the Markdown and
// JSON forms, and the condition syntax.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include <fmt/format.h>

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

RobustnessRow table_row(const std::string& condition, const std::string& controller, double rmse,
                        double ratio, int runs, int crashes, std::uint64_t engagements, std::uint64_t fork,
                        int longest, std::vector<double> holds, double plateau_max) {
  RobustnessRow r = row(condition, controller, ratio, crashes, engagements);
  r.rmse_deg = rmse;
  r.runs = runs;
  r.fork_engagements = fork;
  r.longest_over_steps = longest;
  r.plateau_per_hold_deg = std::move(holds);
  r.plateau_max_abs_deg = plateau_max;
  return r;
}

TEST(Robustness, TheMarkdownIsATableOfEveryRowThenTheLegend) {
  // GIVEN two conditions, the network's second crashed in every run (no figures, no holds)
  const std::vector<Condition> conds = {{"nominal", {}, "the step test's airframe"},
                                        {"light", {"light.xml"}, "-20 % mass"}};
  const std::vector<RobustnessRow> rows = {
      table_row("nominal", "net", 2.92, 1.0714, 10, 0, 0, 0, 19, {0.41, -0.41, -0.11}, 0.41),
      table_row("nominal", "PID", 2.72, 1.0, 10, 0, 0, 0, 13, {0.22, -0.14, -0.06}, 0.22),
      table_row("light", "net", NAN, NAN, 2, 2, 3, 5, 40, {}, NAN),
      table_row("light", "PID", 2.73, 1.0, 2, 0, 0, 0, 11, {0.25}, 0.25)};
  // WHEN it is written
  const std::string md = robustness_markdown(rows, conds);
  // THEN a row per condition and controller ("n/a" for what was not measured), the conditions, then a
  // legend that gives the fallback rule's own limit and debounce
  const std::string table =
      "| condition | controller | RMSE [deg] | / PID | crashes | fallback (fork) | longest | plateau per "
      "hold [deg] | max abs |\n"
      "|---|---|---|---|---|---|---|---|---|\n"
      "| nominal | net | 2.92 | 1.071 | 0/10 | 0 (0) | 19 | 0.41 / -0.41 / -0.11 | 0.41 |\n"
      "| nominal | PID | 2.72 | 1.000 | 0/10 | 0 (0) | 13 | 0.22 / -0.14 / -0.06 | 0.22 |\n"
      "| light | net | n/a | n/a | 2/2 | 3 (5) | 40 | | n/a |\n"
      "| light | PID | 2.73 | 1.000 | 0/2 | 0 (0) | 11 | 0.25 | 0.25 |\n"
      "\n"
      "- `nominal`: the step test's airframe\n"
      "- `light`: -20 % mass\n\nRMSE and plateau on the estimated roll";
  EXPECT_EQ(md.substr(0, table.size()), table);
  const expert::FallbackRule rule;
  EXPECT_THAT(md, HasSubstr(fmt::format("the {} deg/s switch with the shadow's attitude integrals held",
                                        rule.limit_dps)));
  EXPECT_THAT(md, HasSubstr(fmt::format("(it engages at {} steps).\n", rule.engage_steps)));
}

TEST(Robustness, TheTorqueStepMarkdownIsATableOfTheSummariesThenWhatWasFlown) {
  // GIVEN a network that flew 2 of 3 runs and a PID that crashed in all
  TorqueStepOptions o;
  o.roll_nm = 7e-4;
  o.pitch_nm = -4e-4;
  TorqueStepSummary net{"net", 3, 1, 0.224, 0.381}, pid{"PID", 3, 3, NAN, NAN};
  // WHEN the summaries are written
  // THEN a row each, "n/a" where no run flew, then the torque, its onset and the window
  EXPECT_EQ(
      torque_step_markdown({net, pid}, o),
      "| torque step | controller | crashes | error 3 s after, mean [deg] | worst [deg] |\n"
      "|---|---|---|---|---|\n"
      "| hover | net | 1/3 | 0.22 | 0.38 |\n"
      "| hover | PID | 3/3 | n/a | n/a |\n"
      "\n"
      "Hovering level, a constant body torque of 0.0007 N*m roll and -0.0004 N*m pitch steps in at 2.0 s; "
      "the error is the larger of |estimated roll - setpoint| and |pitch - setpoint|, averaged over "
      "3.0-3.5 s after the step, per run.\n");
}

TEST(Robustness, TheSelectionIsATableOfTheCandidatesScoresAndFiguresPerCondition) {
  // GIVEN three candidates flown on five validation conditions, seeds 50001…50005, with their scores
  RobustnessOptions ro;
  ro.runs = 5;
  ro.base_seed = 50001;
  ro.conditions.clear();
  for (const char* n : {"nominal", "heavier", "lighter", "gyro_bias_2", "torque"})
    ro.conditions.push_back({n, {}, ""});
  const double figures[3][5][3] = {
      {{1.085, 0, 0.54}, {1.077, 0, 0.52}, {1.095, 2, 0.35}, {1.088, 0, 0.43}, {1.079, 0, 0.41}},
      {{1.071, 0, 0.43}, {1.066, 0, 0.44}, {1.087, 0, 0.34}, {1.074, 0, 0.44}, {1.067, 0, 0.46}},
      {{1.068, 0, 0.46}, {1.058, 0, 0.42}, {1.082, 1, 0.32}, {1.073, 0, 0.42}, {1.066, 0, 0.47}}};
  const double mean_ratio[3] = {1.085, 1.073, 1.070};
  const std::uint64_t excess[3] = {2, 0, 1};
  std::vector<std::vector<RobustnessRow>> rows(3);
  std::vector<ValidationScore> scores(3);
  for (int k = 0; k < 3; ++k) {
    for (int c = 0; c < 5; ++c) {
      RobustnessRow n = row(ro.conditions[c].name, "candidate " + std::to_string(k), figures[k][c][0], 0,
                            static_cast<std::uint64_t>(figures[k][c][1]));
      n.plateau_max_abs_deg = figures[k][c][2];
      rows[k].push_back(n);
      rows[k].push_back(row(ro.conditions[c].name, "PID", 1.0, 0, 0));
    }
    scores[k].excess_engagements = excess[k];
    scores[k].mean_ratio = mean_ratio[k];
  }
  // WHEN the selection is written with candidate 1 chosen
  const std::string md = selection_markdown(rows, scores, 1, ro);
  // THEN the seeds and the rule, a row per candidate with its score, and per condition the network's figures
  EXPECT_EQ(
      md,
      "The final controller's round 2, trained 3 times with different seeds; each merged, pruned and "
      "flown on validation seeds 50001...50005 under each condition. The chosen one has the fewest "
      "crashes, then the fewest fallback engagements beyond the PID's, then the lowest mean RMSE ratio "
      "to the PID.\n"
      "\n"
      "| candidate | crashes | engagements beyond the PID's | mean / PID | nominal | heavier | lighter | "
      "gyro_bias_2 | torque |\n"
      "|---|---|---|---|---|---|---|---|---|\n"
      "| 0 | 0 | 2 | 1.085 | 1.085 / 0 / 0.54 | 1.077 / 0 / 0.52 | 1.095 / 2 / 0.35 | 1.088 / 0 / 0.43 | "
      "1.079 / 0 / 0.41 |\n"
      "| 1 (chosen) | 0 | 0 | 1.073 | 1.071 / 0 / 0.43 | 1.066 / 0 / 0.44 | 1.087 / 0 / 0.34 | 1.074 / 0 / "
      "0.44 | 1.067 / 0 / 0.46 |\n"
      "| 2 | 0 | 1 | 1.070 | 1.068 / 0 / 0.46 | 1.058 / 0 / 0.42 | 1.082 / 1 / 0.32 | 1.073 / 0 / 0.42 | "
      "1.066 / 0 / 0.47 |\n"
      "\n"
      "(per condition: ratio to the PID / fallback engagements / largest plateau [deg])\n");
  // AND a figure that was not measured reads n/a
  RobustnessOptions one = ro;
  one.conditions.resize(1);
  const std::vector<std::vector<RobustnessRow>> crashed = {{row("nominal", "c", NAN, 5, 0)}};
  ValidationScore s;
  s.crashes = 5;
  s.mean_ratio = 1.5;
  EXPECT_THAT(selection_markdown(crashed, {s}, 0, one),
              HasSubstr("| candidate | crashes | engagements beyond the PID's | mean / PID | nominal |\n"
                        "|---|---|---|---|---|\n"
                        "| 0 (chosen) | 5 | 0 | 1.500 | n/a / 0 / 0.00 |\n"));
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
