// snn_runtime: ns per 2 ms step of the estimator, the controller and the merged network (full 150-150-130
// and pruned 150-100-80), on the dense reference path and the event-driven path, with the spiking
// activity (%) and the synaptic additions per step beside them (the paper's power analysis: ≈42,500 dense
// vs ≈7,500 at 15–20 % activity).
//
// Activity: random Kaiming-uniform weights spike 30–50 % on flight-like inputs, far from a trained
// network's ≈15 %. tune_activity() therefore scales each layer's incoming weights by one factor, found by
// bisection on 2,000 synthetic flight-like steps, so that every layer spikes 15 % (thresholds stay 1, as
// the paper's init). The pruned network is pruned from the tuned full one by contribution and not re-tuned.
// The timed input is another synthetic sequence of 4,096 steps, cycled.
#include <benchmark/benchmark.h>

#include <memory>

#include "snnpilot/snn/init.hpp"
#include "snnpilot/snn/prune.hpp"

namespace {

using namespace snnpilot::snn;

constexpr double kTargetActivity = 0.15;
constexpr int kTuneSteps = 2000;
constexpr int kInputSteps = 4096;

enum class Net { estimator, controller, merged_full, merged_pruned };

struct Fixture {
  std::shared_ptr<const CompiledNetwork> net;
  Matrix inputs;
};

const Fixture& fixture(Net which) {
  static std::unique_ptr<Fixture> cache[4];
  auto& f = cache[static_cast<int>(which)];
  if (f) return *f;
  const NetworkKind kind = which == Net::estimator    ? NetworkKind::estimator
                           : which == Net::controller ? NetworkKind::controller
                                                      : NetworkKind::merged;
  Rng rng(2025);
  NetworkParams p = init_params(kind, rng);
  tune_activity(p, synthetic_inputs(kind, kTuneSteps, rng), kTargetActivity);
  if (which == Net::merged_pruned) {
    std::vector<Matrix> seqs{synthetic_inputs(kind, kTuneSteps, rng),
                             synthetic_inputs(kind, kTuneSteps, rng)};
    p = prune(p, default_prune_sizes(kind), seqs).pruned;
  }
  f = std::make_unique<Fixture>();
  f->net = CompiledNetwork::compile(p);
  f->inputs = synthetic_inputs(kind, kInputSteps, rng);
  return *f;
}

void BM_SnnStep(benchmark::State& state, Net which, StepMode mode) {
  const Fixture& f = fixture(which);
  const CompiledNetwork& net = *f.net;
  NetworkState st = net.make_state();
  Vector y(net.n_outputs());
  const std::size_t n_in = static_cast<std::size_t>(net.n_inputs());
  // Warm up the state so the activity is the steady one.
  for (int t = 0; t < 200; ++t)
    net.step_event(st, {f.inputs.col(t).data(), n_in}, {y.data(), static_cast<std::size_t>(y.size())});
  st.reset_totals();
  Eigen::Index t = 0;
  for (auto _ : state) {
    const std::span<const float> in(f.inputs.col(t).data(), n_in);
    if (mode == StepMode::event)
      net.step_event(st, in, {y.data(), static_cast<std::size_t>(y.size())});
    else
      net.step_dense(st, in, {y.data(), static_cast<std::size_t>(y.size())});
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    t = (t + 1) % kInputSteps;
  }
  state.counters["activity_pct"] = 100.0 * st.totals.activity();
  state.counters["adds_per_step"] = st.totals.ops_per_step();
  state.counters["neurons"] = net.total_neurons();
}

void register_all() {
  struct Entry {
    const char* name;
    Net net;
  };
  const Entry nets[] = {{"estimator_6-150-150r-2", Net::estimator},
                        {"controller_8-130r-3", Net::controller},
                        {"merged_full_150-150-130", Net::merged_full},
                        {"merged_pruned_150-100-80", Net::merged_pruned}};
  for (const Entry& e : nets) {
    for (StepMode mode : {StepMode::dense, StepMode::event}) {
      const std::string name =
          std::string("BM_SnnStep/") + e.name + (mode == StepMode::dense ? "/dense" : "/event");
      benchmark::RegisterBenchmark(name.c_str(), BM_SnnStep, e.net, mode)
          ->Repetitions(5)
          ->ReportAggregatesOnly(true)
          ->Unit(benchmark::kNanosecond);
    }
  }
}

const int kRegistered = (register_all(), 0);

}  // namespace
