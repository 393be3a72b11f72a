#include "snnpilot/commander/commander.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "snnpilot/common/error.hpp"
#include "snnpilot/recorder/csv.hpp"

namespace snnpilot::commander {

namespace {
constexpr double kControlDt = 0.002;
constexpr double kRad = std::numbers::pi / 180.0;
}  // namespace

const ParamTable& commander_param_table() {
  return commander_binding().table();
}

CommanderParams commander_params_from(const ParamSet& s) {
  const CommanderParams p = commander_binding().read(s);  // PidGains::kd stays 0: the position PIDs have no D
  if (p.manual_min_dwell_s > p.manual_max_dwell_s)
    throw Error("commander: manual.min_dwell_s (" + std::to_string(p.manual_min_dwell_s) +
                " s) exceeds manual.max_dwell_s (" + std::to_string(p.manual_max_dwell_s) +
                " s); raise the maximum or lower the minimum");
  return p;
}

CommanderParams default_commander_params() {
  return commander_params_from(resolve_params(commander_param_table(), {}, "commander"));
}

FileProfile load_profile_csv(const std::string& path) {
  const auto csv = recorder::read_numeric_csv(path);
  FileProfile f;
  f.path = path;
  int col[5];
  const char* names[5] = {"t", "roll", "pitch", "yaw_rate", "thrust"};
  for (int i = 0; i < 5; ++i) col[i] = csv.column(names[i]);
  for (int i = 0; i < 4; ++i) {
    if (col[i] < 0)
      throw Error(SourceLocation{path, 1},
                  std::string("profile needs the column `") + names[i] +
                      "` (header t,roll,pitch,yaw_rate[,thrust] in s, deg, deg, deg/s)");
  }
  f.has_thrust = col[4] >= 0;
  struct Bound {
    double lo, hi;
    const char* unit;  // with its leading space; empty for a plain number
    const char* why;
  };
  const Bound bounds[5] = {
      {0, kMaxProfileSeconds, " s", ""},
      {-kMaxProfileAngleDeg, kMaxProfileAngleDeg, " deg", " (the attitude setpoints a Crazyflie flies)"},
      {-kMaxProfileAngleDeg, kMaxProfileAngleDeg, " deg", " (the attitude setpoints a Crazyflie flies)"},
      {-kMaxProfileYawRateDps, kMaxProfileYawRateDps, " deg/s", ""},
      {0, 65535, "", " (the Crazyflie's thrust command)"}};
  if (csv.rows.empty()) throw Error(SourceLocation{path, 1}, "profile has a header but no rows");
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    if (!f.t_s.empty() && row[col[0]] <= f.t_s.back()) {
      throw Error(SourceLocation{path, csv.line_of_row[r]},
                  "column " + std::to_string(col[0] + 1) + " (`t`): time must increase from row to row");
    }
    for (int i = 0; i < 5; ++i) {
      const Bound& bd = bounds[i];
      if (col[i] < 0) continue;  // no thrust column
      const double x = row[col[i]];
      if (x < bd.lo || x > bd.hi)
        throw Error(SourceLocation{path, csv.line_of_row[r]},
                    "column " + std::to_string(col[i] + 1) + " (`" + names[i] + "`): " + std::to_string(x) +
                        bd.unit + " is outside [" + std::to_string(int(bd.lo)) + ", " +
                        std::to_string(int(bd.hi)) + "]" + bd.why);
    }
    f.t_s.push_back(row[col[0]]);
    f.roll_deg.push_back(float(row[col[1]]));
    f.pitch_deg.push_back(float(row[col[2]]));
    f.yaw_rate_dps.push_back(float(row[col[3]]));
    f.thrust.push_back(f.has_thrust ? float(row[col[4]]) : 0.0f);
  }
  return f;
}

Profile make_profile(const std::string& name, const CommanderParams& p) {
  Profile prof;
  if (name == "step") {
    prof.kind = ProfileKind::Step;
    prof.duration_s = p.step_t0_s + p.step_t1_s + p.step_t2_s + p.step_t3_s;
  } else if (name == "hover") {
    prof.kind = ProfileKind::Hover;
    prof.duration_s = p.hover_seconds;
  } else if (name == "manual") {
    prof.kind = ProfileKind::Manual;
    prof.duration_s = p.manual_seconds;
  } else if (name == "position") {
    prof.kind = ProfileKind::Position;
    prof.duration_s = p.pos_hold_s + p.pos_out_s + p.pos_back_s;
  } else {
    prof.kind = ProfileKind::File;
    prof.file = load_profile_csv(name);
    prof.duration_s = prof.file.t_s.back();
  }
  return prof;
}

Commander::Commander(const CommanderParams& params, Profile profile, double hover_thrust)
    : p_(params),
      profile_(std::move(profile)),
      thrust_base_(params.thrust_base > 0 ? params.thrust_base : hover_thrust) {}

