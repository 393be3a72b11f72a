// Merging the estimator and the controller into one network (paper §III-B, eq. W_new):
//
//   W_new = [[ 0,        W_i,cmd ],
//            [ W_i·W_o,  0       ]]
//
// The controller's attitude input columns W_i (controller.l1 weights on stateEstimate.pitch/roll) times the
// estimator readout W_o become direct weights from estimator layer-2 spikes to the controller layer
// (`ctrl.l1.w_ff`, 130×150); the controller's setpoint and gyro columns W_i,cmd stay direct analog inputs
// (`ctrl.l1.w_in`, 130×9 over the merged inputs, zero on acc.*). Scalings are folded in, so the merged
// network takes and gives the same Crazyflie units:
//   ctrl.l1.w_ff = Σ_att W_c[:, att] · (scale_c[att] / out_scale_est[att]) · W_o[att, :]
//   ctrl.l1.w_in[:, m] = W_c[:, c] · scale_c[c] / scale_merged[m]   for the controller column c named like m
#pragma once

#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {

/// Throws SnnError when the kinds are wrong or a controller input is neither an estimator output nor a
/// merged input. The merged version is the larger of the two.
NetworkParams merge(const NetworkParams& estimator, const NetworkParams& controller);

}  // namespace snnpilot::snn
