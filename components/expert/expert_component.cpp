// expert: the Crazyflie's complementary filter + cascaded PID as a component. Steps once per seq when the
// imu and the setpoint of that seq are both here; publishes torque, attitude and the training sample.
#include <array>
#include <optional>
#include <string>

#include "snnpilot/expert/expert.hpp"
#include "snnpilot/expert/expert_component_params.hpp"  // ExpertComponentParams, from params.xml
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeEstimate.h"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/TrainingSample.h"
#include "snnpilot/msg/convert.hpp"

namespace snnpilot::expert {
namespace {

using namespace framework;

class ExpertComponent
    : public ComponentWith<ExpertComponentParams, expert_component_binding, expert_param_table> {
 protected:
  void on_configure() override {
    gains_ = expert_params_from(params());
    torque_pub_ = create_publisher<msg::TorqueCommand>("torque", QosProfile::Command);
    attitude_pub_ = create_publisher<msg::AttitudeEstimate>("attitude", QosProfile::Sensor);
    sample_pub_ = create_publisher<msg::TrainingSample>("sample", QosProfile::Record);
    hold_ = p_.shadow_integrals == ShadowIntegrals::held;
    create_subscription<msg::Imu>("imu", QosProfile::Sensor, [this](const msg::Imu& m) {
      const Imu imu = from_msg(m);
      imus_[imu.seq % kRing] = imu;
      if (waiting_ && imu.seq >= *waiting_ + kFlownPatienceSteps) step_waiting(false);
      if (setpoint_ && setpoint_->seq == imu.seq) try_step(imu, *setpoint_);
    });
    create_subscription<msg::AttitudeSetpoint>("setpoint", QosProfile::Command,
                                               [this](const msg::AttitudeSetpoint& m) {
                                                 setpoint_ = from_msg(m);
                                                 const auto& imu = imus_[setpoint_->seq % kRing];
                                                 if (imu && imu->seq == setpoint_->seq)
                                                   try_step(*imu, *setpoint_);
                                               });
    if (hold_)
      create_subscription<msg::TorqueCommand>(
          "flown", QosProfile::Command, [this](const msg::TorqueCommand& m) {
            const bool by_expert = (m.flags() & kTorqueExpertFallback) != 0 || m.source() == "expert";
            flown_[m.seq() % kRing] = Flown{m.seq(), by_expert};
            if (waiting_ && m.seq() + 1 == *waiting_) step_waiting(true);
          });
  }
  void on_deactivate() override {
    if (waiting_) step_waiting(false);
    if (hold_ && unknown_flown_)
      warn(std::to_string(unknown_flown_) + " steps were taken without knowing who flew the step before " +
           "(no `flown` torque within " + std::to_string(kFlownPatienceSteps) +
           " steps): their attitude integrals followed the last known; is `flown` remapped to the "
           "assurance's torque?");
    info("published " + std::to_string(samples_) + " samples" +
         (samples_ ? " (seqs " + std::to_string(first_seq_) + ".." + std::to_string(last_published_) + ", " +
                         std::to_string(skipped_) + " seqs not stepped: no setpoint within " +
                         std::to_string(kRing) + " steps of their imu)"
                   : std::string()));
    const auto drain = std::chrono::milliseconds(static_cast<std::int64_t>(p_.sample_drain_s * 1e3));
    if (drain.count() > 0 && !sample_pub_.wait_for_acknowledgments(drain))
      warn("stopping with samples not acknowledged by every reader after " +
           std::to_string(p_.sample_drain_s) + " s");
  }
  void on_activate() override {
    state_ = ExpertState{};
    last_seq_.reset();
    samples_ = skipped_ = 0;
    imus_.fill(std::nullopt);
    setpoint_.reset();
    flown_.fill(Flown{});
    waiting_.reset();
    last_by_expert_ = false;
    unknown_flown_ = 0;
  }

 private:
  // Imus are kept by seq for kRing steps: when the setpoint comes from far (a ground station), the imu
  // of the next steps may arrive before the setpoint of this one (realtime mode).
  static constexpr std::size_t kRing = 128;  // 256 ms at 500 Hz
  // Held integrals: a step whose predecessor's flown torque has not come waits for it until the imu of
  // this many steps later is here (the loop went on without it: realtime), then follows the last known.
  static constexpr std::uint64_t kFlownPatienceSteps = 3;

  struct Flown {
    std::uint64_t seq = ~0ull;
    bool by_expert = false;
  };

  // Who flew step seq − 1? In lockstep its torque left the assurance before the bridge sent this step's
  // imu, so it is known or about to be; the first step of a flight follows the SimLoop (nobody flew
  // before it: the switch starts off, the network flies).
  std::optional<bool> expert_flew_before(std::uint64_t seq) const {
    if (!last_seq_ || seq < *last_seq_ || seq == 0) return false;
    const Flown& f = flown_[(seq - 1) % kRing];
    if (f.seq == seq - 1) return f.by_expert;
    return std::nullopt;
  }

  void step_waiting(bool flown_known) {
    const std::uint64_t seq = *waiting_;
    waiting_.reset();
    const auto& imu = imus_[seq % kRing];
    if (!imu || imu->seq != seq || !setpoint_for_waiting_ || setpoint_for_waiting_->seq != seq) return;
    if (!flown_known) ++unknown_flown_;
    try_step(*imu, *setpoint_for_waiting_, flown_known ? expert_flew_before(seq) : last_by_expert_);
  }

  void try_step(const Imu& imu, const AttitudeSetpoint& setpoint,
                std::optional<bool> expert_flew = std::nullopt) {
    if (last_seq_ && *last_seq_ == imu.seq) return;  // one step per seq
    if (hold_ && !expert_flew) {
      expert_flew = expert_flew_before(imu.seq);
      if (!expert_flew) {  // wait for the assurance's decision on the step before
        if (waiting_ && *waiting_ != imu.seq) step_waiting(false);
        waiting_ = imu.seq;
        setpoint_for_waiting_ = setpoint;
        return;
      }
    }
    if (last_seq_ && imu.seq < *last_seq_) {
      state_ = ExpertState{};  // a new flight started over
      samples_ = skipped_ = 0;
      last_seq_.reset();
    }
    const std::optional<std::uint64_t> previous = last_seq_;
    last_seq_ = imu.seq;
    if (hold_) last_by_expert_ = *expert_flew;
    const TorqueCommand cmd = hold_ && !*expert_flew  // a standby: another controller flew the step before
                                  ? expert_step_standby(gains_, state_, imu, setpoint)
                                  : expert_step(gains_, state_, imu, setpoint);
    torque_pub_.publish(to_msg(cmd, "expert"));
    AttitudeEstimate est = state_.estimate;  // refreshed at 250 Hz; published every step with this seq
    est.seq = imu.seq;
    est.stamp_ns = imu.stamp_ns;
    attitude_pub_.publish(to_msg(est, "expert"));
    // Counted only when written (a step racing the deactivation is not published).
    if (sample_pub_.publish(to_msg(expert_sample(state_), p_.flown_by))) {
      if (samples_ == 0) first_seq_ = imu.seq;
      if (samples_ > 0 && previous && imu.seq > *previous + 1) skipped_ += imu.seq - *previous - 1;
      last_published_ = imu.seq;
      ++samples_;
    }
  }

  ExpertParams gains_;
  ExpertState state_;
  std::array<std::optional<Imu>, kRing> imus_{};
  std::optional<AttitudeSetpoint> setpoint_;
  std::optional<std::uint64_t> last_seq_;
  bool hold_ = false;                     // shadow_integrals = held
  std::array<Flown, kRing> flown_{};      // who flew each recent seq (the `flown` topic)
  std::optional<std::uint64_t> waiting_;  // a seq ready but for the decision on the one before
  std::optional<AttitudeSetpoint> setpoint_for_waiting_;
  bool last_by_expert_ = false;
  std::uint64_t unknown_flown_ = 0;
  std::uint64_t first_seq_ = 0, last_published_ = 0, samples_ = 0,
                skipped_ = 0;  // this flight's samples, for the stop log
  Publisher<msg::TorqueCommand> torque_pub_;
  Publisher<msg::AttitudeEstimate> attitude_pub_;
  Publisher<msg::TrainingSample> sample_pub_;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(
    ExpertComponent, "expert",
    "Crazyflie complementary filter + cascaded PID: subscribes imu, setpoint; publishes "
    "torque, attitude, sample");

}  // namespace snnpilot::expert
