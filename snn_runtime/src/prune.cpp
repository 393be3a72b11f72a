#include "snnpilot/snn/prune.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Cholesky>

#include "snnpilot/snn/errors.hpp"
#include "snnpilot/snn/filter.hpp"
#include "snnpilot/snn/init.hpp"

namespace snnpilot::snn {
namespace {

std::int64_t dense_ops(const NetworkParams& p) {
  std::int64_t n = p.readout.w.size();
  for (auto& l : p.layers) n += l.w_ff.size() + l.w_in.size() + l.w_rec.size();
  return n;
}

// Output of `candidate` against `reference` over the sequences: squared error and reference variance summed
// over outputs (network units × output_scale), and the activities.
struct Comparison {
  double se = 0.0, var = 0.0, act_ref = 0.0, act_cand = 0.0;
  std::int64_t steps = 0;
};

double mean_activity(const std::vector<double>& per_layer, const std::vector<int>& sizes) {
  double w = 0, n = 0;
  for (std::size_t l = 0; l < per_layer.size(); ++l) {
    w += per_layer[l] * sizes[l];
    n += sizes[l];
  }
  return n > 0 ? w / n : 0.0;
}

Comparison compare(const NetworkParams& reference, const NetworkParams& candidate,
                   const std::vector<Matrix>& sequences) {
  auto full = CompiledNetwork::compile(reference);
  auto small = CompiledNetwork::compile(candidate);
  const int n_out = reference.n_outputs();
  std::vector<double> se(n_out, 0.0), sum(n_out, 0.0), sum2(n_out, 0.0);
  Comparison c;
  const Vector& scale = reference.output_scale;
  for (const Matrix& seq : sequences) {
    std::vector<double> a1, a2;
    const Matrix yf = run_sequence(*full, seq, &a1);
    const Matrix yp = run_sequence(*small, seq, &a2);
    for (Eigen::Index t = 0; t < yf.cols(); ++t) {
      for (int o = 0; o < n_out; ++o) {
        const double f = double(yf(o, t)) * scale[o];
        const double p = double(yp(o, t)) * scale[o];
        se[o] += (p - f) * (p - f);
        sum[o] += f;
        sum2[o] += f * f;
      }
    }
    c.act_ref += mean_activity(a1, reference.layer_sizes()) * double(seq.cols());
    c.act_cand += mean_activity(a2, candidate.layer_sizes()) * double(seq.cols());
    c.steps += seq.cols();
  }
  for (int o = 0; o < n_out; ++o) {
    const double mean = c.steps > 0 ? sum[o] / double(c.steps) : 0.0;
    c.se += se[o];
    c.var += std::max(0.0, sum2[o] - double(c.steps) * mean * mean);
  }
  return c;
}

double retained_of(const Comparison& c) {
  return c.var > 0 ? 1.0 - c.se / c.var : (c.se == 0 ? 1.0 : 0.0);
}

// W (post × N) reading a layer whose kept neurons are K: W·G[:, K]·(G[K, K] + λI)⁻¹, written into the
// columns K of a zero matrix (keep_neurons then takes those columns).
Matrix refit_columns(const Matrix& w, const Eigen::MatrixXd& gram, const std::vector<int>& kept,
                     double ridge) {
  const auto k = static_cast<Eigen::Index>(kept.size());
  Eigen::MatrixXd gk(gram.rows(), k), gkk(k, k);
  for (Eigen::Index a = 0; a < k; ++a) gk.col(a) = gram.col(kept[static_cast<std::size_t>(a)]);
  for (Eigen::Index a = 0; a < k; ++a) gkk.row(a) = gk.row(kept[static_cast<std::size_t>(a)]);
  const double lambda = ridge * std::max(gkk.diagonal().mean(), 1.0);
  gkk.diagonal().array() += lambda;
  // W' = W·G_K·G_KK⁻¹  ⇔  G_KK·W'ᵀ = G_Kᵀ·Wᵀ (G_KK symmetric positive definite with the ridge)
  const Eigen::MatrixXd rhs = gk.transpose() * w.cast<double>().transpose();
  const Eigen::MatrixXd wt = gkk.ldlt().solve(rhs);
  Matrix out = Matrix::Zero(w.rows(), w.cols());
  for (Eigen::Index a = 0; a < k; ++a)
    out.col(kept[static_cast<std::size_t>(a)]) = wt.row(a).transpose().cast<float>();
  return out;
}

// Runs the network over every sequence (state reset at each start) and calls f(state) after each step.
template <class F>
void for_each_step(const NetworkParams& params, const std::vector<Matrix>& sequences, F&& f) {
  auto net = CompiledNetwork::compile(params);
  NetworkState st = net->make_state();
  Vector x(net->n_inputs()), y(net->n_outputs());
  for (const Matrix& seq : sequences) {
    st.reset();
    for (Eigen::Index t = 0; t < seq.cols(); ++t) {
      x = seq.col(t);
      net->step_event(st, {x.data(), static_cast<std::size_t>(x.size())},
                      {y.data(), static_cast<std::size_t>(y.size())});
      f(static_cast<const NetworkState&>(st));
    }
  }
}

// The matrices that read layer l stacked (next layer's w_ff or the readout, then the layer's own w_rec).
Eigen::MatrixXd readers_of(const NetworkParams& params, std::size_t l) {
  const std::size_t n = params.layers.size();
  const Matrix& next = l + 1 < n ? params.layers[l + 1].w_ff : params.readout.w;
  const Matrix* rec = params.layers[l].recurrent() ? &params.layers[l].w_rec : nullptr;
  Eigen::MatrixXd r(next.rows() + (rec ? rec->rows() : 0), next.cols());
  r.topRows(next.rows()) = next.cast<double>();
  if (rec) r.bottomRows(rec->rows()) = rec->cast<double>();
  return r;
}

// Backward elimination on the refit's residual: R reads the layer (readers_of), G its spike Gram matrix.
// With the kept set K, the refit delivers R·G[:,K]·P, P = (G[K,K] + λI)⁻¹, and removing neuron j from K
// raises the residual Σ_t |R·s(t) − R'·s_K(t)|² by |β_j|² / P_jj (β = R·G[:,K]·P, β_j its column for j;
// the regression identity for dropping one regressor; exact for the ridge objective at fixed λ). Remove the
// cheapest, downdate P, repeat. What is minimised: every row that reads the layer counts alike, including
// rows of neurons pruned elsewhere (the next layer's, the layer's own removed ones) and with the readout's
// few rows unweighted. Kept simple on purpose: the refit fits each row on its own, so only the choice is
// affected, and on the demo's networks this choice already kept the flights. λ here
// uses the full layer's mean diagonal, the final refit the kept neurons' (the same at 10⁻³, within noise).
std::vector<int> select_by_refit(const Eigen::MatrixXd& gram, const Eigen::MatrixXd& readers, int size,
                                 double ridge, const Vector& integrator) {
  const Eigen::Index n = gram.rows();
  std::vector<int> kept(static_cast<std::size_t>(n));
  std::iota(kept.begin(), kept.end(), 0);
  const double lambda = ridge * std::max(gram.diagonal().mean(), 1.0);
  Eigen::MatrixXd p =
      (gram + lambda * Eigen::MatrixXd::Identity(n, n)).ldlt().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd c = readers * gram;  // rows × n: R·G
  while (static_cast<int>(kept.size()) > size) {
    const auto k = static_cast<Eigen::Index>(kept.size());
    Eigen::MatrixXd ck(c.rows(), k);
    for (Eigen::Index a = 0; a < k; ++a) ck.col(a) = c.col(kept[static_cast<std::size_t>(a)]);
    const Eigen::MatrixXd beta = ck * p;
    Eigen::Index drop = 0;
    double lowest = std::numeric_limits<double>::infinity();
    for (Eigen::Index a = 0; a < k; ++a) {
      if (integrator[kept[static_cast<std::size_t>(a)]] != 0.0f) continue;  // integrators always stay
      const double cost = beta.col(a).squaredNorm() / p(a, a);
      if (cost < lowest) {  // ties: the lower index is dropped first (deterministic)
        lowest = cost;
        drop = a;
      }
    }
    // P of K without `drop`: P[-j,-j] − P[-j,j]·P[j,-j] / P[j,j]
    Eigen::MatrixXd q(k - 1, k - 1);
    for (Eigen::Index a = 0, qa = 0; a < k; ++a) {
      if (a == drop) continue;
      for (Eigen::Index b = 0, qb = 0; b < k; ++b) {
        if (b == drop) continue;
        q(qa, qb++) = p(a, b) - p(a, drop) * p(drop, b) / p(drop, drop);
      }
      ++qa;
    }
    p = std::move(q);
    kept.erase(kept.begin() + drop);
  }
  return kept;
}

}  // namespace

std::vector<Eigen::MatrixXd> spike_gram(const NetworkParams& params, const std::vector<Matrix>& sequences) {
  std::vector<Eigen::MatrixXd> g;
  for (const auto& l : params.layers) g.push_back(Eigen::MatrixXd::Zero(l.size(), l.size()));
  for_each_step(params, sequences, [&](const NetworkState& st) {
    for (std::size_t l = 0; l < g.size(); ++l) {
      const auto& ls = st.layers[l];
      for (std::int32_t a = 0; a < ls.n_active; ++a)
        for (std::int32_t b = 0; b < ls.n_active; ++b) g[l](ls.active[a], ls.active[b]) += 1.0;
    }
  });
  return g;
}

namespace {

NetworkParams refit_with_gram(const NetworkParams& params, const std::vector<std::vector<int>>& keep,
                              const std::vector<Eigen::MatrixXd>& gram, double ridge) {
  NetworkParams fit = params;
  const std::size_t n = fit.layers.size();
  for (std::size_t l = 0; l < n; ++l) {
    if (static_cast<int>(keep[l].size()) == params.layers[l].size()) continue;  // nothing removed here
    for (int idx : keep[l])
      if (idx < 0 || idx >= params.layers[l].size()) throw SnnError("keep_neurons: index out of range");
    const Matrix& reads = l + 1 < n ? params.layers[l + 1].w_ff : params.readout.w;
    (l + 1 < n ? fit.layers[l + 1].w_ff : fit.readout.w) = refit_columns(reads, gram[l], keep[l], ridge);
    if (fit.layers[l].recurrent()) {
      fit.layers[l].w_rec = refit_columns(params.layers[l].w_rec, gram[l], keep[l], ridge);
      // The attitude filter's rows read only each other (always kept): plain removal keeps them exact.
      for (const int k : fixed_integrators(params, l))
        fit.layers[l].w_rec.row(k) = params.layers[l].w_rec.row(k);
    }
  }
  return keep_neurons(fit, keep);
}

}  // namespace

NetworkParams keep_neurons_refitted(const NetworkParams& params, const std::vector<std::vector<int>>& keep,
                                    const std::vector<Matrix>& sequences, double ridge) {
  if (keep.size() != params.layers.size()) throw SnnError("keep_neurons: one index list per layer needed");
  if (sequences.empty())
    throw SnnError("keep_neurons_refitted: no sequences to fit on; use keep_neurons for plain removal");
  return refit_with_gram(params, keep, spike_gram(params, sequences), ridge);
}

const char* to_string(PruneSelection s) {
  return s == PruneSelection::refit ? "refit" : "contribution";
}

PruneSelection parse_prune_selection(const std::string& name) {
  if (name == "refit") return PruneSelection::refit;
  if (name == "contribution") return PruneSelection::contribution;
  throw SnnError("pruning selection `" + name + "` is unknown; use refit or contribution");
}

std::string describe_method(const PruneResult& r) {
  if (!r.refitted) return "plain removal by contribution";
  return r.selection == PruneSelection::refit ? "kept by the refit's residual, weights refitted"
                                              : "kept by contribution, weights refitted";
}

std::vector<int> default_prune_sizes(NetworkKind kind) {
  if (kind == NetworkKind::merged) return {150, 100, 80};
  std::vector<int> s;
  for (auto& l : network_spec(kind).layers) s.push_back(l.default_size);
  return s;
}

std::vector<int> at_most_layer_sizes(std::vector<int> sizes, const NetworkParams& p) {
  for (std::size_t l = 0; l < sizes.size() && l < p.layers.size(); ++l)
    sizes[l] = std::min(sizes[l], p.layers[l].size());
  return sizes;
}

std::vector<int> default_prune_sizes(const NetworkParams& p) {
  return at_most_layer_sizes(default_prune_sizes(p.kind), p);
}

std::vector<std::vector<double>> neuron_contributions(const NetworkParams& params,
                                                      const std::vector<Matrix>& sequences) {
  const std::size_t n_layers = params.layers.size();
  // Σ_t s_j(t) per neuron, then times Σ |outgoing weights| (|s·w| = s·|w| since s ∈ {0, 1}).
  std::vector<Eigen::VectorXd> spikes(n_layers);
  for (std::size_t l = 0; l < n_layers; ++l) spikes[l] = Eigen::VectorXd::Zero(params.layers[l].size());
  for_each_step(params, sequences, [&](const NetworkState& st) {
    for (std::size_t l = 0; l < n_layers; ++l) spikes[l] += st.layers[l].s.cast<double>();
  });
  std::vector<std::vector<double>> out(n_layers);
  for (std::size_t l = 0; l < n_layers; ++l) {
    const LifLayerParams& p = params.layers[l];
    const Matrix& next = l + 1 < n_layers ? params.layers[l + 1].w_ff : params.readout.w;
    Eigen::VectorXd outgoing = next.cwiseAbs().colwise().sum().transpose().cast<double>();
    if (p.recurrent()) outgoing += p.w_rec.cwiseAbs().colwise().sum().transpose().cast<double>();
    Eigen::VectorXd c = spikes[l].cwiseProduct(outgoing);
    const double mx = c.maxCoeff();
    if (mx > 0) c /= mx;
    out[l].assign(c.data(), c.data() + c.size());
  }
  return out;
}

NetworkParams keep_neurons(const NetworkParams& params, const std::vector<std::vector<int>>& keep) {
  if (keep.size() != params.layers.size()) throw SnnError("keep_neurons: one index list per layer needed");
  NetworkParams p = params;
  auto rows = [](const Matrix& m, const std::vector<int>& r) {
    Matrix o(static_cast<Eigen::Index>(r.size()), m.cols());
    for (std::size_t k = 0; k < r.size(); ++k) o.row(static_cast<Eigen::Index>(k)) = m.row(r[k]);
    return o;
  };
  auto cols = [](const Matrix& m, const std::vector<int>& c) {
    Matrix o(m.rows(), static_cast<Eigen::Index>(c.size()));
    for (std::size_t k = 0; k < c.size(); ++k) o.col(static_cast<Eigen::Index>(k)) = m.col(c[k]);
    return o;
  };
  auto entries = [](const Vector& v, const std::vector<int>& r) {
    Vector o(static_cast<Eigen::Index>(r.size()));
    for (std::size_t k = 0; k < r.size(); ++k) o[static_cast<Eigen::Index>(k)] = v[r[k]];
    return o;
  };
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const auto& k = keep[l];
    for (int idx : k)
      if (idx < 0 || idx >= params.layers[l].size()) throw SnnError("keep_neurons: index out of range");
    LifLayerParams& L = p.layers[l];
    L.w_ff = rows(L.w_ff, k);
    if (L.has_direct_input()) L.w_in = rows(L.w_in, k);
    if (L.recurrent()) L.w_rec = cols(rows(L.w_rec, k), k);
    L.leak_i = entries(L.leak_i, k);
    L.leak_v = entries(L.leak_v, k);
    L.threshold = entries(L.threshold, k);
    L.integrator = entries(L.integrator, k);
    if (l + 1 < p.layers.size()) {
      p.layers[l + 1].w_ff = cols(p.layers[l + 1].w_ff, k);
    } else {
      p.readout.w = cols(p.readout.w, k);
    }
  }
  p.check();
  return p;
}

