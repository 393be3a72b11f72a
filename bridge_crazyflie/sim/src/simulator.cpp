#include "snnpilot/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace snnpilot::sim {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kStandardGravity = 9.80665;  // the accelerometer's "g"
// The per-flight draw of the constant torque comes from its own stream of the seed, so the sensor-noise
// stream (State::rng) is the same with and without it.
constexpr std::uint64_t kTorqueOffsetStream = 0x746f7271756530ffull;

// x + h·dx for the RK4 stages (the quaternion is renormalised once per step, not per stage).
BodyState axpy(const BodyState& x, double h, const BodyState& dx) {
  BodyState y;
  y.p_m = x.p_m + h * dx.p_m;
  y.v_mps = x.v_mps + h * dx.v_mps;
  y.q.coeffs() = x.q.coeffs() + h * dx.q.coeffs();
  y.w_radps = x.w_radps + h * dx.w_radps;
  y.disturbance_torque_nm = x.disturbance_torque_nm;
  for (int i = 0; i < 4; ++i) y.motor_u[i] = x.motor_u[i] + h * dx.motor_u[i];
  return y;
}

Eigen::Quaterniond yaw_only(const Eigen::Quaterniond& q) {
  const double yaw =
      std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}
}  // namespace

void crazyflie_euler_deg(const Eigen::Quaterniond& q, float& roll, float& pitch, float& yaw) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  roll = static_cast<float>(std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)) * kDeg);
  const double s = std::clamp(2.0 * (w * y - z * x), -1.0, 1.0);
  pitch = static_cast<float>(-std::asin(s) * kDeg);  // legacy sign: nose up positive
  yaw = static_cast<float>(std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)) * kDeg);
}

Eigen::Quaterniond quaternion_from_crazyflie_euler_deg(double roll, double pitch, double yaw) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  return Eigen::Quaterniond(AngleAxisd(yaw / kDeg, Vector3d::UnitZ()) *
                            AngleAxisd(-pitch / kDeg, Vector3d::UnitY()) *
                            AngleAxisd(roll / kDeg, Vector3d::UnitX()));
}

Simulator::Simulator(const SimParams& params)
    : p_(params),
      inertia_(ixx(params), iyy(params), izz(params)),
      lever_m_(params.arm_length_m * std::sqrt(0.5)),
      dt_s_(1.0 / kTickHz),
      onset_tick_(static_cast<std::uint64_t>(std::ceil(params.torque_offset_onset_s * kTickHz - 1e-6))),
      gyro_lpf_(lpf2p_design(float(kTickHz), float(params.gyro_lpf_hz))),
      acc_lpf_(lpf2p_design(float(kTickHz), float(params.acc_lpf_hz))) {}

double Simulator::motor_thrust_n(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  const double full = p_.motor_fit_a2 + p_.motor_fit_a1;
  return p_.motor_max_thrust_n * (p_.motor_fit_a2 * u * u + p_.motor_fit_a1 * u) / full;
}

double Simulator::battery_fraction(std::uint64_t tick) const {
  if (p_.battery_sag_per_min <= 0) return 1.0;
  const double minutes = static_cast<double>(tick) / (60.0 * kTickHz);
  return std::max(p_.battery_min_fraction, 1.0 - p_.battery_sag_per_min * minutes);
}

Simulator::Drive Simulator::drive_at(const State& s, const std::array<double, 4>& u_cmd) const {
  Drive d;
  d.u_cmd = u_cmd;
  const double battery = battery_fraction(s.tick);
  for (int i = 0; i < 4; ++i) d.thrust_gain[i] = p_.motor_thrust_scale[i] * battery;
  if (s.tick >= onset_tick_ && s.torque_offset_nm != Eigen::Vector3d::Zero())
    d.offset_torque_nm = &s.torque_offset_nm;
  return d;
}

double Simulator::hover_command() const {
  const double full = p_.motor_fit_a2 + p_.motor_fit_a1;
  const double c = p_.mass_kg * p_.gravity_mps2 / 4.0 * full / p_.motor_max_thrust_n;  // a2 u² + a1 u = c
  double u = 0;
  if (p_.motor_fit_a2 > 0) {
    u = (-p_.motor_fit_a1 + std::sqrt(p_.motor_fit_a1 * p_.motor_fit_a1 + 4.0 * p_.motor_fit_a2 * c)) /
        (2.0 * p_.motor_fit_a2);
  } else if (p_.motor_fit_a1 > 0) {
    u = c / p_.motor_fit_a1;
  }
  return std::clamp(u, 0.0, 1.0) * 65535.0;
}

