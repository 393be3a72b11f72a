// bridge_serial: the deck's UART link as a component, in two roles.
//
//  role=deck       the host plays the Teensy deck. Frames from the Crazyflie become `imu` and `setpoint`
//                  (seq counts frames); the pipeline's `torque` for that seq goes back as the reply. A torque
//                  that is not there within reply_timeout_us is NOT replaced by an older one: the bridge
//                  sends nothing, and the Crazyflie, missing its reply, flies on its own PID (the firmware
//                  fork's fallback) until replies come back.
//  role=crazyflie  the host plays the Crazyflie, to test a Teensy running our firmware in the loop: `imu` +
//                  `setpoint` of the same seq (from bridge_sim) go out as a frame; the deck's reply comes
//                  back as `torque` (source "deck"). A missing reply publishes nothing (bridge_sim's deadline
//                  then counts a miss and holds the last torque).
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "snnpilot/bridge_serial/bridge_serial_params.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/protocol/deck_uart.h"
#include "snnpilot/serial/serial_port.hpp"

namespace snnpilot::serial {
namespace {

using namespace framework;

int16_t clamp_i16(float v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<int16_t>(std::lround(std::fmax(-32768.f, std::fmin(32767.f, v))));
}

class BridgeSerial : public ComponentWith<SerialBridgeParams, serial_binding> {
 protected:
  void on_configure() override {
    port_ = SerialPort(p_.device, p_.baud);
    deck_role_ = p_.role == Role::deck;
    reply_timeout_ = std::chrono::microseconds(p_.reply_timeout_us);
    if (deck_role_) {
      imu_pub_ = create_publisher<msg::Imu>("imu", QosProfile::Sensor);
      setpoint_pub_ = create_publisher<msg::AttitudeSetpoint>("setpoint", QosProfile::Command);
      create_subscription<msg::TorqueCommand>("torque", QosProfile::Command,
                                              [this](const msg::TorqueCommand& t) {
                                                {
                                                  std::lock_guard<std::mutex> lock(mutex_);
                                                  torque_ = t;
                                                }
                                                cv_.notify_all();
                                              });
    } else {
      torque_pub_ = create_publisher<msg::TorqueCommand>("torque", QosProfile::Command);
      create_subscription<msg::Imu>("imu", QosProfile::Sensor, [this](const msg::Imu& m) {
        imu_ = m;
        try_send_to_deck();
      });
      create_subscription<msg::AttitudeSetpoint>("setpoint", QosProfile::Command,
                                                 [this](const msg::AttitudeSetpoint& s) {
                                                   setpoint_ = s;
                                                   try_send_to_deck();
                                                 });
    }
    create_timer(std::chrono::milliseconds(100), [this] { update_status(); });
  }

  void on_activate() override {
    if (!deck_role_) return;
    running_ = true;
    reader_ = std::thread([this] { deck_loop(); });
  }

  void on_deactivate() override { stop_reader(); }
  void on_shutdown() override {
    stop_reader();
    port_.close();
  }

 private:
  void stop_reader() {
    running_ = false;
    cv_.notify_all();
    if (reader_.joinable()) reader_.join();
  }

  bool in_range(const SnnDeckCfFrame& f) const {
    const double g = p_.max_gyro_dps, a = p_.max_acc_g;
    const float v[10] = {f.thrust,     f.roll_deg,   f.pitch_deg, f.yaw_rate_dps, f.gyro_x_dps,
                         f.gyro_y_dps, f.gyro_z_dps, f.acc_x_g,   f.acc_y_g,      f.acc_z_g};
    for (float x : v)
      if (!std::isfinite(x)) return false;
    return f.thrust >= 0 && f.thrust <= 65535 && std::fabs(f.roll_deg) <= 180 &&
           std::fabs(f.pitch_deg) <= 180 && std::fabs(f.yaw_rate_dps) <= g && std::fabs(f.gyro_x_dps) <= g &&
           std::fabs(f.gyro_y_dps) <= g && std::fabs(f.gyro_z_dps) <= g && std::fabs(f.acc_x_g) <= a &&
           std::fabs(f.acc_y_g) <= a && std::fabs(f.acc_z_g) <= a;
  }

