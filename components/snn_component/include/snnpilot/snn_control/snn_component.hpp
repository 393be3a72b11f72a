// The common body of estimator_snn, controller_snn and merged_snn: a thin DDS wrapper of one SnnStage.
//
//   configure  loads `model` (.snnw) through check_weights() (signature too when `public_key` is set):
//              a bad blob fails configure with the reason. Creates the publishers and the input readers,
//              starts the validation thread.
//   activate   the first timer tick after activation creates the `weights` reader (reliable,
//              TRANSIENT_LOCAL, depth 1), so the newest blob a late joiner receives at once is not
//              dropped by a component that is not ACTIVE yet, and publishes the blob it flies on
//              `weights_flying` (same QoS: a trainer that starts later still gets it).
//   inputs     imu, setpoint (and attitude for controller_snn) are paired by seq in a small ring; a seq
//              steps once, when all its inputs are there, in any arrival order; seqs at or below the last
//              stepped one are late and dropped (counted). With `inline_inputs` (default) they are
//              handled on the thread that delivers them (framework SubscribeOptions::inline_dispatch),
//              still one at a time with the timers and the executor; status inline_steps /
//              inline_fallbacks count how many ran inline and how many were queued (component busy).
//   weights    the executor only copies the bytes to the validation thread (latest wins); that thread runs
//              check_weights() against the running set and, when it passes, SnnStage::swap() — the slot
//              publishes the new set for every step that starts afterwards, so the swap falls between two
//              steps and a step never waits for a validation. A verdict is reported on the executor and
//              published on `weights_verdict` (msg::WeightVerdict: accepted or the check that failed and
//              why; a blob superseded before it was looked at is answered `superseded`); an accepted blob
//              is published on `weights_flying` (the online trainer fine-tunes it).
//   stale      an imu sample with NaN/Inf or beyond the MPU-9250's ranges, or a missed imu deadline after
//              the stream had started, puts the component in "stale input" (status stale_input = 1, error
//              logged once; the deadline is a timer watchdog, not DDS deadline QoS). Torque components then
//              publish, for that seq (or for a missed deadline, the last stepped seq again), a neutral
//              command: roll = pitch = yaw = 0, thrust passed through (the last known one on a deadline),
//              flags bit 0 (stale input), the running weights version; the network is not stepped (its state
//              is held). estimator_snn publishes no attitude for a stale seq. The first good imu sample
//              clears the state.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "snnpilot/framework/component.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeEstimate.h"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/WeightBlob.h"
#include "snnpilot/msg/WeightVerdict.h"
#include "snnpilot/snn_control/snn_controllers.hpp"
#include "snnpilot/snn_control/weights_check.hpp"

namespace snnpilot::snn_control {

class SnnComponent : public framework::Component {
 public:
  /// The parameters every *_snn component takes (the component adds none of its own).
  static ParamTable common_parameters();

  ~SnnComponent() override;

  // For tests and tools: what the component runs and did.
  std::uint64_t weights_version() const { return stage_ ? stage_->version() : 0; }
  std::uint64_t blobs_accepted() const { return accepted_.load(); }
  std::uint64_t blobs_rejected() const { return rejected_.load(); }
  bool stale() const { return stale_.load(); }

 protected:
  /// `kind`'s network; it subscribes to `attitude` when the network takes the attitude estimate.
  explicit SnnComponent(snn::NetworkKind kind);

  void on_configure() override;
  void on_shutdown() override;

 private:
  // Seqs awaiting their other inputs (1 s at 500 Hz, 51 ms at 10 kHz).
  static constexpr std::size_t kRing = 512;
  struct Pending {
    std::uint64_t seq = ~0ull;
    bool has_imu = false, has_setpoint = false, has_attitude = false, imu_bad = false;
    Imu imu;
    AttitudeSetpoint setpoint;
    AttitudeEstimate attitude;
  };
  struct Job {
    std::vector<std::uint8_t> bytes;
    std::string kind;  // as the message says
    std::uint64_t version = 0;
    std::int64_t stamp_ns = 0;  // the message's: which push a verdict answers
  };