void Simulator::derivative(const BodyState& x, const Drive& d, BodyState& dx,
                           Eigen::Vector3d* specific_force_body) const {
  std::array<double, 4> f{};
  for (int i = 0; i < 4; ++i) {
    f[i] = d.thrust_gain[i] * motor_thrust_n(x.motor_u[i]);
    dx.motor_u[i] = p_.motor_tau_s > 0 ? (d.u_cmd[i] - x.motor_u[i]) / p_.motor_tau_s : 0.0;
  }
  const Eigen::Quaterniond qn = x.q.normalized();
  const Eigen::Matrix3d R = qn.toRotationMatrix();
  const Eigen::Vector3d v_body = R.transpose() * x.v_mps;
  const Eigen::Vector3d force_body(-p_.drag_xy_ns_per_m * v_body.x(), -p_.drag_xy_ns_per_m * v_body.y(),
                                   f[0] + f[1] + f[2] + f[3] - p_.drag_z_ns_per_m * v_body.z());
  // Motors: M1 front-right (+L, -L), M2 back-right (-L, -L), M3 back-left (-L, +L), M4 front-left (+L, +L).
  // τ = r × (0, 0, f): τx = y·f, τy = -x·f. M1 and M3 spin counter-clockwise seen from above, so their
  // reaction torque is clockwise (-z).
  const double L = lever_m_;
  Eigen::Vector3d torque(L * (-f[0] - f[1] + f[2] + f[3]), L * (-f[0] + f[1] + f[2] - f[3]),
                         p_.yaw_torque_per_thrust_m * (-f[0] + f[1] - f[2] + f[3]));
  torque -= p_.rot_drag_nms_per_rad * x.w_radps;
  torque += x.disturbance_torque_nm;
  if (d.offset_torque_nm) torque += *d.offset_torque_nm;
  const Eigen::Vector3d& w = x.w_radps;
  dx.w_radps = (torque - w.cross(inertia_.cwiseProduct(w))).cwiseQuotient(inertia_);
  const Eigen::Quaterniond wq(0.0, w.x(), w.y(), w.z());
  dx.q.coeffs() = 0.5 * (x.q * wq).coeffs();
  dx.v_mps = R * force_body / p_.mass_kg - Eigen::Vector3d(0, 0, p_.gravity_mps2);
  dx.p_m = x.v_mps;
  if (specific_force_body) *specific_force_body = force_body / p_.mass_kg;
}

