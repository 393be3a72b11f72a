// ground_link: the air side's view of the ground station (README.md).
//
// The ground's commander answers every `pose` with a setpoint of the same seq, across the link, on
// `setpoint_ground`. This component gives the air side exactly one `setpoint` per pose seq, whatever the
// link does:
//   ground present  the ground's setpoint of that seq, as soon as it arrives; if it has not come
//                   `hold_after_ms` after the pose (or the next pose came first), the last ground setpoint
//                   is repeated for that seq (counted as held_steps).
//   ground lost     no ground setpoint for `lost_after_ms` while poses keep coming: reported (status
//                   ground_lost = 1, last_error, the log); every pose is answered at once with the failsafe
//                   setpoint (`on_loss`: level = roll 0, pitch 0, yaw rate 0 at the last thrust, as the
//                   Crazyflie commander's watchdog; last = the last ground setpoint).
//   ground back     the first ground setpoint after a loss: logged, status ground_lost = 0; the next pose
//                   waits for the ground again.
// Before the first ground setpoint nothing is published (there is nothing safe to hold).
#include <chrono>
#include <cstdint>
#include <optional>

#include <fmt/format.h>

#include "snnpilot/framework/registry.hpp"
#include "snnpilot/ground_link/ground_link_params.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Pose.h"
#include "snnpilot/msg/convert.hpp"

namespace snnpilot::ground_link {
namespace {

using namespace framework;
using Clock = std::chrono::steady_clock;

class GroundLink : public ComponentWith<GroundLinkParams, ground_link_binding> {
 protected:
  void on_configure() override {
    hold_after_ = std::chrono::microseconds(static_cast<std::int64_t>(p_.hold_after_ms * 1e3));
    lost_after_ = std::chrono::microseconds(static_cast<std::int64_t>(p_.lost_after_ms * 1e3));
    level_on_loss_ = p_.on_loss == OnLoss::level;
    out_ = create_publisher<msg::AttitudeSetpoint>("setpoint", QosProfile::Command);
    create_subscription<msg::Pose>("pose", QosProfile::Sensor, [this](const msg::Pose& p) { on_pose(p); });
    create_subscription<msg::AttitudeSetpoint>("setpoint_ground", QosProfile::Command,
                                               [this](const msg::AttitudeSetpoint& m) { on_ground(m); });
    create_timer(std::chrono::milliseconds(1), [this] { on_timer(); });
    create_timer(std::chrono::milliseconds(200), [this] { flush_status(); });
    set_status_value("ground_lost", 0);
  }
  void on_activate() override {
    pending_.reset();
    early_.reset();
    last_.reset();
    lost_ = false;
  }

 private:
  void on_pose(const msg::Pose& p) {
    const auto now = Clock::now();
    last_pose_at_ = now;
    if (pending_) hold(*pending_);  // the next step began before the ground answered the last one
    pending_ = p.seq();
    pending_stamp_ns_ = p.stamp_ns();
    pending_since_ = now;
    if (!last_) return;  // the ground has never spoken: wait for it
    if (early_ && early_->seq() == p.seq()) {
      forward(*early_);
    } else if (lost_) {
      hold(p.seq());
    }
  }

  void on_ground(const msg::AttitudeSetpoint& m) {
    last_ground_at_ = Clock::now();
    if (lost_) {
      lost_ = false;
      info("ground back: setpoint seq " + std::to_string(m.seq()) + " after " + std::to_string(lost_steps_) +
           " steps on the failsafe setpoint");
      set_status_value("ground_lost", 0);
      publish_status_now();
    }
    if (!last_ || m.seq() >= last_->seq()) last_ = m;
    if (pending_ && m.seq() == *pending_) {
      forward(m);
    } else if (!pending_ || m.seq() > *pending_) {
      early_ = m;  // its pose has not reached us yet
    }
  }

  void on_timer() {
    const auto now = Clock::now();
    if (pending_ && last_ && now - pending_since_ >= hold_after_) hold(*pending_);
    // Lost only while the air is flying (poses coming): the end of a flight is not a lost link.
    const bool flying = now - last_pose_at_ < lost_after_;
    if (last_ && !lost_ && flying && now - last_ground_at_ >= lost_after_) {
      lost_ = true;
      ++lost_episodes_;
      lost_steps_ = 0;
      const std::string why = fmt::format(
          "ground lost: no setpoint for {:.0f} ms after seq {}; flying the {} setpoint until it comes back",
          std::chrono::duration<double, std::milli>(now - last_ground_at_).count(), last_->seq(),
          level_on_loss_ ? "level failsafe" : "last");
      set_status_value("ground_lost", 1);
      flush_status();
      report_error(why);
    }
  }

  void forward(const msg::AttitudeSetpoint& m) {
    pending_.reset();
    early_.reset();
    ++forwarded_;
    out_.publish(m);
  }

  void hold(std::uint64_t seq) {
    if (!last_) return;
    msg::AttitudeSetpoint h = *last_;
    if (lost_ && level_on_loss_) {
      h.roll_deg(0);
      h.pitch_deg(0);
      h.yaw_rate_dps(0);
    }
    h.seq(seq);
    if (pending_ && *pending_ == seq) h.stamp_ns(pending_stamp_ns_);
    pending_.reset();
    early_.reset();
    if (lost_)
      ++lost_steps_;
    else
      ++held_;
    out_.publish(h);
  }

  void flush_status() {
    set_status_value("ground_lost", lost_ ? 1 : 0);
    set_status_value("forwarded", static_cast<double>(forwarded_));
    set_status_value("held_steps", static_cast<double>(held_));
    set_status_value("lost_episodes", static_cast<double>(lost_episodes_));
    set_status_value("failsafe_steps", static_cast<double>(lost_steps_));
  }

  std::chrono::microseconds hold_after_{5000}, lost_after_{250000};
  bool level_on_loss_ = true;
  Publisher<msg::AttitudeSetpoint> out_;
  std::optional<std::uint64_t> pending_;
  std::int64_t pending_stamp_ns_ = 0;
  Clock::time_point pending_since_{}, last_pose_at_{}, last_ground_at_{};
  std::optional<msg::AttitudeSetpoint> early_, last_;
  bool lost_ = false;
  std::uint64_t forwarded_ = 0, held_ = 0, lost_episodes_ = 0, lost_steps_ = 0;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(GroundLink, "ground_link",
                            "air side of the ground link: one setpoint per pose from setpoint_ground, held "
                            "when late, a level failsafe and a report when the ground is lost");

}  // namespace snnpilot::ground_link
