// The commander: attitude setpoint profiles for the 500 Hz loop, with the outer loops a pilot or the
// Crazyflie's position controller would close on the (simulated or motion-capture) pose.
//
// Profiles: `step` (the paper's roll step test), `hover` (position hold at (0, 0, z)), `manual` (a pilot
// flying: smoothly varying roll/pitch up to ±20° with varying bandwidth, yaw rate, short holds, kept in
// the room), `position` (hover at (0, 0, 1), 1 m in x, back), or a CSV file (`t,roll,pitch,yaw_rate`
// [`,thrust`], held from each row's t to the next). Thrust comes from the altitude hold unless the file
// gives it. Position and altitude loops are the Crazyflie's position_controller_pid cascade at 100 Hz.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "snnpilot/commander/commander_params.hpp"  // CommanderParams, from flight/commander/params.xml
#include "snnpilot/common/enum_names.hpp"
#include "snnpilot/common/params.hpp"
#include "snnpilot/expert/pid.hpp"
#include "snnpilot/types/messages.hpp"
#include "snnpilot/types/rng.hpp"

namespace snnpilot::commander {

const ParamTable& commander_param_table();
CommanderParams commander_params_from(const ParamSet& set);
CommanderParams default_commander_params();

enum class ProfileKind { Step, Hover, Manual, Position, File };

/// A setpoint profile from a CSV file.
struct FileProfile {
  std::string path;
  std::vector<double> t_s;
  std::vector<float> roll_deg, pitch_deg, yaw_rate_dps, thrust;
  bool has_thrust = false;
};

/// Bounds of a profile file's values: what a Crazyflie's attitude commander flies.
inline constexpr double kMaxProfileAngleDeg = 45.0;     ///< |roll|, |pitch| setpoint
inline constexpr double kMaxProfileYawRateDps = 500.0;  ///< |yaw rate| setpoint
inline constexpr double kMaxProfileSeconds = 86400.0;   ///< t

/// Reads `t,roll,pitch,yaw_rate[,thrust]` (s, deg, deg, deg/s, 0..65535); t must increase from 0 or
/// later and every value lie within the bounds above. Errors name the file, line, column and range.
FileProfile load_profile_csv(const std::string& path);

struct Profile {
  ProfileKind kind = ProfileKind::Hover;
  FileProfile file;       // kind == File
  double duration_s = 0;  // natural length (step 7.5 s, position ...; hover/manual: from params)
};

/// "step", "hover", "manual", "position", or a path to a CSV file.
Profile make_profile(const std::string& name_or_file, const CommanderParams& p);

/// The pilot's excitation generator (manual profile).
struct ManualState {
  double seg_left_s = 0;    // time left in the current segment
  double dwell_left_s = 0;  // time until new targets inside the segment
  bool hold = false;
  double bw_radps = 2;
  double target[3] = {0, 0, 0};  // roll, pitch, yaw rate
  double value[3] = {0, 0, 0};
  double rate[3] = {0, 0, 0};
  double z_target_m = 1.0;
};

struct CommanderState {
  Rng rng;
  expert::PidState px, py, pz, pvx, pvy, pvz;
  float roll_deg = 0, pitch_deg = 0, thrust = 0;  // held between 100 Hz position updates
  ManualState manual;
  std::size_t file_row = 0;
};

class Commander {
 public:
  /// `hover_thrust`: the motor command that carries the weight (Simulator::hover_command()).
  Commander(const CommanderParams& params, Profile profile, double hover_thrust);

  CommanderState initial_state(std::uint64_t seed) const;
  /// The setpoint for control step `seq` (t = seq · 2 ms) given the pose of that step.
  AttitudeSetpoint step(CommanderState& s, std::uint64_t seq, const Pose& pose) const;

  double duration_s() const { return profile_.duration_s; }
  const Profile& profile() const { return profile_; }
  double thrust_base() const { return thrust_base_; }

 private:
  void position_hold(CommanderState& s, const Pose& pose, double x, double y, double z, bool hold_xy) const;
  void manual_excitation(CommanderState& s, double dt) const;

  CommanderParams p_;
  Profile profile_;
  double thrust_base_;
};

/// Disturbance injection for augmentation (docs/method.md §6). Paper: per axis, 1 % chance per step to start
/// a 0.2 s disturbance of U(0, 50) % of the maximum command, random sign. Firmware fork: 0.75 % chance,
/// one event on all axes, U(±7500) roll/pitch and U(±375) yaw for 101 steps.
enum class DisturbanceMode { Off, Paper, Firmware };
inline constexpr EnumName<DisturbanceMode> kDisturbanceModeNames[] = {
    {DisturbanceMode::Off, "off"},
    {DisturbanceMode::Paper, "paper"},
    {DisturbanceMode::Firmware, "firmware"}};

struct DisturbanceParams {
  DisturbanceMode mode = DisturbanceMode::Off;
  double probability_per_step = 0.01;
  int duration_steps = 100;
  double max_fraction = 0.5;                      // paper: of max_command
  double max_command[3] = {32767, 32767, 32767};  // roll, pitch, yaw
  double firmware_amplitude[3] = {7500, 7500, 375};
};

/// The mode's disturbances: the paper's, or the firmware fork's with its own probability and duration.
DisturbanceParams disturbance_defaults(DisturbanceMode mode);

struct DisturbanceState {
  Rng rng;
  int left[3] = {0, 0, 0};
  float value[3] = {0, 0, 0};
};

DisturbanceState disturbance_initial_state(std::uint64_t seed);
/// Advances one control step and writes the offsets to add to roll, pitch, yaw (mixer units).
void disturbance_step(const DisturbanceParams& p, DisturbanceState& s, float out[3]);

}  // namespace snnpilot::commander
