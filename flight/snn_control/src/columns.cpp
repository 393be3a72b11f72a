#include "snnpilot/snn_control/columns.hpp"

#include <algorithm>
#include <string>

#include "snnpilot/common/error.hpp"

namespace snnpilot::snn_control {

namespace {

struct InputName {
  std::string_view name;
  InputField field;
};
struct OutputName {
  std::string_view name;
  OutputField field;
};

constexpr InputName kInputs[] = {
    {"gyro.x", InputField::gyro_x},
    {"gyro.y", InputField::gyro_y},
    {"gyro.z", InputField::gyro_z},
    {"acc.x", InputField::acc_x},
    {"acc.y", InputField::acc_y},
    {"acc.z", InputField::acc_z},
    {"controller.roll", InputField::setpoint_roll},
    {"controller.pitch", InputField::setpoint_pitch},
    {"controller.yawRate", InputField::setpoint_yaw_rate},
    {"stateEstimate.roll", InputField::estimate_roll},
    {"stateEstimate.pitch", InputField::estimate_pitch},
};

constexpr OutputName kOutputs[] = {
    {"pid_rate.roll_output", OutputField::torque_roll},
    {"pid_rate.pitch_output", OutputField::torque_pitch},
    {"pid_rate.yaw_output", OutputField::torque_yaw},
    {"stateEstimate.roll", OutputField::estimate_roll},
    {"stateEstimate.pitch", OutputField::estimate_pitch},
};

// The field `table` names `column`; false (out untouched) for a name it does not hold.
template <class Name, std::size_t N>
bool field_named(const Name (&table)[N], std::string_view column, decltype(Name::field)& out) {
  for (const auto& n : table) {
    if (n.name == column) {
      out = n.field;
      return true;
    }
  }
  return false;
}

}  // namespace

bool input_field_for(std::string_view column, InputField& out) {
  return field_named(kInputs, column, out);
}

bool output_field_for(std::string_view column, OutputField& out) {
  return field_named(kOutputs, column, out);
}

ColumnBinding ColumnBinding::for_spec(const snn::NetworkSpec& spec) {
  ColumnBinding b;
  for (const auto& c : spec.inputs) {
    InputField f;
    if (!input_field_for(c.name, f))
      throw Error("the " + std::string(snn::to_string(spec.kind)) + " network reads input column `" + c.name +
                  "`, which no message field carries (known: gyro.x/y/z, acc.x/y/z, controller.roll/pitch/"
                  "yawRate, stateEstimate.roll/pitch); add it to snn_control/src/columns.cpp");
    b.inputs.push_back(f);
  }
  for (const auto& c : spec.outputs) {
    OutputField f;
    if (!output_field_for(c.name, f))
      throw Error("the " + std::string(snn::to_string(spec.kind)) + " network writes output column `" +
                  c.name +
                  "`, which no message field takes (known: pid_rate.roll/pitch/yaw_output, "
                  "stateEstimate.roll/pitch); add it to snn_control/src/columns.cpp");
    b.outputs.push_back(f);
  }
  return b;
}

bool ColumnBinding::reads(InputField f) const {
  return std::find(inputs.begin(), inputs.end(), f) != inputs.end();
}
bool ColumnBinding::writes(OutputField f) const {
  return std::find(outputs.begin(), outputs.end(), f) != outputs.end();
}

void ColumnBinding::gather(const Imu& imu, const AttitudeSetpoint& sp, const AttitudeEstimate* est,
                           std::span<float> x) const noexcept {
  const std::size_t n = std::min(x.size(), inputs.size());
  for (std::size_t k = 0; k < n; ++k) {
    float v = 0.0f;
    switch (inputs[k]) {
      case InputField::gyro_x:
        v = imu.gyro_x_dps;
        break;
      case InputField::gyro_y:
        v = imu.gyro_y_dps;
        break;
      case InputField::gyro_z:
        v = imu.gyro_z_dps;
        break;
      case InputField::acc_x:
        v = imu.acc_x_g;
        break;
      case InputField::acc_y:
        v = imu.acc_y_g;
        break;
      case InputField::acc_z:
        v = imu.acc_z_g;
        break;
      case InputField::setpoint_roll:
        v = sp.roll_deg;
        break;
      case InputField::setpoint_pitch:
        v = sp.pitch_deg;
        break;
      case InputField::setpoint_yaw_rate:
        v = sp.yaw_rate_dps;
        break;
      case InputField::estimate_roll:
        v = est ? est->roll_deg : 0.0f;
        break;
      case InputField::estimate_pitch:
        v = est ? est->pitch_deg : 0.0f;
        break;
    }
    x[k] = v;
  }
}

void ColumnBinding::scatter(std::span<const float> y, TorqueCommand* torque,
                            AttitudeEstimate* est) const noexcept {
  const std::size_t n = std::min(y.size(), outputs.size());
  for (std::size_t k = 0; k < n; ++k) {
    switch (outputs[k]) {
      case OutputField::torque_roll:
        if (torque) torque->roll = y[k];
        break;
      case OutputField::torque_pitch:
        if (torque) torque->pitch = y[k];
        break;
      case OutputField::torque_yaw:
        if (torque) torque->yaw = y[k];
        break;
      case OutputField::estimate_roll:
        if (est) est->roll_deg = y[k];
        break;
      case OutputField::estimate_pitch:
        if (est) est->pitch_deg = y[k];
        break;
    }
  }
}

}  // namespace snnpilot::snn_control