  Pending* slot_for(std::uint64_t seq);  // null: the input is late (counted)
  /// Puts input `m` in its seq's slot (`field`, marked by `has`); the slot, or null when late.
  template <class Msg, class Field>
  Pending* store_input(const Msg& m, Field Pending::*field, bool Pending::*has);
  void try_step(Pending& p);
  void on_imu(const msg::Imu& m);
  void on_setpoint(const msg::AttitudeSetpoint& m);
  void on_attitude(const msg::AttitudeEstimate& m);
  void on_weights(msg::WeightBlob& m);
  void subscribe_weights_once();
  void publish_flying(std::vector<std::uint8_t> bytes, std::uint64_t version, const std::string& name);
  /// The answer to the blob of `blob_stamp_ns` / `version` (the message's) on `weights_verdict`.
  void publish_verdict(std::int64_t blob_stamp_ns, std::uint64_t version, bool accepted,
                       std::uint64_t flying_version, const std::string& issue, const std::string& reason);
  void check_deadline();
  void enter_stale(const std::string& why);
  void publish_neutral(std::uint64_t seq, std::int64_t stamp_ns, float thrust);
  void flush_status();
  void validation_loop();
  void stop_worker();

  const snn::NetworkKind kind_;
  const bool reads_attitude_;
  std::unique_ptr<SnnStage> stage_;
  std::optional<PublicKey> key_;
  ImuLimits limits_;
  std::string source_;  // model name of the set last seen in a step
  std::uint64_t source_version_ = 0;

  framework::Publisher<msg::TorqueCommand> torque_pub_;
  framework::Publisher<msg::AttitudeEstimate> attitude_pub_;
  framework::Publisher<msg::WeightBlob> flying_pub_;      // `weights_flying`: the blob flown now
  std::vector<std::uint8_t> model_bytes_;                 // the model file's, published once active
  framework::Publisher<msg::WeightVerdict> verdict_pub_;  // `weights_verdict`: each blob's answer
  std::uint64_t flying_seq_ = 0, verdict_seq_ = 0;
  bool flying_ok_ = false, verdict_ok_ = false;
  bool weights_subscribed_ = false;

  std::array<Pending, kRing> ring_{};
  bool stepped_any_ = false;
  std::uint64_t last_seq_ = 0;
  bool imu_seen_ = false;
  std::chrono::steady_clock::time_point last_imu_time_{};
  float last_thrust_ = 0;
  std::int64_t deadline_ms_ = 0;

  // Counters (under the callback lock), flushed to status by a timer.
  std::uint64_t steps_ = 0, late_ = 0, incomplete_ = 0, stale_steps_ = 0, deadline_misses_ = 0;
  std::atomic<bool> stale_{false};

  // Validation thread.
  std::thread worker_;
  std::mutex job_mutex_;
  std::condition_variable job_cv_;
  std::optional<Job> job_;  // latest wins
  bool stop_ = false;
  std::atomic<std::uint64_t> accepted_{0}, rejected_{0};
  std::atomic<double> last_validation_ms_{0};
};

/// A registrable *_snn component: the SnnComponent for `Kind` networks, taking the common parameters.
/// SNNPILOT_REGISTER_SNN_COMPONENT registers one.
template <snn::NetworkKind Kind>
class SnnComponentOf final : public SnnComponent {
 public:
  SnnComponentOf() : SnnComponent(Kind) {}
  static ParamTable parameters() { return common_parameters(); }
};

}  // namespace snnpilot::snn_control

/// SNNPILOT_REGISTER_SNN_COMPONENT(controller, "controller_snn", "what it does"); registers the
/// SnnComponent for snn::NetworkKind::controller networks as type "controller_snn". Put it at namespace
/// scope in the component's .cpp (as SNNPILOT_REGISTER_COMPONENT).
#define SNNPILOT_REGISTER_SNN_COMPONENT(kind, type_name, description)                             \
  [[maybe_unused]] static const int snnpilot_registered_snn_##kind =                              \
      ::snnpilot::framework::detail::register_component<                                          \
          ::snnpilot::snn_control::SnnComponentOf<::snnpilot::snn::NetworkKind::kind>>(type_name, \
                                                                                       description)
