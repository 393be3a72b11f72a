// The integration task of the paper's "Integrator" subsection: fixed-parameter integrator neurons against
// the same neurons with every parameter free (integrator_task.hpp).
#include "snnpilot/pipeline/integrator_task.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/flight/svg_plot.hpp"
#include "snnpilot/snn/init.hpp"
#include "snnpilot/trainer/engine.hpp"
#include "snnpilot/trainer/optim.hpp"

namespace snnpilot::pipeline {

using namespace snnpilot::trainer;

namespace {

void require(bool ok, const std::string& option, const std::string& range, double value) {
  if (ok) return;
  throw Error(fmt::format("{} is {:g}; it must be {}", option, value, range));
}

// Copies sequences `idx` of a data set (layout t·count + b) into a batch (layout t·B + j).
void gather(const IntegratorData& d, const std::vector<int>& idx, SequenceBatch<float>& b) {
  const int B = static_cast<int>(idx.size());
  b.steps = d.steps;
  b.batch = B;
  b.inputs.resize(d.inputs.rows(), static_cast<Eigen::Index>(d.steps) * B);
  b.targets.resize(d.targets.rows(), static_cast<Eigen::Index>(d.steps) * B);
  for (int t = 0; t < d.steps; ++t)
    for (int j = 0; j < B; ++j) {
      const Eigen::Index from = static_cast<Eigen::Index>(t) * d.count + idx[static_cast<std::size_t>(j)];
      const Eigen::Index to = static_cast<Eigen::Index>(t) * B + j;
      b.inputs.col(to) = d.inputs.col(from);
      b.targets.col(to) = d.targets.col(from);
    }
}

// One layer of N neurons reading the inputs, a linear readout: the same weights for both variants, only
// the integrator flags differ. Rows 2k and 2k+1 of the input projection are opposite (± pairs: an
// integrator only counts positive input); Kaiming-uniform bounds as snn::init_params. Raw leaks σ⁻¹(leak)
// and raw thresholds 1 for every neuron (integrators ignore them: the runtime fixes them to 1).
snn::NetworkParams task_network(const IntegratorTaskOptions& o, std::uint64_t seed, bool integrators) {
  snn::Rng rng(seed);
  const int n = o.neurons, c = o.channels;
  snn::NetworkParams p;
  p.kind = snn::NetworkKind::controller;  // not used: the trainer takes the architecture, not the kind
  p.name = "integrator_task";
  p.input_scale = snn::Vector::Ones(c);
  p.output_scale = snn::Vector::Ones(c);
  snn::LifLayerParams l;
  l.name = "int.l1";
  l.w_ff.resize(n, c);
  const double bound_in = 1.0 / std::sqrt(double(c));
  for (int k = 0; k + 1 < n; k += 2)
    for (int j = 0; j < c; ++j) {
      const float w = static_cast<float>(rng.uniform(-bound_in, bound_in));
      l.w_ff(k, j) = w;
      l.w_ff(k + 1, j) = -w;
    }
  const float raw_leak = static_cast<float>(std::log(o.free_leak / (1.0 - o.free_leak)));
  l.leak_i = snn::Vector::Constant(n, raw_leak);
  l.leak_v = snn::Vector::Constant(n, raw_leak);
  l.threshold = snn::Vector::Constant(n, 1.0f);
  l.integrator = snn::Vector::Constant(n, integrators ? 1.0f : 0.0f);
  p.layers.push_back(std::move(l));
  p.readout.w.resize(c, n);
  const double bound_out = 1.0 / std::sqrt(double(n));
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < c; ++k) p.readout.w(k, j) = static_cast<float>(rng.uniform(-bound_out, bound_out));
  return p;
}

struct Stats {
  double mean = 0, min = 0, max = 0;
};
Stats stats_of(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= double(v.size());
  return s;
}

std::string format_table(const IntegratorTaskResult& r) {
  const IntegratorTaskOptions& o = r.options;
  std::string t = fmt::format(
      "integrator task: {} channels, {} steps, {} neurons; {} epochs x {} batches x {} sequences (RAdam, lr "
      "{:g}); {} seeds; validation {} sequences, target variance {:.4g}\n",
      o.channels, o.steps, o.neurons, o.epochs, o.batches_per_epoch, o.batch, o.lr, o.seeds,
      o.validation_sequences, r.target_variance);
  t += fmt::format(
      "validation MSE: final and best epoch, mean [min-max] over seeds; reach: first epoch with MSE <= "
      "{:.4g} "
      "(R^2 >= {:.2f}), mean [min-max]\n",
      r.reach_level, 1.0 - o.reach_fraction);
  t += fmt::format("{:<7} {:<9} {:<28} {:<28} {}\n", "variant", "initial", "final", "best", "reach");
  for (const auto& s : r.summary) {
    const std::string fin = fmt::format("{:.4g} [{:.4g}-{:.4g}]", s.final_mean, s.final_min, s.final_max);
    const std::string best = fmt::format("{:.4g} [{:.4g}-{:.4g}]", s.best_mean, s.best_min, s.best_max);
    const std::string reach = s.reached == 0 ? fmt::format("never (0/{} seeds)", o.seeds)
                                             : fmt::format("{:.1f} [{}-{}] ({}/{} seeds)", s.reach_mean,
                                                           s.reach_min, s.reach_max, s.reached, o.seeds);
    t += fmt::format("{:<7} {:<9.4g} {:<28} {:<28} {}\n", s.variant, s.initial_mean, fin, best, reach);
  }
  return t;
}

void write_csv(const std::string& path, const IntegratorTaskResult& r) {
  std::ostringstream f;
  f << "epoch,variant,seed,val_mse\n";
  for (int e = 0; e <= r.options.epochs; ++e)
    for (const auto& run : r.runs) {
      const double v = e == 0 ? run.initial_mse : run.val_mse[static_cast<std::size_t>(e - 1)];
      f << e << "," << run.variant << "," << run.seed << "," << fmt::format("{:.9g}", v) << "\n";
    }
  files::write_file_atomically(path, f.str());
}

void write_svg(const std::string& path, const IntegratorTaskResult& r) {
  const char* colors[] = {"#1f77b4", "#d62728"};
  std::vector<flight::Series> series;
  for (std::size_t v = 0; v < r.summary.size(); ++v) {
    const std::string& name = r.summary[v].variant;
    flight::Series mean;
    mean.label = name == "fixed" ? "fixed: integrator leaks and threshold fixed (mean over seeds)"
                                 : "free: every neuron parameter trained (mean over seeds)";
    mean.color = colors[v % 2];
    mean.width = 2.5;
    std::vector<double> sum(static_cast<std::size_t>(r.options.epochs) + 1, 0.0);
    int n = 0;
    for (const auto& run : r.runs) {
      if (run.variant != name) continue;
      flight::Series s;
      s.color = colors[v % 2];
      s.width = 1.0;
      s.opacity = 0.35;
      for (int e = 0; e <= r.options.epochs; ++e) {
        const double y = e == 0 ? run.initial_mse : run.val_mse[static_cast<std::size_t>(e - 1)];
        s.x.push_back(e);
        s.y.push_back(y);
        sum[static_cast<std::size_t>(e)] += y;
      }
      ++n;
      series.push_back(std::move(s));
    }
    for (int e = 0; e <= r.options.epochs; ++e) {
      mean.x.push_back(e);
      mean.y.push_back(n ? sum[static_cast<std::size_t>(e)] / n : 0.0);
    }
    series.push_back(std::move(mean));
  }
  flight::Series reach;
  reach.label = "R^2 = " + std::to_string(1.0 - r.options.reach_fraction).substr(0, 4) + " level";
  reach.color = "#555555";
  reach.width = 1.0;
  reach.dashed = true;
  reach.x = {0.0, double(r.options.epochs)};
  reach.y = {r.reach_level, r.reach_level};
  series.push_back(std::move(reach));
  flight::PlotOptions po;
  po.title =
      fmt::format("Integration task: {} neurons, {} channels, {}-step sequences, {} seeds (thin: each seed)",
                  r.options.neurons, r.options.channels, r.options.steps, r.options.seeds);
  po.x_label = "epoch";
  po.y_label = "validation MSE";
  po.log_y = true;
  flight::write_svg_line_plot(path, series, po);
}

}  // namespace

