// snnpilot bench MODEL [--flight LOG]: what one step of any network costs on a flight's inputs, event-driven
// and dense, with its activity and synaptic additions (replay::bench_open_loop). Without --flight the expert
// flies the step test's profile in the simulator first and its rows are the inputs.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cli.hpp"
#include "snnpilot/common/table.hpp"
#include "snnpilot/flight/json.hpp"
#include "snnpilot/pipeline/flights.hpp"
#include "snnpilot/pipeline/learn.hpp"
#include "snnpilot/recorder/dataset.hpp"
#include "snnpilot/replay/replay.hpp"

namespace {

using namespace snnpilot;

struct BenchOptions {
  std::string model;
  std::string flight;
  std::uint64_t seed = 30001;
  int repeats = 20;
  std::string mode = "both";
  std::string json;
};

void run_bench(const BenchOptions& o) {
  const auto net = snn::CompiledNetwork::compile(pipeline::load_blob_or_explain(o.model));
  std::vector<TrainingSample> rows;
  std::string source;
  if (o.flight.empty()) {
    rows = pipeline::expert_flight("step", o.seed);
    source = fmt::format("the expert's step-test flight, seed {}", o.seed);
  } else {
    rows = recorder::read_flight_csv(o.flight);
    source = o.flight;
  }
  std::vector<snn::StepMode> modes;
  if (o.mode != "dense") modes.push_back(snn::StepMode::event);
  if (o.mode != "event") modes.push_back(snn::StepMode::dense);

  std::printf("bench: \"%s\" v%llu, a %s network of %s neurons; %zu rows of %s, %d passes\n",
              net->params().name.c_str(), static_cast<unsigned long long>(net->version()),
              std::string(snn::to_string(net->params().spec().kind)).c_str(),
              snn::sizes_string(net->params().layer_sizes(), "-").c_str(), rows.size(), source.c_str(),
              o.repeats);
  Table t({{"step", -6},
           {"steps timed", 11},
           {"mean [ns]", 9},
           {"p50 [ns]", 8},
           {"p99 [ns]", 8},
           {"max [ns]", 9},
           {"activity [%]", 12},
           {"additions per step", 18}});
  flight::JsonObject j;
  j.set("model", o.model).set("inputs", source).set("rows", static_cast<long long>(rows.size()));
  for (const auto mode : modes) {
    const replay::StepBench r = replay::bench_open_loop(*net, rows, mode, o.repeats);
    const std::string name(name_of(snn::kStepModeNames, mode));
    t.add_row({name, std::to_string(r.steps), fmt::format("{:.0f}", r.mean_ns),
               fmt::format("{:.0f}", r.p50_ns), fmt::format("{:.0f}", r.p99_ns),
               fmt::format("{:.0f}", r.max_ns), fmt::format("{:.1f}", 100.0 * r.activity),
               fmt::format("{:.0f}", r.additions_per_step)});
    flight::JsonObject m;
    m.set("steps", static_cast<long long>(r.steps))
        .set("mean_ns", r.mean_ns)
        .set("p50_ns", r.p50_ns)
        .set("p99_ns", r.p99_ns)
        .set("max_ns", r.max_ns)
        .set("activity", r.activity)
        .set("additions_per_step", r.additions_per_step);
    j.set(name, m);
  }
  std::printf("%s", t.text("  ").c_str());
  std::printf(
      "  (mean: the timed passes' wall time per step; p50/p99/max: one more pass timed step by step, "
      "one clock read included)\n");
  if (!o.json.empty()) j.write(o.json);
}

}  // namespace

SNNPILOT_CLI_COMMANDS(62, "bench", [](CLI::App& root) {
  auto o = std::make_shared<BenchOptions>();
  auto* c =
      root.add_subcommand("bench",
                          "time one step of a network on a flight's inputs, event-driven and dense, with "
                          "its activity and synaptic additions per step");
  c->add_option("model", o->model, "network (.snnw)")->required()->check(CLI::ExistingFile);
  c->add_option("--flight", o->flight,
                "flight log (CSV, Crazyflie log names) whose rows are the inputs (default: the expert flies "
                "the step test's profile first)")
      ->check(CLI::ExistingFile);
  c->add_option("--seed", o->seed, "seed of the expert's flight when no --flight is given")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1} << 53))
      ->capture_default_str();
  c->add_option("--repeat", o->repeats, "timed passes over the flight")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  c->add_option("--mode", o->mode, "which step: both, event or dense")
      ->check(CLI::IsMember({"both", "event", "dense"}))
      ->capture_default_str();
  c->add_option("--json", o->json, "also write the figures to this JSON file");
  c->callback([o] { run_bench(*o); });
});