  // deck role: one thread reads the UART, publishes each frame, waits for its torque and replies.
  void deck_loop() {
    SnnDeckParser parser;
    snn_deck_parser_init(&parser, SNN_DECK_CF_FRAME_LEN);
    std::uint8_t buf[256];
    std::uint8_t frame[SNN_DECK_MAX_FRAME_LEN];
    while (running_) {
      const long n = port_.read_some(buf, sizeof(buf), std::chrono::milliseconds(10));
      if (n < 0) {
        report_error("serial device " + port_.name() + " went away");
        break;
      }
      for (long i = 0; i < n && running_; ++i) {
        if (!snn_deck_parser_push(&parser, buf[i], frame)) continue;
        SnnDeckCfFrame f{};
        snn_deck_decode_cf(frame, SNN_DECK_CF_FRAME_LEN, &f);  // the parser only emits valid frames
        if (!in_range(f)) {
          out_of_range_++;
          continue;
        }
        last_frame_ns_ = steady_ns();
        frames_in_++;
        handle_cf_frame(f);
      }
      bad_checksum_ = parser.bad_checksum;
      skipped_bytes_ = parser.skipped_bytes;
    }
  }

  void handle_cf_frame(const SnnDeckCfFrame& f) {
    const std::uint64_t seq = next_seq_++;
    const std::int64_t stamp = steady_ns();
    const Imu imu{.seq = seq,
                  .stamp_ns = stamp,
                  .gyro_x_dps = f.gyro_x_dps,
                  .gyro_y_dps = f.gyro_y_dps,
                  .gyro_z_dps = f.gyro_z_dps,
                  .acc_x_g = f.acc_x_g,
                  .acc_y_g = f.acc_y_g,
                  .acc_z_g = f.acc_z_g};
    setpoint_pub_.publish(to_msg(AttitudeSetpoint{.seq = seq,
                                                  .stamp_ns = stamp,
                                                  .roll_deg = f.roll_deg,
                                                  .pitch_deg = f.pitch_deg,
                                                  .yaw_rate_dps = f.yaw_rate_dps,
                                                  .thrust = f.thrust}));
    imu_pub_.publish(to_msg(imu));
    // Wait for this step's torque; an older one is never sent in its place.
    std::optional<msg::TorqueCommand> t;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, reply_timeout_, [&] { return !running_ || (torque_ && torque_->seq() >= seq); });
      if (torque_ && torque_->seq() == seq) t = torque_;
    }
    if (!t) {
      late_replies_++;
      return;
    }
    SnnDeckReplyFrame r{clamp_i16(t->roll()), clamp_i16(t->pitch()), clamp_i16(t->yaw()),
                        clamp_i16(t->integral_roll()), clamp_i16(t->integral_pitch())};
    std::uint8_t out[SNN_DECK_REPLY_FRAME_LEN];
    snn_deck_encode_reply(&r, out);
    if (port_.write_all(out, sizeof(out))) {
      frames_out_++;
    } else {
      report_error("write to " + port_.name() + " failed");
    }
  }