void check_options(const IntegratorTaskOptions& o) {
  require(o.epochs >= 1 && o.epochs <= 100000, "--epochs", "in [1, 100000]", o.epochs);
  require(o.seeds >= 1 && o.seeds <= 1000, "--seeds", "in [1, 1000]", o.seeds);
  require(o.neurons >= 2 && o.neurons <= 10000 && o.neurons % 2 == 0, "--neurons",
          "even (± pairs: an integrator counts positive input only) and in [2, 10000]", o.neurons);
  require(o.steps >= 10 && o.steps <= 100000, "--steps", "in [10, 100000]", o.steps);
  require(o.channels >= 1 && o.channels <= 64, "channels", "in [1, 64]", o.channels);
  require(o.train_sequences >= 1, "train_sequences", "at least 1", o.train_sequences);
  require(o.validation_sequences >= 1, "validation_sequences", "at least 1", o.validation_sequences);
  require(o.batch >= 1 && o.batch <= o.train_sequences, "batch", "in [1, train_sequences]", o.batch);
  require(o.batches_per_epoch >= 1, "batches_per_epoch", "at least 1", o.batches_per_epoch);
  require(o.lr > 0 && o.lr <= 10, "lr", "in (0, 10]", o.lr);
  require(o.free_leak > 0 && o.free_leak < 1, "free_leak", "in (0, 1) (σ of the raw leak)", o.free_leak);
  require(o.noise >= 0 && o.noise <= 10, "noise", "in [0, 10]", o.noise);
  require(o.hold_fraction >= 0 && o.hold_fraction <= 1, "hold_fraction", "in [0, 1]", o.hold_fraction);
  require(o.reach_fraction > 0 && o.reach_fraction < 1, "reach_fraction", "in (0, 1)", o.reach_fraction);
  require(o.threads >= 1 && o.threads <= 256, "threads", "in [1, 256]", o.threads);
  if (!o.out.empty() && std::filesystem::exists(o.out) && !std::filesystem::is_directory(o.out))
    throw Error("--out `" + o.out +
                "` is a file; give a folder (integrator_task.csv and .svg are written into it)");
}

