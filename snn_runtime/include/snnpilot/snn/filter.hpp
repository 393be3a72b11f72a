// The attitude filter built into the estimator: the Crazyflie's complementary filter, linearised, as
// pairs of integrator neurons in est.l2 (docs/method.md §9).
//
// In level flight without yaw rate the filter's roll and pitch obey, to within 0.05° (docs/method.md §9):
//   roll'  =  gyro.x + k·(acc.y·180/π − roll)        k = twoKp / 2 (sensfusion6: 0.4 /s)
//   pitch' = −gyro.y + k·(acc.x·180/π − pitch)       (the legacy pitch sign)
// a leaky integrator (τ = 1/k = 2.5 s) of a linear function of the raw IMU. One pair of integrator
// neurons holds it exactly: neuron + has current x = angle / range, neuron − has −x (mirrored weights),
// each fires at the rate max(0, ±x) (soft reset, floor 0), and the leak −k·x is their own spikes fed back
// through w_rec. The readout of the pair is range·(s₊ − s₋): unbiased, with one spike of quantisation,
// which the pairs' different ranges spread out. The yaw-rate coupling of a turning drone (roll' gains
// r·pitch) is not linear; the rest of the network learns it.
#pragma once

#include <vector>

#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {

struct AttitudeFilterOptions {
  int pairs_per_axis = 4;   ///< pairs for roll and for pitch: 4 × this neurons; [1, 32]
  double range_deg = 45.0;  ///< full scale (1 spike per step) of the narrowest pair; (0, 180]. Pair j of
                            ///< N has range·(1 + j/(2N)).
  double two_kp = 0.8;      ///< the filter's accelerometer gain twoKp (1/s; sensfusion6 and the expert's
                            ///< mahony.two_kp: 0.8); (0, 100]
};

/// Makes the last 4·pairs_per_axis neurons of an estimator's est.l2 the filter's integrator pairs: their
/// w_ff rows zero, w_in and w_rec rows as above (for the network's own input scales), their readout
/// columns set, every other readout column zero (the network starts as the filter, and training adds
/// what the filter misses). Adds est.l2.w_in if absent. Throws SnnError naming the value and its range
/// (options out of range, a network that is not an estimator, a layer too small).
void add_attitude_filter(NetworkParams& p, const AttitudeFilterOptions& options = {});

/// The neurons of layer `layer` that are fixed integrators (LayerSpec::fixed_integrators): the
/// attitude filter's. Training leaves their rows and readout columns as they are.
std::vector<int> fixed_integrators(const NetworkParams& p, std::size_t layer);

}  // namespace snnpilot::snn
