// The trainer's forward pass is the runtime's: same outputs as CompiledNetwork::step_dense on the same
// parameters, over a few hundred steps, for every network kind (integrator neurons included).
#include <gtest/gtest.h>

#include "snnpilot/snn/init.hpp"
#include "snnpilot/trainer/bptt.hpp"

namespace snnpilot::trainer {
namespace {

struct Runs {
  Mat<float> y_trainer;  // n_out × T·B
  std::vector<snn::Matrix> y_runtime;
  std::vector<Mat<float>> spikes_runtime;  // per layer: N × T·B in trainer layout
  BpttWorker<float> worker;
};

void run_both(snn::NetworkKind kind, int steps, int batch, Runs& r, std::uint64_t seed) {
  snn::Rng rng(seed);
  snn::NetworkParams p = snn::init_params(kind, rng);
  // Random weights barely spike; tune them to the paper's ≈15 % so the comparison means something.
  snn::tune_activity(p, snn::synthetic_inputs(kind, 300, rng), 0.15);
  const auto net = snn::CompiledNetwork::compile(p);
  const Architecture arch = architecture_of(p);
  const NetTensors<float> t = tensors_of<float>(p);
  Mat<float> u(p.n_inputs(), steps * batch);
  r.spikes_runtime.assign(p.layers.size(), Mat<float>());
  for (std::size_t l = 0; l < p.layers.size(); ++l)
    r.spikes_runtime[l].resize(p.layers[l].size(), steps * batch);
  for (int b = 0; b < batch; ++b) {
    const snn::Matrix x = snn::synthetic_inputs(kind, steps, rng);
    snn::NetworkState st = net->make_state();
    snn::Matrix y(p.n_outputs(), steps);
    snn::Vector xi(p.n_inputs()), yo(p.n_outputs());
    for (int k = 0; k < steps; ++k) {
      xi = x.col(k);
      net->step_dense(st, {xi.data(), std::size_t(xi.size())}, {yo.data(), std::size_t(yo.size())});
      y.col(k) = yo;
      u.col(k * batch + b) = x.col(k).cwiseProduct(p.input_scale);
      for (std::size_t l = 0; l < p.layers.size(); ++l)
        r.spikes_runtime[l].col(k * batch + b) = st.layers[l].s;
    }
    r.y_runtime.push_back(y);
  }
  r.y_trainer = r.worker.forward(arch, t, u, steps, batch, BpttOptions{});
  // Runtime outputs are y / output_scale; the trainer works in scaled units.
  for (int b = 0; b < batch; ++b)
    for (int k = 0; k < steps; ++k)
      r.y_runtime[b].col(k) = r.y_runtime[b].col(k).cwiseProduct(p.output_scale);
}

class Equivalence : public ::testing::TestWithParam<snn::NetworkKind> {};

TEST_P(Equivalence, FloatForwardMatchesRuntimeStepDense) {
  // GIVEN a network of the paper's sizes at ≈15 % activity and 3 synthetic flights of 400 steps
  const int steps = 400, batch = 3;
  Runs r;
  run_both(GetParam(), steps, batch, r, 42);
  // WHEN the trainer's forward pass and the runtime's dense step run on the same inputs
  // THEN the spikes agree (a flip could only come from float rounding right at the threshold) and the
  // outputs agree to float rounding
  std::int64_t flips = 0, total = 0, spikes = 0;
  for (std::size_t l = 0; l < r.spikes_runtime.size(); ++l) {
    const Mat<float>& a = r.spikes_runtime[l];
    const Mat<float>& b = r.worker.spikes(static_cast<int>(l));
    flips += (a.array() != b.array()).count();
    total += a.size();
    spikes += static_cast<std::int64_t>(a.sum());
  }
  EXPECT_EQ(flips, 0) << "of " << total << " neuron-steps";
  EXPECT_GT(spikes, total / 50) << "the network should spike";
  double max_err = 0.0, max_y = 0.0;
  for (int b = 0; b < batch; ++b)
    for (int k = 0; k < steps; ++k)
      for (int o = 0; o < r.y_trainer.rows(); ++o) {
        max_err = std::max(max_err, double(std::fabs(r.y_trainer(o, k * batch + b) - r.y_runtime[b](o, k))));
        max_y = std::max(max_y, double(std::fabs(r.y_runtime[b](o, k))));
      }
  EXPECT_LE(max_err, 1e-5 * std::max(1.0, max_y));
}

INSTANTIATE_TEST_SUITE_P(Kinds, Equivalence,
                         ::testing::Values(snn::NetworkKind::estimator, snn::NetworkKind::controller,
                                           snn::NetworkKind::merged),
                         [](const auto& info) { return std::string(snn::to_string(info.param)); });

TEST(Equivalence, DoubleMirrorMatchesFloatRuntimePath) {
  // GIVEN the controller (integrator neurons, soft reset, v ≥ 0 floor) at ≈15 % activity
  snn::Rng rng(3);
  snn::NetworkParams p = snn::init_params(snn::NetworkKind::controller, rng);
  snn::tune_activity(p, snn::synthetic_inputs(p.kind, 300, rng), 0.15);
  const Architecture arch = architecture_of(p);
  const snn::Matrix x = snn::synthetic_inputs(p.kind, 300, rng);
  const Mat<float> u = (x.array().colwise() * p.input_scale.array()).matrix();
  // WHEN the float pass (which calls snn::lif_neuron_update) and the double mirror run
  BpttWorker<float> wf;
  BpttWorker<double> wd;
  const Mat<float> yf = wf.forward(arch, tensors_of<float>(p), u, 300, 1, {});
  const Mat<double> yd = wd.forward(arch, tensors_of<double>(p), u.cast<double>(), 300, 1, {});
  // THEN the spikes are the same and the outputs agree to float rounding
  EXPECT_EQ((wf.spikes(0).cast<double>().array() != wd.spikes(0).array()).count(), 0);
  EXPECT_LE((yf.cast<double>() - yd).cwiseAbs().maxCoeff(), 1e-5);
}

}  // namespace
}  // namespace snnpilot::trainer
