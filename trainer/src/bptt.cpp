#include "snnpilot/trainer/bptt.hpp"

#include <cmath>

#include "gemm.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/snn/lif.hpp"

namespace snnpilot::trainer {
namespace {

// A column-major view (a matrix or a block of consecutive columns of one).
template <class S>
struct View {
  S* d;
  int rows, cols, ld;
};
template <class S, class M>
View<S> view(M&& m) {
  return {const_cast<S*>(m.data()), static_cast<int>(m.rows()), static_cast<int>(m.cols()),
          static_cast<int>(m.outerStride())};
}

// C = beta·C + op(A)·op(B), beta 0 or 1. Float goes to the ISA-dispatched kernels (gemm.hpp); double
// (gradient checks) to Eigen's product.
template <class S>
void product(bool ta, View<S> a, bool tb, View<S> b, S beta, View<S> c) {
  const int k = ta ? a.rows : a.cols;
  if constexpr (std::is_same_v<S, float>) {
    gemm::sgemm(ta, tb, c.rows, c.cols, k, a.d, a.ld, b.d, b.ld, beta, c.d, c.ld);
  } else {
    using M = Mat<S>;
    using Map = Eigen::Map<M, Eigen::Unaligned, Eigen::OuterStride<>>;
    Map A(a.d, a.rows, a.cols, Eigen::OuterStride<>(a.ld)),
        B(b.d, b.rows, b.cols, Eigen::OuterStride<>(b.ld));
    Map C(c.d, c.rows, c.cols, Eigen::OuterStride<>(c.ld));
    if (beta == S(0)) C.setZero();
    if (!ta && !tb)
      C.noalias() += A * B;
    else if (ta && !tb)
      C.noalias() += A.transpose() * B;
    else if (!ta && tb)
      C.noalias() += A * B.transpose();
    else
      C.noalias() += A.transpose() * B.transpose();
  }
}

// The neuron step of lif.hpp for any scalar type and either spike function. For float with the
// Heaviside spike the worker calls snn::lif_neuron_update itself; this mirror is used for the double
// gradient checks and the smooth spike (a test checks that the two agree).
template <class S>
inline S mirror_update(S& i, S& v, S s_prev, S input, S ai, S av, S th, S hard, S soft, S floor,
                       SpikeMode mode, S h_over_s, S slope) {
  const S lim = static_cast<S>(snn::kStateLimit);
  S ik = i * ai + input;
  ik = ik > -lim ? ik : -lim;
  ik = ik < lim ? ik : lim;
  S vk = v * av * (S(1) - hard * s_prev) + ik - soft * s_prev;
  vk = vk > floor ? vk : floor;
  vk = vk < lim ? vk : lim;
  i = ik;
  v = vk;
  if (mode == SpikeMode::heaviside) return vk > th ? S(1) : S(0);
  return S(0.5) + h_over_s * std::atan(slope * (vk - th));
}

template <class S>
struct LayerWork {
  int n = 0;
  // Per-neuron coefficients (snn::neuron_coefficients) and the derivatives of the raw transforms.
  Vec<S> ai, av, th, hard, soft, floor;
  Vec<S> dsig_i, dsig_v, drelu;  // σ'(a), σ'(a), [θ_raw > 0]; 0 for integrator neurons (fixed)
  // States over the whole chunk (n × T·B): after the step's update.
  Mat<S> i, v, s;
  Mat<S> cur;                     // forward: I_in; backward: dL/dI_in
  Mat<S> gs;                      // backward: dL/ds from the layer above (or the readout)
  Mat<S> gs_t, gv_next, gi_next;  // n × B carries
  Vec<S> g_ai, g_av, g_th;        // accumulated over time: dL/dα_i, dL/dα_v, dL/dθ
};

}  // namespace

template <class S>
struct BpttWorker<S>::Impl {
  const Architecture* arch = nullptr;
  const NetTensors<S>* params = nullptr;
  const Mat<S>* inputs = nullptr;
  BpttOptions options;
  int steps = 0, batch = 0;
  std::vector<LayerWork<S>> layers;
  Mat<S> y;

