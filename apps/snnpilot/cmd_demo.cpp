// snnpilot demo: the paper's method start to finish (pipeline/README.md). The CLI only fills DemoConfig.
//
//   snnpilot demo [--full] [--from STAGE] [--out DIR] [--runs N] [--seed S]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "snnpilot/pipeline/demo.hpp"

namespace {

using namespace snnpilot;

struct DemoOptions {
  bool full = false;
  bool miniature = false;
  std::string from = "record";
  std::string out = ".";
  std::uint64_t seed = 1;
  int runs = 0;
  std::vector<std::string> sim_configs;
  double record_minutes = 0, dagger_minutes = 0, slow_minutes = -1, step_pilot_minutes = -1,
         dagger_step_pilot_minutes = -1;
  int estimator_epochs = 0, controller_epochs = 0, retrain_epochs = 0, seq_len = 0;
  int candidates = 0, selection_runs = 0, shift = -1, derivative_shift = -1;
  std::string prune_select;
  std::vector<int> prune_sizes;
  std::string shadow_integral = "held";
  std::string randomize, dagger_targets;
  std::vector<std::string> estimator_sets, controller_sets;
};

void run(const DemoOptions& o) {
  pipeline::DemoConfig c = o.full        ? pipeline::DemoConfig::full()
                           : o.miniature ? pipeline::DemoConfig::miniature()
                                         : pipeline::DemoConfig{};
  c.out = o.out;
  c.from = pipeline::parse_stage(o.from);
  c.seed = o.seed;
  c.sim_configs = o.sim_configs;
  if (o.runs) c.runs = o.runs;
  if (o.record_minutes > 0) c.record_minutes = o.record_minutes;
  if (o.slow_minutes >= 0) c.slow_minutes = o.slow_minutes;
  if (o.step_pilot_minutes >= 0) c.step_pilot_minutes = o.step_pilot_minutes;
  if (o.dagger_minutes > 0) c.dagger_minutes = o.dagger_minutes;
  if (o.dagger_step_pilot_minutes >= 0) c.dagger_step_pilot_minutes = o.dagger_step_pilot_minutes;
  if (o.estimator_epochs) c.estimator_epochs = o.estimator_epochs;
  if (o.controller_epochs) c.controller_epochs = o.controller_epochs;
  if (o.retrain_epochs) c.retrain_epochs = o.retrain_epochs;
  if (o.seq_len) c.seq_len = o.seq_len;
  if (o.shift >= 0) c.shift = o.shift;
  if (o.derivative_shift >= 0) c.derivative_shift = o.derivative_shift;
  if (o.candidates) c.candidates = o.candidates;
  if (o.selection_runs) c.selection_runs = o.selection_runs;
  c.hold_shadow_integral = o.shadow_integral == "held";
  if (!o.randomize.empty()) c.randomize = o.randomize == "none" ? std::string() : o.randomize;
  if (!o.dagger_targets.empty()) c.dagger_running_targets = o.dagger_targets == "running";
  for (const auto& s : o.estimator_sets) c.estimator_sets.push_back(s);
  for (const auto& s : o.controller_sets) c.controller_sets.push_back(s);
  if (!o.prune_select.empty()) c.prune_selection = snn::parse_prune_selection(o.prune_select);
  if (!o.prune_sizes.empty()) c.prune_sizes = o.prune_sizes;
  std::printf(
      "snnpilot demo (%s): data %.1f + %.1f simulated min, second collection %.1f min; estimator %d "
      "epochs, controllers %d + %d epochs, sequences of %d steps, batch %d; %d step-test runs; from "
      "stage `%s`; work in %s/demo_work, report in %s/report\n",
      o.full        ? "--full, the paper's sizes"
      : o.miniature ? "miniature"
                    : "quick default",
      c.record_minutes, c.record_minutes, c.dagger_minutes, c.estimator_epochs, c.controller_epochs,
      c.retrain_epochs, c.seq_len, c.batch, c.runs, o.from.c_str(), c.out.c_str(), c.out.c_str());
  std::fflush(stdout);
  const auto r = pipeline::run_demo(c);
  if (!r.report_index.empty())
    std::printf("demo: %s; final network %s; targets %s\n", r.report_index.c_str(), r.final_model.c_str(),
                r.targets_met ? "met" : "not met (see the table)");
}

}  // namespace

