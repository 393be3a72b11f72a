#include "snnpilot/framework/convert.hpp"

namespace snnpilot::framework {

msg::Imu to_msg(const Imu& m) {
  msg::Imu o;
  o.seq(m.seq);
  o.stamp_ns(m.stamp_ns);
  o.gyro_x_dps(m.gyro_x_dps);
  o.gyro_y_dps(m.gyro_y_dps);
  o.gyro_z_dps(m.gyro_z_dps);
  o.acc_x_g(m.acc_x_g);
  o.acc_y_g(m.acc_y_g);
  o.acc_z_g(m.acc_z_g);
  return o;
}

Imu from_msg(const msg::Imu& m) {
  Imu o;
  o.seq = m.seq();
  o.stamp_ns = m.stamp_ns();
  o.gyro_x_dps = m.gyro_x_dps();
  o.gyro_y_dps = m.gyro_y_dps();
  o.gyro_z_dps = m.gyro_z_dps();
  o.acc_x_g = m.acc_x_g();
  o.acc_y_g = m.acc_y_g();
  o.acc_z_g = m.acc_z_g();
  return o;
}

msg::AttitudeSetpoint to_msg(const AttitudeSetpoint& m) {
  msg::AttitudeSetpoint o;
  o.seq(m.seq);
  o.stamp_ns(m.stamp_ns);
  o.roll_deg(m.roll_deg);
  o.pitch_deg(m.pitch_deg);
  o.yaw_rate_dps(m.yaw_rate_dps);
  o.thrust(m.thrust);
  return o;
}

AttitudeSetpoint from_msg(const msg::AttitudeSetpoint& m) {
  AttitudeSetpoint o;
  o.seq = m.seq();
  o.stamp_ns = m.stamp_ns();
  o.roll_deg = m.roll_deg();
  o.pitch_deg = m.pitch_deg();
  o.yaw_rate_dps = m.yaw_rate_dps();
  o.thrust = m.thrust();
  return o;
}

msg::AttitudeEstimate to_msg(const AttitudeEstimate& m, const std::string& source,
                             std::uint64_t weights_version) {
  msg::AttitudeEstimate o;
  o.seq(m.seq);
  o.stamp_ns(m.stamp_ns);
  o.roll_deg(m.roll_deg);
  o.pitch_deg(m.pitch_deg);
  o.yaw_deg(m.yaw_deg);
  o.source(source);
  o.weights_version(weights_version);
  return o;
}

AttitudeEstimate from_msg(const msg::AttitudeEstimate& m) {
  AttitudeEstimate o;
  o.seq = m.seq();
  o.stamp_ns = m.stamp_ns();
  o.roll_deg = m.roll_deg();
  o.pitch_deg = m.pitch_deg();
  o.yaw_deg = m.yaw_deg();
  return o;
}

msg::TorqueCommand to_msg(const TorqueCommand& m, const std::string& source) {
  msg::TorqueCommand o;
  o.seq(m.seq);
  o.stamp_ns(m.stamp_ns);
  o.roll(m.roll);
  o.pitch(m.pitch);
  o.yaw(m.yaw);
  o.integral_roll(m.integral_roll);
  o.integral_pitch(m.integral_pitch);
  o.thrust(m.thrust);
  o.source(source);
  o.weights_version(m.weights_version);
  o.flags(m.flags);
  return o;
}

TorqueCommand from_msg(const msg::TorqueCommand& m) {
  TorqueCommand o;
  o.seq = m.seq();
  o.stamp_ns = m.stamp_ns();
  o.roll = m.roll();
  o.pitch = m.pitch();
  o.yaw = m.yaw();
  o.integral_roll = m.integral_roll();
  o.integral_pitch = m.integral_pitch();
  o.thrust = m.thrust();
  o.weights_version = m.weights_version();
  o.flags = m.flags();
  return o;
}

msg::Pose to_msg(const Pose& m) {
  msg::Pose o;
  o.seq(m.seq);
  o.stamp_ns(m.stamp_ns);
  o.x_m(m.x_m);
  o.y_m(m.y_m);
  o.z_m(m.z_m);
  o.vx_mps(m.vx_mps);
  o.vy_mps(m.vy_mps);
  o.vz_mps(m.vz_mps);
  o.qw(m.qw);
  o.qx(m.qx);
  o.qy(m.qy);
  o.qz(m.qz);
  o.roll_deg(m.roll_deg);
  o.pitch_deg(m.pitch_deg);
  o.yaw_deg(m.yaw_deg);
  o.rate_x_dps(m.rate_x_dps);
  o.rate_y_dps(m.rate_y_dps);
  o.rate_z_dps(m.rate_z_dps);
  return o;
}

Pose from_msg(const msg::Pose& m) {
  Pose o;
  o.seq = m.seq();
  o.stamp_ns = m.stamp_ns();
  o.x_m = m.x_m();
  o.y_m = m.y_m();
  o.z_m = m.z_m();
  o.vx_mps = m.vx_mps();
  o.vy_mps = m.vy_mps();
  o.vz_mps = m.vz_mps();
  o.qw = m.qw();
  o.qx = m.qx();
  o.qy = m.qy();
  o.qz = m.qz();
  o.roll_deg = m.roll_deg();
  o.pitch_deg = m.pitch_deg();
  o.yaw_deg = m.yaw_deg();
  o.rate_x_dps = m.rate_x_dps();
  o.rate_y_dps = m.rate_y_dps();
  o.rate_z_dps = m.rate_z_dps();
  return o;
}

// The TrainingSample fields, once, for both directions.
#define SNNPILOT_SAMPLE_FIELDS(X)                                                                       \
  X(timestamp)                                                                                          \
  X(gyro_x) X(gyro_y) X(gyro_z) X(acc_x) X(acc_y) X(acc_z) X(controller_roll) X(controller_pitch)       \
      X(controller_rollRate) X(controller_pitchRate) X(controller_yawRate) X(controller_actuatorThrust) \
          X(stateEstimate_roll) X(stateEstimate_pitch) X(stateEstimate_yaw) X(pid_attitude_roll_output) \
              X(pid_attitude_pitch_output) X(pid_attitude_yaw_output) X(pid_attitude_roll_outI)         \
                  X(pid_attitude_pitch_outI) X(pid_attitude_yaw_outI) X(pid_rate_roll_output)           \
                      X(pid_rate_pitch_output) X(pid_rate_yaw_output) X(pid_rate_roll_outP)             \
                          X(pid_rate_pitch_outP) X(pid_rate_yaw_outP) X(pid_rate_roll_outI)             \
                              X(pid_rate_pitch_outI) X(pid_rate_yaw_outI) X(pid_rate_roll_outD)         \
                                  X(pid_rate_pitch_outD) X(pid_rate_yaw_outD)

msg::TrainingSample to_msg(const TrainingSample& m, const std::string& flown_by) {
  msg::TrainingSample o;
  o.seq(m.seq);
  o.stamp_ns(m.stamp_ns);
  o.flight_id(m.flight_id);
#define SNNPILOT_TO(f) o.f(m.f);
  SNNPILOT_SAMPLE_FIELDS(SNNPILOT_TO)
#undef SNNPILOT_TO
  o.flown_by(flown_by);
  return o;
}

TrainingSample from_msg(const msg::TrainingSample& m) {
  TrainingSample o;
  o.seq = m.seq();
  o.stamp_ns = m.stamp_ns();
  o.flight_id = m.flight_id();
#define SNNPILOT_FROM(f) o.f = m.f();
  SNNPILOT_SAMPLE_FIELDS(SNNPILOT_FROM)
#undef SNNPILOT_FROM
  return o;
}

}  // namespace snnpilot::framework
