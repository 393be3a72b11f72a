// snn_runtime on the networks a demo trained: ns per 2 ms step of its estimator, final controller, merged
// and pruned (shipped) networks, dense and event-driven, with their activity (%) and synaptic additions per
// step, on the inputs of a flight: the expert flying the step test's profile at the test seed 30001
// (pipeline::expert_flight), cycled. The networks are the files of a demo folder named by the environment:
//
//   SNNPILOT_BENCH_DEMO=DS build/release/bench/snnpilot_bench --benchmark_filter=SnnStepTrained
//
// (DS from `snnpilot demo --out DS`: DS/demo_work/{estimator,controller_final,merged_final}.snnw and
// DS/report/final.snnw; a missing file is left out). Without the variable these cases are not registered.
// Each pass over the flight starts from a reset state primed on its first input, as the deck does at
// take-off (not timed), so that the integrators do not carry one pass's integral into the next.
// `snnpilot bench MODEL` measures any one network the same way from the command line.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "snnpilot/pipeline/flights.hpp"
#include "snnpilot/replay/replay.hpp"
#include "snnpilot/snn/blob.hpp"

namespace {

using namespace snnpilot;
using namespace snnpilot::snn;

struct Trained {
  std::shared_ptr<const CompiledNetwork> net;
  Matrix inputs;  ///< n_inputs × the flight's rows
};

const std::vector<TrainingSample>& flight_rows() {
  static const std::vector<TrainingSample> rows = pipeline::expert_flight("step", 30001);
  return rows;
}

void BM_SnnStepTrained(benchmark::State& state, std::string path, StepMode mode) {
  static std::map<std::string, std::unique_ptr<Trained>> cache;
  auto& t = cache[path];
  if (!t) {
    t = std::make_unique<Trained>();
    t->net = CompiledNetwork::compile(read_blob(read_file_bytes(path)));
    t->inputs = replay::logged_inputs(t->net->params().spec(), flight_rows());
  }
  const CompiledNetwork& net = *t->net;
  NetworkState st = net.make_state();
  Vector y(net.n_outputs());
  const auto n_in = static_cast<std::size_t>(net.n_inputs());
  const std::span<float> out(y.data(), static_cast<std::size_t>(y.size()));
  net.prime(st, {t->inputs.col(0).data(), n_in}, out, kTakeoffPrimeSteps);
  st.reset_totals();
  Eigen::Index k = 0;
  for (auto _ : state) {
    const std::span<const float> in(t->inputs.col(k).data(), n_in);
    if (mode == StepMode::event)
      net.step_event(st, in, out);
    else
      net.step_dense(st, in, out);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    if (++k == t->inputs.cols()) {  // the flight again from take-off, as a new flight: not timed
      state.PauseTiming();
      const ActivityTotals totals = st.totals;
      st.reset();
      net.prime(st, {t->inputs.col(0).data(), n_in}, out, kTakeoffPrimeSteps);
      st.totals = totals;
      k = 0;
      state.ResumeTiming();
    }
  }
  state.counters["activity_pct"] = 100.0 * st.totals.activity();
  state.counters["adds_per_step"] = st.totals.ops_per_step();
  state.counters["neurons"] = net.total_neurons();
}

int register_trained() {
  const char* demo = std::getenv("SNNPILOT_BENCH_DEMO");
  if (!demo || !*demo) return 0;
  const std::filesystem::path d(demo);
  const std::pair<const char*, std::filesystem::path> nets[] = {
      {"estimator", d / "demo_work" / "estimator.snnw"},
      {"controller", d / "demo_work" / "controller_final.snnw"},
      {"merged", d / "demo_work" / "merged_final.snnw"},
      {"pruned", d / "report" / "final.snnw"}};
  int n = 0;
  for (const auto& [label, path] : nets) {
    if (!std::filesystem::is_regular_file(path)) continue;
    for (StepMode mode : {StepMode::dense, StepMode::event}) {
      const std::string name =
          std::string("BM_SnnStepTrained/") + label + "/" + name_of(kStepModeNames, mode);
      benchmark::RegisterBenchmark(name.c_str(), BM_SnnStepTrained, path.string(), mode)
          ->Repetitions(5)
          ->ReportAggregatesOnly(true)
          ->Unit(benchmark::kNanosecond);
      ++n;
    }
  }
  return n;
}

const int kRegisteredTrained = register_trained();

}  // namespace