void Simulator::tick(State& s, const TorqueCommand& applied) const {
  // The Crazyflie side: control_t from the command (int16, yaw negated), then the legacy mixer.
  const float thrust = std::isfinite(applied.thrust) ? std::clamp(applied.thrust, 0.0f, 65535.0f) : 0.0f;
  if (thrust <= 0.0f) {
    s.motors = MotorCommands{};
  } else {
    const std::int16_t yaw = static_cast<std::int16_t>(-saturate_int16(applied.yaw));
    s.motors = mix_legacy(static_cast<std::int32_t>(thrust), saturate_int16(applied.roll),
                          saturate_int16(applied.pitch), yaw);
  }
  std::array<double, 4> u_cmd{};
  for (int i = 0; i < 4; ++i) u_cmd[i] = s.motors.m[i] / 65535.0;
  BodyState& x = s.body;
  if (p_.motor_tau_s <= 0) x.motor_u = u_cmd;

  if (p_.turbulence_torque_sd_nm > 0) {
    // Ornstein–Uhlenbeck: stationary SD turbulence_torque_sd_nm, correlation time turbulence_tau_s.
    const double a = std::exp(-dt_s_ / p_.turbulence_tau_s);
    const double b = p_.turbulence_torque_sd_nm * std::sqrt(1.0 - a * a);
    for (int i = 0; i < 3; ++i)
      x.disturbance_torque_nm[i] = a * x.disturbance_torque_nm[i] + b * s.rng.normal();
  }
  // Thrust gains and the constant torque are those of the tick's start, held over the tick.
  const Drive d = drive_at(s, u_cmd);
  const double h = dt_s_ / p_.rk4_substeps;
  for (int k = 0; k < p_.rk4_substeps; ++k) {
    BodyState k1, k2, k3, k4;
    derivative(x, d, k1, nullptr);
    derivative(axpy(x, 0.5 * h, k1), d, k2, nullptr);
    derivative(axpy(x, 0.5 * h, k2), d, k3, nullptr);
    derivative(axpy(x, h, k3), d, k4, nullptr);
    x.p_m += h / 6.0 * (k1.p_m + 2.0 * k2.p_m + 2.0 * k3.p_m + k4.p_m);
    x.v_mps += h / 6.0 * (k1.v_mps + 2.0 * k2.v_mps + 2.0 * k3.v_mps + k4.v_mps);
    x.q.coeffs() += h / 6.0 * (k1.q.coeffs() + 2.0 * k2.q.coeffs() + 2.0 * k3.q.coeffs() + k4.q.coeffs());
    x.q.normalize();
    x.w_radps += h / 6.0 * (k1.w_radps + 2.0 * k2.w_radps + 2.0 * k3.w_radps + k4.w_radps);
    for (int i = 0; i < 4; ++i) {
      x.motor_u[i] += h / 6.0 * (k1.motor_u[i] + 2.0 * k2.motor_u[i] + 2.0 * k3.motor_u[i] + k4.motor_u[i]);
      x.motor_u[i] = std::clamp(x.motor_u[i], 0.0, 1.0);
    }
  }

  BodyState dx;
  derivative(x, d, dx, &s.specific_force_body_mps2);
  s.on_ground = false;
  if (p_.ground_enabled && x.p_m.z() <= 0.0) {
    // Floor contact: no falling through; the floor holds the drone (and levels it on its legs) until the
    // motors lift more than its weight.
    x.p_m.z() = 0.0;
    if (x.v_mps.z() < 0.0) x.v_mps.z() = 0.0;
    const Eigen::Vector3d lift_world = x.q.toRotationMatrix() * s.specific_force_body_mps2 * p_.mass_kg;
    if (lift_world.z() < p_.mass_kg * p_.gravity_mps2) {
      s.on_ground = true;
      x.v_mps.setZero();
      x.w_radps.setZero();
      x.q = yaw_only(x.q);
      s.specific_force_body_mps2 = x.q.conjugate() * Eigen::Vector3d(0, 0, p_.gravity_mps2);
    }
  }
  ++s.tick;
  sample_imu(s);
}

void Simulator::sample_imu(State& s) const {
  const double white_bw = std::sqrt(kTickHz / 2.0);  // noise density over the Nyquist band
  const double battery = battery_fraction(s.tick);
  double thrust_frac = 0;
  for (int i = 0; i < 4; ++i)
    thrust_frac += p_.motor_thrust_scale[i] * battery * motor_thrust_n(s.body.motor_u[i]);
  thrust_frac /= 4.0 * p_.motor_max_thrust_n;
  const double sqrt_dt = std::sqrt(dt_s_);
  const Eigen::Vector3d gyro_true = s.body.w_radps * kDeg;
  const Eigen::Vector3d acc_true = s.specific_force_body_mps2 / kStandardGravity;
  float gyro[3], acc[3];
  for (int i = 0; i < 3; ++i) {
    double g = gyro_true[i] + s.imu.gyro_bias_dps[i] +
               s.rng.normal() * p_.gyro_noise_density_dps_rthz * white_bw +
               s.rng.normal() * p_.gyro_vibration_sd_dps * thrust_frac;
    double a = acc_true[i] + s.imu.acc_bias_g[i] + s.rng.normal() * p_.acc_noise_density_g_rthz * white_bw +
               s.rng.normal() * p_.acc_vibration_sd_g * thrust_frac;
    g = std::clamp(g, -p_.gyro_range_dps, p_.gyro_range_dps);
    a = std::clamp(a, -p_.acc_range_g, p_.acc_range_g);
    gyro[i] = p_.gyro_lpf_hz > 0 ? lpf2p_apply(gyro_lpf_, s.imu.gyro_lpf[i], float(g)) : float(g);
    acc[i] = p_.acc_lpf_hz > 0 ? lpf2p_apply(acc_lpf_, s.imu.acc_lpf[i], float(a)) : float(a);
    s.imu.gyro_bias_dps[i] += s.rng.normal() * p_.gyro_bias_rw_dps_rts * sqrt_dt;
    s.imu.acc_bias_g[i] += s.rng.normal() * p_.acc_bias_rw_g_rts * sqrt_dt;
  }
  Imu& m = s.imu.last;
  m.seq = s.tick / kTicksPerControlStep;
  m.stamp_ns = static_cast<std::int64_t>(s.tick) * 1'000'000;
  m.gyro_x_dps = gyro[0];
  m.gyro_y_dps = gyro[1];
  m.gyro_z_dps = gyro[2];
  m.acc_x_g = acc[0];
  m.acc_y_g = acc[1];
  m.acc_z_g = acc[2];
}

