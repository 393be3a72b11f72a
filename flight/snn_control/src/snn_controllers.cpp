#include "snnpilot/snn_control/snn_controllers.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "snnpilot/common/error.hpp"
#include "snnpilot/snn/blob.hpp"

namespace snnpilot::snn_control {

namespace {

// Saturates to the mixer's int16 range; true when it had to.
bool clamp_torque(TorqueCommand& t) {
  bool sat = false;
  for (float* v : {&t.roll, &t.pitch, &t.yaw}) {
    if (*v > kMaxTorqueCmd) *v = kMaxTorqueCmd, sat = true;
    if (*v < -kMaxTorqueCmd) *v = -kMaxTorqueCmd, sat = true;
  }
  return sat;
}

std::uint32_t torque_flags(std::uint32_t step_flags) {
  return (step_flags & (snn::kNonFiniteInput | snn::kBadCall)) ? kTorqueStaleInput : 0u;
}

// One torque step of a controller (`est` set) or merged (`est` null) stage: thrust 0 resets the network
// and returns zero torques; otherwise the network's torques, clamped, with their flags.
TorqueCommand torque_step(SnnStage& stage, const Imu& imu, const AttitudeSetpoint& sp,
                          const AttitudeEstimate* est) {
  TorqueCommand t;
  t.seq = imu.seq;
  t.stamp_ns = imu.stamp_ns;
  t.thrust = sp.thrust;
  if (!(sp.thrust > 0.0f)) {
    stage.reset();
    t.weights_version = stage.version();
    return t;
  }
  const std::uint32_t f = stage.step(imu, sp, est);
  stage.scatter(&t, nullptr);
  t.weights_version = stage.last().params_version;
  t.flags = torque_flags(f) | (clamp_torque(t) ? kTorqueSaturated : 0u);
  return t;
}

}  // namespace

SnnStage::SnnStage(std::shared_ptr<const snn::CompiledNetwork> network, snn::StepMode mode)
    : runner_(network, mode),
      version_(network->version()),
      kind_(network->params().kind),
      binding_(ColumnBinding::for_spec(network->params().spec())),
      x_(static_cast<std::size_t>(network->n_inputs()), 0.0f),
      y_(static_cast<std::size_t>(network->n_outputs()), 0.0f) {}

std::uint32_t SnnStage::step(const Imu& imu, const AttitudeSetpoint& sp,
                             const AttitudeEstimate* est) noexcept {
  binding_.gather(imu, sp, est, x_);
  if (!primed_) {  // outside the step's timing
    runner_.prime(x_, y_, prime_steps_);
    primed_ = true;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint32_t flags = runner_.step(x_, y_);
  const std::int64_t ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  timing_.last_ns = ns;
  timing_.max_ns = std::max(timing_.max_ns, ns);
  timing_.sum_ns += ns;
  ++timing_.steps;
  return flags;
}

std::shared_ptr<const snn::CompiledNetwork> load_network_file(const std::string& path,
                                                              snn::NetworkKind kind) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = snn::read_file_bytes(path);
  } catch (const std::exception& e) {
    throw Error(std::string("cannot read weights: ") + e.what());
  }
  const snn::BlobReport r = snn::validate_blob(bytes);
  if (r.contents && r.contents->kind && *r.contents->kind != kind)
    throw Error("`" + path + "` holds the " + std::string(snn::to_string(*r.contents->kind)) +
                " network, but the " + std::string(snn::to_string(kind)) +
                " network is needed here; give a " + std::string(snn::to_string(kind)) + " blob");
  if (!r.ok() || !r.params)
    throw Error("`" + path + "` is not a valid parameter blob: " + r.summary() +
                " (check it with `snnpilot weights verify " + path + "`)");
  return snn::CompiledNetwork::compile(*r.params);
}

SnnEstimator::SnnEstimator(std::shared_ptr<const snn::CompiledNetwork> network, snn::StepMode mode)
    : stage_(std::move(network), mode) {
  if (stage_.kind() != snn::NetworkKind::estimator)
    throw Error("SnnEstimator needs an estimator network, got a " +
                std::string(snn::to_string(stage_.kind())));
}

