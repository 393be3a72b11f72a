// Losses (values on known signals, gradients against finite differences) and optimisers (Adam/RAdam
// against hand-computed first steps, masks, clipping, schedules).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "snnpilot/trainer/loss.hpp"
#include "snnpilot/trainer/optim.hpp"

namespace snnpilot::trainer {
namespace {

Mat<double> sine(int rows, int steps, int batch, double phase) {
  Mat<double> m(rows, steps * batch);
  for (int t = 0; t < steps; ++t)
    for (int b = 0; b < batch; ++b)
      for (int k = 0; k < rows; ++k) m(k, t * batch + b) = std::sin(0.3 * t + phase + k + 0.5 * b);
  return m;
}

TEST(Loss, KnownValues) {
  // GIVEN target signals of 2 outputs, 50 steps, 2 sequences
  const Mat<double> tgt = sine(2, 50, 2, 0.0);
  LossOptions o;
  o.pearson_weight = 1.0;
  // WHEN the output equals the target THEN MSE 0, ρ 1
  LossValue v = sequence_loss<double>(tgt, tgt, 50, 2, 2, o, nullptr);
  EXPECT_NEAR(v.mse, 0.0, 1e-15);
  EXPECT_NEAR(v.rho, 1.0, 1e-9);
  // WHEN the output is 2·target + 3 THEN ρ is still 1 (Pearson ignores gain and offset)
  v = sequence_loss<double>((2.0 * tgt.array() + 3.0).matrix(), tgt, 50, 2, 2, o, nullptr);
  EXPECT_NEAR(v.rho, 1.0, 1e-9);
  // WHEN the output is −target THEN ρ = −1 and the Pearson loss is 2
  v = sequence_loss<double>(-tgt, tgt, 50, 2, 2, o, nullptr);
  EXPECT_NEAR(v.rho, -1.0, 1e-9);
  EXPECT_NEAR(v.total(o) - v.mse, 2.0, 1e-9);
  // WHEN the output is target + 0.5 everywhere THEN MSE = 0.25 and smooth-L1 (β = 1) = 0.125
  o.smooth_l1_weight = 1.0;
  v = sequence_loss<double>((tgt.array() + 0.5).matrix(), tgt, 50, 2, 2, o, nullptr);
  EXPECT_NEAR(v.mse, 0.25, 1e-12);
  EXPECT_NEAR(v.smooth_l1, 0.125, 1e-12);
  // AND with an error of 3 (> β) smooth-L1 is linear: 3 − 0.5
  v = sequence_loss<double>((tgt.array() + 3.0).matrix(), tgt, 50, 2, 2, o, nullptr);
  EXPECT_NEAR(v.smooth_l1, 2.5, 1e-12);
}

TEST(Loss, SkipStepsAreNotScored) {
  // GIVEN an output that is wrong only in the first 10 steps
  Mat<double> tgt = sine(1, 40, 1, 0.2), y = tgt;
  y.leftCols(10).array() += 100.0;
  LossOptions o;
  o.skip_steps = 10;
  // WHEN the first 10 steps are skipped THEN the loss is that of a perfect output
  const LossValue v = sequence_loss<double>(y, tgt, 40, 1, 1, o, nullptr);
  EXPECT_NEAR(v.mse, 0.0, 1e-15);
  EXPECT_NEAR(v.total(o), 0.0, 1e-8);
}

TEST(Loss, EachSequenceCanSkipItsOwnSteps) {
  // GIVEN 2 sequences of 40 steps, wrong by 10 on steps 0..19 of both and by 1 on steps 20..39
  const Mat<double> tgt = sine(1, 40, 2, 0.1);
  Mat<double> y = tgt;
  for (int t = 0; t < 40; ++t)
    for (int b = 0; b < 2; ++b) y(0, t * 2 + b) += t < 20 ? 10.0 : 1.0;
  LossOptions o;
  o.pearson_weight = 0.0;
  // WHEN sequence 0 skips 20 steps and sequence 1 skips 0
  Mat<double> g;
  const LossValue v = sequence_loss<double>(y, tgt, 40, 2, 60.0, {20, 0}, 2, o, &g);
  // THEN the MSE is the mean over the 20 + 40 scored steps: (20·1 + 20·100 + 20·1) / 60
  EXPECT_NEAR(v.mse, (20.0 + 2000.0 + 20.0) / 60.0, 1e-12);
  // AND no gradient reaches the skipped steps of sequence 0, while sequence 1's first steps have one
  EXPECT_EQ(g(0, 5 * 2 + 0), 0.0);
  EXPECT_NE(g(0, 5 * 2 + 1), 0.0);
  // AND a sequence that skips every step drops out: the MSE is that of the other sequence alone
  Mat<double> y0(1, 40), t0(1, 40);
  for (int t = 0; t < 40; ++t) y0(0, t) = y(0, t * 2), t0(0, t) = tgt(0, t * 2);
  o.skip_steps = 20;
  const LossValue alone = sequence_loss<double>(y0, t0, 40, 1, 1, o, nullptr);
  const LossValue both = sequence_loss<double>(y, tgt, 40, 2, 20.0, {20, 40}, 2, o, nullptr);
  EXPECT_DOUBLE_EQ(both.mse, alone.mse);
  EXPECT_NEAR(alone.mse, 1.0, 1e-12);  // steps 20..39 of sequence 0 are wrong by 1
}

TEST(Loss, GradientMatchesFiniteDifferences) {
  // GIVEN random outputs and targets and every loss term on
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const int T = 20, B = 3;
  Mat<double> y = Mat<double>::NullaryExpr(2, T * B, [&] { return n(rng); });
  const Mat<double> tgt = Mat<double>::NullaryExpr(2, T * B, [&] { return n(rng); });
  const LossOptions o{.mse_target_weight = 1.5,
                      .smooth_l1_weight = 0.3,
                      .pearson_weight = 0.7,
                      .smooth_l1_beta = 0.5,
                      .skip_steps = 3,
                      .lowpass_weight = 0.9,
                      .lowpass_tau_ms = 6.0,
                      .difference_weight = 0.4};
  Mat<double> g;
  // WHEN the analytic gradient is taken, with this batch as the first of a batch of 5 sequences
  sequence_loss<double>(y, tgt, T, B, 5, o, &g);
  // THEN it matches central differences to 1e-7
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < y.size(); ++k) {
    const double y0 = y.data()[k];
    y.data()[k] = y0 + h;
    const double lp = sequence_loss<double>(y, tgt, T, B, 5, o, nullptr).total(o);
    y.data()[k] = y0 - h;
    const double lm = sequence_loss<double>(y, tgt, T, B, 5, o, nullptr).total(o);
    y.data()[k] = y0;
    EXPECT_NEAR(g.data()[k], (lp - lm) / (2 * h), 1e-7) << "element " << k;
  }
}

TEST(Loss, TheTargetWeightCountsLargeTargetsMore) {
  // GIVEN 1 output, 4 steps of targets 0, 1, −2, 0.5 and an output off by 0.5 at every step
  Mat<double> tgt(1, 4);
  tgt << 0.0, 1.0, -2.0, 0.5;
  const Mat<double> y = (tgt.array() + 0.5).matrix();
  LossOptions o;
  o.pearson_weight = 0.0;
  // WHEN the MSE is plain THEN it is 0.25
  EXPECT_NEAR(sequence_loss<double>(y, tgt, 4, 1, 1, o, nullptr).mse, 0.25, 1e-12);
  // WHEN each element weighs 1 + 2·|target| THEN weights 1, 3, 5, 2: MSE = 0.25·11/4
  o.mse_target_weight = 2.0;
  Mat<double> g;
  EXPECT_NEAR(sequence_loss<double>(y, tgt, 4, 1, 1, o, &g).mse, 0.25 * 11.0 / 4.0, 1e-12);
  // AND the gradient at the −2 target is five times the one at the 0 target
  EXPECT_NEAR(g(0, 2), 5.0 * g(0, 0), 1e-12);
  EXPECT_NEAR(g(0, 0), 2.0 * 0.5 / 4.0, 1e-12);
}

TEST(Loss, TheDifferenceTermWeighsHowTheOutputChangesAndNotAnOffset) {
  // GIVEN 1 output, 100 steps of a target that steps by 1 every step (a ramp: a steady D part)
  const int T = 100;
  Mat<double> tgt(1, T), offset(1, T), flat(1, T);
  for (int t = 0; t < T; ++t) tgt(0, t) = t, offset(0, t) = t + 3.0, flat(0, t) = 50.0;
  LossOptions o;
  o.mse_weight = 0.0;
  o.pearson_weight = 0.0;
  o.difference_weight = 2.0;
  o.skip_steps = 10;
  // WHEN an output off by a constant and a flat output are scored
  // THEN the constant offset costs nothing: it changes as the target does
  EXPECT_NEAR(sequence_loss<double>(offset, tgt, T, 1, 1, o, nullptr).difference, 0.0, 1e-12);
  // AND the flat output misses a change of 1 at each of the 89 steps after the first scored one, over the
  // 90 scored steps
  const LossValue f = sequence_loss<double>(flat, tgt, T, 1, 1, o, nullptr);
  EXPECT_NEAR(f.difference, 89.0 / 90.0, 1e-12);
  // AND its weight enters the total
  EXPECT_NEAR(f.total(o), 2.0 * 89.0 / 90.0, 1e-12);
}

TEST(Loss, TheLowPassTermWeighsABiasAndNotTheNoise) {
  // GIVEN 1 output, 200 steps: an error of a constant 0.5, or of ±0.5 alternating every step
  const int T = 200;
  const Mat<double> tgt = sine(1, T, 1, 0.0);
  Mat<double> bias = tgt, noise = tgt;
  bias.array() += 0.5;
  for (int t = 0; t < T; ++t) noise(0, t) += t % 2 ? 0.5 : -0.5;
  LossOptions o;
  o.mse_weight = 0.0;
  o.pearson_weight = 0.0;
  o.lowpass_weight = 1.0;
  o.lowpass_tau_ms = 10.0;  // a = e^-0.2
  // WHEN both are scored THEN the MSE would be 0.25 for both, but the low-pass term is the filtered bias
  const double a = std::exp(-0.2);
  double z = 0.0, want = 0.0;
  for (int t = 0; t < T; ++t) z = a * z + (1 - a) * 0.5, want += z * z / T;
  EXPECT_NEAR(sequence_loss<double>(bias, tgt, T, 1, 1, o, nullptr).lowpass, want, 1e-12);
  // AND the alternating error is mostly filtered out: (1 − a)/(1 + a) of its amplitude remains
  const double left = (1 - a) / (1 + a) * 0.5;
  EXPECT_NEAR(sequence_loss<double>(noise, tgt, T, 1, 1, o, nullptr).lowpass, left * left, 0.1 * left * left);
  EXPECT_LT(sequence_loss<double>(noise, tgt, T, 1, 1, o, nullptr).lowpass, 0.02 * want);
  // AND its weight enters the total
  EXPECT_NEAR(sequence_loss<double>(bias, tgt, T, 1, 1, o, nullptr).total(o), want, 1e-12);
}

struct Quadratic {
  Architecture arch;
  NetTensors<float> p, g, mask;
  Quadratic() {
    arch.names = {"q"};
    LayerTensors<float> l;
    l.w_ff = Mat<float>::Constant(2, 2, 1.0f);
    l.leak_i = Vec<float>::Constant(2, 1.0f);
    l.leak_v = Vec<float>::Constant(2, 1.0f);
    l.threshold = Vec<float>::Constant(2, 1.0f);
    p.layers = {l};
    p.readout = Mat<float>::Constant(1, 2, 1.0f);
    g = p.constant_like(0.0f);
    mask = p.constant_like(1.0f);
  }
  // An optimizer of `kind` over p, the gradient's norm clipped at clip_norm (0: not clipped).
  Optimizer optimizer(OptimizerKind kind, double clip_norm) const {
    OptimizerOptions o;
    o.kind = kind;
    o.clip_norm = clip_norm;
    return Optimizer(p, arch, o);
  }
  // L = Σ (x − 3)²/2 over every scalar: gradient x − 3.
  void gradient() {
    g.visit_with(p, arch.names, [](const std::string&, float* gd, float* pd, Eigen::Index n) {
      for (Eigen::Index k = 0; k < n; ++k) gd[k] = pd[k] - 3.0f;
    });
  }
};

TEST(Optimizer, AdamFirstStepIsLrTimesSign) {
  // GIVEN Adam without clipping on L = Σ(x − 3)²/2 from x = 1
  Quadratic q;
  Optimizer opt = q.optimizer(OptimizerKind::adam, 0);
  q.gradient();
  // WHEN one step of lr 0.1 is taken THEN every scalar moves by lr (m̂/√v̂ = sign(g)) towards 3
  opt.step(q.p, q.g, q.mask, 0.1);
  EXPECT_NEAR(q.p.readout(0, 0), 1.1f, 1e-6);
  EXPECT_NEAR(q.p.layers[0].w_ff(1, 0), 1.1f, 1e-6);
}

TEST(Optimizer, RadamStartsAsMomentumSgdThenConverges) {
  // GIVEN RAdam on the same quadratic
  Quadratic q;
  Optimizer opt = q.optimizer(OptimizerKind::radam, 0);
  q.gradient();
  // WHEN one step is taken THEN the update is lr·m̂ = lr·g (the variance is not yet rectifiable)
  opt.step(q.p, q.g, q.mask, 0.1);
  EXPECT_NEAR(q.p.readout(0, 0), 1.0f + 0.1f * 2.0f, 1e-6);
  // AND after 3000 steps every scalar is at the minimum
  for (int k = 0; k < 3000; ++k) {
    q.gradient();
    opt.step(q.p, q.g, q.mask, 0.02);
  }
  EXPECT_NEAR(q.p.readout(0, 1), 3.0f, 1e-2);
  EXPECT_NEAR(q.p.layers[0].threshold[0], 3.0f, 1e-2);
}

TEST(Optimizer, MaskedScalarsNeverMoveAndClippingBoundsTheStep) {
  // GIVEN Adam with a frozen threshold and a norm clip of 1
  Quadratic q;
  q.mask.layers[0].threshold[1] = 0.0f;
  Optimizer opt = q.optimizer(OptimizerKind::adam, 1.0);
  q.gradient();
  // WHEN a step is taken THEN the returned norm is the unclipped one of the 11 free scalars (each −2)
  const double norm = opt.step(q.p, q.g, q.mask, 0.1);
  EXPECT_NEAR(norm, 2.0 * std::sqrt(11.0), 1e-5);
  // AND the frozen scalar did not move while the others did
  EXPECT_EQ(q.p.layers[0].threshold[1], 1.0f);
  EXPECT_NE(q.p.layers[0].threshold[0], 1.0f);
  EXPECT_EQ(opt.second_moment().layers[0].threshold[1], 0.0f);
}

TEST(Schedule, WarmupCosineAndStep) {
  LrSchedule s{.kind = ScheduleKind::cosine, .lr = 1.0, .lr_min = 0.1, .epochs = 11, .warmup_epochs = 1};
  // GIVEN one warm-up epoch and a cosine to 0.1 at epoch 11 THEN lr(0) = 1 (warm-up 1/1), the midpoint
  // is (1 + 0.1)/2 and the end is 0.1
  EXPECT_NEAR(s.at(0), 1.0, 1e-12);
  EXPECT_NEAR(s.at(6), 0.55, 1e-12);
  EXPECT_NEAR(s.at(11), 0.1, 1e-12);
  s.kind = ScheduleKind::step;
  s.warmup_epochs = 0;
  s.step_epochs = 5;
  s.gamma = 0.5;
  EXPECT_NEAR(s.at(4), 1.0, 1e-12);
  EXPECT_NEAR(s.at(5), 0.5, 1e-12);
  EXPECT_NEAR(s.at(10), 0.25, 1e-12);
}

}  // namespace
}  // namespace snnpilot::trainer
