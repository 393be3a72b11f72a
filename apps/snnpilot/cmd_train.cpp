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
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/trainer/training.hpp"

namespace {

using namespace snnpilot;
using namespace snnpilot::trainer;

struct TrainOptions {
  std::string recipe;
  std::string data = "data";
  std::string out;
  std::vector<std::string> sets;
  std::string init;
  bool resume = false;
  std::string checkpoint;
  std::string curve;
  std::string plot;
  std::string json;
  bool quiet = false;
  bool list_keys = false;
};

std::string stem_of(const std::string& out) {
  const std::filesystem::path p(out);
  return (p.parent_path() / p.stem()).string();
}

std::string duration(double s) {
  char b[32];
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  return b;
}

void save_blob_atomically(const std::string& path, const snn::NetworkParams& p) {
  const std::string tmp = path + ".tmp";
  snn::save_blob_file(tmp, p);
  std::filesystem::rename(tmp, path);
}

void write_plot(const std::string& path, const std::vector<EpochRecord>& h, const std::string& title) {
  flight::Series train, val;
  train.label = "train loss";
  val.label = "validation loss";
  train.color = "#1f77b4";
  val.color = "#d62728";
  for (const auto& r : h) {
    train.x.push_back(r.epoch);
    train.y.push_back(r.train_loss);
    if (r.validated) {
      val.x.push_back(r.epoch);
      val.y.push_back(r.validation.loss);
    }
  }
  flight::PlotOptions o;
  o.title = title;
  o.x_label = "epoch";
  o.y_label = "loss";
  o.log_y = true;
  flight::write_svg_line_plot(path, {train, val}, o);
}

void run_train(const TrainOptions& o) {
  if (o.list_keys) {
    std::cout << describe_recipe_keys();
    return;
  }
  if (o.recipe.empty() || o.out.empty()) throw Error("train: --recipe and --out are required");
  TrainConfig cfg = load_recipe(o.recipe, o.sets);
  const std::string train_dir = (std::filesystem::path(o.data) / cfg.train_folder).string();
  const std::string val_dir = (std::filesystem::path(o.data) / cfg.validation_folder).string();
  FlightSet train = FlightSet::load(train_dir, cfg.columns);
  FlightSet val = FlightSet::load(val_dir, cfg.columns);
  const std::string ckpt = o.checkpoint.empty() ? o.out + ".ckpt" : o.checkpoint;
  snn::NetworkParams initial;
  if (!o.init.empty()) {
    initial = snn::load_blob_file(o.init);
    if (initial.kind != cfg.kind)
      throw Error(SourceLocation{o.init, 0}, "holds a " + std::string(snn::to_string(initial.kind)) +
                                                 " network but the recipe (" + o.recipe + ") trains a " +
                                                 std::string(snn::to_string(cfg.kind)));
  } else {
    initial = initial_params(cfg);
  }
  const std::size_t train_samples = train.samples(), val_samples = val.samples();
  Training run(cfg, std::move(train), std::move(val), std::move(initial));
  if (o.resume) {
    if (!std::filesystem::exists(ckpt))
      throw Error(SourceLocation{ckpt, 0},
                  "--resume: no checkpoint here (train without --resume to start afresh)");
    run.load_checkpoint(ckpt);
    std::printf("train: resumed %s at epoch %d (best validation loss %.6g at epoch %d)\n", ckpt.c_str(),
                run.epoch(), run.best_loss(), run.best_epoch());
  }
  const std::string curve = o.curve.empty() ? stem_of(o.out) + ".loss.csv" : o.curve;
  const std::string plot = o.plot.empty() ? stem_of(o.out) + ".loss.svg" : o.plot;
  const auto& outputs = cfg.columns.outputs;
  std::printf(
      "train: %s network, %zu parameters; %zu training sequences (%zu samples), %zu validation (%zu "
      "samples)\n",
      std::string(snn::to_string(cfg.kind)).c_str(), tensors_of<float>(run.best_params()).size(),
      run.train_sequences(), train_samples, run.validation_sequences(), val_samples);
  std::printf("train: %d epochs × %d batches × %d sequences × %d steps, %d threads, recipe %s\n", cfg.epochs,
              cfg.batches_per_epoch, cfg.batch, cfg.seq_len, cfg.threads, o.recipe.c_str());
  std::fflush(stdout);
  const int start_epoch = run.epoch();
  const double start_elapsed = run.history().empty() ? 0.0 : run.history().back().elapsed_s;
  double sps_sum = 0.0;
  int sps_n = 0;
  while (!run.done()) {
    const EpochRecord r = run.run_epoch();
    sps_sum += r.sample_steps_per_s;
    ++sps_n;
    if (r.improved) save_blob_atomically(o.out, run.best_params());
    if (r.epoch % cfg.checkpoint_every == 0 || run.done()) run.save_checkpoint(ckpt);
    if (!o.quiet) {
      const double per_epoch = (r.elapsed_s - start_elapsed) / double(r.epoch - start_epoch);
      std::string line;
      char b[256];
      std::snprintf(b, sizeof b, "epoch %4d/%d  train %.5f", r.epoch, cfg.epochs, r.train_loss);
      line += b;
      if (r.validated) {
        std::snprintf(b, sizeof b, "  val %.5f%s  rmse", r.validation.loss, r.improved ? " *" : "  ");
        line += b;
        for (double x : r.validation.rmse) std::snprintf(b, sizeof b, " %.3g", x), line += b;
        line += "  rho";
        for (double x : r.validation.rho) std::snprintf(b, sizeof b, " %.3f", x), line += b;
      }
      std::snprintf(b, sizeof b, "  %.1fk sample-steps/s  %s  ETA %s", r.sample_steps_per_s / 1e3,
                    duration(r.elapsed_s).c_str(), duration(per_epoch * (cfg.epochs - r.epoch)).c_str());
      line += b;
      std::puts(line.c_str());
      std::fflush(stdout);
    }
    if (r.epoch % 10 == 0) write_history_csv(curve, run.history(), outputs);
  }
  write_history_csv(curve, run.history(), outputs);
  write_plot(plot, run.history(), std::string(snn::to_string(cfg.kind)) + " training (" + o.recipe + ")");
  // The best epoch's validation figures.
  const EpochRecord* best = nullptr;
  for (const auto& r : run.history())
    if (r.epoch == run.best_epoch()) best = &r;
  const double total_s = run.history().empty() ? 0.0 : run.history().back().elapsed_s;
  std::printf(
      "train: best validation loss %.6g at epoch %d of %d, %s of training, %.1fk sample-steps/s mean\n",
      run.best_loss(), run.best_epoch(), run.epoch(), duration(total_s).c_str(),
      sps_n ? sps_sum / sps_n / 1e3 : 0.0);
  if (best) {
    for (std::size_t k = 0; k < outputs.size(); ++k)
      std::printf("  %-24s validation RMSE %.4g %s, Pearson %.4f\n", outputs[k].c_str(),
                  best->validation.rmse[k], snn::network_spec(cfg.kind).outputs[k].unit.c_str(),
                  best->validation.rho[k]);
  }
  std::printf("  model %s, checkpoint %s, loss curve %s, plot %s\n", o.out.c_str(), ckpt.c_str(),
              curve.c_str(), plot.c_str());
  if (!o.json.empty()) {
    flight::JsonObject j;
    j.set("command", "train").set("network", std::string(snn::to_string(cfg.kind))).set("recipe", o.recipe);
    j.set("data", o.data).set("out", o.out).set("epochs", run.epoch()).set("best_epoch", run.best_epoch());
    j.set("best_val_loss", run.best_loss()).set("train_time_s", total_s);
    j.set("sample_steps_per_s", sps_n ? sps_sum / sps_n : 0.0).set("threads", cfg.threads);
    j.set("train_sequences", static_cast<long long>(run.train_sequences()));
    j.set("validation_sequences", static_cast<long long>(run.validation_sequences()));
    if (best) {
      flight::JsonObject rm, rh;
      for (std::size_t k = 0; k < outputs.size(); ++k) {
        rm.set(outputs[k], best->validation.rmse[k]);
        rh.set(outputs[k], best->validation.rho[k]);
      }
      j.set("val_rmse", rm).set("val_pearson", rh);
    }
    j.write(o.json);
  }
}

SNNPILOT_CLI_COMMANDS(50, "train", [](CLI::App& root) {
  auto o = std::make_shared<TrainOptions>();
  auto* c =
      root.add_subcommand("train", "train a network by BPTT from a recipe and a dataset (trainer/README.md)");
  c->add_option("--recipe", o->recipe, "recipe XML (trainer/recipes/estimator.xml, controller.xml)");
  c->add_option("--data", o->data, "dataset folder with Train/ and Validation/ flight CSVs");
  c->add_option("--out", o->out, "the best model (.snnw), rewritten whenever validation improves");
  c->add_option("--set", o->sets, "override a recipe key: --set epochs=50 (repeatable)");
  c->add_option("--init", o->init, "start from this blob instead of a fresh network (same kind)");
  c->add_flag("--resume", o->resume, "continue from the checkpoint (<out>.ckpt or --checkpoint)");
  c->add_option("--checkpoint", o->checkpoint, "checkpoint file (default <out>.ckpt)");
  c->add_option("--curve", o->curve, "loss curve CSV (default <out stem>.loss.csv)");
  c->add_option("--plot", o->plot, "loss curve SVG (default <out stem>.loss.svg)");
  c->add_option("--json", o->json, "write the final figures to this JSON file");
  c->add_flag("--quiet", o->quiet, "no per-epoch line");
  c->add_flag("--list-keys", o->list_keys, "print every recipe key with unit, range and meaning, and exit");
  c->callback([o] {
    try {
      run_train(*o);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "train: error: %s\n", e.what());
      snnpilot::cli::set_exit_code(2);
    }
  });
});

}  // namespace
