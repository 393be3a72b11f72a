// The paper's step-test metrics (docs/method.md §6): RMSE between the roll setpoint and the roll (true and
// estimated), the average SD (per run, the standard deviation of the run minus the mean response of all
// runs; averaged), the 10–90 % rise time and the overshoot of each setpoint transition, and the plateau
// error of each hold (the mean error over its last 0.5 s: what is left when the response has settled).
#pragma once

#include <cstddef>
#include <vector>

namespace snnpilot::flight {

/// One run of the step test, sampled at the control rate.
struct StepRun {
  std::vector<double> t_s, setpoint_deg, true_deg, est_deg;
};

/// A jump of the setpoint at sample `begin`, holding `to` until `end` (exclusive).
struct Transition {
  std::size_t begin = 0, end = 0;
  double from = 0, to = 0;
};

std::vector<Transition> find_transitions(const std::vector<double>& setpoint);

/// Time from the first 10 % crossing to the first 90 % crossing of the transition (s); NaN if never.
double rise_time_s(const std::vector<double>& t_s, const std::vector<double>& y, const Transition& tr);
/// Time from the transition to the first 50 % crossing (s); NaN if never.
double time_to_half_s(const std::vector<double>& t_s, const std::vector<double>& y, const Transition& tr);
/// Largest excursion beyond the new setpoint, in % of the step size (0 if none).
double overshoot_pct(const std::vector<double>& y, const Transition& tr);
double rmse(const std::vector<double>& a, const std::vector<double>& b);
/// The hold's steady error: mean of y − setpoint over the transition's last `window_s` seconds (the whole
/// hold when it is shorter); NaN for an empty hold.
double plateau_error_deg(const std::vector<double>& t_s, const std::vector<double>& y, const Transition& tr,
                         double window_s = 0.5);

/// One signal's figures (true or estimated roll), averaged over runs and transitions.
struct SignalMetrics {
  double rmse_deg = 0;
  double avg_sd_deg = 0;
  double rise_time_s = 0;
  double time_to_half_s = 0;
  double overshoot_pct = 0;
  std::vector<double> rmse_per_run, sd_per_run, rise_per_run, overshoot_per_run;
  /// Per hold (transition), plateau_error_deg averaged over the runs (signed), and the largest |·| of them.
  std::vector<double> plateau_per_hold_deg;
  double plateau_max_abs_deg = 0;
};

struct StepTestMetrics {
  int runs = 0;
  int transitions = 0;
  SignalMetrics true_roll, est_roll;
};

/// All runs must have the same length and setpoint (the paper aligns them on the setpoint).
StepTestMetrics step_test_metrics(const std::vector<StepRun>& runs);

/// Mean response over runs, sample by sample.
std::vector<double> mean_response(const std::vector<std::vector<double>>& runs);

}  // namespace snnpilot::flight
