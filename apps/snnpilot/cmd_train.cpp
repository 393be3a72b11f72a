// snnpilot train: BPTT training of a network from a recipe and a dataset folder (trainer/README.md).
//
//   snnpilot train --recipe trainer/recipes/controller.xml --data data/ --out controller.snnw
//
// One progress line per epoch; the best model by validation loss is written to --out whenever it
// improves; a resumable checkpoint (<out>.ckpt) every checkpoint_every epochs and at the end; the loss
// curve as CSV and SVG; --json with the final figures.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/flight/json.hpp"
#include "snnpilot/flight/svg_plot.hpp"
#include "snnpilot/pipeline/learn.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/trainer/training.hpp"

namespace {

using namespace snnpilot;
using namespace snnpilot::trainer;

struct TrainOptions {
  pipeline::TrainJob job;
  bool list_keys = false;
};

void run_train(const TrainOptions& o) {
  if (o.list_keys) {
    std::cout << describe_recipe_keys();
    return;
  }
  pipeline::train_network(o.job);
}

SNNPILOT_CLI_COMMANDS(50, "train", [](CLI::App& root) {
  auto o = std::make_shared<TrainOptions>();
  auto* c =
      root.add_subcommand("train", "train a network by BPTT from a recipe and a dataset (trainer/README.md)");
  o->job.data.clear();
  c->add_option("--recipe", o->job.recipe, "recipe XML (trainer/recipes/estimator.xml, controller.xml)");
  c->add_option("--data", o->job.data,
                "dataset folder with Train/ and Validation/ flight CSVs; repeat to train on the union "
                "(default data)");
  c->add_option("--out", o->job.out, "the best model (.snnw), rewritten whenever validation improves");
  c->add_option("--set", o->job.sets, "override a recipe key: --set epochs=50 (repeatable)");
  c->add_option("--init", o->job.init, "start from this blob instead of a fresh network (same kind)");
  c->add_flag("--resume", o->job.resume, "continue from the checkpoint (<out>.ckpt or --checkpoint)");
  c->add_option("--checkpoint", o->job.checkpoint, "checkpoint file (default <out>.ckpt)");
  c->add_option("--curve", o->job.curve, "loss curve CSV (default <out stem>.loss.csv)");
  c->add_option("--plot", o->job.plot, "loss curve SVG (default <out stem>.loss.svg)");
  c->add_option("--json", o->job.json, "write the final figures to this JSON file");
  c->add_flag("--quiet", o->job.quiet, "no per-epoch line");
  c->add_flag("--list-keys", o->list_keys, "print every recipe key with unit, range and meaning, and exit");
  c->callback([o] {
    if (o->job.data.empty()) o->job.data = {"data"};
    try {
      run_train(*o);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "train: error: %s\n", e.what());
      snnpilot::cli::set_exit_code(2);
    }
  });
});

}  // namespace

// snnpilot relabel: the dataset with its attitude columns replaced by an estimator network's output, so a
// controller can be trained on the attitude the merged network will feed it.
SNNPILOT_CLI_COMMANDS(51, "relabel", [](CLI::App& root) {
  auto est = std::make_shared<std::string>();
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto* c = root.add_subcommand(
      "relabel",
      "copy a dataset with stateEstimate.roll/pitch replaced by an estimator network's open-loop output");
  c->add_option("--estimator", *est, "estimator network (.snnw)")->required();
  c->add_option("--data", *in, "dataset folder (Train/, Validation/, Test/)")->required();
  c->add_option("--out", *out, "new dataset folder")->required();
  c->callback([=] {
    cli::refuse_overwrite("--out", *out, {{"--data", *in}, {"--estimator", *est}});
    const auto r = pipeline::relabel_estimates(*est, *in, *out);
    std::printf(
        "relabel: %d flights, %llu rows -> %s; network vs complementary filter RMSE roll %.2f deg, pitch "
        "%.2f deg\n",
        r.flights, static_cast<unsigned long long>(r.rows), out->c_str(), r.rmse_roll_deg, r.rmse_pitch_deg);
  });
});
