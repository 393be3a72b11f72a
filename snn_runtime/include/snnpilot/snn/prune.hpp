// Pruning by contribution (paper §III-D): run the network on test sequences, score every hidden neuron by
// Σ_t Σ_outgoing |s_j(t) · w| (its spikes times the absolute weights of all its outgoing synapses: the
// next layer's w_ff column or the readout column, and its own w_rec column), normalise per layer to the
// largest, and keep the highest-scoring neurons of each layer up to the target size.
//
// Refit (on by default; not in the paper): a removed neuron's spikes were part of the input current of
// every neuron it projected to. Each matrix that reads a pruned layer (the next layer's w_ff, the layer's
// own w_rec, the readout) is replaced by the least-squares fit over the kept neurons of the current the
// full matrix delivered on the same sequences: W' = W·G[:, K]·(G[K, K] + λI)⁻¹ with G = Σ_t s(t)s(t)ᵀ the
// layer's spike Gram matrix (unpruned network) and λ = ridge × max(1, mean diagonal of G[K, K]). A removed
// neuron that fired with kept ones hands its weights to them instead of its share being lost.
//
// Selection by the refit (PruneSelection::refit; not in the paper): instead of ranking by contribution,
// remove one neuron at a time, always the one whose current the refit over the remaining ones reproduces
// best (backward elimination on the refit's residual, over the same sequences). A neuron that fires a lot
// but in step with others is then dropped before a quieter one that nobody else can stand in for.
#pragma once

#include <string>
#include <vector>

#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {

/// Per layer, the contribution of each neuron normalised to the layer's largest (0 … 1).
std::vector<std::vector<double>> neuron_contributions(const NetworkParams& params,
                                                      const std::vector<Matrix>& sequences);

/// A copy of params that keeps, per layer, the neurons listed in keep[l] (increasing indices).
NetworkParams keep_neurons(const NetworkParams& params, const std::vector<std::vector<int>>& keep);

/// keep_neurons with the refit of the header comment: the weights that read a pruned layer are fitted, by
/// ridge least squares (λ = ridge × mean diagonal), to the current the full weights delivered over the
/// sequences (the unpruned network's spikes).
NetworkParams keep_neurons_refitted(const NetworkParams& params, const std::vector<std::vector<int>>& keep,
                                    const std::vector<Matrix>& sequences, double ridge = 1e-3);

/// Which neurons a layer keeps.
enum class PruneSelection {
  contribution,  ///< the paper's: the highest Σ_t s_j(t)·Σ|outgoing w| (header comment)
  refit,         ///< backward elimination: drop, one at a time, the neuron whose current the refit over the
                 ///< others reproduces best (least rise of the refit's residual; needs `refit`)
};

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
  /// The same fraction for the paper's way (the lowest contributions removed, no refit); equals
  /// `retained` when refit is off or did not beat it.
  double retained_without_refit = 0.0;
  bool refitted = false;  ///< a refitted candidate beat plain removal and was kept
  /// Whose neurons `kept` holds: the contribution ranking's (also when refitted), or the backward
  /// elimination's (only asked for with PruneOptions::selection = refit, and kept when it retained most).
  PruneSelection selection = PruneSelection::contribution;
  double activity_before = 0.0;
  double activity_after = 0.0;
  std::int64_t dense_ops_before = 0;  ///< synaptic additions per step of the dense path
  std::int64_t dense_ops_after = 0;
};

struct PruneOptions {
  bool refit = true;    ///< least-squares refit of the weights that read a pruned layer (header comment)
  double ridge = 1e-3;  ///< λ relative to the mean diagonal of the kept neurons' Gram matrix
  /// The library's default is the paper's ranking; `snnpilot prune` and the demo ask for refit. With refit,
  /// both refitted candidates are compared and the better kept (PruneResult::selection says which).
  PruneSelection selection = PruneSelection::contribution;
};

/// "contribution" / "refit" (the CLIs' spelling).
const char* to_string(PruneSelection s);
/// The inverse of to_string; throws SnnError naming the accepted values.
PruneSelection parse_prune_selection(const std::string& name);
/// How a result's neurons were chosen and whether its weights were refitted, for a printed line:
/// "kept by the refit's residual, weights refitted", "kept by contribution, weights refitted" or
/// "plain removal by contribution".
std::string describe_method(const PruneResult& r);

/// Integrator neurons are always kept (both selections): they are the network's integral path, and the
/// deck reports their readout share as the integral term. Throws SnnError when sizes has the wrong length
/// or a size is < 1, larger than the layer, or smaller than the layer's integrator count.
PruneResult prune(const NetworkParams& params, const std::vector<int>& sizes,
                  const std::vector<Matrix>& sequences, const PruneOptions& options = {});

/// Per layer, Σ over the sequences' steps of s(t)·s(t)ᵀ (the spike Gram matrix; state reset per sequence).
std::vector<Eigen::MatrixXd> spike_gram(const NetworkParams& params, const std::vector<Matrix>& sequences);

/// The paper's deployed sizes for a kind (merged: 150-100-80); the trained sizes for the others.
std::vector<int> default_prune_sizes(NetworkKind kind);
/// `sizes`, each at most the size of that layer of `p` (a layer already smaller, such as an estimator of
/// the filter's pairs alone, stays as it is).
std::vector<int> at_most_layer_sizes(std::vector<int> sizes, const NetworkParams& p);
/// The kind's defaults for `p`: at_most_layer_sizes(default_prune_sizes(p.kind), p).
std::vector<int> default_prune_sizes(const NetworkParams& p);

}  // namespace snnpilot::snn
