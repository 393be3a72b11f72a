#include "snnpilot/flight/sim_loop.hpp"

#include <cmath>

namespace snnpilot::flight {

SimLoop::SimLoop(const sim::Simulator& sim, const commander::Commander& commander, Controller& flying,
                 std::uint64_t seed, SimLoopOptions options, const expert::ExpertParams& shadow_params)
    : sim_(sim), commander_(commander), flying_(flying), opt_(options) {
  flying_expert_ = dynamic_cast<expert::ExpertController*>(&flying_);
  if (!flying_expert_ && (opt_.shadow_expert || opt_.fallback)) shadow_.emplace(shadow_params);
  if (shadow_ && opt_.hold_shadow_attitude_integral && (opt_.count_fork_rule || opt_.running_shadow_targets))
    fork_shadow_.emplace(shadow_params);
  reset(seed);
}

void SimLoop::reset(std::uint64_t seed) {
  sim_state_ = sim_.initial_state(seed);
  commander_state_ = commander_.initial_state(seed);
  disturbance_state_ = commander::disturbance_initial_state(seed);
  flying_.reset();
  if (shadow_) shadow_->reset();
  if (fork_shadow_) fork_shadow_->reset();
  fork_monitor_.reset();
  rec_ = StepRecord{};
  monitor_.reset();
}

void SimLoop::control_step() {
  StepRecord& r = rec_;
  r.seq = sim_.control_step(sim_state_);
  r.t_s = static_cast<double>(r.seq) * 0.002;
  r.imu = sim_.imu(sim_state_);
  r.pose = sim_.pose(sim_state_);
  r.setpoint = commander_.step(commander_state_, r.seq, r.pose);
  r.controller = flying_.step(r.imu, r.setpoint);
  r.flown = r.controller;
  r.fell_back = false;
  if (shadow_) {
    // The switch was off on the step before: the network flew it, so the shadow is a standby.
    const TorqueCommand expert_cmd = opt_.hold_shadow_attitude_integral && !monitor_.engaged
                                         ? shadow_->step_standby(r.imu, r.setpoint)
                                         : shadow_->step(r.imu, r.setpoint);
    if (r.setpoint.thrust <= 0) monitor_.reset();  // a new flight (the PIDs reset too)
    const bool engaged = monitor_.update(opt_.fallback_rule, shadow_->state(), r.imu);
    if (fork_shadow_) {
      fork_shadow_->step(r.imu, r.setpoint);
      if (r.setpoint.thrust <= 0) fork_monitor_.reset();
      fork_monitor_.update(opt_.fallback_rule, fork_shadow_->state(), r.imu);
    }
    if (opt_.fallback && engaged) {
      r.flown = expert_cmd;
      r.flown.flags |= kTorqueExpertFallback;
      r.fell_back = true;
    }
  }
  commander::disturbance_step(opt_.disturbance, disturbance_state_, r.disturbance);
  r.flown.roll += r.disturbance[0];
  r.flown.pitch += r.disturbance[1];
  r.flown.yaw += r.disturbance[2];
  r.has_target = flying_expert_ != nullptr || shadow_.has_value();
  if (flying_expert_)
    r.target = flying_expert_->sample();
  else if (fork_shadow_ && opt_.running_shadow_targets)
    r.target = fork_shadow_->sample();
  else if (shadow_)
    r.target = shadow_->sample();
  sim_.apply_command(sim_state_, r.flown);
}

bool SimLoop::run_tick() {
  const bool control = sim_state_.tick % sim::kTicksPerControlStep == 0;
  if (control) control_step();
  sim_.tick(sim_state_, sim_state_.applied);
  return control;
}

const StepRecord& SimLoop::step() {
  run_tick();  // the control tick
  while (sim_state_.tick % sim::kTicksPerControlStep != 0) run_tick();
  return rec_;
}

}  // namespace snnpilot::flight
