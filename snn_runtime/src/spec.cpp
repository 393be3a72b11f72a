#include "snnpilot/snn/spec.hpp"

namespace snnpilot::snn {
namespace {

// docs/method.md §2. Scales: network value = log value × scale.
constexpr float kGyroScaleEstimator = 0.01f;
constexpr float kAccXyScaleEstimator = 1.0f;
constexpr float kAccZScaleEstimator = 0.3f;
constexpr float kControllerCommandScale = 0.03f;  // setpoints and gyro at the controller
constexpr float kAttitudeScale = 0.05f;           // stateEstimate.* (estimator output, controller input)
constexpr float kTorqueScale = 5.0e-5f;           // pid_rate.*_output

// Layer sizes and init spreads of the paper's networks (docs/method.md §1-§2).
constexpr int kEstimatorL1 = 150;
constexpr int kEstimatorL2 = 150;
constexpr int kControllerL1 = 130;
constexpr int kControllerIntegrators = 10;
constexpr float kEstimatorLeakStd = 0.5f;
constexpr float kControllerLeakStd = 1.0f;

std::vector<ColumnSpec> imu_inputs() {
  return {{"gyro.x", "deg/s", kGyroScaleEstimator}, {"gyro.y", "deg/s", kGyroScaleEstimator},
          {"gyro.z", "deg/s", kGyroScaleEstimator}, {"acc.x", "g", kAccXyScaleEstimator},
          {"acc.y", "g", kAccXyScaleEstimator},     {"acc.z", "g", kAccZScaleEstimator}};
}
std::vector<ColumnSpec> setpoint_inputs() {
  return {{"controller.roll", "deg", kControllerCommandScale},
          {"controller.pitch", "deg", kControllerCommandScale},
          {"controller.yawRate", "deg/s", kControllerCommandScale}};
}
std::vector<ColumnSpec> torque_outputs() {
  return {{"pid_rate.roll_output", "cmd", kTorqueScale},
          {"pid_rate.pitch_output", "cmd", kTorqueScale},
          {"pid_rate.yaw_output", "cmd", kTorqueScale}};
}
std::vector<std::string> torque_subtract() {
  return {"pid_rate.roll_outI", "pid_rate.pitch_outI", "pid_rate.yaw_outI"};
}
constexpr int kImuColumns = 6;  // imu_inputs(): the leading columns of the estimator and merged inputs

LayerSpec est_l1() {
  return {"est.l1", kEstimatorL1, false, 0, false, 0, false, kEstimatorLeakStd};
}
LayerSpec est_l2() {
  return {"est.l2", kEstimatorL2, true, kImuColumns, true, 0, true, kEstimatorLeakStd};
}
LayerSpec ctrl_l1(int direct_inputs) {
  return {"ctrl.l1", kControllerL1,          true,  direct_inputs,
          false,     kControllerIntegrators, false, kControllerLeakStd};
}

NetworkSpec make_estimator() {
  NetworkSpec s;
  s.kind = NetworkKind::estimator;
  s.inputs = imu_inputs();
  s.outputs = {{"stateEstimate.pitch", "deg", kAttitudeScale}, {"stateEstimate.roll", "deg", kAttitudeScale}};
  s.target_subtract = {"", ""};
  s.layers = {est_l1(), est_l2()};
  s.first_layer_inputs = kImuColumns;
  return s;
}

NetworkSpec make_controller() {
  NetworkSpec s;
  s.kind = NetworkKind::controller;
  s.inputs = setpoint_inputs();
  s.inputs.push_back({"gyro.x", "deg/s", kControllerCommandScale});
  s.inputs.push_back({"gyro.y", "deg/s", kControllerCommandScale});
  s.inputs.push_back({"gyro.z", "deg/s", kControllerCommandScale});
  s.inputs.push_back({"stateEstimate.pitch", "deg", kAttitudeScale});
  s.inputs.push_back({"stateEstimate.roll", "deg", kAttitudeScale});
  s.outputs = torque_outputs();
  s.target_subtract = torque_subtract();
  s.layers = {ctrl_l1(0)};
  s.first_layer_inputs = 8;
  return s;
}

NetworkSpec make_merged() {
  NetworkSpec s;
  s.kind = NetworkKind::merged;
  s.inputs = imu_inputs();
  for (auto& c : setpoint_inputs()) s.inputs.push_back(c);
  s.outputs = torque_outputs();
  s.target_subtract = torque_subtract();
  s.layers = {est_l1(), est_l2(), ctrl_l1(static_cast<int>(s.inputs.size()))};
  s.first_layer_inputs = kImuColumns;  // IMU only
  return s;
}

}  // namespace

std::string_view to_string(NetworkKind kind) {
  return name_of(kNetworkKindNames, kind, "unknown");
}

std::optional<NetworkKind> parse_network_kind(std::string_view text) {
  return value_of(kNetworkKindNames, text);
}

std::vector<std::string> NetworkSpec::input_names() const {
  std::vector<std::string> n;
  for (auto& c : inputs) n.push_back(c.name);
  return n;
}
std::vector<std::string> NetworkSpec::output_names() const {
  std::vector<std::string> n;
  for (auto& c : outputs) n.push_back(c.name);
  return n;
}
int NetworkSpec::input_index(std::string_view name) const {
  for (std::size_t k = 0; k < inputs.size(); ++k)
    if (inputs[k].name == name) return static_cast<int>(k);
  return -1;
}
int NetworkSpec::output_index(std::string_view name) const {
  for (std::size_t k = 0; k < outputs.size(); ++k)
    if (outputs[k].name == name) return static_cast<int>(k);
  return -1;
}

const NetworkSpec& network_spec(NetworkKind kind) {
  static const NetworkSpec estimator = make_estimator();
  static const NetworkSpec controller = make_controller();
  static const NetworkSpec merged = make_merged();
  switch (kind) {
    case NetworkKind::estimator:
      return estimator;
    case NetworkKind::controller:
      return controller;
    case NetworkKind::merged:
      return merged;
  }
  return merged;
}

}  // namespace snnpilot::snn
