// The rate PID's integral action built into the controller: pairs of integrator neurons in ctrl.l1 that
// hold the cascaded PID's attitude and rate integrals exactly (docs/method.md §9).
//
// The expert's integrals obey, to float rounding, on every logged flight (docs/method.md §9):
//   I_att  += dt·(setpoint − estimate)                          roll, pitch   (outI = ki_att · I_att)
//   I_rate += dt·(kp_att·(setpoint − estimate) + ki_att·I_att − rate)       (outI = ki_rate · I_rate)
//   I_yaw  += dt·(controller.yawRate − gyro.z)                  rate = gyro.x (roll), −gyro.y (pitch)
// and their part of the torque is ki_rate·I_rate + kp_rate·ki_att·I_att (the second through the rate P
// term). Each integral is linear in the controller's inputs and the other integrals, so a pair of
// integrator neurons holds it as the attitude filter does (snn/filter.hpp): neuron + has current
// I / range, neuron − the mirror, and the readout of the pair is that torque part. Not modelled: the
// PID's integral bounds (i-limit; a pair saturates at one spike per step instead).
#pragma once

#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {

struct PidIntegralOptions {
  int pairs = 1;                ///< pairs per built integral (all five: 10 × this neurons); [1, 16]
  double attitude_range = 4.0;  ///< full scale of an attitude-integral pair [deg·s]; (0, 1e3]
  double rate_range = 12.0;     ///< full scale of a rate-integral pair [deg]; (0, 1e3]
  /// The expert's gains (flight/expert, its parameters' defaults), roll and pitch alike.
  double attitude_kp = 6.0, attitude_ki = 3.0, rate_kp = 250.0, rate_ki = 500.0, yaw_rate_ki = 16.7;
};

/// Makes the last neurons of a controller's ctrl.l1 the PID integral's integrator pairs, `pairs` per
/// integral that has a share of the torque (no other neuron stays an integrator): the roll and pitch
/// attitude integrals when rate_kp·attitude_ki > 0 (or a rate integral reads them), the roll and pitch
/// rate integrals when rate_ki > 0, the yaw-rate integral when yaw_rate_ki > 0; with the expert's gains
/// all five, 10·pairs neurons; with rate_ki = yaw_rate_ki = 0 the attitude integrals only, 4·pairs. Their
/// w_ff and w_rec rows as above for the network's own input scales, their readout columns set, and what
/// other neurons read from them (w_rec columns) zero. Throws SnnError naming the value and its range
/// (options out of range, gains that give no integral a share, a network that is not a controller, a
/// layer too small).
void add_pid_integral(NetworkParams& p, const PidIntegralOptions& options = {});

}  // namespace snnpilot::snn