  void prepare(const Architecture& a, const NetTensors<S>& p, int T, int B) {
    const Eigen::Index cols = static_cast<Eigen::Index>(T) * B;
    layers.resize(static_cast<std::size_t>(a.layer_count()));
    for (int l = 0; l < a.layer_count(); ++l) {
      LayerWork<S>& w = layers[static_cast<std::size_t>(l)];
      const int n = a.sizes[static_cast<std::size_t>(l)];
      w.n = n;
      auto fit = [&](Mat<S>& m, Eigen::Index r, Eigen::Index c) {
        if (m.rows() != r || m.cols() != c) m.resize(r, c);
      };
      fit(w.i, n, cols);
      fit(w.v, n, cols);
      fit(w.s, n, cols);
      fit(w.cur, n, cols);
      fit(w.gs, n, cols);
      fit(w.gs_t, n, B);
      fit(w.gv_next, n, B);
      fit(w.gi_next, n, B);
      for (Vec<S>* c : {&w.ai, &w.av, &w.th, &w.hard, &w.soft, &w.floor, &w.dsig_i, &w.dsig_v, &w.drelu,
                        &w.g_ai, &w.g_av, &w.g_th})
        if (c->size() != n) c->resize(n);
      const LayerTensors<S>& t = p.layers[static_cast<std::size_t>(l)];
      const Vec<float>& integ = a.integrator[static_cast<std::size_t>(l)];
      for (int k = 0; k < n; ++k) {
        if (integ[k] != 0.0f) {
          // snn::neuron_coefficients: leaks and threshold 1, soft reset, v ≥ 0.
          w.ai[k] = S(1), w.av[k] = S(1), w.th[k] = S(1), w.hard[k] = S(0), w.soft[k] = S(1),
          w.floor[k] = S(0);
          w.dsig_i[k] = w.dsig_v[k] = w.drelu[k] = S(0);
        } else {
          if constexpr (std::is_same_v<S, float>) {
            // Bit for bit the runtime's coefficients.
            w.ai[k] = snn::sigmoid(t.leak_i[k]);
            w.av[k] = snn::sigmoid(t.leak_v[k]);
            w.th[k] = snn::relu(t.threshold[k]);
          } else {
            w.ai[k] = S(1) / (S(1) + std::exp(-t.leak_i[k]));
            w.av[k] = S(1) / (S(1) + std::exp(-t.leak_v[k]));
            w.th[k] = t.threshold[k] > S(0) ? t.threshold[k] : S(0);
          }
          w.hard[k] = S(1), w.soft[k] = S(0), w.floor[k] = static_cast<S>(-snn::kStateLimit);
          w.dsig_i[k] = w.ai[k] * (S(1) - w.ai[k]);
          w.dsig_v[k] = w.av[k] * (S(1) - w.av[k]);
          w.drelu[k] = t.threshold[k] > S(0) ? S(1) : S(0);
        }
      }
    }
    if (y.rows() != a.n_outputs || y.cols() != cols) y.resize(a.n_outputs, cols);
  }

  // The leading input columns a layer's direct input reads (LayerSpec::direct_inputs).
  View<S> leading_inputs(const LayerTensors<S>& t) const {
    View<S> v = view<S>(*inputs);
    v.rows = static_cast<int>(t.w_in.cols());
    return v;
  }

  void forward_layer(int l) {
    LayerWork<S>& w = layers[static_cast<std::size_t>(l)];
    const LayerTensors<S>& t = params->layers[static_cast<std::size_t>(l)];
    const Mat<S>& x = l == 0 ? *inputs : layers[static_cast<std::size_t>(l) - 1].s;
    // I_in = W_ff·x + W_in·u (all steps at once) + W_rec·s_prev (step by step below).
    // Layer 0 reads the leading w_ff.cols() input columns only (spec.first_layer_inputs).
    View<S> xv = view<S>(x);
    if (l == 0) xv.rows = static_cast<int>(t.w_ff.cols());
    product<S>(false, view<S>(t.w_ff), false, xv, S(0), view<S>(w.cur));
    if (t.w_in.size()) product<S>(false, view<S>(t.w_in), false, leading_inputs(t), S(1), view<S>(w.cur));
    const int B = batch;
    const int n = w.n;
    const S h_over_s = static_cast<S>(options.surrogate.height / options.surrogate.slope);
    const S slope = static_cast<S>(options.surrogate.slope);
    const bool use_runtime = std::is_same_v<S, float> && options.spike == SpikeMode::heaviside;
    for (int step = 0; step < steps; ++step) {
      const Eigen::Index c0 = static_cast<Eigen::Index>(step) * B;
      if (t.w_rec.size() && step > 0)
        product<S>(false, view<S>(t.w_rec), false, view<S>(w.s.middleCols(c0 - B, B)), S(1),
                   view<S>(w.cur.middleCols(c0, B)));
      for (int b = 0; b < B; ++b) {
        const Eigen::Index c = c0 + b;
        const S* in = w.cur.col(c).data();
        S* io = w.i.col(c).data();
        S* vo = w.v.col(c).data();
        S* so = w.s.col(c).data();
        const S* ip = step > 0 ? w.i.col(c - B).data() : nullptr;
        const S* vp = step > 0 ? w.v.col(c - B).data() : nullptr;
        const S* sp = step > 0 ? w.s.col(c - B).data() : nullptr;
        for (int k = 0; k < n; ++k) {
          S ik = ip ? ip[k] : S(0);
          S vk = vp ? vp[k] : S(0);
          const S sk = sp ? sp[k] : S(0);
          S sn;
          if constexpr (std::is_same_v<S, float>) {
            if (use_runtime)
              sn = snn::lif_neuron_update(ik, vk, sk, in[k], w.ai[k], w.av[k], w.th[k], w.hard[k], w.soft[k],
                                          w.floor[k]);
            else
              sn = mirror_update<S>(ik, vk, sk, in[k], w.ai[k], w.av[k], w.th[k], w.hard[k], w.soft[k],
                                    w.floor[k], options.spike, h_over_s, slope);
          } else {
            sn = mirror_update<S>(ik, vk, sk, in[k], w.ai[k], w.av[k], w.th[k], w.hard[k], w.soft[k],
                                  w.floor[k], options.spike, h_over_s, slope);
          }
          io[k] = ik;
          vo[k] = vk;
          so[k] = sn;
        }
      }
    }
  }

