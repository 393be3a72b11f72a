#include "snnpilot/trainer/tensors.hpp"

#include "snnpilot/common/error.hpp"
#include "snnpilot/snn/filter.hpp"

namespace snnpilot::trainer {

template <class S>
std::size_t NetTensors<S>::size() const {
  std::size_t n = static_cast<std::size_t>(readout.size());
  for (const auto& l : layers)
    n += static_cast<std::size_t>(l.w_ff.size() + l.w_in.size() + l.w_rec.size() + l.leak_i.size() +
                                  l.leak_v.size() + l.threshold.size());
  return n;
}

template <class S>
NetTensors<S> NetTensors<S>::constant_like(S value) const {
  NetTensors<S> r = *this;
  r.set_constant(value);
  return r;
}

template <class S>
void NetTensors<S>::set_constant(S value) {
  for (auto& l : layers) {
    l.w_ff.setConstant(value);
    l.w_in.setConstant(value);
    l.w_rec.setConstant(value);
    l.leak_i.setConstant(value);
    l.leak_v.setConstant(value);
    l.threshold.setConstant(value);
  }
  readout.setConstant(value);
}

template struct NetTensors<float>;
template struct NetTensors<double>;

std::vector<std::string> Architecture::tensor_names() const {
  std::vector<std::string> out;
  for (int l = 0; l < layer_count(); ++l) {
    const std::string& n = names[static_cast<std::size_t>(l)];
    out.push_back(n + ".w_ff");
    if (direct_input[static_cast<std::size_t>(l)]) out.push_back(n + ".w_in");
    if (recurrent[static_cast<std::size_t>(l)]) out.push_back(n + ".w_rec");
    out.push_back(n + ".leak_i");
    out.push_back(n + ".leak_v");
    out.push_back(n + ".threshold");
  }
  out.push_back("readout.w");
  return out;
}

Architecture architecture_of(const snn::NetworkParams& p) {
  Architecture a;
  for (const auto& l : p.layers) {
    a.names.push_back(l.name);
    a.sizes.push_back(l.size());
    a.recurrent.push_back(l.recurrent());
    a.direct_input.push_back(l.has_direct_input());
    a.integrator.push_back(l.integrator);
  }
  a.n_inputs = p.n_inputs();
  a.n_outputs = p.n_outputs();
  a.first_layer_inputs = p.layers.empty() ? p.n_inputs() : static_cast<int>(p.layers[0].w_ff.cols());
  return a;
}

template <class S>
NetTensors<S> tensors_of(const snn::NetworkParams& p) {
  NetTensors<S> t;
  for (const auto& l : p.layers) {
    LayerTensors<S> x;
    x.w_ff = l.w_ff.cast<S>();
    x.w_in = l.w_in.cast<S>();
    x.w_rec = l.w_rec.cast<S>();
    x.leak_i = l.leak_i.cast<S>();
    x.leak_v = l.leak_v.cast<S>();
    x.threshold = l.threshold.cast<S>();
    t.layers.push_back(std::move(x));
  }
  t.readout = p.readout.w.cast<S>();
  return t;
}

template <class S>
void store_tensors(const NetTensors<S>& t, snn::NetworkParams& p) {
  if (t.layers.size() != p.layers.size())
    throw Error("trainer: " + std::to_string(t.layers.size()) + " trained layers but the network has " +
                std::to_string(p.layers.size()));
  auto put = [](const auto& from, auto& to, const std::string& name) {
    if (from.rows() != to.rows() || from.cols() != to.cols())
      throw Error("trainer: tensor `" + name + "` is " + std::to_string(from.rows()) + "×" +
                  std::to_string(from.cols()) + " but the network has " + std::to_string(to.rows()) + "×" +
                  std::to_string(to.cols()));
    to = from.template cast<float>();
  };
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    auto& d = p.layers[l];
    const auto& s = t.layers[l];
    put(s.w_ff, d.w_ff, d.name + ".w_ff");
    put(s.w_in, d.w_in, d.name + ".w_in");
    put(s.w_rec, d.w_rec, d.name + ".w_rec");
    put(s.leak_i, d.leak_i, d.name + ".leak_i");
    put(s.leak_v, d.leak_v, d.name + ".leak_v");
    put(s.threshold, d.threshold, d.name + ".threshold");
  }
  put(t.readout, p.readout.w, "readout.w");
}

template NetTensors<float> tensors_of<float>(const snn::NetworkParams&);
template NetTensors<double> tensors_of<double>(const snn::NetworkParams&);
template void store_tensors<float>(const NetTensors<float>&, snn::NetworkParams&);
template void store_tensors<double>(const NetTensors<double>&, snn::NetworkParams&);

NetTensors<float> default_masks(const snn::NetworkParams& p) {
  NetTensors<float> m = tensors_of<float>(p);
  m.set_constant(1.0f);
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const auto& integ = p.layers[l].integrator;
    for (Eigen::Index k = 0; k < integ.size(); ++k) {
      if (integ[k] != 0.0f) {
        m.layers[l].leak_i[k] = 0.0f;
        m.layers[l].leak_v[k] = 0.0f;
        m.layers[l].threshold[k] = 0.0f;
      }
    }
    // The attitude filter's neurons are set by hand: their rows and readout columns stay as they are
    // (docs/method.md §9).
    const bool last = l + 1 == p.layers.size();
    for (const int k : snn::fixed_integrators(p, l)) {
      auto& t = m.layers[l];
      t.w_ff.row(k).setZero();
      if (t.w_in.size()) t.w_in.row(k).setZero();
      if (t.w_rec.size()) t.w_rec.row(k).setZero();
      if (last) m.readout.col(k).setZero();
    }
  }
  return m;
}

void freeze(NetTensors<float>& masks, const Architecture& a, const std::string& name) {
  static const char* members[] = {"w_ff", "w_in", "w_rec", "leak_i", "leak_v", "threshold"};
  bool found = false;
  masks.visit(a.names, [&](const std::string& tensor, float* d, Eigen::Index n) {
    const std::string member = tensor.substr(tensor.rfind('.') + 1);
    if (tensor == name || member == name) {
      std::fill(d, d + n, 0.0f);
      found = true;
    }
  });
  if (!found) {
    bool is_member = false;
    for (const char* m : members) is_member = is_member || name == m;
    std::string known;
    for (const auto& t : a.tensor_names()) known += (known.empty() ? "" : ", ") + t;
    throw Error("freeze: no tensor `" + name + "` in this network" +
                (is_member ? " (no layer has one)" : "") + "; known tensors: " + known +
                " (or a member name for every layer: w_ff, w_in, w_rec, leak_i, leak_v, threshold)");
  }
}

}  // namespace snnpilot::trainer
