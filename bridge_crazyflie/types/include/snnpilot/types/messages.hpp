// Plain C++ mirrors of the IDL topic types (idl/*.idl), for code that runs without DDS: the simulator,
// the expert, the commander, the recorder and the in-process SimLoop. Field for field the same as the
// IDL (minus the strings, which would allocate per step), so a DDS wrapper copies them one to one.
// Units are Crazyflie log units (docs/architecture.md): deg/s, g, deg, int16-range mixer units.
#pragma once

#include <cstdint>

namespace snnpilot {

/// One IMU reading after the firmware's low-pass filters (idl/Imu.idl).
struct Imu {
  std::uint64_t seq = 0;  // 500 Hz control step index
  std::int64_t stamp_ns = 0;
  float gyro_x_dps = 0, gyro_y_dps = 0, gyro_z_dps = 0;  // gyro.x/y/z
  float acc_x_g = 0, acc_y_g = 0, acc_z_g = 0;           // acc.x/y/z
};

/// What the commander asks for (idl/AttitudeSetpoint.idl): roll/pitch angles in the Crazyflie's
/// legacy convention (pitch positive = nose up), yaw as a rate, thrust in motor command units.
struct AttitudeSetpoint {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  float roll_deg = 0;      // controller.roll
  float pitch_deg = 0;     // controller.pitch
  float yaw_rate_dps = 0;  // yaw-rate setpoint (the firmware integrates it into a yaw angle setpoint)
  float thrust = 0;        // controller.actuatorThrust, 0..65535; 0 = motors off, PIDs reset
};

/// An attitude estimate (idl/AttitudeEstimate.idl), degrees, legacy signs.
struct AttitudeEstimate {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  float roll_deg = 0;   // stateEstimate.roll
  float pitch_deg = 0;  // stateEstimate.pitch
  float yaw_deg = 0;    // stateEstimate.yaw
};

/// Flags of a TorqueCommand (idl/TorqueCommand.idl).
enum TorqueFlags : std::uint32_t {
  kTorqueStaleInput = 1u << 0,
  kTorqueExpertFallback = 1u << 1,
  kTorqueSaturated = 1u << 2,
};

/// The roll/pitch/yaw commands that go into the motor mixer (idl/TorqueCommand.idl), in pid_rate
/// output units. `yaw` is pid_rate.yaw_output *before* the firmware's yaw negation: the Crazyflie side
/// (the simulator's power stage, or the firmware) negates it, so a learner's target and the command a
/// network sends are the same number.
struct TorqueCommand {
  std::uint64_t seq = 0;  // the control step whose inputs produced this command
  std::int64_t stamp_ns = 0;
  float roll = 0;            // pid_rate.roll_output
  float pitch = 0;           // pid_rate.pitch_output
  float yaw = 0;             // pid_rate.yaw_output
  float integral_roll = 0;   // pid_rate.roll_outI (0 when not computed)
  float integral_pitch = 0;  // pid_rate.pitch_outI
  float thrust = 0;          // controller.actuatorThrust passed through
  std::uint64_t weights_version = 0;
  std::uint32_t flags = 0;  // TorqueFlags
};

/// True pose of the vehicle (idl/Pose.idl). World frame x forward, y left, z up.
struct Pose {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  double x_m = 0, y_m = 0, z_m = 0;
  double vx_mps = 0, vy_mps = 0, vz_mps = 0;
  double qw = 1, qx = 0, qy = 0, qz = 0;                 // body to world
  float roll_deg = 0, pitch_deg = 0, yaw_deg = 0;        // Crazyflie conventions (legacy pitch: nose up > 0)
  float rate_x_dps = 0, rate_y_dps = 0, rate_z_dps = 0;  // true body rates
};

/// One 500 Hz row of a training log (idl/TrainingSample.idl); the CSV columns are the Crazyflie log
/// names of docs/method.md §7 (see snnpilot/recorder/columns.hpp).
struct TrainingSample {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::uint32_t flight_id = 0;
  float timestamp = 0;  // ms since the start of the flight
  float gyro_x = 0, gyro_y = 0, gyro_z = 0;
  float acc_x = 0, acc_y = 0, acc_z = 0;
  float controller_roll = 0, controller_pitch = 0;
  float controller_rollRate = 0, controller_pitchRate = 0, controller_yawRate = 0;
  float controller_actuatorThrust = 0;
  float stateEstimate_roll = 0, stateEstimate_pitch = 0, stateEstimate_yaw = 0;
  float pid_attitude_roll_output = 0, pid_attitude_pitch_output = 0, pid_attitude_yaw_output = 0;
  float pid_attitude_roll_outI = 0, pid_attitude_pitch_outI = 0, pid_attitude_yaw_outI = 0;
  float pid_rate_roll_output = 0, pid_rate_pitch_output = 0, pid_rate_yaw_output = 0;
  float pid_rate_roll_outP = 0, pid_rate_pitch_outP = 0, pid_rate_yaw_outP = 0;
  float pid_rate_roll_outI = 0, pid_rate_pitch_outI = 0, pid_rate_yaw_outI = 0;
  float pid_rate_roll_outD = 0, pid_rate_pitch_outD = 0, pid_rate_yaw_outD = 0;
};

}  // namespace snnpilot