  // crazyflie role: runs on the component's thread when imu and setpoint of one seq are both here.
  void try_send_to_deck() {
    if (!imu_ || !setpoint_ || imu_->seq() != setpoint_->seq()) return;
    const std::uint64_t seq = imu_->seq();
    if (last_sent_seq_ && *last_sent_seq_ == seq) return;
    last_sent_seq_ = seq;
    SnnDeckCfFrame f{
        setpoint_->thrust(), setpoint_->roll_deg(), setpoint_->pitch_deg(), setpoint_->yaw_rate_dps(),
        imu_->gyro_x_dps(),  imu_->gyro_y_dps(),    imu_->gyro_z_dps(),     imu_->acc_x_g(),
        imu_->acc_y_g(),     imu_->acc_z_g()};
    std::uint8_t frame[SNN_DECK_CF_FRAME_LEN];
    snn_deck_encode_cf(&f, frame);
    if (!port_.write_all(frame, sizeof(frame))) {
      report_error("write to " + port_.name() + " failed");
      return;
    }
    frames_out_++;
    // Read the reply, within the timeout.
    const auto deadline = std::chrono::steady_clock::now() + reply_timeout_;
    std::uint8_t buf[64];
    std::uint8_t reply[SNN_DECK_MAX_FRAME_LEN];
    for (;;) {
      const auto left =
          std::chrono::duration_cast<std::chrono::microseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      // Read one byte at a time up to a frame so bytes of the next reply stay in the driver.
      const long n = port_.read_some(buf, 1, left);
      if (n < 0) {
        report_error("serial device " + port_.name() + " went away");
        return;
      }
      if (n == 0) continue;
      if (!snn_deck_parser_push(&reply_parser_, buf[0], reply)) continue;
      SnnDeckReplyFrame r{};
      snn_deck_decode_reply(reply, SNN_DECK_REPLY_FRAME_LEN, &r);
      frames_in_++;
      last_frame_ns_ = steady_ns();
      msg::TorqueCommand t;
      t.seq(seq);
      t.stamp_ns(steady_ns());
      t.roll(r.torque_x);
      t.pitch(r.torque_y);
      t.yaw(r.torque_z);
      t.integral_roll(r.integral_x);
      t.integral_pitch(r.integral_y);
      t.thrust(setpoint_->thrust());
      t.source("deck");
      torque_pub_.publish(t);
      return;
    }
    late_replies_++;
    bad_checksum_ = reply_parser_.bad_checksum;
    skipped_bytes_ = reply_parser_.skipped_bytes;
  }

  void update_status() {
    set_status_value("frames_in", static_cast<double>(frames_in_.load()));
    set_status_value("frames_out", static_cast<double>(frames_out_.load()));
    set_status_value("bad_checksum", static_cast<double>(bad_checksum_.load()));
    set_status_value("skipped_bytes", static_cast<double>(skipped_bytes_.load()));
    set_status_value("out_of_range", static_cast<double>(out_of_range_.load()));
    set_status_value("late_replies", static_cast<double>(late_replies_.load()));
    const std::int64_t silent_ns = p_.silent_timeout_ms * 1'000'000;
    const bool silent = last_frame_ns_.load() == 0 || steady_ns() - last_frame_ns_.load() > silent_ns;
    if (silent != peer_silent_) {
      peer_silent_ = silent;
      if (silent && last_frame_ns_.load() != 0) warn("peer silent on " + port_.name());
      publish_status_now();
    }
    set_status_value("peer_silent", silent ? 1.0 : 0.0);
  }

  SerialPort port_;
  bool deck_role_ = true;
  std::chrono::microseconds reply_timeout_{1500};
  Publisher<msg::Imu> imu_pub_;
  Publisher<msg::AttitudeSetpoint> setpoint_pub_;
  Publisher<msg::TorqueCommand> torque_pub_;

  // deck role
  std::thread reader_;
  std::atomic<bool> running_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<msg::TorqueCommand> torque_;
  std::uint64_t next_seq_ = 0;

  // crazyflie role (component thread only)
  std::optional<msg::Imu> imu_;
  std::optional<msg::AttitudeSetpoint> setpoint_;
  std::optional<std::uint64_t> last_sent_seq_;
  SnnDeckParser reply_parser_ = [] {
    SnnDeckParser p;
    snn_deck_parser_init(&p, SNN_DECK_REPLY_FRAME_LEN);
    return p;
  }();

  std::atomic<std::uint64_t> frames_in_{0}, frames_out_{0}, bad_checksum_{0}, skipped_bytes_{0},
      out_of_range_{0}, late_replies_{0};
  std::atomic<std::int64_t> last_frame_ns_{0};
  bool peer_silent_ = true;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(
    BridgeSerial, "bridge_serial",
    "UART link to a Crazyflie (role=deck: publishes imu, setpoint; replies with torque) or "
    "to a deck (role=crazyflie: sends imu+setpoint, publishes the reply as torque)");

}  // namespace snnpilot::serial
