// The robustness table: one network and the PID flown through the attitude step test under each of a list
// of conditions (the nominal airframe, perturbed airframes, a gyro bias, a constant torque), with the same
// seeds for both. Per condition and controller: the RMSE and its ratio to the PID's, crashes, fallback
// engagements (the held rule and the fork's) and the plateau error of each hold. `snnpilot robustness` and
// the demo's report call the same code.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "snnpilot/flight/json.hpp"
#include "snnpilot/pipeline/flights.hpp"

namespace snnpilot::pipeline {

/// A condition: a name and the sim-config overrides that make it (empty: the nominal airframe).
struct Condition {
  std::string name;
  std::vector<std::string> sim_configs;
  std::string what;  ///< one line for the table's legend
};

/// nominal, then config/airframes/{heavy,light,gyro_bias,offset}.xml of the source tree.
std::vector<Condition> default_conditions();
/// The model selection's conditions: nominal, then config/airframes/validation/{heavier,lighter,gyro_bias,
/// torque}.xml: other airframes and disturbances than the test's, so that choosing on them does not tune to
/// those.
std::vector<Condition> validation_conditions();
/// "NAME=FILE" (repeatable FILE: "NAME=A.xml,B.xml"); throws Error naming the expected form.
Condition parse_condition(const std::string& spec);

struct RobustnessRow {
  std::string condition, controller;
  double rmse_deg = 0;      ///< estimated roll, mean of runs
  double ratio_to_pid = 0;  ///< rmse / the PID's on the same condition and seeds
  int runs = 0, crashes = 0;
  std::uint64_t engagements = 0, fork_engagements = 0;
  int longest_over_steps = 0;
  std::vector<double> plateau_per_hold_deg;  ///< estimated roll − setpoint over each hold's last 0.5 s
  double plateau_max_abs_deg = 0;
};

struct RobustnessOptions {
  std::vector<Condition> conditions = default_conditions();
  int runs = 10;
  std::uint64_t base_seed = 30001;  ///< run k of every condition flies seed base + k
  bool hold_shadow_integral = true;
  bool progress = true;  ///< one line per condition on stdout
};

/// Flies `network` and the PID under every condition. `network_label` names the network's rows.
std::vector<RobustnessRow> run_robustness(Controller& network, const std::string& network_label,
                                          const RobustnessOptions& o);

/// A constant body torque that steps in while the drone hovers level: the error it leaves 3 s later.
struct TorqueStepOptions {
  double roll_nm = 0, pitch_nm = 0;      ///< the torque [N*m] (torque_step_options(): offset.xml's)
  double onset_s = 2.0;                  ///< flight time it starts at
  double after_s = 3.0, window_s = 0.5;  ///< the error is averaged over [onset + after, + window]
  SimSetup sim;                          ///< base airframe and seed (the torque is set on top)
  bool hold_shadow_integral = true;
  double crash_tilt_deg = StepTestOptions{}.crash_tilt_deg;  ///< the step test's crash rule
};

struct TorqueStepResult {
  bool crashed = false;            ///< tilted past crash_tilt_deg or touched the ground
  double roll_err_deg = NAN;       ///< mean of estimated roll − setpoint over the window (signed)
  double pitch_err_deg = NAN;      ///< the same for pitch
  double roll_mean_abs_deg = NAN;  ///< mean of |estimated roll − setpoint| over the window: the steady error
                                   ///< and the ripple around it
  double max_abs_deg() const;  ///< the larger of the two magnitudes (NaN after a crash)
};

/// The robustness table's torque step: the torque of its `offset` condition (config/airframes/offset.xml,
/// read from the file), the other fields at their defaults.
TorqueStepOptions torque_step_options();

/// Flies `c` through the hover profile with the torque stepping in (pipeline/README.md, "Other commands").
TorqueStepResult run_torque_step(Controller& c, const TorqueStepOptions& o);

/// The torque step over `runs` seeds (o.sim.seed + k) for a network and for the PID.
struct TorqueStepSummary {
  std::string controller;
  int runs = 0, crashes = 0;
  double mean_deg = NAN;   ///< mean over the runs that flew of max_abs_deg()
  double worst_deg = NAN;  ///< the largest of them
};
std::vector<TorqueStepSummary> run_torque_steps(Controller& network, const std::string& network_label,
                                                const TorqueStepOptions& o, int runs);
/// Two lines of Markdown: a table of the summaries and what was flown.
std::string torque_step_markdown(const std::vector<TorqueStepSummary>& s, const TorqueStepOptions& o);
flight::JsonObject torque_step_json(const std::vector<TorqueStepSummary>& s);

/// One network's figures over a robustness run, for ranking candidates (the demo's selection). Counts are
/// summed over conditions; an engagement counts only beyond the PID's own on the same condition and seeds.
struct ValidationScore {
  int crashes = 0;
  std::uint64_t excess_engagements = 0;
  double mean_ratio = 0;  ///< mean over conditions of the RMSE ratio to the PID
  /// The better of two: fewer crashes, then fewer excess engagements, then the lower mean ratio.
  bool operator<(const ValidationScore& o) const;
};

/// The score of `network_label`'s rows among `rows` (run_robustness's). Throws Error when it has none or a
/// condition has no PID row.
ValidationScore validation_score(const std::vector<RobustnessRow>& rows, const std::string& network_label);

/// The model selection's Markdown (the demo's report/selection.md): the candidates, the seeds and the rule,
/// then a row per candidate k (scores[k], `best` marked chosen) with, per condition of `ro`, the network's
/// ratio to the PID / fallback engagements / largest plateau from rows[k] (run_robustness's, on ro).
std::string selection_markdown(const std::vector<std::vector<RobustnessRow>>& rows,
                               const std::vector<ValidationScore>& scores, int best,
                               const RobustnessOptions& ro);

/// The table as Markdown (one row per condition and controller) with a legend of the conditions.
std::string robustness_markdown(const std::vector<RobustnessRow>& rows, const std::vector<Condition>& conds);
/// The rows as JSON: {condition: {controller: {rmse_deg, ratio_to_pid, …}}}.
flight::JsonObject robustness_json(const std::vector<RobustnessRow>& rows);

}  // namespace snnpilot::pipeline