IntegratorData integrator_task_data(int channels, int steps, int count, double noise, double hold_fraction,
                                    std::uint64_t seed) {
  // Per sequence and channel, segments of random length (steps/10 … steps/3) of a constant level chosen
  // so the running integral heads for a random point in ±0.8 by the segment's end (from wherever the
  // noise left it), plus white noise. The target is the exact running integral (sum) of the input as the
  // network receives it, so it stays within ±1: a persistent, slowly varying, zero-mean signal whose
  // integral must be held over the whole sequence.
  snn::Rng rng(seed);
  IntegratorData d;
  d.steps = steps;
  d.count = count;
  d.inputs.resize(channels, static_cast<Eigen::Index>(steps) * count);
  d.targets.resize(channels, static_cast<Eigen::Index>(steps) * count);
  const double typical = 4.0 / steps;  // ±0.8 reached in steps/5 steps
  const int min_len = std::max(1, steps / 10), max_len = std::max(min_len, steps / 3);
  for (int b = 0; b < count; ++b)
    for (int c = 0; c < channels; ++c) {
      double sum = 0.0;
      int t = 0;
      while (t < steps) {
        const int len = min_len + static_cast<int>(rng.uniform() * (max_len - min_len + 1));
        const bool hold = rng.uniform() < hold_fraction;
        const double level = hold ? 0.0 : (rng.uniform(-0.8, 0.8) - sum) / len;
        for (int k = 0; k < len && t < steps; ++k, ++t) {
          const float u = static_cast<float>(level + noise * typical * rng.normal());
          sum += u;
          const Eigen::Index col = static_cast<Eigen::Index>(t) * count + b;
          d.inputs(c, col) = u;
          d.targets(c, col) = static_cast<float>(sum);
        }
      }
    }
  return d;
}

