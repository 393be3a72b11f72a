// bridge_sim: the simulated Crazyflie as a component.
//
// Publishes `imu` and `pose` for control step t and integrates to t+1 with the `torque` of step t:
//  - mode=lockstep: only when that torque has arrived, or, after `deadline_ms`, with the last torque held
//    (a miss, counted); when a miss finds fewer imu subscribers than the run started with (the
//    controller went away), the run ends with an error. Deterministic: the same seed gives the same
//    trajectory as the in-process SimLoop, bit for bit, because both call the same Simulator functions in the
//    same order.
//  - mode=realtime: every 2 ms of wall clock, with step t's torque if it arrived by then; else (a miss) with
//    the newest torque that did arrive, as a vehicle flies the last command it received: a torque of an
//    earlier step that came late replaces an older held one, so a loop running one step behind flies a
//    command one step old instead of holding a single stale torque for as long as the lag lasts.
// The deck's reply delay (torque_delay_steps) is inside the simulator, as in SimLoop.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>

#include "snnpilot/bridge_sim/bridge_sim_params.hpp"
#include "snnpilot/commander/commander.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/Pose.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/sim/simulator.hpp"

namespace snnpilot::sim {
namespace {

using namespace framework;
using Clock = std::chrono::steady_clock;

class BridgeSim : public ComponentWith<BridgeSimParams, bridge_sim_binding> {
 protected:
  void on_configure() override {
    const auto files = config_files({p_.sim_config});
    RawParams overrides;
    // The seed reaches the simulator with the place it was written, which its errors name.
    overrides["seed"] = RawParam{std::to_string(p_.seed), params().where("seed")};
    if (overrides["seed"].where.file.empty()) overrides["seed"].where.file = "bridge_sim seed";
    sim_.emplace(load_sim_params(files, overrides));
    disturbance_ = commander::disturbance_defaults(p_.disturbance);
    realtime_ = p_.mode == Mode::realtime;
    end_step_ = p_.seconds > 0 ? static_cast<std::uint64_t>(std::llround(p_.seconds / 0.002)) : 0;
    deadline_ = std::chrono::microseconds(static_cast<std::int64_t>(p_.deadline_ms * 1000));

    imu_pub_ = create_publisher<msg::Imu>("imu", QosProfile::Sensor);
    pose_pub_ = create_publisher<msg::Pose>("pose", QosProfile::Sensor);
    create_subscription<msg::TorqueCommand>("torque", QosProfile::Command,
                                            [this](const msg::TorqueCommand& t) { on_torque(t); });
    create_timer(realtime_ ? std::chrono::milliseconds(2) : std::chrono::milliseconds(1),
                 [this] { on_timer(); });
    create_timer(std::chrono::milliseconds(500), [this] { update_status(); });
  }

  void on_activate() override {
    state_ = sim_->initial_state(p_.seed);
    disturbance_state_ = commander::disturbance_initial_state(p_.seed);
    last_torque_ = TorqueCommand{};
    have_torque_ = fresh_ = false;
    late_flown_ = hold_run_ = longest_hold_ = 0;
    started_ = false;
    waiting_ = false;
    done_ = false;
    activated_at_ = Clock::now();
  }

 private:
  // Start once the peers are there (lockstep would otherwise count the discovery time as misses).
  bool ready() {
    if (imu_pub_.matched() >= p_.min_imu_subscribers && pose_pub_.matched() >= p_.min_pose_subscribers)
      return true;
    return Clock::now() - activated_at_ > std::chrono::duration<double>(p_.start_timeout_s);
  }

  void on_timer() {
    if (done_) return;
    if (!started_) {
      if (!ready()) return;
      started_ = true;
      peers_at_start_ = imu_pub_.matched();
      wall_start_ = Clock::now();
      publish_step();
      return;
    }
    if (realtime_) {
      // One control step per 2 ms tick: step t's torque if it came, else the newest one that did.
      if (waiting_) ++misses_;
      hold_run_ = fresh_ ? 0 : hold_run_ + 1;
      longest_hold_ = std::max(longest_hold_, hold_run_);
      fresh_ = false;
      advance(last_torque_);
    } else if (waiting_ && Clock::now() - wait_start_ > deadline_) {
      ++misses_;
      if (peer_gone()) return;
      advance(last_torque_);
    }
  }

