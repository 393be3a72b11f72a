// snnpilot robustness: a network and the PID through the attitude step test under each condition (the
// nominal airframe, perturbed airframes, a gyro bias, a constant torque; pipeline/robustness.hpp):
// RMSE and its ratio to the PID's, crashes, fallback engagements, plateau error per hold.
//
//   snnpilot robustness --model M.snnw [--controller snn|split --estimator E] [--runs 10] [--seed 30001]
//                       [--condition NAME=FILE.xml]... [--markdown F.md] [--json F.json]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "cli.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/pipeline/robustness.hpp"

namespace {

using namespace snnpilot;

struct RobustnessCli {
  std::string controller = "snn", model, estimator;
  int runs = 10;
  std::uint64_t seed = 30001;
  std::vector<std::string> conditions;
  std::string markdown, json, shadow_integral = "held";
  int prime_steps = snn::kTakeoffPrimeSteps;
};

void run(const RobustnessCli& c) {
  auto network = pipeline::make_controller({c.controller, c.model, c.estimator, c.prime_steps});
  pipeline::RobustnessOptions o;
  o.runs = c.runs;
  o.base_seed = c.seed;
  o.hold_shadow_integral = c.shadow_integral == "held";
  if (!c.conditions.empty()) {
    o.conditions.clear();
    for (const auto& s : c.conditions) o.conditions.push_back(pipeline::parse_condition(s));
  }
  const auto rows = pipeline::run_robustness(*network, c.model, o);
  pipeline::TorqueStepOptions to = pipeline::torque_step_options();
  to.sim.seed = c.seed;
  to.hold_shadow_integral = o.hold_shadow_integral;
  const auto steps = pipeline::run_torque_steps(*network, c.model, to, c.runs);
  const std::string md =
      pipeline::robustness_markdown(rows, o.conditions) + "\n" + pipeline::torque_step_markdown(steps, to);
  std::printf("\n%s", md.c_str());
  if (!c.markdown.empty()) files::write_file_atomically(c.markdown, md);
  if (!c.json.empty()) {
    auto j = pipeline::robustness_json(rows);
    j.set("torque_step", pipeline::torque_step_json(steps));
    j.write(c.json);
  }
}

}  // namespace

SNNPILOT_CLI_COMMANDS(56, "robustness", [](CLI::App& root) {
  auto c = std::make_shared<RobustnessCli>();
  auto* s = root.add_subcommand(
      "robustness",
      "a network and the PID through the attitude step test on the nominal airframe, perturbed airframes, "
      "a gyro bias and a constant torque (config/airframes/): RMSE ratio, crashes, fallback, plateau error");
  s->add_option("--controller", c->controller, "snn (a merged network) or split (estimator + controller)")
      ->check(CLI::IsMember({"snn", "split"}))
      ->capture_default_str();
  s->add_option("--model", c->model, "the merged network, or the controller network for split")->required();
  s->add_option("--estimator", c->estimator, "split: the estimator network, or `expert` (the filter)");
  cli::add_prime_steps_option(s, c->prime_steps);
  s->add_option("--runs", c->runs, "runs per condition and controller")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  s->add_option("--seed", c->seed,
                "run k of every condition flies seed SEED + k (the demo's test seeds: 30001)")
      ->check(cli::whole_upto(cli::kMaxVersionOrSeed))
      ->capture_default_str();
  s->add_option("--condition", c->conditions,
                "NAME=FILE.xml[,FILE2.xml] sim-config overrides; repeatable; replaces the default list "
                "(nominal, heavy, light, gyro_bias, offset)");
  s->add_option("--shadow-integral", c->shadow_integral, "held or running (the fallback rule; see steptest)")
      ->check(CLI::IsMember({"held", "running"}))
      ->capture_default_str();
  s->add_option("--markdown", c->markdown, "also write the table to this file");
  s->add_option("--json", c->json, "also write the figures to this JSON file");
  s->callback([c] {
    try {
      run(*c);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "robustness: error: %s\n", e.what());
      snnpilot::cli::set_exit_code(2);
    }
  });
});
