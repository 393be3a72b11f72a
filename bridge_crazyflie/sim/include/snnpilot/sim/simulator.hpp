// The simulated Crazyflie: rigid body with quaternion attitude (RK4 at 1 kHz or finer), the legacy X
// mixer, first-order motors with the Bitcraze thrust fit, yaw torque from thrust, gravity, ground
// contact and linear drag; persistent disturbances (a constant body torque from an onset time, per-motor
// thrust scales, battery sag of full thrust); an MPU-9250-like IMU at 1 kHz (white noise, constant +
// random-walk bias, thrust-dependent vibration, the firmware's Butterworth low-pass), and the deck's torque
// delay.
//
// The simulator itself holds only parameters; everything that changes lives in sim::State (no hidden
// state, ), including the random stream, so two runs with one seed are bit-identical.
//
// Step boundary (the same for the in-process SimLoop and a DDS lockstep bridge):
//   at control step t (500 Hz, t = tick/2)  imu(s), pose(s)  give the Imu and Pose of step t;
//   a controller maps (Imu_t, Setpoint_t) to TorqueCommand_t;
//   step(s, command_t) applies the torque of step t - delay (thrust of step t) and integrates two
//   1 kHz ticks, so s is then at step t+1.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "snnpilot/sim/lpf2p.hpp"
#include "snnpilot/sim/mixer.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/types/messages.hpp"
#include "snnpilot/types/rng.hpp"

namespace snnpilot::sim {

inline constexpr int kTickHz = 1000;            // firmware main loop and IMU rate
inline constexpr int kTicksPerControlStep = 2;  // control at 500 Hz
inline constexpr int kMaxTorqueDelaySteps = 63;

/// Rigid body plus motor states (world frame x forward, y left, z up; body frame the same at rest).
struct BodyState {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_mps = Eigen::Vector3d::Zero();                  // world frame
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();            // body to world
  Eigen::Vector3d w_radps = Eigen::Vector3d::Zero();                // body frame
  std::array<double, 4> motor_u{};                                  // lagged normalised motor commands (0..1)
  Eigen::Vector3d disturbance_torque_nm = Eigen::Vector3d::Zero();  // turbulence, held over a tick
};

struct ImuState {
  Eigen::Vector3d gyro_bias_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_bias_g = Eigen::Vector3d::Zero();
  std::array<Lpf2pState, 3> gyro_lpf{};
  std::array<Lpf2pState, 3> acc_lpf{};
  Imu last;  // the newest filtered sample
};

/// Ring buffer of the commands still in flight on the link.
struct TorqueDelayLine {
  std::array<TorqueCommand, kMaxTorqueDelaySteps + 1> buf{};
  int head = 0;
};

struct State {
  std::uint64_t tick = 0;  // 1 kHz base tick
  BodyState body;
  ImuState imu;
  TorqueDelayLine delay;
  Rng rng;
  bool on_ground = false;
  MotorCommands motors;   // the mixer's output of the last tick
  TorqueCommand applied;  // the command the mixer used in the last step (after the delay)
  Eigen::Vector3d specific_force_body_mps2 = Eigen::Vector3d::Zero();
  /// The flight's constant body torque (body frame, N·m: the disturb.* torques with their per-flight draw),
  /// applied from tick Simulator::torque_offset_onset_tick() on.
  Eigen::Vector3d torque_offset_nm = Eigen::Vector3d::Zero();
};

class Simulator {
 public:
  explicit Simulator(const SimParams& params);

  const SimParams& params() const { return p_; }

  /// Power-on state for `seed`: pose from the init.* parameters, motors at hover when airborne,
  /// IMU biases drawn, filters settled, the first IMU sample taken (step 0).
  State initial_state(std::uint64_t seed) const;

  /// The Imu of the current control step (valid when tick is even).
  const Imu& imu(const State& s) const { return s.imu.last; }
  /// The true pose of the current step.
  Pose pose(const State& s) const;
  std::uint64_t control_step(const State& s) const { return s.tick / kTicksPerControlStep; }

  /// Applies TorqueCommand_t (after the configured delay) and integrates to step t+1:
  /// apply_command() then two tick()s.
  void step(State& s, const TorqueCommand& command) const;

  /// Hands TorqueCommand_t to the link: s.applied becomes the command of step t - delay (with the thrust
  /// of step t). A base-tick loop calls this on control ticks and tick(s, s.applied) on every tick.
  void apply_command(State& s, const TorqueCommand& command) const;

  /// One 1 kHz tick with `applied` going into the mixer (no delay). step() calls it twice.
  void tick(State& s, const TorqueCommand& applied) const;

  /// Motor command (0..65535) at which the four motors together carry the weight.
  double hover_command() const;
  /// Thrust of one motor [N] for a normalised command u in [0, 1] (the Bitcraze fit, scaled), nominal:
  /// without motor.thrust_scale_m* and battery sag.
  double motor_thrust_n(double u) const;
  /// Full thrust at base tick `tick` over the nominal: max(battery.min_fraction, 1 - sag_per_min · t/60 s).
  double battery_fraction(std::uint64_t tick) const;
  /// The first base tick the constant torque acts in (disturb.torque_onset_s rounded up to a tick).
  std::uint64_t torque_offset_onset_tick() const { return onset_tick_; }

 private:
  // What drives the body over one tick besides its state.
  struct Drive {
    std::array<double, 4> u_cmd{};                      // mixer output, normalised
    std::array<double, 4> thrust_gain{};                // motor.thrust_scale_m* times battery_fraction
    const Eigen::Vector3d* offset_torque_nm = nullptr;  // the constant torque, when it acts
  };
  Drive drive_at(const State& s, const std::array<double, 4>& u_cmd) const;
  void derivative(const BodyState& x, const Drive& d, BodyState& dx,
                  Eigen::Vector3d* specific_force_body) const;
  void sample_imu(State& s) const;

  SimParams p_;
  Eigen::Vector3d inertia_;
  double lever_m_;
  double dt_s_;
  std::uint64_t onset_tick_;
  Lpf2pCoeffs gyro_lpf_, acc_lpf_;
};

/// Crazyflie Euler angles (degrees, legacy pitch: nose up positive) of a body-to-world quaternion.
void crazyflie_euler_deg(const Eigen::Quaterniond& q, float& roll, float& pitch, float& yaw);
/// The quaternion of Crazyflie Euler angles (ZYX, legacy pitch).
Eigen::Quaterniond quaternion_from_crazyflie_euler_deg(double roll, double pitch, double yaw);

}  // namespace snnpilot::sim
