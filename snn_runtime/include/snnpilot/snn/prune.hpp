// Pruning by contribution (paper §III-D): run the network on test sequences, score every hidden neuron by
// Σ_t Σ_outgoing |s_j(t) · w| (its spikes times the absolute weights of all its outgoing synapses: the
// next layer's w_ff column or the readout column, and its own w_rec column), normalise per layer to the
// largest, and keep the highest-scoring neurons of each layer up to the target size.
#pragma once

#include <vector>

#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {

/// Per layer, the contribution of each neuron normalised to the layer's largest (0 … 1).
std::vector<std::vector<double>> neuron_contributions(const NetworkParams& params,
                                                      const std::vector<Matrix>& sequences);

/// A copy of params that keeps, per layer, the neurons listed in keep[l] (increasing indices).
NetworkParams keep_neurons(const NetworkParams& params, const std::vector<std::vector<int>>& keep);

struct PruneResult {
  NetworkParams pruned;
  std::vector<std::vector<int>> kept;              ///< per layer, kept neuron indices of the original
  std::vector<std::vector<double>> contributions;  ///< per layer, normalised, original indexing
  /// Over the sequences, with the unpruned network's own output as the reference (network units,
  /// i.e. outputs × output_scale): MSE of the pruned output and the variance of the reference.
  double mse = 0.0;
  double reference_variance = 0.0;
  /// Fraction of the output retained: 1 − mse / reference_variance (1 = identical outputs).
  double retained = 0.0;
  double activity_before = 0.0;
  double activity_after = 0.0;
  std::int64_t dense_ops_before = 0;  ///< synaptic additions per step of the dense path
  std::int64_t dense_ops_after = 0;
};

/// Throws SnnError when sizes has the wrong length or a size is < 1 or larger than the layer.
PruneResult prune(const NetworkParams& params, const std::vector<int>& sizes,
                  const std::vector<Matrix>& sequences);

/// The paper's deployed sizes for a kind (merged: 150-100-80); the trained sizes for the others.
std::vector<int> default_prune_sizes(NetworkKind kind);

}  // namespace snnpilot::snn
