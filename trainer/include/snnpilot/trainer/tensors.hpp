// The learnable tensors of a network in the trainer's scalar type, their gradients, and the masks that
// freeze parts of them. A NetTensors mirrors snn::NetworkParams tensor for tensor (same names, same
// shapes), so converting is a copy and a trained set goes back into a blob unchanged in structure.
//
// Raw values are stored, as the runtime stores them: leaks before the sigmoid, thresholds before the
// ReLU. The gradient of a raw leak a is dL/dα · σ'(a); of a raw threshold r, dL/dθ · [r > 0].
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "snnpilot/snn/network.hpp"

namespace snnpilot::trainer {

template <class S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
template <class S>
using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

/// One layer's learnable tensors (empty matrices: no such connection).
template <class S>
struct LayerTensors {
  Mat<S> w_ff, w_in, w_rec;
  Vec<S> leak_i, leak_v, threshold;
};

/// Every learnable tensor of a network. Also used for gradients, optimiser moments and masks.
template <class S>
struct NetTensors {
  std::vector<LayerTensors<S>> layers;
  Mat<S> readout;

  /// Calls f(name, data, size) for every non-empty tensor, in blob order. `names` are the layer names.
  template <class F>
  void visit(const std::vector<std::string>& names, F&& f) {
    for (std::size_t l = 0; l < layers.size(); ++l) {
      LayerTensors<S>& t = layers[l];
      const std::string& n = names[l];
      if (t.w_ff.size()) f(n + ".w_ff", t.w_ff.data(), t.w_ff.size());
      if (t.w_in.size()) f(n + ".w_in", t.w_in.data(), t.w_in.size());
      if (t.w_rec.size()) f(n + ".w_rec", t.w_rec.data(), t.w_rec.size());
      f(n + ".leak_i", t.leak_i.data(), t.leak_i.size());
      f(n + ".leak_v", t.leak_v.data(), t.leak_v.size());
      f(n + ".threshold", t.threshold.data(), t.threshold.size());
    }
    if (readout.size()) f(std::string("readout.w"), readout.data(), readout.size());
  }
  /// Same, visiting two sets of equal shapes together: f(name, a, b, size).
  template <class T, class F>
  void visit_with(NetTensors<T>& other, const std::vector<std::string>& names, F&& f) {
    std::vector<std::pair<T*, Eigen::Index>> o;
    other.visit(names, [&](const std::string&, T* d, Eigen::Index n) { o.emplace_back(d, n); });
    std::size_t k = 0;
    visit(names, [&](const std::string& name, S* d, Eigen::Index n) {
      f(name, d, o[k].first, n);
      ++k;
    });
  }

  /// Number of scalars.
  std::size_t size() const;
  /// A set of the same shapes, every value `value`.
  NetTensors constant_like(S value) const;
  void set_constant(S value);
  template <class T>
  NetTensors<T> cast() const {
    NetTensors<T> r;
    r.layers.resize(layers.size());
    for (std::size_t l = 0; l < layers.size(); ++l) {
      r.layers[l].w_ff = layers[l].w_ff.template cast<T>();
      r.layers[l].w_in = layers[l].w_in.template cast<T>();
      r.layers[l].w_rec = layers[l].w_rec.template cast<T>();
      r.layers[l].leak_i = layers[l].leak_i.template cast<T>();
      r.layers[l].leak_v = layers[l].leak_v.template cast<T>();
      r.layers[l].threshold = layers[l].threshold.template cast<T>();
    }
    r.readout = readout.template cast<T>();
    return r;
  }
};

/// The fixed structure of a network: what is not learned.
struct Architecture {
  std::vector<std::string> names;  ///< layer names (blob tensor prefixes)
  std::vector<int> sizes;          ///< neurons per layer
  std::vector<bool> recurrent, direct_input;
  std::vector<Vec<float>> integrator;  ///< per layer: 1 = integrator neuron (leaks and θ fixed to 1)
  int n_inputs = 0;
  int n_outputs = 0;
  /// The first layer's projection reads the leading this-many input columns (snn::NetworkSpec::
  /// first_layer_inputs: the merged network's estimator layers never see the setpoints); 0: all.
  int first_layer_inputs = 0;

  int layer_count() const { return static_cast<int>(sizes.size()); }
  int input_size(int l) const {
    return l == 0 ? (first_layer_inputs > 0 ? first_layer_inputs : n_inputs)
                  : sizes[static_cast<std::size_t>(l) - 1];
  }
  /// All tensor names, blob order (as NetTensors::visit).
  std::vector<std::string> tensor_names() const;
};

Architecture architecture_of(const snn::NetworkParams& p);
template <class S>
NetTensors<S> tensors_of(const snn::NetworkParams& p);
/// Writes the learnable tensors back into `p` (shapes must match; throws snnpilot::Error otherwise).
template <class S>
void store_tensors(const NetTensors<S>& t, snn::NetworkParams& p);

/// 1 where a scalar is learned, 0 where it is frozen. The default freezes the leaks and thresholds of
/// integrator neurons (paper §Integrator: fixed to 1; the runtime ignores their raw values anyway).
NetTensors<float> default_masks(const snn::NetworkParams& p);
/// Freezes a whole tensor by name ("ctrl.l1.w_rec", "readout.w") or by member for every layer
/// ("leak_i", "leak_v", "threshold", "w_ff", "w_in", "w_rec"). Throws snnpilot::Error naming the
/// unknown name and the known ones.
void freeze(NetTensors<float>& masks, const Architecture& a, const std::string& name);

}  // namespace snnpilot::trainer