  // Lockstep, on a miss: when fewer imu subscribers are matched than the run started with the controller
  // went away (it ended or was killed), and every later step would be a miss of `deadline_ms`. The run
  // ends with an error (exit code 4) instead of flying the rest on a held torque.
  bool peer_gone() {
    const int now = imu_pub_.matched();
    if (peers_at_start_ == 0 || now >= peers_at_start_) return false;
    done_ = true;
    update_status();
    report_error("lockstep: " + std::to_string(peers_at_start_ - now) +
                 " of the imu subscribers the run started with went away at step " +
                 std::to_string(steps_done_) + " (no torque for " + std::to_string(p_.deadline_ms) +
                 " ms); a lockstep run waits on its controller, so it ends here");
    request_shutdown(4);
    return true;
  }

  void on_torque(const msg::TorqueCommand& m) {
    if (!started_ || done_) return;
    if (realtime_ && m.seq() < step_ && (!have_torque_ || m.seq() > last_torque_.seq)) {
      // Late for its step (a miss), but newer than the held torque: flown from the next tick on.
      last_torque_ = from_msg(m);
      have_torque_ = fresh_ = true;
      ++late_flown_;
      return;
    }
    if (!waiting_ || m.seq() != step_) return;  // an old, repeated or foreign command
    last_torque_ = from_msg(m);
    have_torque_ = true;
    if (realtime_) {
      waiting_ = false;  // applied on the next 2 ms tick
      fresh_ = true;
      return;
    }
    advance(last_torque_);
  }

  void publish_step() {
    step_ = sim_->control_step(state_);
    Pose pose = sim_->pose(state_);
    Imu imu = sim_->imu(state_);
    waiting_ = true;
    wait_start_ = Clock::now();
    pose_pub_.publish(to_msg(pose));
    imu_pub_.publish(to_msg(imu));
  }

  // Integrates step t -> t+1 with `cmd` (disturbance added as in SimLoop), then publishes step t+1.
  void advance(TorqueCommand cmd) {
    waiting_ = false;
    float d[3];
    commander::disturbance_step(disturbance_, disturbance_state_, d);
    cmd.roll += d[0];
    cmd.pitch += d[1];
    cmd.yaw += d[2];
    sim_->step(state_, cmd);
    ++steps_done_;
    if (end_step_ != 0 && sim_->control_step(state_) >= end_step_) {
      done_ = true;
      update_status();
      std::string line =
          "simulated " + std::to_string(steps_done_) + " steps, " + std::to_string(misses_) + " misses";
      if (realtime_)
        line += " (" + std::to_string(late_flown_) + " late torques flown; longest run on one held torque " +
                std::to_string(longest_hold_) + " steps)";
      info(line);
      request_shutdown(0);
      return;
    }
    publish_step();
  }

  void update_status() {
    set_status_value("step", static_cast<double>(steps_done_));
    set_status_value("misses", static_cast<double>(misses_));
    if (realtime_) {
      set_status_value("late_torques_flown", static_cast<double>(late_flown_));
      set_status_value("longest_hold_steps", static_cast<double>(longest_hold_));
    }
    set_status_value("sim_time_s", static_cast<double>(steps_done_) * 0.002);
    if (started_) {
      const double wall = std::chrono::duration<double>(Clock::now() - wall_start_).count();
      set_status_value("steps_per_s", wall > 0 ? static_cast<double>(steps_done_) / wall : 0.0);
    }
  }

  std::optional<Simulator> sim_;
  State state_;
  commander::DisturbanceParams disturbance_;
  commander::DisturbanceState disturbance_state_;
  bool realtime_ = false;
  std::uint64_t end_step_ = 0;
  std::chrono::microseconds deadline_{200000};
  Publisher<msg::Imu> imu_pub_;
  Publisher<msg::Pose> pose_pub_;
  TorqueCommand last_torque_;
  std::uint64_t step_ = 0, steps_done_ = 0, misses_ = 0;
  bool have_torque_ = false;      // a torque arrived this flight (last_torque_ is one, not the zero start)
  bool fresh_ = false;            // realtime: a torque arrived since the last tick (on time or late)
  std::uint64_t late_flown_ = 0;  // realtime: late torques that replaced a held one
  std::uint64_t hold_run_ = 0, longest_hold_ = 0;  // realtime: ticks in a row on one held torque
  bool started_ = false, waiting_ = false, done_ = false;
  int peers_at_start_ = 0;  // imu subscribers matched when the run started
  Clock::time_point activated_at_, wall_start_, wait_start_;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(
    BridgeSim, "bridge_sim",
    "simulated Crazyflie: publishes imu and pose of step t, integrates with torque of "
    "step t (lockstep or realtime)");

}  // namespace snnpilot::sim