PruneResult prune(const NetworkParams& params, const std::vector<int>& sizes,
                  const std::vector<Matrix>& sequences, const PruneOptions& options) {
  params.check();
  const auto current = params.layer_sizes();
  if (sizes.size() != current.size()) {
    throw SnnError("sizes " + sizes_string(sizes, ",") + " have " + std::to_string(sizes.size()) +
                   " entries but a " + std::string(to_string(params.kind)) + " network has " +
                   std::to_string(current.size()) + " layers (" + sizes_string(current, ",") +
                   "); give one size per layer");
  }
  for (std::size_t l = 0; l < sizes.size(); ++l) {
    if (sizes[l] < 1 || sizes[l] > current[l]) {
      throw SnnError("size " + std::to_string(sizes[l]) + " for layer `" + params.layers[l].name +
                     "` must be 1-" + std::to_string(current[l]) + " (pruning only removes neurons)");
    }
    const int n_int = params.layers[l].integrator_count();
    if (sizes[l] < n_int) {
      throw SnnError("size " + std::to_string(sizes[l]) + " for layer `" + params.layers[l].name +
                     "` is below its " + std::to_string(n_int) +
                     " integrator neurons, which pruning always keeps; give at least " +
                     std::to_string(n_int) + "-" + std::to_string(current[l]));
    }
  }
  if (options.selection == PruneSelection::refit && (!options.refit || sequences.empty()))
    throw SnnError(
        "prune: PruneSelection::refit ranks neurons by the refit's residual, so it needs the refit "
        "and sequences to fit on (refit " +
        std::string(options.refit ? "on" : "off") + ", " + std::to_string(sequences.size()) +
        " sequences); set refit or use PruneSelection::contribution");
  PruneResult r;
  r.contributions = neuron_contributions(params, sequences);
  for (std::size_t l = 0; l < sizes.size(); ++l) {
    const auto& c = r.contributions[l];
    std::vector<int> order(c.size());
    std::iota(order.begin(), order.end(), 0);
    // Integrator neurons first (always kept: the integral path), then the highest contribution; ties
    // keep the lower index so the result is deterministic.
    const LifLayerParams& L = params.layers[l];
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      if (L.is_integrator(a) != L.is_integrator(b)) return L.is_integrator(a);
      return c[a] > c[b];
    });
    order.resize(static_cast<std::size_t>(sizes[l]));
    std::sort(order.begin(), order.end());
    r.kept.push_back(std::move(order));
  }
  // The paper's way (contribution, plain removal) is the baseline every other candidate must beat.
  const NetworkParams plain = keep_neurons(params, r.kept);
  const Comparison without = compare(params, plain, sequences);
  r.retained_without_refit = retained_of(without);
  r.pruned = plain;
  Comparison chosen = without;
  if (options.refit && !sequences.empty()) {
    // Candidates, refitted: the contribution ranking's neurons, and with PruneSelection::refit also the
    // backward elimination's. The one that preserves the output best on the sequences is kept, and only
    // if it beats plain removal.
    const auto gram = spike_gram(params, sequences);
    std::vector<std::pair<PruneSelection, std::vector<std::vector<int>>>> candidates{
        {PruneSelection::contribution, r.kept}};
    if (options.selection == PruneSelection::refit) {
      std::vector<std::vector<int>> keep(sizes.size());
      for (std::size_t l = 0; l < sizes.size(); ++l)
        keep[l] = select_by_refit(gram[l], readers_of(params, l), sizes[l], options.ridge,
                                  params.layers[l].integrator);
      candidates.emplace_back(PruneSelection::refit, std::move(keep));
    }
    for (auto& [selection, keep] : candidates) {
      NetworkParams refitted = refit_with_gram(params, keep, gram, options.ridge);
      const Comparison with = compare(params, refitted, sequences);
      if (retained_of(with) > retained_of(chosen)) {
        r.pruned = std::move(refitted);
        r.kept = std::move(keep);
        r.refitted = true;
        r.selection = selection;
        chosen = with;
      }
    }
  }
  if (chosen.steps > 0) {
    r.mse = chosen.se / double(chosen.steps * params.n_outputs());
    r.reference_variance = chosen.var / double(chosen.steps * params.n_outputs());
    r.retained = retained_of(chosen);
    r.activity_before = chosen.act_ref / double(chosen.steps);
    r.activity_after = chosen.act_cand / double(chosen.steps);
  }
  r.dense_ops_before = dense_ops(params);
  r.dense_ops_after = dense_ops(r.pruned);
  return r;
}

}  // namespace snnpilot::snn
