#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "scratch.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/flight/json.hpp"
#include "snnpilot/flight/metrics.hpp"
#include "snnpilot/flight/svg_plot.hpp"

using namespace snnpilot::flight;
using ::testing::HasSubstr;

namespace {
// The step sequence with an exact first-order response of time constant tau.
StepRun first_order_run(double tau, double offset = 0) {
  StepRun r;
  double y = 0;
  for (int k = 0; k < 3750; ++k) {
    const double t = k * 0.002;
    const double sp = t < 2.0 ? 0 : t < 3.5 ? 10 : t < 5.0 ? -10 : 0;
    y = sp + (y - sp) * std::exp(-0.002 / tau);
    r.t_s.push_back(t);
    r.setpoint_deg.push_back(sp);
    r.true_deg.push_back(y + offset);
    r.est_deg.push_back(y + offset);
  }
  return r;
}

// A hand-made run of n samples at 500 Hz: the setpoint steps from 0 to 10° at sample step_at, the true
// angle at sample k is true_deg(k).
StepRun one_step_run(int n, int step_at, const std::function<double(int)>& true_deg) {
  StepRun r;
  for (int k = 0; k < n; ++k) {
    r.t_s.push_back(k * 0.002);
    r.setpoint_deg.push_back(k < step_at ? 0 : 10);
    r.true_deg.push_back(true_deg(k));
  }
  return r;
}
}  // namespace

TEST(Metrics, FirstOrderResponseHasTheAnalyticFigures) {
  // GIVEN a first-order response with tau = 0.1 s to the 0 / +10 / -10 / 0 sequence
  const auto m = step_test_metrics({first_order_run(0.1)});
  // THEN rise 10–90 % = tau·ln 9, half-way at tau·ln 2 (to the 2 ms sample), no overshoot,
  // RMSE = sqrt(tau/2 · (10² + 20² + 10²) / 7.5 s) = sqrt(40·tau)
  EXPECT_EQ(m.transitions, 3);
  EXPECT_NEAR(m.est_roll.rise_time_s, 0.1 * std::log(9.0), 0.0025);
  EXPECT_NEAR(m.est_roll.time_to_half_s, 0.1 * std::log(2.0), 0.0025);
  EXPECT_NEAR(m.est_roll.overshoot_pct, 0.0, 1e-9);
  EXPECT_NEAR(m.est_roll.rmse_deg, std::sqrt(40.0 * 0.1), 0.03);
}

TEST(Metrics, AverageSdIgnoresConstantOffsetsButSeesShapes) {
  // GIVEN two runs that differ only by a constant offset: as in the paper (np.std of run - mean), SD 0
  auto m = step_test_metrics({first_order_run(0.1, 0.5), first_order_run(0.1, -0.5)});
  EXPECT_NEAR(m.est_roll.avg_sd_deg, 0.0, 1e-9);
  // GIVEN two runs of different speed: SD > 0
  m = step_test_metrics({first_order_run(0.08), first_order_run(0.12)});
  EXPECT_GT(m.est_roll.avg_sd_deg, 0.1);
}

TEST(Metrics, OvershootIsMeasuredBeyondTheNewSetpoint) {
  const StepRun r = one_step_run(100, 10, [](int k) { return k < 20 ? 0 : k < 30 ? 12 : 10; });
  const auto tr = find_transitions(r.setpoint_deg);
  ASSERT_EQ(tr.size(), 1u);
  EXPECT_NEAR(overshoot_pct(r.true_deg, tr[0]), 20.0, 1e-9);
}