CommanderState Commander::initial_state(std::uint64_t seed) const {
  CommanderState s;
  s.rng = Rng::from_seed(seed ^ 0xC0FFEE5EEDull);
  s.thrust = static_cast<float>(thrust_base_);
  s.manual.z_target_m = p_.hover_z_m;
  return s;
}

void Commander::position_hold(CommanderState& s, const Pose& pose, double x, double y, double z,
                              bool hold_xy) const {
  const float dt = static_cast<float>(kControlDt * p_.position_divider);
  const float vz_sp = std::clamp(expert::pid_update(p_.pos_z, s.pz, float(z), float(pose.z_m), dt, false),
                                 float(-p_.vz_max_mps), float(p_.vz_max_mps));
  const float vz_out = expert::pid_update(p_.vel_z, s.pvz, vz_sp, float(pose.vz_mps), dt, false);
  s.thrust = static_cast<float>(std::clamp(thrust_base_ + p_.thrust_scale * vz_out, p_.thrust_min, 65535.0));
  if (!hold_xy) return;
  const float vxmax = float(p_.vxy_max_mps);
  const float vx_sp =
      std::clamp(expert::pid_update(p_.pos_xy, s.px, float(x), float(pose.x_m), dt, false), -vxmax, vxmax);
  const float vy_sp =
      std::clamp(expert::pid_update(p_.pos_xy, s.py, float(y), float(pose.y_m), dt, false), -vxmax, vxmax);
  // Velocities in the yaw-aligned body frame (heading from motion capture).
  const double c = std::cos(pose.yaw_deg * kRad), sn = std::sin(pose.yaw_deg * kRad);
  const float bvx = float(pose.vx_mps * c + pose.vy_mps * sn),
              bvy = float(-pose.vx_mps * sn + pose.vy_mps * c);
  const float bvx_sp = float(vx_sp * c + vy_sp * sn), bvy_sp = float(-vx_sp * sn + vy_sp * c);
  const float lim = float(p_.rp_limit_deg);
  // Legacy signs: nose down (pitch < 0) accelerates +x; roll > 0 (right side down) accelerates -y.
  s.pitch_deg = std::clamp(-expert::pid_update(p_.vel_xy, s.pvx, bvx_sp, bvx, dt, false), -lim, lim);
  s.roll_deg = std::clamp(-expert::pid_update(p_.vel_xy, s.pvy, bvy_sp, bvy, dt, false), -lim, lim);
}

void Commander::manual_excitation(CommanderState& s, double dt) const {
  ManualState& m = s.manual;
  Rng& r = s.rng;
  if (m.seg_left_s <= 0) {
    m.hold = r.uniform() < p_.manual_hold_probability;
    m.seg_left_s = m.hold ? r.uniform(0.5, 2.0) : r.uniform(1.5, 8.0);
    m.bw_radps = std::exp(r.uniform(std::log(p_.manual_min_bw_radps), std::log(p_.manual_max_bw_radps)));
    if (r.uniform() < 0.3) m.z_target_m = r.uniform(p_.manual_z_min_m, p_.manual_z_max_m);
    m.dwell_left_s = 0;
  }
  if (m.dwell_left_s <= 0) {
    m.dwell_left_s =
        std::clamp(r.uniform(1.0, 4.0) / m.bw_radps, p_.manual_min_dwell_s, p_.manual_max_dwell_s);
    if (m.hold) {
      m.target[0] = m.target[1] = m.target[2] = 0;
    } else {
      const double a = p_.manual_max_angle_deg * r.uniform(0.25, 1.0);
      m.target[0] = r.uniform(-a, a);
      m.target[1] = r.uniform(-a, a);
      m.target[2] = r.uniform() < 0.5 ? 0.0 : r.uniform(-1.0, 1.0) * p_.manual_max_yaw_rate_dps;
    }
  }
  m.seg_left_s -= dt;
  m.dwell_left_s -= dt;
  // The stick: a critically damped second-order response to the targets at the segment's bandwidth.
  const double w = m.bw_radps;
  for (int i = 0; i < 3; ++i) {
    const double acc = w * w * (m.target[i] - m.value[i]) - 2.0 * w * m.rate[i];
    m.rate[i] += acc * dt;
    m.value[i] += m.rate[i] * dt;
  }
}

