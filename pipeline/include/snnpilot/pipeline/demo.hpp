// `snnpilot demo`: the paper's method start to finish (record → train → merge → prune → DAgger-like
// second collection → evaluate → report), each stage reading and writing files in a work folder so
// any stage can be resumed (`--from STAGE`). The CLI only fills DemoConfig.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "snnpilot/snn/prune.hpp"

namespace snnpilot::pipeline {

/// The stages, in order. `merge` also prunes; `report` writes report/ and exports the final .snnw.
enum class Stage { record, train, merge, prune, dagger, steptest, report };
const std::vector<std::pair<Stage, std::string>>& stage_names();
/// Throws Error listing the stage names for an unknown one.
Stage parse_stage(const std::string& name);

/// config/randomize.xml of the source tree: the demo's airframe randomisation.
std::string default_randomization_file();

struct DemoConfig {
  std::string out = ".";   ///< demo_work/ and report/ are created in here
  std::string work_dir;    ///< default <out>/demo_work
  std::string report_dir;  ///< default <out>/report
  Stage from = Stage::record;
  std::uint64_t seed = 1;
  std::vector<std::string> sim_configs;

  // Data (simulated minutes of manual flight; the paper: 20 minutes)
  double record_minutes = 30;  ///< per dataset: augmented (disturbances) and clean (cheap: ≈400× real time)
  double flight_minutes = 0.5;  ///< one CSV per flight; Validation and Test get ≈10 % of flights each
  /// The second collection (the merged SNN flying, expert in shadow), simulated minutes. With
  /// retrain_epochs 200 it engaged the fallback once in 40 validation runs, where 4 and 100 did 5 times
  /// (docs/results.md, "The second collection").
  double dagger_minutes = 8;
  /// The shadow expert's roll/pitch attitude integrals held while the SNN flies, in the second collection
  /// and the step tests (flight::SimLoopOptions::hold_shadow_attitude_integral; docs/results.md, "The
  /// held fallback rule", says why). false: they run all the time, as in the firmware fork.
  bool hold_shadow_integral = true;
  /// The second collection's step pilot (0: none): the SNN flies the step pilot's manoeuvre
  /// (step_pilot_commander_sets) for this many more minutes, added to the augmented controllers' round 2.
  double dagger_step_pilot_minutes = 0;
  std::string disturbance = "paper";
  /// Per-flight airframe randomisation of every recording and of the second collection (a
  /// config/randomize.xml-style file; sim/randomize.hpp); empty: the nominal airframe. The step tests
  /// always fly the nominal one.
  std::string randomize = default_randomization_file();
  /// The second collection's targets with the shadow's integrals held: from a second shadow whose
  /// attitude integrals run (flight::SimLoopOptions::running_shadow_targets), so they carry the
  /// integral's response to what the SNN flew; false: the held shadow's own.
  bool dagger_running_targets = false;
  /// A third recording for the estimator only (0: none): the same pilot with a slower stick (and the
  /// disturbances), so attitudes held for a second or more — as in the step test — are in its data. Off by
  /// default.
  double slow_minutes = 0;
  std::vector<std::string> slow_commander_sets{"manual.min_bw_radps=0.5", "manual.max_bw_radps=5"};
  /// Two more recordings for the controllers (0: none): a pilot who flicks the stick and rests on the new
  /// target for 1 s (the commander's dwell, U(1, 4)/bandwidth, is under min_dwell_s at these bandwidths;
  /// a new segment may cut it short) — the step test's manoeuvre, at random amplitudes on both axes — with
  /// the disturbances (added to the augmented variants' data) and without (the clean variants'). The manual
  /// pilot's fast stick rests for a fraction of a second only, so its data hardly has a sharp edge followed
  /// by a hold. Off by default.
  double step_pilot_minutes = 0;
  std::vector<std::string> step_pilot_commander_sets{"manual.min_bw_radps=15", "manual.max_bw_radps=60",
                                                     "manual.min_dwell_s=1.0"};

