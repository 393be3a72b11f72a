// The closed loop in one process, no DDS: simulator, commander and a Controller called directly, from
// one 1 kHz base tick with sub-rate gating: the simulator every tick, control (commander,
// controller, shadow expert, disturbance) on every 2nd tick (500 Hz), the expert's estimator on every
// 4th (250 Hz, gated inside the expert on imu.seq).
//
// Step boundary, identical to the DDS lockstep loop: at control step t the simulator gives (Imu_t,
// Pose_t); the commander maps Pose_t to Setpoint_t; the controller maps (Imu_t, Setpoint_t) to
// TorqueCommand_t; the simulator's link delays it (link.torque_delay_steps) and integrates to t+1.
// Deterministic for a seed: every random stream is seeded from it and lives in an explicit state.
#pragma once

#include <cstdint>
#include <optional>

#include "snnpilot/commander/commander.hpp"
#include "snnpilot/expert/expert.hpp"
#include "snnpilot/expert/fallback.hpp"
#include "snnpilot/sim/simulator.hpp"
#include "snnpilot/types/controller.hpp"

namespace snnpilot::flight {

struct SimLoopOptions {
  /// Run an expert beside a flying controller that is not the expert; its would-be torques become the
  /// training targets (the DAgger collection). Implied by `fallback`.
  bool shadow_expert = false;
  /// Fly the shadow expert's command while the runtime-assurance switch is engaged (expert/fallback.hpp:
  /// the firmware fork's rate-error rule, FallbackRule, roll/pitch, debounced). With a shadow and `fallback`
  /// off the switch still runs and counts the steps it would have flown the expert.
  bool fallback = false;
  expert::FallbackRule fallback_rule;
  /// Hold the shadow expert's roll and pitch attitude-loop integrals while the flying controller flies:
  /// the increment of step t is kept only when the expert flew step t − 1 (the switch was engaged), as a
  /// standby controller with bumpless transfer. Off: they run all the time, as in the firmware fork.
  /// Running, they integrate any offset between the flying network's attitude and the complementary
  /// filter's; their output enters the shadow's rate setpoints, hence the rule's rate error and the
  /// targets it records, and grows through a whole flight (up to ki × i-limit = 60 deg/s), so the rule
  /// would depend on how long the network has flown (expert/fallback.hpp). The DDS path does the same:
  /// the `expert` component with `shadow_integrals=held` (pipelines/air.xml).
  bool hold_shadow_attitude_integral = true;
  /// With the integrals held: also step a second shadow expert whose integrals run, as the fork's, and
  /// count what the fork's switch would do on the same flight (fork_monitor()). It never flies.
  bool count_fork_rule = false;
  /// With the integrals held: record the targets of a second shadow expert whose integrals run (the one
  /// count_fork_rule steps; implies it), while the held shadow still decides and flies the fallback. The
  /// running shadow's targets carry the attitude integral's response to what the network flew, which is
  /// what a controller with integral action should imitate; the held one's do not.
  bool running_shadow_targets = false;
  commander::DisturbanceParams disturbance;  // added to the flown command (augmentation)
};

/// Everything about one control step.
struct StepRecord {
  std::uint64_t seq = 0;
  double t_s = 0;
  Imu imu;
  Pose pose;  // true pose at step t
  AttitudeSetpoint setpoint;
  TorqueCommand controller;  // what the flying controller asked for
  TorqueCommand flown;       // what went to the link (fallback and disturbance applied)
  float disturbance[3] = {0, 0, 0};
  bool fell_back = false;
  bool has_target = false;
  TrainingSample target;  // the expert's row: the flying expert's, or the (running, when asked) shadow's
};

class SimLoop {
 public:
  /// The loop keeps references to `sim`, `commander` and `flying`; they must outlive it.
  SimLoop(const sim::Simulator& sim, const commander::Commander& commander, Controller& flying,
          std::uint64_t seed, SimLoopOptions options = {},
          const expert::ExpertParams& shadow_params = expert::default_expert_params());

  /// Power-on state for `seed` (controllers reset).
  void reset(std::uint64_t seed);
  /// One 1 kHz base tick; returns true when it was a control tick (the record is then new).
  bool run_tick();
  /// Runs base ticks up to and including the next control step's integration; returns its record.
  const StepRecord& step();

  const StepRecord& last() const { return rec_; }
  const sim::State& sim_state() const { return sim_state_; }
  std::uint64_t control_steps() const { return sim_state_.tick / sim::kTicksPerControlStep; }
  /// Steps the switch was engaged (flown by the expert when `fallback`, counted only otherwise).
  std::uint64_t fallback_steps() const { return monitor_.engaged_steps; }
  const expert::FallbackMonitor& fallback_monitor() const { return monitor_; }
  /// The fork's switch (shadow integrals running), counted only; null unless `count_fork_rule` applies.
  const expert::FallbackMonitor* fork_monitor() const { return fork_shadow_ ? &fork_monitor_ : nullptr; }
  const expert::ExpertController* shadow() const { return shadow_ ? &*shadow_ : nullptr; }

 private:
  void control_step();

  const sim::Simulator& sim_;
  const commander::Commander& commander_;
  Controller& flying_;
  expert::ExpertController* flying_expert_ = nullptr;  // set when the flying controller is the expert
  std::optional<expert::ExpertController> shadow_;
  std::optional<expert::ExpertController> fork_shadow_;  // count_fork_rule: integrals running
  SimLoopOptions opt_;
  sim::State sim_state_;
  commander::CommanderState commander_state_;
  commander::DisturbanceState disturbance_state_;
  StepRecord rec_;
  expert::FallbackMonitor monitor_;
  expert::FallbackMonitor fork_monitor_;
};

}  // namespace snnpilot::flight