IntegratorTaskResult run_integrator_task(const IntegratorTaskOptions& o) {
  check_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  IntegratorTaskResult res;
  res.options = o;
  res.options.on_epoch = nullptr;
  const IntegratorData train =
      integrator_task_data(o.channels, o.steps, o.train_sequences, o.noise, o.hold_fraction, o.data_seed);
  const IntegratorData val = integrator_task_data(o.channels, o.steps, o.validation_sequences, o.noise,
                                                  o.hold_fraction, o.data_seed + 1);
  {
    const double mean = val.targets.mean();
    res.target_variance = (val.targets.array() - static_cast<float>(mean)).square().mean();
  }
  res.reach_level = o.reach_fraction * res.target_variance;
  std::vector<int> all(static_cast<std::size_t>(o.validation_sequences));
  for (int k = 0; k < o.validation_sequences; ++k) all[static_cast<std::size_t>(k)] = k;
  SequenceBatch<float> val_batch, batch;
  gather(val, all, val_batch);
  LossOptions loss;
  loss.mse_weight = 1.0;
  loss.pearson_weight = 0.0;
  loss.skip_steps = 0;
  OptimizerOptions oo;
  oo.kind = OptimizerKind::radam;
  oo.clip_norm = o.clip_norm;

  for (int seed = 1; seed <= o.seeds; ++seed) {
    for (const bool fixed : {true, false}) {
      IntegratorRun run;
      run.variant = fixed ? "fixed" : "free";
      run.seed = seed;
      const snn::NetworkParams p = task_network(o, static_cast<std::uint64_t>(seed), fixed);
      const Architecture arch = architecture_of(p);
      NetTensors<float> params = tensors_of<float>(p);
      NetTensors<float> grad = params.constant_like(0.0f);
      const NetTensors<float> masks = default_masks(p);  // fixed: integrator leaks and θ frozen
      run.initial = params;
      BpttEngine<float> engine(arch, BpttOptions{}, o.threads);
      BpttEngine<float> val_engine(arch, BpttOptions{}, o.threads);
      Optimizer opt(params, arch, oo);
      run.initial_mse = val_engine.evaluate(params, val_batch, loss).mse;
      // The batch order depends on the seed only: both variants see the same batches.
      std::mt19937_64 order(static_cast<std::uint64_t>(seed) * 0x9E3779B97F4A7C15ull);
      std::vector<int> idx(static_cast<std::size_t>(o.batch));
      for (int e = 1; e <= o.epochs; ++e) {
        for (int k = 0; k < o.batches_per_epoch; ++k) {
          for (auto& i : idx) i = static_cast<int>(order() % static_cast<std::uint64_t>(o.train_sequences));
          gather(train, idx, batch);
          engine.loss_and_gradient(params, batch, loss, grad);
          opt.step(params, grad, masks, o.lr);
        }
        const double v = val_engine.evaluate(params, val_batch, loss).mse;
        run.val_mse.push_back(v);
        if (run.reach_epoch == 0 && v <= res.reach_level) run.reach_epoch = e;
        if (o.on_epoch) o.on_epoch(run.variant, seed, e, v);
      }
      run.trained = params;
      res.runs.push_back(std::move(run));
    }
  }

  for (const char* name : {"fixed", "free"}) {
    IntegratorVariantSummary s;
    s.variant = name;
    std::vector<double> fin, best, init, reach;
    for (const auto& r : res.runs) {
      if (r.variant != name) continue;
      fin.push_back(r.val_mse.back());
      best.push_back(*std::min_element(r.val_mse.begin(), r.val_mse.end()));
      init.push_back(r.initial_mse);
      if (r.reach_epoch > 0) reach.push_back(r.reach_epoch);
    }
    const Stats f = stats_of(fin), b = stats_of(best), r = stats_of(reach);
    s.final_mean = f.mean, s.final_min = f.min, s.final_max = f.max;
    s.best_mean = b.mean, s.best_min = b.min, s.best_max = b.max;
    s.initial_mean = stats_of(init).mean;
    s.reached = static_cast<int>(reach.size());
    s.reach_mean = r.mean, s.reach_min = static_cast<int>(r.min), s.reach_max = static_cast<int>(r.max);
    res.summary.push_back(s);
  }
  res.table = format_table(res);
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    res.csv = (std::filesystem::path(o.out) / "integrator_task.csv").string();
    res.svg = (std::filesystem::path(o.out) / "integrator_task.svg").string();
    write_csv(res.csv, res);
    write_svg(res.svg, res);
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace snnpilot::pipeline