  // Training (recipes in trainer/recipes; these override their keys)
  /// The estimator recipe's network is the filter's pairs with a frozen readout (estimator.xml), so one
  /// epoch writes it; a recipe that trains its other neurons needs ≈220 (`--estimator-epochs`).
  int estimator_epochs = 1;
  int controller_epochs = 200;  ///< first round
  int retrain_epochs = 200;     ///< on the union after the second collection (the un-augmented
                                ///< variants get controller_epochs + retrain_epochs in one go)
  int seq_len = 500;            ///< controllers; the estimator keeps its recipe's (estimator.xml)
  int batch = 16;
  int threads = 2;
  std::vector<std::string> estimator_sets, controller_sets;  ///< extra key=value overrides
  /// Merged layers after pruning, at most (smaller ones stay): the paper's 150-100 estimator, and 150 of
  /// the controller recipes' 200 (docs/results.md, "Network size").
  std::vector<int> prune_sizes{150, 100, 150};
  int prune_steps = 6000;  ///< at most this many steps of each Test flight for the contributions
  /// Which neurons stay (snn/prune.hpp): refit = backward elimination on the refit's residual;
  /// contribution = the paper's ranking (snn_runtime/README.md, "Prune").
  snn::PruneSelection prune_selection = snn::PruneSelection::refit;

  /// Model selection: the final controller's round 2 is trained this many times with different seeds,
  /// and the one that flies best on validation seeds (seed + 50000) under selection_conditions (names of
  /// pipeline::validation_conditions(): airframes the tests do not fly), with selection_runs runs each,
  /// ships (report/selection.md; 1: no selection).
  int candidates = 3;
  int selection_runs = 5;
  std::vector<std::string> selection_conditions{"nominal", "heavier", "lighter", "gyro_bias_2", "torque"};

  // Evaluation
  int runs = 10;
  /// The robustness table (pipeline/robustness.hpp): the final SNN and the PID on every condition, `runs`
  /// runs each, on the step test's seeds. Empty: none.
  std::vector<std::string> robustness_conditions{"nominal", "heavy", "light", "gyro_bias", "offset"};
  /// The final network cross-compiled for the Teensy 4.0 and its step counted in qemu (deploy_teensy);
  /// when the toolchain is missing the report says so and the demo goes on.
  bool teensy_report = true;
  /// Epochs of the integration task (pipeline/integrator_task.hpp) whose loss curves the report shows
  /// (0: not run).
  int integrator_task_epochs = 120;
  int delay_max_shift = 12;
  /// The time-shifted variants' target shift, 2 ms steps (the paper: ≈6). Chosen on the model selection's
  /// validation seeds and airframes (docs/results.md, "Target shift"): 8 engaged the fallback
  /// least.
  int shift = 8;
  /// The time-shifted variants' shift of the rate PID's D part (the recipes' derivative_columns), 2 ms
  /// steps: the rest of the target leads by `shift`, the D part by this (docs/method.md "The target
  /// shift"; chosen with the recipes' low-pass error term, docs/results.md "The slow error"). The other
  /// variants take both at 0.
  int derivative_shift = 5;

  /// The paper's sizes, sequence length and epochs (docs/method.md §2): 20 min of data, seq 2000, 400 epochs.
  static DemoConfig full();
  /// A miniature run (tiny networks, seconds of data) for the end-to-end test.
  static DemoConfig miniature();
};

struct StageTime {
  std::string stage;
  double wall_s = 0;
};

struct DemoResult {
  std::vector<StageTime> stages;
  std::string table;         ///< the printed table (text)
  std::string report_index;  ///< report/index.html
  std::string final_model;   ///< report/final.snnw
  bool targets_met = false;  ///< final SNN: no crash, RMSE ≤ 1.15 × PID, position test held
};

/// Runs from cfg.from to the end, printing progress stage by stage. Throws Error when a stage's input
/// file is missing (naming the stage that writes it).
DemoResult run_demo(const DemoConfig& cfg);

}  // namespace snnpilot::pipeline