State Simulator::initial_state(std::uint64_t seed) const {
  State s;
  s.rng = Rng::from_seed(seed);
  s.body.p_m = Eigen::Vector3d(0, 0, p_.init_z_m);
  s.body.q = quaternion_from_crazyflie_euler_deg(p_.init_roll_deg, p_.init_pitch_deg, p_.init_yaw_deg);
  const bool airborne = p_.init_z_m > 0.0 || !p_.ground_enabled;
  const double u0 = airborne ? hover_command() / 65535.0 : 0.0;
  s.body.motor_u = {u0, u0, u0, u0};
  for (int i = 0; i < 3; ++i) {
    s.imu.gyro_bias_dps[i] = s.rng.normal() * p_.gyro_bias_sd_dps;
    s.imu.acc_bias_g[i] = s.rng.normal() * p_.acc_bias_sd_g;
  }
  for (int i = 0; i < 3; ++i) s.body.disturbance_torque_nm[i] = s.rng.normal() * p_.turbulence_torque_sd_nm;
  // The constant torque in body axes: roll about +x, pitch (nose up > 0, as the legacy angle) about −y.
  Rng offset_rng = Rng::from_seed(seed ^ kTorqueOffsetStream);
  const double roll_draw = offset_rng.normal() * p_.torque_offset_sd_nm;
  const double pitch_draw = offset_rng.normal() * p_.torque_offset_sd_nm;
  s.torque_offset_nm =
      Eigen::Vector3d(p_.torque_offset_roll_nm + roll_draw, -(p_.torque_offset_pitch_nm + pitch_draw), 0.0);
  BodyState dx;
  derivative(s.body, drive_at(s, s.body.motor_u), dx, &s.specific_force_body_mps2);
  if (!airborne) {
    s.on_ground = true;
    s.body.q = yaw_only(s.body.q);
    s.specific_force_body_mps2 = s.body.q.conjugate() * Eigen::Vector3d(0, 0, p_.gravity_mps2);
  }
  // Filters settled on the reading at rest, as after the firmware's start-up calibration period.
  const Eigen::Vector3d acc0 = s.specific_force_body_mps2 / kStandardGravity;
  for (int i = 0; i < 3; ++i) {
    s.imu.gyro_lpf[i] =
        lpf2p_steady_state(gyro_lpf_, float(s.body.w_radps[i] * kDeg + s.imu.gyro_bias_dps[i]));
    s.imu.acc_lpf[i] = lpf2p_steady_state(acc_lpf_, float(acc0[i] + s.imu.acc_bias_g[i]));
  }
  sample_imu(s);
  return s;
}

void Simulator::step(State& s, const TorqueCommand& command) const {
  apply_command(s, command);
  for (int k = 0; k < kTicksPerControlStep; ++k) tick(s, s.applied);
}

void Simulator::apply_command(State& s, const TorqueCommand& command) const {
  TorqueCommand applied = command;
  const int d = p_.torque_delay_steps;
  if (d > 0) {
    // The link returns the torque of step t - d; thrust is the Crazyflie's own, from step t.
    TorqueCommand& slot = s.delay.buf[s.delay.head];
    applied = slot;
    applied.thrust = command.thrust;
    slot = command;
    s.delay.head = (s.delay.head + 1) % d;
  }
  s.applied = applied;
}

Pose Simulator::pose(const State& s) const {
  Pose p;
  p.seq = control_step(s);
  p.stamp_ns = static_cast<std::int64_t>(s.tick) * 1'000'000;
  p.x_m = s.body.p_m.x();
  p.y_m = s.body.p_m.y();
  p.z_m = s.body.p_m.z();
  p.vx_mps = s.body.v_mps.x();
  p.vy_mps = s.body.v_mps.y();
  p.vz_mps = s.body.v_mps.z();
  p.qw = s.body.q.w();
  p.qx = s.body.q.x();
  p.qy = s.body.q.y();
  p.qz = s.body.q.z();
  crazyflie_euler_deg(s.body.q, p.roll_deg, p.pitch_deg, p.yaw_deg);
  p.rate_x_dps = static_cast<float>(s.body.w_radps.x() * kDeg);
  p.rate_y_dps = static_cast<float>(s.body.w_radps.y() * kDeg);
  p.rate_z_dps = static_cast<float>(s.body.w_radps.z() * kDeg);
  return p;
}

}  // namespace snnpilot::sim
