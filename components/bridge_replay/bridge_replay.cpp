// bridge_replay: a Crazyflie CSV log played back as the topics a live bridge publishes (imu, setpoint) and
// what the on-board expert logged (expert_attitude, expert_torque), at the log's rate or as fast as
// possible, so a network can run open loop on real flights.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

#include "snnpilot/bridge_replay/bridge_replay_params.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/replay/replay.hpp"

namespace snnpilot::replay {
namespace {

using namespace framework;

class BridgeReplay : public ComponentWith<ReplayParams, replay_binding> {
 protected:
  void on_configure() override {
    steps_ = load_log(p_.file, &report_);  // errors name file, line, column
    rows_total_ = steps_.size();
    imu_pub_ = create_publisher<msg::Imu>("imu", QosProfile::Sensor);
    setpoint_pub_ = create_publisher<msg::AttitudeSetpoint>("setpoint", QosProfile::Command);
    attitude_pub_ = create_publisher<msg::AttitudeEstimate>("expert_attitude", QosProfile::Sensor);
    torque_pub_ = create_publisher<msg::TorqueCommand>("expert_torque", QosProfile::Command);
    create_timer(std::chrono::milliseconds(100), [this] {
      set_status_value("rows", static_cast<double>(rows_total_));
      set_status_value("played", static_cast<double>(played_.load()));
      set_status_value("missing_columns", static_cast<double>(report_.missing.size()));
    });
  }

  void on_activate() override {
    running_ = true;
    player_ = std::thread([this] { play(); });
  }
  void on_deactivate() override { stop(); }
  void on_shutdown() override { stop(); }

 private:
  void stop() {
    running_ = false;
    if (player_.joinable()) player_.join();
  }

  void play() {
    const int want = p_.wait_for_subscribers;
    if (want > 0) {  // every topic: a volatile sample published before its reader matched is lost
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(p_.wait_timeout_ms);
      const auto left = [&] {
        return std::max(std::chrono::milliseconds(0), std::chrono::duration_cast<std::chrono::milliseconds>(
                                                          until - std::chrono::steady_clock::now()));
      };
      imu_pub_.wait_for_matched(want, left());
      setpoint_pub_.wait_for_matched(want, left());
      attitude_pub_.wait_for_matched(want, left());
      torque_pub_.wait_for_matched(want, left());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(p_.start_delay_ms));
    const double speed = p_.speed;
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t stamp0 = steps_.empty() ? 0 : steps_.front().imu.stamp_ns;
    for (const ReplayStep& s : steps_) {
      if (!running_) return;
      if (speed > 0) {
        const auto due = t0 + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                  static_cast<double>(s.imu.stamp_ns - stamp0) / speed));
        std::this_thread::sleep_until(due);
      }
      // Setpoint first: a controller that steps on imu then has this step's setpoint (bridge_serial's order).
      setpoint_pub_.publish(to_msg(s.setpoint));
      attitude_pub_.publish(to_msg(s.expert_attitude, "log"));
      torque_pub_.publish(to_msg(s.expert_torque, "expert"));
      imu_pub_.publish(to_msg(s.imu));
      played_++;
    }
    if (p_.shutdown_when_done) request_shutdown(0);
  }

  std::vector<ReplayStep> steps_;
  recorder::ReadReport report_;
  std::size_t rows_total_ = 0;
  std::atomic<std::uint64_t> played_{0};
  std::atomic<bool> running_{false};
  std::thread player_;
  Publisher<msg::Imu> imu_pub_;
  Publisher<msg::AttitudeSetpoint> setpoint_pub_;
  Publisher<msg::AttitudeEstimate> attitude_pub_;
  Publisher<msg::TorqueCommand> torque_pub_;
};

SNNPILOT_REGISTER_COMPONENT(BridgeReplay, "bridge_replay",
                            "plays a Crazyflie CSV log at its rate or as fast as possible: publishes imu, "
                            "setpoint, expert_attitude, expert_torque");

}  // namespace
}  // namespace snnpilot::replay