SNNPILOT_CLI_COMMANDS(90, "demo", [](CLI::App& root) {
  auto o = std::make_shared<DemoOptions>();
  auto* d = root.add_subcommand(
      "demo",
      "the paper's method end to end: record, train, merge, prune, second collection, step tests, report/");
  d->add_flag("--full", o->full, "the paper's data size, sequence length and epochs (hours on 2 cores)");
  d->add_flag("--miniature", o->miniature, "tiny networks and seconds of data (the CI test; seconds)");
  d->add_option("--from", o->from,
                "resume at this stage: record, train, merge, prune, dagger, steptest, report");
  d->add_option("--out", o->out, "folder for demo_work/ and report/ (default: the current one)");
  // Its flights use seed + offsets up to about 1e5 (test seeds + 30000, validation + 50000, ...).
  d->add_option("--seed", o->seed, "seed of every flight and of training")
      ->check(cli::whole_upto(1'000'000'000'000));
  d->add_option("--runs", o->runs, "step-test runs per controller (default 10)")->check(CLI::Range(1, 1000));
  d->add_option("--sim-config", o->sim_configs, "XML overriding simulator parameters; repeatable");
  d->add_option("--record-minutes", o->record_minutes, "simulated minutes per dataset (augmented, clean)");
  d->add_option("--slow-minutes", o->slow_minutes,
                "simulated minutes of a slower-stick recording added to the estimator's data (default 0)");
  d->add_option(
      "--step-pilot-minutes", o->step_pilot_minutes,
      "simulated minutes of the step pilot (stick flicks, then holds of about 1 s), with and without the "
      "disturbances, added to the controllers' data (0: none)");
  d->add_option("--dagger-minutes", o->dagger_minutes, "simulated minutes of the second collection");
  d->add_option("--shadow-integral", o->shadow_integral,
                "the shadow expert's roll/pitch attitude integrals while the SNN flies, in the second "
                "collection and the step tests: held (default) or running (the firmware fork's)")
      ->check(CLI::IsMember({"held", "running"}));
  d->add_option("--dagger-step-pilot-minutes", o->dagger_step_pilot_minutes,
                "simulated minutes of the step pilot in the second collection, the SNN flying (0: none)");
  d->add_option("--randomize", o->randomize,
                "per-flight airframe randomisation of the recordings and the second collection (default: "
                "config/randomize.xml; `none`: the nominal airframe); the step tests fly the nominal one");
  d->add_option("--dagger-targets", o->dagger_targets,
                "the second collection's targets with held shadow integrals: held (the judging shadow's) or "
                "running (a second shadow whose attitude integrals run)")
      ->check(CLI::IsMember({"held", "running"}));
  d->add_option("--estimator-set", o->estimator_sets,
                "override an estimator recipe key (key=value; repeatable)");
  d->add_option("--controller-set", o->controller_sets,
                "override a controller recipe key, every variant and round (key=value; repeatable)");
  d->add_option("--estimator-epochs", o->estimator_epochs, "estimator epochs");
  d->add_option("--controller-epochs", o->controller_epochs, "controller epochs, first round");
  d->add_option("--retrain-epochs", o->retrain_epochs, "controller epochs after the second collection");
  d->add_option("--seq-len", o->seq_len, "training sequence length (steps)");
  d->add_option("--shift", o->shift,
                "target shift of the time-shifted variants (the final one among them), steps of 2 ms "
                "(default " +
                    std::to_string(pipeline::DemoConfig{}.shift) + ")")
      ->check(CLI::Range(0, 50));
  d->add_option("--derivative-shift", o->derivative_shift,
                "shift of the rate PID's D part in the time-shifted variants' targets, steps of 2 ms "
                "(default " +
                    std::to_string(pipeline::DemoConfig{}.derivative_shift) + ")")
      ->check(CLI::Range(0, 50));
  d->add_option("--candidates", o->candidates,
                "round-2 trainings of the final controller (different seeds); the best on validation seeds "
                "ships (1: no selection)")
      ->check(CLI::Range(1, 16));
  d->add_option("--selection-runs", o->selection_runs,
                "validation step-test runs per condition for each candidate")
      ->check(CLI::Range(1, 100));
  d->add_option("--prune-select", o->prune_select,
                "which neurons pruning keeps: refit (default; backward elimination on the refit's residual) "
                "or contribution (the paper's ranking)")
      ->check(CLI::IsMember({"contribution", "refit"}));
  d->add_option("--prune-sizes", o->prune_sizes,
                "the merged network's layers after pruning, at most (est.l1, est.l2, ctrl.l1; smaller ones "
                "stay), e.g. --prune-sizes 150,100,80")
      ->delimiter(',')
      ->expected(3)
      ->check(CLI::Range(1, 100000));
  d->callback([o] {
    if (o->full && o->miniature) throw std::runtime_error("--full and --miniature exclude each other");
    run(*o);
  });
});