AttitudeSetpoint Commander::step(CommanderState& s, std::uint64_t seq, const Pose& pose) const {
  const double t = static_cast<double>(seq) * kControlDt;
  const bool pos_tick = seq % static_cast<std::uint64_t>(p_.position_divider) == 0;
  AttitudeSetpoint sp;
  sp.seq = seq;
  sp.stamp_ns = static_cast<std::int64_t>(seq) * 2'000'000;
  switch (profile_.kind) {
    case ProfileKind::Step: {
      const double a = p_.step_amplitude_deg;
      double roll = 0;
      if (t >= p_.step_t0_s && t < p_.step_t0_s + p_.step_t1_s)
        roll = a;
      else if (t >= p_.step_t0_s + p_.step_t1_s && t < p_.step_t0_s + p_.step_t1_s + p_.step_t2_s)
        roll = -a;
      if (pos_tick) position_hold(s, pose, 0, 0, p_.hover_z_m, false);
      sp.roll_deg = float(roll);
      break;
    }
    case ProfileKind::Hover:
    case ProfileKind::Position: {
      double x = 0;
      if (profile_.kind == ProfileKind::Position && t >= p_.pos_hold_s && t < p_.pos_hold_s + p_.pos_out_s)
        x = p_.pos_step_x_m;
      if (pos_tick) position_hold(s, pose, x, 0, p_.hover_z_m, true);
      sp.roll_deg = s.roll_deg;
      sp.pitch_deg = s.pitch_deg;
      break;
    }
    case ProfileKind::Manual: {
      manual_excitation(s, kControlDt);
      if (pos_tick) position_hold(s, pose, 0, 0, s.manual.z_target_m, false);
      // The pilot keeps the drone in the room: a soft pull back to the centre on top of the stick.
      const double c = std::cos(pose.yaw_deg * kRad), sn = std::sin(pose.yaw_deg * kRad);
      const double bx = pose.x_m * c + pose.y_m * sn, by = -pose.x_m * sn + pose.y_m * c;
      const double bvx = pose.vx_mps * c + pose.vy_mps * sn, bvy = -pose.vx_mps * sn + pose.vy_mps * c;
      const double lim = p_.manual_max_angle_deg;
      sp.roll_deg = float(std::clamp(
          s.manual.value[0] + p_.manual_room_kp_deg_per_m * by + p_.manual_room_kd_deg_per_mps * bvy, -lim,
          lim));
      sp.pitch_deg = float(std::clamp(
          s.manual.value[1] + p_.manual_room_kp_deg_per_m * bx + p_.manual_room_kd_deg_per_mps * bvx, -lim,
          lim));
      sp.yaw_rate_dps = float(s.manual.value[2]);
      break;
    }
    case ProfileKind::File: {
      const auto& f = profile_.file;
      while (s.file_row + 1 < f.t_s.size() && f.t_s[s.file_row + 1] <= t) ++s.file_row;
      sp.roll_deg = f.roll_deg[s.file_row];
      sp.pitch_deg = f.pitch_deg[s.file_row];
      sp.yaw_rate_dps = f.yaw_rate_dps[s.file_row];
      if (f.has_thrust) {
        sp.thrust = f.thrust[s.file_row];
        return sp;
      }
      if (pos_tick) position_hold(s, pose, 0, 0, p_.hover_z_m, false);
      break;
    }
  }
  sp.thrust = s.thrust;
  return sp;
}

// ---- disturbances ----------------------------------------------------------------------------------

DisturbanceParams disturbance_defaults(DisturbanceMode mode) {
  DisturbanceParams p;
  p.mode = mode;
  if (mode == DisturbanceMode::Firmware) {
    p.probability_per_step = 0.0075;
    p.duration_steps = 101;
  }
  return p;
}

DisturbanceState disturbance_initial_state(std::uint64_t seed) {
  DisturbanceState s;
  s.rng = Rng::from_seed(seed ^ 0xD157u);
  return s;
}

void disturbance_step(const DisturbanceParams& p, DisturbanceState& s, float out[3]) {
  switch (p.mode) {
    case DisturbanceMode::Off:
      break;
    case DisturbanceMode::Paper:
      for (int i = 0; i < 3; ++i) {
        if (s.left[i] == 0 && s.rng.uniform() < p.probability_per_step) {
          s.left[i] = p.duration_steps;
          const double sign = s.rng.uniform() < 0.5 ? -1.0 : 1.0;
          s.value[i] = float(sign * s.rng.uniform(0.0, p.max_fraction) * p.max_command[i]);
        }
      }
      break;
    case DisturbanceMode::Firmware:
      if (s.left[0] == 0 && s.rng.uniform() < p.probability_per_step) {
        for (int i = 0; i < 3; ++i) {
          s.left[i] = p.duration_steps;
          s.value[i] = float(s.rng.uniform(-p.firmware_amplitude[i], p.firmware_amplitude[i]));
        }
      }
      break;
  }
  for (int i = 0; i < 3; ++i) {
    out[i] = s.left[i] > 0 ? s.value[i] : 0.0f;
    if (s.left[i] > 0) --s.left[i];
  }
}

}  // namespace snnpilot::commander
