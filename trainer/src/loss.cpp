#include "snnpilot/trainer/loss.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "snnpilot/common/error.hpp"

namespace snnpilot::trainer {

template <class S>
LossValue sequence_loss(const Mat<S>& y, const Mat<S>& target, int steps, int batch, int total_batch,
                        const LossOptions& o, Mat<S>* grad) {
  const int skip = std::min(std::max(o.skip_steps, 0), steps);
  const std::vector<int> skips(static_cast<std::size_t>(std::max(batch, 0)), skip);
  return sequence_loss(y, target, steps, batch, static_cast<double>(steps - skip) * total_batch, skips,
                       total_batch, o, grad);
}

namespace {

// What every term of the loss reads: the outputs and targets of `batch` sequences of `steps` steps
// (column t·batch + b), which steps are scored, the normalisers, and the gradient (null: value only).
template <class S>
struct LossTerms {
  const Mat<S>& y;
  const Mat<S>& target;
  int steps, batch, n_out;
  const int* skip;  // skip[b]: steps of sequence b before its first scored one, within [0, steps]
  double n_el, n_seq;
  const LossOptions& o;
  Mat<S>* grad;
};

// MSE (target-weighted) and smooth L1, point by point; they set the gradient the other terms add to.
template <class S>
void pointwise_terms(const LossTerms<S>& q, LossValue& r) {
  const auto& [y, target, steps, batch, n_out, skip, n_el, n_seq, o, grad] = q;
  auto skip_of = [skip = skip](int b) { return skip[b]; };
  const double beta = o.smooth_l1_beta;
  for (int t = 0; t < steps; ++t) {
    for (int b = 0; b < batch; ++b) {
      if (t < skip_of(b)) continue;
      const Eigen::Index c = static_cast<Eigen::Index>(t) * batch + b;
      for (int k = 0; k < n_out; ++k) {
        const double d = double(y(k, c)) - double(target(k, c));
        double g = 0.0;
        if (o.mse_weight != 0.0) {
          const double w = 1.0 + o.mse_target_weight * std::fabs(double(target(k, c)));
          r.mse += w * d * d / n_el;
          g += o.mse_weight * 2.0 * w * d / n_el;
        }
        if (o.smooth_l1_weight != 0.0) {
          const double a = std::fabs(d);
          if (a < beta) {
            r.smooth_l1 += 0.5 * d * d / beta / n_el;
            g += o.smooth_l1_weight * d / beta / n_el;
          } else {
            r.smooth_l1 += (a - 0.5 * beta) / n_el;
            g += o.smooth_l1_weight * (d > 0 ? 1.0 : -1.0) / n_el;
          }
        }
        if (grad) (*grad)(k, c) = static_cast<S>(g);
      }
    }
  }
}

template <class S>
void lowpass_term(const LossTerms<S>& q, LossValue& r) {
  const auto& [y, target, steps, batch, n_out, skip, n_el, n_seq, o, grad] = q;
  auto skip_of = [skip = skip](int b) { return skip[b]; };
  // z_t = a·z_{t−1} + (1 − a)·d_t from z = 0 before the first scored step; L = Σ z² / n_el. Backward:
  // dL/dz_t = 2·z_t/n_el + a·dL/dz_{t+1}, dL/dd_t = (1 − a)·dL/dz_t.
  const double a = std::exp(-2.0 / std::max(o.lowpass_tau_ms, 1e-3));
  thread_local std::vector<double> z;  // grows once per thread, not per batch
  z.resize(static_cast<std::size_t>(steps));
  for (int b = 0; b < batch; ++b) {
    const int skip = skip_of(b);
    for (int k = 0; k < n_out; ++k) {
      double zt = 0.0;
      for (int t = skip; t < steps; ++t) {
        const Eigen::Index c = static_cast<Eigen::Index>(t) * batch + b;
        zt = a * zt + (1.0 - a) * (double(y(k, c)) - double(target(k, c)));
        z[static_cast<std::size_t>(t)] = zt;
        r.lowpass += zt * zt / n_el;
      }
      if (!grad) continue;
      double gz = 0.0;
      for (int t = steps - 1; t >= skip; --t) {
        const Eigen::Index c = static_cast<Eigen::Index>(t) * batch + b;
        gz = 2.0 * z[static_cast<std::size_t>(t)] / n_el + a * gz;
        (*grad)(k, c) += static_cast<S>(o.lowpass_weight * (1.0 - a) * gz);
      }
    }
  }
}

template <class S>
void difference_term(const LossTerms<S>& q, LossValue& r) {
  const auto& [y, target, steps, batch, n_out, skip, n_el, n_seq, o, grad] = q;
  auto skip_of = [skip = skip](int b) { return skip[b]; };
  // e_t = (y_t − y_{t−1}) − (ŷ_t − ŷ_{t−1}) for t > skip; L = Σ e² / n_el (the MSE's denominator).
  // Backward: dL/dy_t += 2·e_t/n_el, dL/dy_{t−1} −= 2·e_t/n_el.
  for (int b = 0; b < batch; ++b) {
    const int skip = skip_of(b);
    for (int k = 0; k < n_out; ++k) {
      for (int t = skip + 1; t < steps; ++t) {
        const Eigen::Index c = static_cast<Eigen::Index>(t) * batch + b, p = c - batch;
        const double e = (double(y(k, c)) - double(y(k, p))) - (double(target(k, c)) - double(target(k, p)));
        r.difference += e * e / n_el;
        if (!grad) continue;
        const double g = o.difference_weight * 2.0 * e / n_el;
        (*grad)(k, c) += static_cast<S>(g);
        (*grad)(k, p) -= static_cast<S>(g);
      }
    }
  }
}

// 1 − Pearson's ρ per sequence and output.
template <class S>
void pearson_term(const LossTerms<S>& q, LossValue& r) {
  const auto& [y, target, steps, batch, n_out, skip, n_el, n_seq, o, grad] = q;
  auto skip_of = [skip = skip](int b) { return skip[b]; };
  for (int b = 0; b < batch; ++b) {
    const int skip = skip_of(b), scored = steps - skip;
    if (scored <= 0) continue;
    for (int k = 0; k < n_out; ++k) {
      double my = 0, mt = 0;
      for (int t = skip; t < steps; ++t) {
        const Eigen::Index c = static_cast<Eigen::Index>(t) * batch + b;
        my += y(k, c);
        mt += target(k, c);
      }
      my /= scored;
      mt /= scored;
      double saa = 0, scc = 0, sac = 0;
      for (int t = skip; t < steps; ++t) {
        const Eigen::Index c = static_cast<Eigen::Index>(t) * batch + b;
        const double a = y(k, c) - my, cc = target(k, c) - mt;
        saa += a * a;
        scc += cc * cc;
        sac += a * cc;
      }
      const double na = std::sqrt(saa), nc = std::sqrt(scc);
      const double den = na * nc + o.pearson_eps;
      const double rho = sac / den;
      r.rho += rho / n_seq;
      if (!grad) continue;
      // dρ/da_t = c_t/D − ρ·(‖c‖/‖a‖)·a_t/D; both terms have zero mean, so this is also dρ/dy_t.
      const double w = -o.pearson_weight / n_seq;
      const double ka = na > 0 ? rho * nc / (na * den) : 0.0;
      for (int t = skip; t < steps; ++t) {
        const Eigen::Index c = static_cast<Eigen::Index>(t) * batch + b;
        const double a = y(k, c) - my, cc = target(k, c) - mt;
        (*grad)(k, c) += static_cast<S>(w * (cc / den - ka * a));
      }
    }
  }
}

}  // namespace

template <class S>
LossValue sequence_loss(const Mat<S>& y, const Mat<S>& target, int steps, int batch, double total_scored,
                        const std::vector<int>& skips, int total_batch, const LossOptions& o, Mat<S>* grad) {
  const Eigen::Index cols = static_cast<Eigen::Index>(steps) * batch;
  if (y.cols() != cols || target.cols() != cols || y.rows() != target.rows())
    throw Error("loss: outputs " + std::to_string(y.rows()) + "×" + std::to_string(y.cols()) +
                " and targets " + std::to_string(target.rows()) + "×" + std::to_string(target.cols()) +
                " differ");
  if (skips.size() != static_cast<std::size_t>(batch))
    throw Error("loss: " + std::to_string(skips.size()) + " skip counts for " + std::to_string(batch) +
                " sequences");
  thread_local std::vector<int> skip;  // grows once per thread, not per batch
  skip.resize(static_cast<std::size_t>(batch));
  for (int b = 0; b < batch; ++b)
    skip[static_cast<std::size_t>(b)] = std::min(std::max(skips[static_cast<std::size_t>(b)], 0), steps);
  const int n_out = static_cast<int>(y.rows());
  LossValue r;
  if (grad) {
    if (grad->rows() != y.rows() || grad->cols() != cols) grad->resize(y.rows(), cols);
    grad->setZero();
  }
  if (total_scored <= 0) return r;
  const LossTerms<S> q{
      y, target, steps, batch, n_out, skip.data(), total_scored * n_out, double(total_batch) * n_out,
      o, grad};
  pointwise_terms(q, r);
  if (o.lowpass_weight != 0.0) lowpass_term(q, r);
  if (o.difference_weight != 0.0) difference_term(q, r);
  if (o.pearson_weight != 0.0) pearson_term(q, r);
  return r;
}

template LossValue sequence_loss<float>(const Mat<float>&, const Mat<float>&, int, int, int,
                                        const LossOptions&, Mat<float>*);
template LossValue sequence_loss<double>(const Mat<double>&, const Mat<double>&, int, int, int,
                                         const LossOptions&, Mat<double>*);
template LossValue sequence_loss<float>(const Mat<float>&, const Mat<float>&, int, int, double,
                                        const std::vector<int>&, int, const LossOptions&, Mat<float>*);
template LossValue sequence_loss<double>(const Mat<double>&, const Mat<double>&, int, int, double,
                                         const std::vector<int>&, int, const LossOptions&, Mat<double>*);

}  // namespace snnpilot::trainer
