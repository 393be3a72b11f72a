#include "snnpilot/trainer/training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/snn/init.hpp"

namespace snnpilot::trainer {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

snn::NetworkParams initial_params(const TrainConfig& cfg) {
  snn::Rng rng(cfg.seed);
  snn::InitOptions o;
  o.weight_gain = static_cast<float>(cfg.weight_gain);
  o.integrators = cfg.integrators;
  snn::NetworkParams p = snn::init_params(cfg.kind, rng, o);
  const auto& spec = snn::network_spec(cfg.kind);
  bool custom = false;
  for (std::size_t l = 0; l < cfg.layer_sizes.size(); ++l)
    custom = custom || cfg.layer_sizes[l] != p.layers[l].size();
  if (custom) {
    // The same distributions as snn::init_params at other sizes.
    snn::Rng r2(cfg.seed);
    int prev = spec.first_layer_inputs > 0 ? spec.first_layer_inputs : p.n_inputs();
    for (std::size_t l = 0; l < p.layers.size(); ++l) {
      const int n = cfg.layer_sizes[l];
      const int n_int = snn::integrator_count(spec, l, n, cfg.integrators);
      p.layers[l] = snn::init_layer(spec.layers[l], n, prev, n_int, cfg.weight_gain, r2);
      prev = n;
    }
    p.readout.w = snn::kaiming_uniform(p.n_outputs(), prev, cfg.weight_gain, r2);
  }
  for (int k = 0; k < p.n_inputs(); ++k)
    p.input_scale[k] = cfg.columns.input_scales[static_cast<std::size_t>(k)];
  for (int k = 0; k < p.n_outputs(); ++k)
    p.output_scale[k] = cfg.columns.output_scales[static_cast<std::size_t>(k)];
  p.name = cfg.model_name;
  // After the scales (the pairs' weights are for the inputs and outputs as the network scales them), and
  // before the time constants (which go to the neurons that are not integrators).
  if (cfg.filter.pairs_per_axis > 0) snn::add_attitude_filter(p, cfg.filter);
  if (cfg.pid_integral.pairs > 0) snn::add_pid_integral(p, cfg.pid_integral);
  if (cfg.synapse_tau_ms.size() == 2) {
    // σ = exp(−dt/τ) for τ log-spaced from lo to hi over the layer's LIF neurons; raw = logit(σ).
    constexpr double kDtMs = 2.0;
    const double lo = cfg.synapse_tau_ms[0], hi = cfg.synapse_tau_ms[1];
    for (auto& L : p.layers) {
      std::vector<int> lif;
      for (int k = 0; k < L.size(); ++k)
        if (!L.is_integrator(k)) lif.push_back(k);
      for (std::size_t j = 0; j < lif.size(); ++j) {
        const double u = lif.size() > 1 ? double(j) / double(lif.size() - 1) : 0.0;
        const double sigma = std::exp(-kDtMs / (lo * std::pow(hi / lo, u)));
        L.leak_i[lif[j]] = static_cast<float>(std::log(sigma / (1.0 - sigma)));
      }
    }
  }
  p.check();
  return p;
}

std::string adopt_scales_of(const snn::NetworkParams& p, TrainConfig& cfg) {
  std::string note;
  auto adopt = [&](const snn::Vector& have, std::vector<float>& recipe,
                   const std::vector<std::string>& names) {
    for (int k = 0; k < have.size(); ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (i < recipe.size() && recipe[i] != have[k]) {
        note += fmt::format("{}{} {:g} (recipe {:g})", note.empty() ? "" : ", ",
                            i < names.size() ? names[i] : "?", have[k], recipe[i]);
      }
    }
    recipe.assign(have.data(), have.data() + have.size());
  };
  adopt(p.input_scale, cfg.columns.input_scales, cfg.columns.inputs);
  adopt(p.output_scale, cfg.columns.output_scales, cfg.columns.outputs);
  if (!p.name.empty()) cfg.model_name = p.name;
  return note;
}

Training::Training(TrainConfig cfg, FlightSet train, FlightSet validation, snn::NetworkParams initial)
    : cfg_(std::move(cfg)), base_(std::move(initial)) {
  check_fits(base_, "the initial parameters");
  // The recipe's scalings are what the network is trained with, so they are what the blob carries.
  for (int k = 0; k < base_.n_inputs(); ++k)
    base_.input_scale[k] = cfg_.columns.input_scales[static_cast<std::size_t>(k)];
  for (int k = 0; k < base_.n_outputs(); ++k)
    base_.output_scale[k] = cfg_.columns.output_scales[static_cast<std::size_t>(k)];
  base_.name = cfg_.model_name;
  arch_ = architecture_of(base_);
  params_ = tensors_of<float>(base_);
  grad_ = params_.constant_like(0.0f);
  masks_ = default_masks(base_);
  for (const auto& f : cfg_.freeze) freeze(masks_, arch_, f);
  if (cfg_.integrator_epochs > 0 || cfg_.separate_integral_path) {
    // Only the integrator neurons' input rows and readout columns learn (and never what --freeze froze).
    const auto& last = base_.layers.back();
    bool integral = false;
    for (const auto& col : cfg_.columns.subtract) integral = integral || !col.empty();
    if (last.integrator_count() == 0 || !integral)
      throw Error(SourceLocation{cfg_.origin, 0},
                  "integrator_epochs (" + std::to_string(cfg_.integrator_epochs) +
                      ") or integral_path=separate needs integrator neurons " +
                      "in the last layer (this network's `" + last.name + "` has " +
                      std::to_string(last.integrator_count()) + ") and an integral column for an output " +
                      "(integral_columns); set integrators or integrator_epochs=0");
    integrator_masks_ = masks_.constant_like(0.0f);
    for (std::size_t l = 0; l < base_.layers.size(); ++l) {
      const auto& L = base_.layers[l];
      auto& m = integrator_masks_.layers[l];
      const auto& keep = masks_.layers[l];
      for (int k = 0; k < L.size(); ++k) {
        if (!L.is_integrator(k)) continue;
        if (m.w_ff.size()) m.w_ff.row(k) = keep.w_ff.row(k);
        if (m.w_in.size()) m.w_in.row(k) = keep.w_in.row(k);
        if (m.w_rec.size()) m.w_rec.row(k) = keep.w_rec.row(k);
      }
    }
    for (int k = 0; k < last.size(); ++k)
      if (last.is_integrator(k)) integrator_masks_.readout.col(k) = masks_.readout.col(k);
    others_masks_ = masks_;
    for (std::size_t l = 0; l < base_.layers.size(); ++l) {
      const auto& L = base_.layers[l];
      auto& m = others_masks_.layers[l];
      for (int k = 0; k < L.size(); ++k) {
        if (!L.is_integrator(k)) continue;
        if (m.w_ff.size()) m.w_ff.row(k).setZero();
        if (m.w_in.size()) m.w_in.row(k).setZero();
        // Neither their rows nor what the others read from them: a sequence starts the integrators at
        // zero, not at the integral the flight had, so what the others would learn from their spikes in
        // training is not what those spikes carry in flight. The integral path only adds at the readout.
        if (m.w_rec.size()) {
          m.w_rec.row(k).setZero();
          m.w_rec.col(k).setZero();
        }
      }
    }
    for (int k = 0; k < last.size(); ++k)
      if (last.is_integrator(k)) others_masks_.readout.col(k).setZero();
    integrator_loss_ = LossOptions{};
    integrator_loss_.mse_weight = 1.0;
    integrator_loss_.smooth_l1_weight = 0.0;
    integrator_loss_.pearson_weight = 0.0;
    integrator_loss_.skip_steps = cfg_.loss.skip_steps;
  }
  set_data(std::move(train), std::move(validation));
  if (cfg_.integrator_epochs > 0) prepare_integrators();
  lr_scale_ = params_.constant_like(1.0f);
  for (std::size_t l = 0; l < base_.layers.size(); ++l) {
    const auto& L = base_.layers[l];
    auto& t = params_.layers[l];
    auto& r = lr_scale_.layers[l];
    for (int k = 0; k < L.size(); ++k) {
      if (!L.is_integrator(k)) continue;
      for (auto [w, s] : {std::pair{&t.w_ff, &r.w_ff}, {&t.w_in, &r.w_in}, {&t.w_rec, &r.w_rec}}) {
        if (!w->size()) continue;
        const double kaiming_rms = 1.0 / std::sqrt(3.0 * double(w->cols()));  // U(±1/√fan_in)
        // Rows of about Kaiming size (a fresh network) keep the recipe's rate.
        const double ratio = std::sqrt(double(w->row(k).squaredNorm()) / double(w->cols())) / kaiming_rms;
        s->row(k).setConstant(static_cast<float>(ratio < 0.5 ? std::max(ratio, 1e-2) : 1.0));
      }
    }
  }
  engine_ = std::make_unique<BpttEngine<float>>(arch_, cfg_.bptt, cfg_.threads);
  val_engine_ = std::make_unique<BpttEngine<float>>(arch_, cfg_.bptt, cfg_.threads);
  optimizer_ = std::make_unique<Optimizer>(params_, arch_, cfg_.optimizer);
  rng_.seed(cfg_.seed * 0x9E3779B97F4A7C15ull + 1);
  best_ = base_;
  best_loss_ = std::numeric_limits<double>::infinity();
}

Training::~Training() = default;

void Training::check_fits(const snn::NetworkParams& p, const std::string& what) const {
  if (p.kind != cfg_.kind)
    throw Error(SourceLocation{cfg_.origin, 0}, what + " are a " + std::string(snn::to_string(p.kind)) +
                                                    " network but the recipe trains a " +
                                                    std::string(snn::to_string(cfg_.kind)) +
                                                    "; start from a blob of that kind or from scratch");
  p.check();
}

void Training::set_data(FlightSet train, FlightSet validation) {
  auto train_windows = train.windows(cfg_.seq_len, cfg_.train_stride,
                                     train.origin().empty() ? "training data" : train.origin());
  auto val_windows =
      validation.windows(cfg_.seq_len, cfg_.validation_stride,
                         validation.origin().empty() ? "validation data" : validation.origin());
  train_ = std::move(train);
  val_ = std::move(validation);
  train_windows_ = std::move(train_windows);
  val_windows_ = std::move(val_windows);
}

snn::NetworkParams Training::current_params() const {
  snn::NetworkParams p = base_;
  store_tensors(params_, p);
  return p;
}

bool Training::done() const {
  if (epoch_ >= total_epochs()) return true;
  return cfg_.patience > 0 && stale_validations_ >= cfg_.patience;
}

void Training::prepare_integrators() {
  // The integrators' currents over up to 32 training windows spread over the data, w_rec rows zeroed
  // (their current is then the running sum of their feed-forward and direct input alone).
  NetTensors<float> probe = params_;
  for (std::size_t l = 0; l < base_.layers.size(); ++l)
    for (int k = 0; k < base_.layers[l].size(); ++k)
      if (base_.layers[l].is_integrator(k) && probe.layers[l].w_rec.size())
        probe.layers[l].w_rec.row(k).setZero();
  std::vector<Window> sel;
  const std::size_t n = train_windows_.size(), want = std::min<std::size_t>(32, n);
  for (std::size_t j = 0; j < want; ++j) sel.push_back(train_windows_[j * n / want]);
  SequenceBatch<float> batch;
  train_.fill(sel, cfg_.seq_len, batch);
  BpttWorker<float> worker;
  worker.forward(arch_, probe, batch.inputs, cfg_.seq_len, static_cast<int>(sel.size()), cfg_.bptt);
  for (std::size_t l = 0; l < base_.layers.size(); ++l) {
    const auto& L = base_.layers[l];
    auto& t = params_.layers[l];
    std::vector<int> hot;  // integrators that would saturate
    const auto& cur = worker.currents(static_cast<int>(l));
    if (!snn::fixed_integrators(base_, l).empty()) continue;  // the attitude filter is set by hand
    for (int k = 0; k < L.size(); ++k) {
      if (!L.is_integrator(k)) continue;
      const double rms =
          std::sqrt(double(cur.row(k).squaredNorm()) / double(std::max<Eigen::Index>(cur.cols(), 1)));
      if (rms <= 1.0) continue;
      const float g = static_cast<float>(0.5 / rms);
      if (t.w_ff.size()) t.w_ff.row(k) *= g;
      if (t.w_in.size()) t.w_in.row(k) *= g;
      if (t.w_rec.size()) t.w_rec.row(k).setZero();
      hot.push_back(k);
    }
    const std::size_t half = hot.size() / 2;
    for (std::size_t j = 0; j < half; ++j) {
      const int a = hot[j], b = hot[half + j];
      if (t.w_ff.size()) t.w_ff.row(b) = -t.w_ff.row(a);
      if (t.w_in.size()) t.w_in.row(b) = -t.w_in.row(a);
    }
  }
}

const NetTensors<float>& Training::integrator_view(bool others) {
  integrator_params_ = params_;
  const auto& last = base_.layers.back();
  for (int k = 0; k < last.size(); ++k)
    if (last.is_integrator(k) == others) integrator_params_.readout.col(k).setZero();
  return integrator_params_;
}

EpochRecord Training::run_epoch() {
  const auto t0 = Clock::now();
  EpochRecord r;
  const bool integ = in_integrator_phase();
  // The whole network starts its training with fresh optimiser moments (RAdam's warm-up included).
  if (cfg_.integrator_epochs > 0 && epoch_ == cfg_.integrator_epochs)
    optimizer_ = std::make_unique<Optimizer>(params_, arch_, cfg_.optimizer);
  r.integrator_phase = integ;
  r.lr = integ ? cfg_.schedule.lr : cfg_.schedule.at(epoch_ - cfg_.integrator_epochs);
  const LossOptions& loss = integ ? integrator_loss_ : cfg_.loss;
  const bool separate = !integ && cfg_.separate_integral_path;
  const TargetPart part = integ      ? TargetPart::integral
                          : separate ? TargetPart::without_integral
                                     : TargetPart::all;
  const NetTensors<float>& masks = integ ? integrator_masks_ : separate ? others_masks_ : masks_;
  const int B = cfg_.batch;
  const int n = static_cast<int>(train_windows_.size());
  std::vector<Window> sel(static_cast<std::size_t>(B));
  std::vector<int> order(static_cast<std::size_t>(n));
  double loss_sum = 0.0, norm_sum = 0.0, train_s = 0.0;
  for (int k = 0; k < cfg_.batches_per_epoch; ++k) {
    // B distinct windows when there are enough (a partial Fisher–Yates), else with repetition.
    for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
    for (int b = 0; b < B; ++b) {
      int pick;
      if (b < n) {
        const int j = b + static_cast<int>(rng_() % static_cast<std::uint64_t>(n - b));
        std::swap(order[static_cast<std::size_t>(b)], order[static_cast<std::size_t>(j)]);
        pick = order[static_cast<std::size_t>(b)];
      } else {
        pick = static_cast<int>(rng_() % static_cast<std::uint64_t>(n));
      }
      sel[static_cast<std::size_t>(b)] = train_windows_[static_cast<std::size_t>(pick)];
    }
    train_.fill(sel, cfg_.seq_len, batch_, part);
    set_skips(sel, batch_);
    const auto tb = Clock::now();
    const LossValue lv = engine_->loss_and_gradient(integ      ? integrator_view()
                                                    : separate ? integrator_view(true)
                                                               : params_,
                                                    batch_, loss, grad_);
    norm_sum += optimizer_->step(params_, grad_, masks, r.lr, &lr_scale_);
    train_s += std::chrono::duration<double>(Clock::now() - tb).count();
    loss_sum += lv.total(loss);
  }
  ++epoch_;
  r.epoch = epoch_;
  r.train_loss = loss_sum / cfg_.batches_per_epoch;
  r.grad_norm = norm_sum / cfg_.batches_per_epoch;
  r.sample_steps_per_s = double(cfg_.batches_per_epoch) * B * cfg_.seq_len / std::max(train_s, 1e-9);
  if (integ) {
    if (epoch_ % cfg_.validate_every == 0 || epoch_ == cfg_.integrator_epochs) {
      r.validated = true;
      r.validation = validate_part(integrator_view(), TargetPart::integral, integrator_loss_);
    }
  } else if (epoch_ % cfg_.validate_every == 0 || epoch_ >= total_epochs()) {
    r.validated = true;
    r.validation = separate ? validate_part(integrator_view(true), TargetPart::without_integral, cfg_.loss)
                            : validate(params_);
    if (r.validation.loss < best_loss_) {
      r.improved = true;
      best_loss_ = r.validation.loss;
      best_epoch_ = epoch_;
      best_ = current_params();
      stale_validations_ = 0;
    } else {
      ++stale_validations_;
    }
  }
  elapsed_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
  r.elapsed_s = elapsed_s_;
  history_.push_back(r);
  return r;
}

void Training::set_skips(const std::vector<Window>& windows, SequenceBatch<float>& batch) const {
  const int T = cfg_.seq_len;
  const int at_start =
      cfg_.flight_start_skip_steps >= 0 ? cfg_.flight_start_skip_steps : cfg_.loss.skip_steps;
  batch.skip.resize(windows.size());
  for (std::size_t b = 0; b < windows.size(); ++b)
    batch.skip[b] = std::min(windows[b].start == 0 ? at_start : cfg_.loss.skip_steps, T);
}

Validation Training::validate(const NetTensors<float>& params) {
  return validate_part(params, TargetPart::all, cfg_.loss);
}

Validation Training::validate_part(const NetTensors<float>& params, TargetPart part,
                                   const LossOptions& loss_options) {
  Validation v;
  const int n_out = arch_.n_outputs;
  const int T = cfg_.seq_len;
  std::vector<double> se(n_out, 0.0), sy(n_out, 0.0), st(n_out, 0.0), syy(n_out, 0.0), stt(n_out, 0.0),
      syt(n_out, 0.0);
  double count = 0.0, loss = 0.0;
  const std::size_t total = val_windows_.size();
  const std::size_t B = static_cast<std::size_t>(std::max(cfg_.batch, 1));
  std::vector<Window> sel;
  for (std::size_t b0 = 0; b0 < total; b0 += B) {
    sel.assign(val_windows_.begin() + static_cast<std::ptrdiff_t>(b0),
               val_windows_.begin() + static_cast<std::ptrdiff_t>(std::min(total, b0 + B)));
    val_.fill(sel, T, val_batch_, part);
    set_skips(sel, val_batch_);
    const LossValue lv = val_engine_->evaluate(params, val_batch_, loss_options, &val_y_);
    loss += lv.total(loss_options) * double(sel.size()) / double(total);
    v.spike_rate += lv.spike_rate * double(sel.size()) / double(total);
    const int nb = static_cast<int>(sel.size());
    for (int t = 0; t < T; ++t)
      for (int b = 0; b < nb; ++b) {
        if (t < val_batch_.skip[static_cast<std::size_t>(b)]) continue;
        const Eigen::Index c = static_cast<Eigen::Index>(t) * nb + b;
        for (int k = 0; k < n_out; ++k) {
          const double y = val_y_(k, c), g = val_batch_.targets(k, c);
          se[k] += (y - g) * (y - g);
          sy[k] += y, st[k] += g, syy[k] += y * y, stt[k] += g * g, syt[k] += y * g;
        }
        count += 1.0;
      }
  }
  v.loss = loss;
  v.sequences = total;
  for (int k = 0; k < n_out; ++k) {
    const double scale = base_.output_scale[k];
    v.rmse.push_back(std::sqrt(se[k] / std::max(count, 1.0)) / std::fabs(scale));
    const double cov = syt[k] - sy[k] * st[k] / count;
    const double vy = syy[k] - sy[k] * sy[k] / count, vt = stt[k] - st[k] * st[k] / count;
    v.rho.push_back(vy > 0 && vt > 0 ? cov / std::sqrt(vy * vt) : 0.0);
  }
  return v;
}

}  // namespace snnpilot::trainer