  void backward_layer(int l, NetTensors<S>& grad, const Mat<S>* spike_grad) {
    LayerWork<S>& w = layers[static_cast<std::size_t>(l)];
    const LayerTensors<S>& t = params->layers[static_cast<std::size_t>(l)];
    LayerTensors<S>& g = grad.layers[static_cast<std::size_t>(l)];
    const int B = batch;
    const int n = w.n;
    const S h = static_cast<S>(options.surrogate.height);
    const S slope = static_cast<S>(options.surrogate.slope);
    const S lim = static_cast<S>(snn::kStateLimit);
    const bool rec = t.w_rec.size() != 0;
    w.g_ai.setZero();
    w.g_av.setZero();
    w.g_th.setZero();
    Mat<S>& gI = w.cur;  // dL/dI_in, overwrites the forward's I_in
    for (int step = steps - 1; step >= 0; --step) {
      const Eigen::Index c0 = static_cast<Eigen::Index>(step) * B;
      const bool has_next = step + 1 < steps;
      // dL/ds_t from outside the layer, and through W_rec from I_in at t+1.
      w.gs_t = w.gs.middleCols(c0, B);
      if (spike_grad)
        for (int b = 0; b < B; ++b) {
          const S g = (*spike_grad)(l, b);
          const Vec<float>& integ = arch->integrator[static_cast<std::size_t>(l)];
          for (int k = 0; k < n; ++k)
            if (integ[k] == 0.0f) w.gs_t(k, b) += g;
        }
      if (rec && has_next)
        product<S>(true, view<S>(t.w_rec), false, view<S>(gI.middleCols(c0 + B, B)), S(1), view<S>(w.gs_t));
      for (int b = 0; b < B; ++b) {
        const Eigen::Index c = c0 + b;
        const S* iv = w.i.col(c).data();
        const S* vv = w.v.col(c).data();
        const S* sv = w.s.col(c).data();
        const S* ip = step > 0 ? w.i.col(c - B).data() : nullptr;
        const S* vp = step > 0 ? w.v.col(c - B).data() : nullptr;
        const S* sp = step > 0 ? w.s.col(c - B).data() : nullptr;
        const S* gst = w.gs_t.col(b).data();
        S* gvn = w.gv_next.col(b).data();  // in: dL/dv_pre at t+1; out: at t
        S* gin = w.gi_next.col(b).data();  // in: dL/di_pre at t+1; out: at t
        S* gio = gI.col(c).data();
        for (int k = 0; k < n; ++k) {
          const S v = vv[k];
          const S x = v - w.th[k];
          const S sg = h / (S(1) + (slope * x) * (slope * x));
          const S gv_up = has_next ? gvn[k] : S(0);
          const S gi_up = has_next ? gin[k] : S(0);
          // v_{t+1} = α_v·v_t·(1 − hard·s_t) + i_{t+1} − soft·s_t  ⇒  ∂v_{t+1}/∂s_t, ∂v_{t+1}/∂v_t.
          const S g_s = gst[k] + gv_up * (-(w.av[k] * v * w.hard[k]) - w.soft[k]);
          const S g_v = g_s * sg + gv_up * w.av[k] * (S(1) - w.hard[k] * sv[k]);
          // Clamps (integrator floor, ±kStateLimit): exact derivative, zero where the bound is active.
          const S g_vpre = (v > w.floor[k] && v < lim) ? g_v : S(0);
          const S g_i = g_vpre + gi_up * w.ai[k];
          const S g_ipre = (iv[k] > -lim && iv[k] < lim) ? g_i : S(0);
          gio[k] = g_ipre;
          if (ip) {
            w.g_ai[k] += g_ipre * ip[k];
            w.g_av[k] += g_vpre * vp[k] * (S(1) - w.hard[k] * sp[k]);
          }
          w.g_th[k] -= g_s * sg;
          gvn[k] = g_vpre;
          gin[k] = g_ipre;
        }
      }
    }
    // Weight gradients: one GEMM each over all steps.
    const Mat<S>& x = l == 0 ? *inputs : layers[static_cast<std::size_t>(l) - 1].s;
    View<S> xv = view<S>(x);
    if (l == 0) xv.rows = static_cast<int>(t.w_ff.cols());
    product<S>(false, view<S>(gI), true, xv, S(1), view<S>(g.w_ff));
    if (t.w_in.size()) product<S>(false, view<S>(gI), true, leading_inputs(t), S(1), view<S>(g.w_in));
    if (rec && steps > 1) {
      const Eigen::Index m = static_cast<Eigen::Index>(steps - 1) * B;
      product<S>(false, view<S>(gI.rightCols(m)), true, view<S>(w.s.leftCols(m)), S(1), view<S>(g.w_rec));
    }
    g.leak_i += w.g_ai.cwiseProduct(w.dsig_i);
    g.leak_v += w.g_av.cwiseProduct(w.dsig_v);
    g.threshold += w.g_th.cwiseProduct(w.drelu);
    if (l > 0)
      product<S>(true, view<S>(t.w_ff), false, view<S>(gI), S(0),
                 view<S>(layers[static_cast<std::size_t>(l) - 1].gs));
  }
};

template <class S>
BpttWorker<S>::BpttWorker() : impl_(std::make_unique<Impl>()) {}
template <class S>
BpttWorker<S>::~BpttWorker() = default;
template <class S>
BpttWorker<S>::BpttWorker(BpttWorker&&) noexcept = default;
template <class S>
BpttWorker<S>& BpttWorker<S>::operator=(BpttWorker&&) noexcept = default;

template <class S>
const Mat<S>& BpttWorker<S>::forward(const Architecture& arch, const NetTensors<S>& params,
                                     const Mat<S>& inputs, int steps, int batch, const BpttOptions& options) {
  Impl& m = *impl_;
  if (inputs.rows() != arch.n_inputs || inputs.cols() != static_cast<Eigen::Index>(steps) * batch)
    throw Error("bptt: inputs are " + std::to_string(inputs.rows()) + "×" + std::to_string(inputs.cols()) +
                " but the network takes " + std::to_string(arch.n_inputs) + " inputs × " +
                std::to_string(steps) + " steps·" + std::to_string(batch) + " sequences");
  m.arch = &arch;
  m.params = &params;
  m.inputs = &inputs;
  m.options = options;
  m.steps = steps;
  m.batch = batch;
  m.prepare(arch, params, steps, batch);
  for (int l = 0; l < arch.layer_count(); ++l) m.forward_layer(l);
  product<S>(false, view<S>(params.readout), false, view<S>(m.layers.back().s), S(0), view<S>(m.y));
  return m.y;
}

template <class S>
void BpttWorker<S>::backward(const Mat<S>& grad_y, NetTensors<S>& grad, const Mat<S>* spike_grad) {
  Impl& m = *impl_;
  if (!m.params || grad_y.rows() != m.y.rows() || grad_y.cols() != m.y.cols())
    throw Error("bptt: backward() needs dL/dy of the last forward's shape");
  if (spike_grad && (spike_grad->rows() != m.arch->layer_count() || spike_grad->cols() != m.batch))
    throw Error("bptt: backward()'s spike gradient needs layers × sequences of the last forward");
  LayerWork<S>& last = m.layers.back();
  product<S>(false, view<S>(grad_y), true, view<S>(last.s), S(1), view<S>(grad.readout));
  product<S>(true, view<S>(m.params->readout), false, view<S>(grad_y), S(0), view<S>(last.gs));
  for (int l = m.arch->layer_count() - 1; l >= 0; --l) m.backward_layer(l, grad, spike_grad);
}

template <class S>
const Mat<S>& BpttWorker<S>::spikes(int layer) const {
  return impl_->layers.at(static_cast<std::size_t>(layer)).s;
}

template <class S>
const Mat<S>& BpttWorker<S>::currents(int layer) const {
  return impl_->layers.at(static_cast<std::size_t>(layer)).i;
}

template class BpttWorker<float>;
template class BpttWorker<double>;

}  // namespace snnpilot::trainer