TEST(Metrics, PlateauErrorIsTheMeanErrorOverEachHoldsLastHalfSecond) {
  // GIVEN two runs of a first-order response (tau 0.1 s, settled long before each hold ends) held 0.4° and
  // 0.2° above every setpoint
  const auto m = step_test_metrics({first_order_run(0.1, 0.4), first_order_run(0.1, 0.2)});
  // THEN each of the three holds (+10, −10, 0) has the mean offset 0.3° as its plateau error
  ASSERT_EQ(m.est_roll.plateau_per_hold_deg.size(), 3u);
  for (double p : m.est_roll.plateau_per_hold_deg) EXPECT_NEAR(p, 0.3, 1e-3);
  EXPECT_NEAR(m.est_roll.plateau_max_abs_deg, 0.3, 1e-3);
  // AND over a hand-made hold the window is its last 0.5 s only: 1 s at 10° whose last 0.5 s read 9°
  const StepRun r = one_step_run(600, 100, [](int k) { return k < 100 ? 0 : k < 350 ? 20 : 9; });
  const auto tr = find_transitions(r.setpoint_deg);
  EXPECT_NEAR(plateau_error_deg(r.t_s, r.true_deg, tr[0]), -1.0, 1e-9);
  EXPECT_NEAR(plateau_error_deg(r.t_s, r.true_deg, tr[0], 0.7), (-1.0 * 250 + 10.0 * 100) / 350, 1e-9);
}

TEST(SvgPlot, WritesEverySeriesAndNiceTicks) {
  EXPECT_THAT(nice_ticks(0, 7.5), ::testing::ElementsAre(0, 1, 2, 3, 4, 5, 6, 7));
  EXPECT_THAT(nice_ticks(-18, 18), ::testing::ElementsAre(-15, -10, -5, 0, 5, 10, 15));
  std::vector<Series> s = {{"run", {0, 1, 2}, {0, 1, 4}, "#f00", 1.0, 0.3},
                           {"mean & co", {0, 1, 2}, {0, NAN, 3}, "#00f", 2.5, 1.0}};
  PlotOptions o;
  o.title = "Roll <step>";
  const std::string svg = svg_line_plot(s, o);
  EXPECT_THAT(svg, HasSubstr("<svg xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_THAT(svg, HasSubstr("Roll &lt;step&gt;"));
  EXPECT_THAT(svg, HasSubstr("mean &amp; co"));
  // the NaN splits the second series into two polylines: three in all
  std::size_t n = 0;
  for (std::size_t p = svg.find("<polyline"); p != std::string::npos; p = svg.find("<polyline", p + 1)) ++n;
  EXPECT_EQ(n, 3u);
  EXPECT_THAT(svg, HasSubstr("</svg>"));
}

TEST(Json, WritesNestedObjectsInOrderAndNullForNonFinite) {
  JsonObject inner;
  inner.set("rmse_deg", 2.5).set("per_run", std::vector<double>{1, NAN});
  JsonObject j;
  j.set("command", "steptest").set("runs", 10).set("ok", true).set("est", inner).set("a_last", "x\"y");
  const std::string s = j.str();
  EXPECT_THAT(s, HasSubstr("\"command\": \"steptest\""));
  // THEN it reads back as written: keys in insertion order, NaN as null, the quote escaped
  const auto back = nlohmann::ordered_json::parse(s);
  std::vector<std::string> keys;
  for (const auto& [k, v] : back.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"command", "runs", "ok", "est", "a_last"}));
  EXPECT_EQ(back["runs"], 10);
  EXPECT_EQ(back["a_last"], "x\"y");
  EXPECT_DOUBLE_EQ(json_number(back["est"], "rmse_deg"), 2.5);
  EXPECT_TRUE(back["est"]["per_run"][1].is_null());
  EXPECT_TRUE(std::isnan(json_number(back["est"], "absent")));
}

TEST(Json, ReadJsonNamesTheFileAndTheByteOfASyntaxError) {
  const std::string dir = snnpilot::test::scratch_dir("json_read").string();
  const std::string good = dir + "/good.json", bad = dir + "/bad.json";
  JsonObject j;
  j.set("held", 10);
  j.write(good);
  EXPECT_DOUBLE_EQ(json_number(read_json(good), "held"), 10.0);
  std::ofstream(bad) << "{\"held\": 10,, }";
  try {
    read_json(bad);
    FAIL() << "a broken file was read";
  } catch (const snnpilot::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad));
    EXPECT_THAT(e.what(), HasSubstr("at byte 13"));
  }
  // AND a folder or a device is refused before anything is read
  EXPECT_THROW(read_json(dir), snnpilot::Error);
  EXPECT_THROW(read_json("/dev/zero"), snnpilot::Error);
}
