// Binding of a network's input and output columns (Crazyflie log names from snn::network_spec) to the
// fields of the plain messages. Built once from the names, never from column positions, so a network
// whose spec orders or chooses its columns differently still reads the right numbers.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "snnpilot/snn/spec.hpp"
#include "snnpilot/types/messages.hpp"

namespace snnpilot::snn_control {

/// A message field a network input column reads.
enum class InputField : std::uint8_t {
  gyro_x,             // gyro.x, Imu::gyro_x_dps
  gyro_y,             // gyro.y
  gyro_z,             // gyro.z
  acc_x,              // acc.x, Imu::acc_x_g
  acc_y,              // acc.y
  acc_z,              // acc.z
  setpoint_roll,      // controller.roll, AttitudeSetpoint::roll_deg
  setpoint_pitch,     // controller.pitch
  setpoint_yaw_rate,  // controller.yawRate, AttitudeSetpoint::yaw_rate_dps
  estimate_roll,      // stateEstimate.roll, AttitudeEstimate::roll_deg
  estimate_pitch,     // stateEstimate.pitch
};

/// A message field a network output column writes.
enum class OutputField : std::uint8_t {
  torque_roll,     // pid_rate.roll_output, TorqueCommand::roll
  torque_pitch,    // pid_rate.pitch_output
  torque_yaw,      // pid_rate.yaw_output (before the firmware's negation, as TorqueCommand::yaw)
  estimate_roll,   // stateEstimate.roll, AttitudeEstimate::roll_deg
  estimate_pitch,  // stateEstimate.pitch
};

/// The field of a column name; false when the name is not one this library knows.
bool input_field_for(std::string_view column, InputField& out);
bool output_field_for(std::string_view column, OutputField& out);

/// All input and output columns of one network kind, in network order.
struct ColumnBinding {
  std::vector<InputField> inputs;
  std::vector<OutputField> outputs;

  /// Throws snnpilot::Error naming the column when the spec has a column no message field carries.
  static ColumnBinding for_spec(const snn::NetworkSpec& spec);

  bool reads(InputField f) const;
  bool writes(OutputField f) const;

  /// Copies the bound fields into `x` (size inputs.size()). `estimate` may be null when no input reads it.
  void gather(const Imu& imu, const AttitudeSetpoint& setpoint, const AttitudeEstimate* estimate,
              std::span<float> x) const noexcept;
  /// Writes the outputs `y` into the bound fields (either message may be null when nothing writes it).
  void scatter(std::span<const float> y, TorqueCommand* torque, AttitudeEstimate* estimate) const noexcept;
};

}  // namespace snnpilot::snn_control
