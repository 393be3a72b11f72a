// The analytic BPTT gradient against central finite differences, in double precision, for every
// parameter kind. The spike is replaced by the surrogate's antiderivative (SpikeMode::smooth) so the
// forward pass is differentiable and its exact derivative is what the backward pass computes.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "snnpilot/trainer/engine.hpp"
#include "test_util.hpp"

namespace snnpilot::trainer {
namespace {

struct Problem {
  Architecture arch = testing::tiny_architecture();
  NetTensors<double> params;
  SequenceBatch<double> batch;
  LossOptions loss;
  BpttOptions options;
};

Problem make_problem(std::uint64_t seed, int steps, int batch) {
  Problem p;
  std::mt19937_64 rng(seed);
  p.params = testing::random_tensors<double>(p.arch, rng, 1.2);
  // One negative raw threshold: relu'(θ) = 0 there, and the check must agree.
  p.params.layers[0].threshold[1] = -0.3;
  std::normal_distribution<double> n(0.0, 1.0);
  p.batch.steps = steps;
  p.batch.batch = batch;
  p.batch.inputs = Mat<double>::NullaryExpr(3, steps * batch, [&] { return 0.8 * n(rng); });
  p.batch.targets = Mat<double>::NullaryExpr(2, steps * batch, [&] { return 0.5 * n(rng); });
  p.loss.mse_weight = 1.0;
  p.loss.smooth_l1_weight = 0.7;
  p.loss.smooth_l1_beta = 0.3;
  p.loss.pearson_weight = 0.5;
  p.loss.skip_steps = 2;
  // The activity penalty on (smooth spikes average ≈0.5, so every layer and sequence is above 0.05)
  p.loss.activity_weight = 2.0;
  p.loss.activity_target = 0.05;
  p.options.spike = SpikeMode::smooth;
  p.options.surrogate = {1.0, 3.0};
  return p;
}

TEST(GradientCheck, EveryParameterKindMatchesCentralDifferences) {
  // GIVEN a small two-layer network (feed-forward, then recurrent with direct input and two integrator
  // neurons), a batch of 3 sequences of 14 steps and the weighted MSE + smooth-L1 + Pearson + activity
  // loss
  Problem p = make_problem(7, 14, 3);
  BpttEngine<double> engine(p.arch, p.options, 2);
  NetTensors<double> grad;
  engine.loss_and_gradient(p.params, p.batch, p.loss, grad);

  // WHEN every scalar is perturbed by ±h
  const double h = 1e-6;
  std::map<std::string, double> max_err, max_abs;
  NetTensors<double> probe = p.params;
  std::vector<std::pair<std::string, double*>> scalars;
  std::vector<double*> grads;
  probe.visit(p.arch.names, [&](const std::string& name, double* d, Eigen::Index n) {
    for (Eigen::Index k = 0; k < n; ++k) scalars.emplace_back(name, d + k);
  });
  grad.visit(p.arch.names, [&](const std::string&, double* d, Eigen::Index n) {
    for (Eigen::Index k = 0; k < n; ++k) grads.push_back(d + k);
  });
  ASSERT_EQ(scalars.size(), grads.size());
  for (std::size_t s = 0; s < scalars.size(); ++s) {
    double* x = scalars[s].second;
    const double x0 = *x;
    *x = x0 + h;
    const double lp = engine.evaluate(probe, p.batch, p.loss).total(p.loss);
    *x = x0 - h;
    const double lm = engine.evaluate(probe, p.batch, p.loss).total(p.loss);
    *x = x0;
    const double numeric = (lp - lm) / (2 * h);
    const double analytic = *grads[s];
    const std::string kind = scalars[s].first.substr(scalars[s].first.rfind('.') + 1);
    const std::string tensor = scalars[s].first;
    // THEN they agree to 1e-6 relative (plus 1e-8 absolute for gradients near zero)
    const double err =
        std::fabs(numeric - analytic) / (1e-8 / 1e-6 + std::max(std::fabs(numeric), std::fabs(analytic)));
    EXPECT_LE(std::fabs(numeric - analytic), 1e-8 + 1e-6 * std::max(std::fabs(numeric), std::fabs(analytic)))
        << tensor << " scalar " << s << ": analytic " << analytic << " numeric " << numeric;
    max_err[kind] = std::max(max_err[kind], err);
    max_abs[tensor] = std::max(max_abs[tensor], std::fabs(analytic));
  }
  // AND every tensor has a non-trivial gradient (the check is not vacuous)
  for (const auto& name : p.arch.tensor_names()) EXPECT_GT(max_abs[name], 1e-4) << name;
  // AND the frozen parts get exactly zero: integrator leaks and thresholds, the ReLU-clipped threshold
  EXPECT_EQ(grad.layers[1].leak_i[3], 0.0);
  EXPECT_EQ(grad.layers[1].leak_v[4], 0.0);
  EXPECT_EQ(grad.layers[1].threshold[3], 0.0);
  EXPECT_EQ(grad.layers[0].threshold[1], 0.0);
  for (const auto& [kind, e] : max_err) RecordProperty("max_rel_err_" + kind, std::to_string(e));
}

TEST(GradientCheck, TheActivityPenaltyIsTheHandValueAndLeavesIntegratorsAlone) {
  // GIVEN the problem with Heaviside spikes (binary, as training runs them)
  Problem p = make_problem(5, 30, 2);
  p.options.spike = SpikeMode::heaviside;
  p.loss.activity_target = 0.1;
  // (no neuron reads the two integrators' spikes but the readout)
  p.params.layers[1].w_rec.col(3).setZero();
  p.params.layers[1].w_rec.col(4).setZero();
  BpttEngine<double> engine(p.arch, p.options, 2);
  NetTensors<double> grad;
  const LossValue lv = engine.loss_and_gradient(p.params, p.batch, p.loss, grad);
  // WHEN the penalty is computed by hand from the spikes of a single-sequence forward pass
  double hand = 0.0, all_spikes = 0.0;
  for (int b = 0; b < 2; ++b) {
    BpttWorker<double> w;
    Mat<double> x(3, 30);
    for (int t = 0; t < 30; ++t) x.col(t) = p.batch.inputs.col(t * 2 + b);
    w.forward(p.arch, p.params, x, 30, 1, p.options);
    for (int l = 0; l < 2; ++l) {
      double lif = 0.0;
      int n_lif = 0;
      for (int k = 0; k < p.arch.sizes[l]; ++k) {
        const double n = w.spikes(l).row(k).sum();
        all_spikes += n;
        if (p.arch.integrator[l][k] == 0.0f) lif += n, ++n_lif;
      }
      const double excess = std::max(0.0, lif / (30.0 * n_lif) - 0.1);
      hand += excess * excess / 2.0;
    }
  }
  // THEN the engine's penalty and spike rate equal it
  ASSERT_GT(hand, 0.0);
  EXPECT_NEAR(lv.activity, hand, 1e-12);
  EXPECT_NEAR(lv.spike_rate, all_spikes / (30.0 * 9 * 2), 1e-12);
  // AND it enters the total with its weight
  LossOptions off = p.loss;
  off.activity_weight = 0.0;
  EXPECT_NEAR(lv.total(p.loss) - lv.total(off), 2.0 * hand, 1e-12);
  // AND turning it on changes LIF neurons' input gradients but not the integrator neurons' rows (they are
  // not penalised, and only the readout reads them)
  NetTensors<double> grad_off;
  engine.loss_and_gradient(p.params, p.batch, off, grad_off);
  const auto& on_l2 = grad.layers[1].w_in;
  const auto& off_l2 = grad_off.layers[1].w_in;
  EXPECT_GT((on_l2.topRows(3) - off_l2.topRows(3)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(on_l2.bottomRows(2), off_l2.bottomRows(2));
}

TEST(GradientCheck, ThreadsDoNotChangeTheGradient) {
  // GIVEN the same problem with 5 sequences
  Problem p = make_problem(11, 10, 5);
  NetTensors<double> g1, g3;
  // WHEN the gradient is computed on 1 thread and on 3 threads
  BpttEngine<double> one(p.arch, p.options, 1), three(p.arch, p.options, 3);
  const double l1 = one.loss_and_gradient(p.params, p.batch, p.loss, g1).total(p.loss);
  const double l3 = three.loss_and_gradient(p.params, p.batch, p.loss, g3).total(p.loss);
  // THEN loss and gradient agree to rounding
  EXPECT_NEAR(l1, l3, 1e-12);
  g1.visit_with(g3, p.arch.names, [](const std::string& name, double* a, double* b, Eigen::Index n) {
    for (Eigen::Index k = 0; k < n; ++k) EXPECT_NEAR(a[k], b[k], 1e-12 * (1 + std::fabs(a[k]))) << name;
  });
}

TEST(GradientCheck, HeavisideSpikesUseTheArctanSurrogate) {
  // GIVEN one LIF neuron driven by a constant input, Heaviside spikes, surrogate height 2 and slope 5
  Architecture a;
  a.names = {"n"};
  a.sizes = {1};
  a.recurrent = {false};
  a.direct_input = {false};
  a.integrator = {Vec<float>::Zero(1)};
  a.n_inputs = 1;
  a.n_outputs = 1;
  NetTensors<double> p;
  LayerTensors<double> l;
  l.w_ff = Mat<double>::Constant(1, 1, 0.3);
  l.leak_i = Vec<double>::Constant(1, -50.0);  // α_i ≈ 0: i = input
  l.leak_v = Vec<double>::Constant(1, -50.0);  // α_v ≈ 0: v = i
  l.threshold = Vec<double>::Constant(1, 0.5);
  p.layers = {l};
  p.readout = Mat<double>::Constant(1, 1, 1.0);
  BpttOptions o;
  o.surrogate = {2.0, 5.0};
  BpttWorker<double> w;
  const Mat<double> x = Mat<double>::Constant(1, 1, 1.0);
  // WHEN one step runs: v = 0.3 < θ = 0.5, no spike; dL/dy = 1
  const Mat<double>& y = w.forward(a, p, x, 1, 1, o);
  EXPECT_EQ(y(0, 0), 0.0);
  NetTensors<double> g = p.constant_like(0.0);
  w.backward(Mat<double>::Constant(1, 1, 1.0), g);
  // THEN dL/dθ = −h / (1 + (s·(v − θ))²) = −2 / (1 + 1) = −1 and dL/dw = 1 · 1/(1+1)·2 · x = 1
  EXPECT_NEAR(g.layers[0].threshold[0], -1.0, 1e-12);
  EXPECT_NEAR(g.layers[0].w_ff(0, 0), 1.0, 1e-12);
}

}  // namespace
}  // namespace snnpilot::trainer
