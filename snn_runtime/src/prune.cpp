#include "snnpilot/snn/prune.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "snnpilot/snn/errors.hpp"
#include "snnpilot/snn/init.hpp"

namespace snnpilot::snn {
namespace {

std::string sizes_str(const std::vector<int>& s) {
  std::string o;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (k) o += ",";
    o += std::to_string(s[k]);
  }
  return o;
}

std::int64_t dense_ops(const NetworkParams& p) {
  std::int64_t n = p.readout.w.size();
  for (auto& l : p.layers) n += l.w_ff.size() + l.w_in.size() + l.w_rec.size();
  return n;
}

}  // namespace

std::vector<int> default_prune_sizes(NetworkKind kind) {
  if (kind == NetworkKind::merged) return {150, 100, 80};
  std::vector<int> s;
  for (auto& l : network_spec(kind).layers) s.push_back(l.default_size);
  return s;
}

std::vector<std::vector<double>> neuron_contributions(const NetworkParams& params,
                                                      const std::vector<Matrix>& sequences) {
  auto net = CompiledNetwork::compile(params);
  const std::size_t n_layers = params.layers.size();
  // Σ_t s_j(t) per neuron, then times Σ |outgoing weights| (|s·w| = s·|w| since s ∈ {0, 1}).
  std::vector<Eigen::VectorXd> spikes(n_layers);
  for (std::size_t l = 0; l < n_layers; ++l) spikes[l] = Eigen::VectorXd::Zero(params.layers[l].size());
  NetworkState st = net->make_state();
  Vector x(net->n_inputs()), y(net->n_outputs());
  for (const Matrix& seq : sequences) {
    st.reset();
    for (Eigen::Index t = 0; t < seq.cols(); ++t) {
      x = seq.col(t);
      net->step_event(st, {x.data(), static_cast<std::size_t>(x.size())},
                      {y.data(), static_cast<std::size_t>(y.size())});
      for (std::size_t l = 0; l < n_layers; ++l) spikes[l] += st.layers[l].s.cast<double>();
    }
  }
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
                  const std::vector<Matrix>& sequences) {
  params.check();
  const auto current = params.layer_sizes();
  if (sizes.size() != current.size()) {
    throw SnnError("sizes " + sizes_str(sizes) + " have " + std::to_string(sizes.size()) + " entries but a " +
                   std::string(to_string(params.kind)) + " network has " + std::to_string(current.size()) +
                   " layers (" + sizes_str(current) + "); give one size per layer");
  }
  for (std::size_t l = 0; l < sizes.size(); ++l) {
    if (sizes[l] < 1 || sizes[l] > current[l]) {
      throw SnnError("size " + std::to_string(sizes[l]) + " for layer `" + params.layers[l].name +
                     "` must be 1-" + std::to_string(current[l]) + " (pruning only removes neurons)");
    }
  }
  PruneResult r;
  r.contributions = neuron_contributions(params, sequences);
  for (std::size_t l = 0; l < sizes.size(); ++l) {
    const auto& c = r.contributions[l];
    std::vector<int> order(c.size());
    std::iota(order.begin(), order.end(), 0);
    // Highest contribution first; ties keep the lower index so the result is deterministic.
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return c[a] > c[b]; });
    order.resize(static_cast<std::size_t>(sizes[l]));
    std::sort(order.begin(), order.end());
    r.kept.push_back(std::move(order));
  }
  r.pruned = keep_neurons(params, r.kept);
  auto full = CompiledNetwork::compile(params);
  auto small = CompiledNetwork::compile(r.pruned);
  // Per output: squared error against the unpruned output and the variance of the unpruned output.
  const int n_out = params.n_outputs();
  std::vector<double> se(n_out, 0.0), sum(n_out, 0.0), sum2(n_out, 0.0);
  double act_full = 0.0, act_small = 0.0;
  std::int64_t steps = 0;
  const Vector& scale = params.output_scale;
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
    double n1 = 0, n2 = 0, w1 = 0, w2 = 0;
    for (std::size_t l = 0; l < a1.size(); ++l) {
      w1 += a1[l] * current[l];
      n1 += current[l];
      w2 += a2[l] * sizes[l];
      n2 += sizes[l];
    }
    act_full += w1 / n1 * double(seq.cols());
    act_small += w2 / n2 * double(seq.cols());
    steps += seq.cols();
  }
  if (steps > 0) {
    double se_total = 0.0, var_total = 0.0;
    for (int o = 0; o < n_out; ++o) {
      const double mean = sum[o] / double(steps);
      se_total += se[o];
      var_total += std::max(0.0, sum2[o] - double(steps) * mean * mean);
    }
    r.mse = se_total / double(steps * n_out);
    r.reference_variance = var_total / double(steps * n_out);
    r.retained = var_total > 0 ? 1.0 - se_total / var_total : (se_total == 0 ? 1.0 : 0.0);
    r.activity_before = act_full / double(steps);
    r.activity_after = act_small / double(steps);
  }
  r.dense_ops_before = dense_ops(params);
  r.dense_ops_after = dense_ops(r.pruned);
  return r;
}

}  // namespace snnpilot::snn
