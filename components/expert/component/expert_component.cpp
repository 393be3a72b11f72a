// expert: the Crazyflie's complementary filter + cascaded PID as a component. Steps once per seq when the
// imu and the setpoint of that seq are both here; publishes torque, attitude and the training sample.
#include <array>
#include <optional>

#include "snnpilot/expert/expert.hpp"
#include "snnpilot/framework/convert.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeEstimate.h"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/TrainingSample.h"

namespace snnpilot::expert {
namespace {

using namespace framework;

class ExpertComponent : public Component {
 public:
  static ParamTable parameters() {
    ParamTable t = {
        param_string("flown_by", "expert",
                     "recorded as flown_by in samples: `expert`, or the flying model's name when in shadow"),
        param_double("sample_drain_s", 5.0, "s", 0.0, 600.0,
                     "on stop, wait up to this long for the recorder/trainer to acknowledge every sample "
                     "(a ground station still catching up after a cut link)"),
    };
    for (const auto& p : expert_param_table()) t.push_back(p);
    return t;
  }

 protected:
  void on_configure() override {
    expert_params_ = expert_params_from(params());
    torque_pub_ = create_publisher<msg::TorqueCommand>("torque", QosProfile::Command);
    attitude_pub_ = create_publisher<msg::AttitudeEstimate>("attitude", QosProfile::Sensor);
    sample_pub_ = create_publisher<msg::TrainingSample>("sample", QosProfile::Record);
    create_subscription<msg::Imu>("imu", QosProfile::Sensor, [this](const msg::Imu& m) {
      const Imu imu = from_msg(m);
      imus_[imu.seq % kRing] = imu;
      if (setpoint_ && setpoint_->seq == imu.seq) try_step(imu, *setpoint_);
    });
    create_subscription<msg::AttitudeSetpoint>("setpoint", QosProfile::Command,
                                               [this](const msg::AttitudeSetpoint& m) {
                                                 setpoint_ = from_msg(m);
                                                 const auto& imu = imus_[setpoint_->seq % kRing];
                                                 if (imu && imu->seq == setpoint_->seq)
                                                   try_step(*imu, *setpoint_);
                                               });
  }
  void on_deactivate() override {
    info("published " + std::to_string(samples_) + " samples" +
         (samples_ ? " (seqs " + std::to_string(first_seq_) + ".." + std::to_string(last_published_) + ", " +
                         std::to_string(skipped_) + " seqs not stepped: no setpoint within " +
                         std::to_string(kRing) + " steps of their imu)"
                   : std::string()));
    const auto drain =
        std::chrono::milliseconds(static_cast<std::int64_t>(params().get_double("sample_drain_s") * 1e3));
    if (drain.count() > 0 && !sample_pub_.wait_for_acknowledgments(drain))
      warn("stopping with samples not acknowledged by every reader after " +
           std::to_string(params().get_double("sample_drain_s")) + " s");
  }
  void on_activate() override {
    state_ = ExpertState{};
    last_seq_.reset();
    samples_ = skipped_ = 0;
    imus_.fill(std::nullopt);
    setpoint_.reset();
  }

 private:
  // Imus are kept by seq for kRing steps: when the setpoint comes from far (a ground station), the imu
  // of the next steps may arrive before the setpoint of this one (realtime mode).
  static constexpr std::size_t kRing = 128;  // 256 ms at 500 Hz

  void try_step(const Imu& imu, const AttitudeSetpoint& setpoint) {
    if (last_seq_ && *last_seq_ == imu.seq) return;  // one step per seq
    if (last_seq_ && imu.seq < *last_seq_) {
      state_ = ExpertState{};  // a new flight started over
      samples_ = skipped_ = 0;
      last_seq_.reset();
    }
    const std::optional<std::uint64_t> previous = last_seq_;
    last_seq_ = imu.seq;
    TorqueCommand cmd = expert_step(expert_params_, state_, imu, setpoint);
    torque_pub_.publish(to_msg(cmd, "expert"));
    AttitudeEstimate est = state_.estimate;  // refreshed at 250 Hz; published every step with this seq
    est.seq = imu.seq;
    est.stamp_ns = imu.stamp_ns;
    attitude_pub_.publish(to_msg(est, "expert", 0));
    // Counted only when written (a step racing the deactivation is not published).
    if (sample_pub_.publish(to_msg(expert_sample(state_), params().get_string("flown_by")))) {
      if (samples_ == 0) first_seq_ = imu.seq;
      if (samples_ > 0 && previous && imu.seq > *previous + 1) skipped_ += imu.seq - *previous - 1;
      last_published_ = imu.seq;
      ++samples_;
    }
  }

  ExpertParams expert_params_;
  ExpertState state_;
  std::array<std::optional<Imu>, kRing> imus_{};
  std::optional<AttitudeSetpoint> setpoint_;
  std::optional<std::uint64_t> last_seq_;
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