AttitudeEstimate SnnEstimator::step(const Imu& imu, const AttitudeSetpoint& sp) noexcept {
  AttitudeEstimate e;
  e.seq = imu.seq;
  e.stamp_ns = imu.stamp_ns;
  if (!(sp.thrust > 0.0f)) {  // motors off: the deck resets the network
    stage_.reset();
    flags_ = 0;
    return e;
  }
  flags_ = stage_.step(imu, sp, nullptr);
  stage_.scatter(nullptr, &e);
  return e;
}

SnnAttitudeController::SnnAttitudeController(std::shared_ptr<const snn::CompiledNetwork> network,
                                             snn::StepMode mode)
    : stage_(std::move(network), mode) {
  if (stage_.kind() != snn::NetworkKind::controller)
    throw Error("SnnAttitudeController needs a controller network, got a " +
                std::string(snn::to_string(stage_.kind())));
}

TorqueCommand SnnAttitudeController::step(const Imu& imu, const AttitudeSetpoint& sp,
                                          const AttitudeEstimate& est) noexcept {
  return torque_step(stage_, imu, sp, &est);
}

MergedSnnController::MergedSnnController(std::shared_ptr<const snn::CompiledNetwork> network,
                                         snn::StepMode mode)
    : stage_(network, mode), name_(network->params().name.empty() ? "merged" : network->params().name) {
  if (stage_.kind() != snn::NetworkKind::merged)
    throw Error("--controller snn needs a merged network (imu + setpoints -> torque), got a " +
                std::string(snn::to_string(stage_.kind())) +
                "; fly an estimator + controller pair with --controller split, or merge them with "
                "`snnpilot merge EST CTRL --out merged.snnw`");
}

TorqueCommand MergedSnnController::step(const Imu& imu, const AttitudeSetpoint& sp) {
  return torque_step(stage_, imu, sp, nullptr);
}

SplitSnnController::SplitSnnController(std::shared_ptr<const snn::CompiledNetwork> estimator,
                                       std::shared_ptr<const snn::CompiledNetwork> controller,
                                       snn::StepMode mode)
    : estimator_(estimator, mode),
      controller_(controller, mode),
      name_((estimator->params().name.empty() ? std::string("estimator") : estimator->params().name) + "+" +
            (controller->params().name.empty() ? std::string("controller") : controller->params().name)) {}

TorqueCommand SplitSnnController::step(const Imu& imu, const AttitudeSetpoint& sp) {
  estimate_ = estimator_.step(imu, sp);
  TorqueCommand t = controller_.step(imu, sp, estimate_);
  if (estimator_.last_flags() & (snn::kNonFiniteInput | snn::kBadCall)) t.flags |= kTorqueStaleInput;
  return t;
}

bool imu_problem(const Imu& imu, const ImuLimits& lim, char* buf, std::size_t n) noexcept {
  struct F {
    const char* name;
    float v;
    float limit;
  };
  const F fields[] = {
      {"gyro.x", imu.gyro_x_dps, lim.max_abs_gyro_dps}, {"gyro.y", imu.gyro_y_dps, lim.max_abs_gyro_dps},
      {"gyro.z", imu.gyro_z_dps, lim.max_abs_gyro_dps}, {"acc.x", imu.acc_x_g, lim.max_abs_acc_g},
      {"acc.y", imu.acc_y_g, lim.max_abs_acc_g},        {"acc.z", imu.acc_z_g, lim.max_abs_acc_g}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.v)) {
      std::snprintf(buf, n, "imu seq %llu: %s = %g (not finite)", static_cast<unsigned long long>(imu.seq),
                    f.name, static_cast<double>(f.v));
      return true;
    }
    if (std::fabs(f.v) > f.limit) {
      std::snprintf(buf, n, "imu seq %llu: %s = %g outside +-%g", static_cast<unsigned long long>(imu.seq),
                    f.name, static_cast<double>(f.v), static_cast<double>(f.limit));
      return true;
    }
  }
  return false;
}

ActivityReport activity_report(const SnnStage& stage) {
  ActivityReport r;
  r.activity = stage.totals().activity();
  r.ops_per_step = stage.totals().ops_per_step();
  r.step_us_mean = stage.timing().mean_us();
  r.step_us_max = 1e-3 * double(stage.timing().max_ns);
  r.steps = stage.totals().steps;
  return r;
}

}  // namespace snnpilot::snn_control
