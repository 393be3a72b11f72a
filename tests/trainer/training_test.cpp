// One training run on a task with a known answer reduces the loss; checkpoints resume exactly; a blob
// of another network kind is refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "scratch.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/snn/init.hpp"
#include "snnpilot/trainer/training.hpp"

namespace snnpilot::trainer {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Estimator-shaped flights whose answer is known: pitch(t) = 0.1 · gyro.x(t − 4) (a fixed delay),
// roll(t) = −20 · acc.y(t) (a static gain). Smooth random inputs (sums of sines).
FlightSet delay_task(const TrainConfig& cfg, int flights, int length, std::uint64_t seed) {
  snn::Rng rng(seed);
  FlightSet set(cfg.columns);
  set.set_origin("synthetic");
  const std::vector<std::string> header = {
      "gyro.x", "gyro.y", "gyro.z", "acc.x", "acc.y", "acc.z", "stateEstimate.pitch", "stateEstimate.roll"};
  for (int f = 0; f < flights; ++f) {
    const snn::Matrix x = snn::synthetic_inputs(snn::NetworkKind::estimator, length + 4, rng);
    std::vector<std::vector<double>> rows;
    std::vector<int> lines;
    for (int t = 4; t < length + 4; ++t) {
      std::vector<double> r(8);
      for (int k = 0; k < 6; ++k) r[k] = x(k, t);
      r[6] = 0.1 * x(0, t - 4);
      r[7] = -20.0 * x(4, t);
      rows.push_back(r);
      lines.push_back(t);
    }
    set.add(FlightSet::make_flight("synthetic", header, rows, lines, cfg.columns));
  }
  return set;
}

// The training configuration of the recipe keys and values `kv` (their source: "test", line 0).
TrainConfig config_of(std::initializer_list<std::pair<const char*, const char*>> kv) {
  RawParams raw;
  for (const auto& [k, v] : kv) raw[k] = RawParam{v, {"test", 0}};
  return make_config(raw, "test");
}

TrainConfig small_config() {
  return config_of({
      {"network", "estimator"},
      {"layer_sizes", "24,24"},
      {"integral_removal", "none"},
      {"seq_len", "200"},
      {"train_stride", "50"},
      {"validation_stride", "200"},
      {"skip_steps", "20"},
      {"loss_mse", "1"},
      {"loss_pearson", "0"},
      {"lr", "5e-3"},
      {"optimizer", "adam"},
      {"batch", "8"},
      {"batches_per_epoch", "4"},
      {"epochs", "40"},
      {"threads", "2"},
      {"seed", "3"},
  });
}

// A flight of the delay task whose targets are `bad` (far off anything the network outputs) on
// steps [from, to) of the flight.
FlightSet spoiled_flight(const TrainConfig& cfg, int length, int from, int to) {
  FlightSet set = delay_task(cfg, 1, length, 7);
  Flight f = set.flights()[0];
  f.targets.middleCols(from, to - from).setConstant(50.0f);
  FlightSet out(cfg.columns);
  out.add(std::move(f));
  return out;
}

TEST(Training, FlightStartSequencesSkipTheirOwnStepCount) {
  // GIVEN validation windows of 200 steps at 0 and 200 of one 400-step flight (skip_steps 20)
  TrainConfig cfg = small_config();
  auto loss_with = [&](int flight_start_skip, int from, int to) {
    cfg.flight_start_skip_steps = flight_start_skip;
    Training run(cfg, delay_task(cfg, 1, 400, 1), spoiled_flight(cfg, 400, from, to), initial_params(cfg));
    return run.validate(tensors_of<float>(initial_params(cfg))).loss;
  };
  const double clean = loss_with(-1, 0, 0);
  // WHEN the targets are spoiled on steps 30..150 of the flight (inside the first window)
  // THEN the loss sees it with the common skip, and not when flight-start windows skip 150 steps
  EXPECT_GT(loss_with(-1, 30, 150), 100 * clean);
  EXPECT_NEAR(loss_with(150, 30, 150), loss_with(150, 0, 0), 1e-12);
  // AND a window that does not start the flight keeps the common skip: steps 230..350 still count
  EXPECT_GT(loss_with(150, 230, 350), 100 * clean);
  // AND the first window is scored from step 150 on, not from 20: spoiling 150..160 counts
  EXPECT_GT(loss_with(150, 150, 160), 10 * loss_with(150, 0, 0));
}

TEST(Training, LearnsAFixedDelayAndAGain) {
  // GIVEN a small estimator (24-24) and synthetic flights where the answer is a delay and a gain
  const TrainConfig cfg = small_config();
  Training run(cfg, delay_task(cfg, 3, 1200, 1), delay_task(cfg, 1, 800, 2), initial_params(cfg));
  const double before = run.validate(tensors_of<float>(initial_params(cfg))).loss;
  // WHEN it trains for 40 epochs of 4 batches
  EpochRecord last;
  while (!run.done()) last = run.run_epoch();
  // THEN the best validation loss is below a fifth of the untrained network's
  EXPECT_LT(run.best_loss(), 0.2 * before) << "before " << before;
  EXPECT_EQ(run.history().size(), 40u);
  EXPECT_GT(last.sample_steps_per_s, 0.0);
  // AND the best parameters are a valid blob of the same kind that the runtime runs
  EXPECT_NO_THROW(snn::CompiledNetwork::compile(run.best_params()));
  EXPECT_EQ(run.best_params().kind, snn::NetworkKind::estimator);
}

TEST(Training, CheckpointResumesExactly) {
  // GIVEN a run checkpointed after 3 epochs, then continued for 2 more
  TrainConfig cfg = small_config();
  cfg.epochs = 5;
  const auto path = (snnpilot::test::scratch_root() / "ckpt").string();
  Training a(cfg, delay_task(cfg, 2, 600, 1), delay_task(cfg, 1, 400, 2), initial_params(cfg));
  for (int k = 0; k < 3; ++k) a.run_epoch();
  a.save_checkpoint(path);
  while (!a.done()) a.run_epoch();
  // WHEN a fresh run resumes from the checkpoint and finishes
  Training b(cfg, delay_task(cfg, 2, 600, 1), delay_task(cfg, 1, 400, 2), initial_params(cfg));
  b.load_checkpoint(path);
  EXPECT_EQ(b.epoch(), 3);
  while (!b.done()) b.run_epoch();
  // THEN it ends with the same parameters, bit for bit, and the same history length
  const auto pa = a.current_params(), pb = b.current_params();
  EXPECT_EQ(pa.readout.w, pb.readout.w);
  EXPECT_EQ(pa.layers[1].w_rec, pb.layers[1].w_rec);
  EXPECT_EQ(b.history().size(), 5u);
  EXPECT_EQ(a.best_loss(), b.best_loss());
  std::remove(path.c_str());
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Training, RefusesInitialParametersOfAnotherKind) {
  // GIVEN an estimator recipe and controller parameters
  const TrainConfig cfg = small_config();
  snn::Rng rng(1);
  const snn::NetworkParams ctrl = snn::init_params(snn::NetworkKind::controller, rng);
  // WHEN training is set up THEN it stops with an error naming both kinds
  EXPECT_THAT([&] { Training run(cfg, delay_task(cfg, 1, 400, 1), delay_task(cfg, 1, 400, 2), ctrl); },
              ThrowsMessage<Error>(AllOf(HasSubstr("controller network"), HasSubstr("trains a estimator"))));
}

TEST(Training, FrozenTensorsDoNotChange) {
  // GIVEN a recipe freezing every recurrent matrix and the first layer's leaks
  TrainConfig cfg = small_config();
  cfg.epochs = 2;
  cfg.freeze = {"w_rec", "est.l1.leak_i"};
  const snn::NetworkParams init = initial_params(cfg);
  Training run(cfg, delay_task(cfg, 2, 600, 1), delay_task(cfg, 1, 400, 2), init);
  while (!run.done()) run.run_epoch();
  // THEN those tensors are as initialised and the others moved
  const auto p = run.current_params();
  EXPECT_EQ(p.layers[1].w_rec, init.layers[1].w_rec);
  EXPECT_EQ(p.layers[0].leak_i, init.layers[0].leak_i);
  EXPECT_NE(p.layers[0].leak_v, init.layers[0].leak_v);
  EXPECT_NE(p.readout.w, init.readout.w);
}

// Controller-shaped flights whose rate-PID integral is known: outI(t) = 5 · Σ_{u ≤ t} controller.roll(u)
// (a slowly switching level, like a persistent rate error), output = 100 · gyro.x + outI. The other inputs
// are noise.
FlightSet integral_task(const TrainConfig& cfg, int flights, int length, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> level(-8.0, 8.0);
  FlightSet set(cfg.columns);
  set.set_origin("synthetic");
  std::vector<std::string> header = cfg.columns.inputs;
  for (const auto& o : cfg.columns.outputs) header.push_back(o);
  for (const auto& c : cfg.columns.subtract) header.push_back(c);
  for (int f = 0; f < flights; ++f) {
    std::vector<std::vector<double>> rows;
    std::vector<int> lines;
    double e = level(rng), integral = 0.0;
    for (int t = 0; t < length; ++t) {
      if (t % 150 == 0) e = level(rng);
      std::vector<double> r(header.size(), 0.0);
      r[0] = e;
      for (std::size_t k = 1; k < 8; ++k) r[k] = 5.0 * noise(rng);
      integral += 5.0 * e;
      r[8] = 100.0 * r[3] + integral;  // pid_rate.roll_output
      r[11] = integral;                // pid_rate.roll_outI
      rows.push_back(r);
      lines.push_back(t + 2);
    }
    set.add(FlightSet::make_flight("synthetic", header, rows, lines, cfg.columns));
  }
  return set;
}

TrainConfig integrator_config() {
  return config_of({
      {"network", "controller"},
      {"layer_sizes", "24"},
      {"integrators", "6"},
      {"integral_removal", "initial"},
      {"integrator_epochs", "30"},
      {"seq_len", "300"},
      {"train_stride", "50"},
      {"validation_stride", "300"},
      {"skip_steps", "10"},
      {"loss_pearson", "0"},
      {"lr", "1e-2"},
      {"optimizer", "adam"},
      {"batch", "8"},
      {"batches_per_epoch", "4"},
      {"epochs", "3"},
      {"threads", "2"},
      {"seed", "5"},
  });
}

TEST(Training, TheIntegratorPhaseTrainsOnlyTheIntegratorsOnTheIntegralThenEverything) {
  // GIVEN a 24-neuron controller with 6 integrator neurons (the last 6) and flights whose integral is known
  const TrainConfig cfg = integrator_config();
  const snn::NetworkParams init = initial_params(cfg);
  Training run(cfg, integral_task(cfg, 4, 1500, 1), integral_task(cfg, 2, 900, 2), init);
  EXPECT_EQ(run.total_epochs(), 33);
  // THEN before any epoch the integrators' rows are scaled into range (Kaiming rows would saturate them),
  // in ± pairs, with no recurrent input; the LIF neurons' rows are untouched
  {
    const snn::NetworkParams p0 = run.current_params();
    const auto& W = p0.layers[0].w_ff;
    std::vector<int> scaled;
    for (int k = 18; k < 24; ++k) {
      if (W.row(k) == init.layers[0].w_ff.row(k)) continue;  // in range already: untouched
      scaled.push_back(k);
      EXPECT_TRUE(p0.layers[0].w_rec.row(k).isZero()) << k;
    }
    ASSERT_GE(scaled.size(), 4u);  // Kaiming rows integrate this task's inputs far out of [0, 1]
    const std::size_t half = scaled.size() / 2;
    for (std::size_t j = 0; j < half; ++j) {
      const int a = scaled[j], b = scaled[half + j];
      EXPECT_EQ(W.row(b), (-W.row(a)).eval()) << a << " " << b;
      EXPECT_LT(W.row(a).norm(), 0.5f * init.layers[0].w_ff.row(a).norm()) << a;
    }
    EXPECT_EQ(W.topRows(18), init.layers[0].w_ff.topRows(18));
  }
  // WHEN the 30 integrator epochs run
  std::vector<double> phase_loss;
  while (run.in_integrator_phase()) {
    const EpochRecord r = run.run_epoch();
    EXPECT_TRUE(r.integrator_phase);
    EXPECT_FALSE(r.improved);
    if (r.validated) phase_loss.push_back(r.validation.loss);
  }
  ASSERT_EQ(run.epoch(), 30);
  // THEN the integral alone was learned: its validation MSE fell to below half the first epoch's
  ASSERT_GE(phase_loss.size(), 2u);
  EXPECT_LT(phase_loss.back(), 0.5 * phase_loss.front()) << "first " << phase_loss.front();
  // AND only the integrator neurons' input rows and readout columns moved; no best model was kept
  const snn::NetworkParams p = run.current_params();
  const auto& L = p.layers[0];
  const auto& L0 = init.layers[0];
  EXPECT_EQ(L.leak_i, L0.leak_i);
  EXPECT_EQ(L.leak_v, L0.leak_v);
  EXPECT_EQ(L.threshold, L0.threshold);
  EXPECT_EQ(L.w_ff.topRows(18), L0.w_ff.topRows(18));
  EXPECT_EQ(L.w_rec.topRows(18), L0.w_rec.topRows(18));
  EXPECT_EQ(p.readout.w.leftCols(18), init.readout.w.leftCols(18));
  EXPECT_NE(L.w_ff.bottomRows(6), L0.w_ff.bottomRows(6));
  EXPECT_NE(p.readout.w.rightCols(6), init.readout.w.rightCols(6));
  EXPECT_EQ(run.best_epoch(), 0);
  // WHEN the whole network then trains its 3 epochs
  while (!run.done()) EXPECT_FALSE(run.run_epoch().integrator_phase);
  // THEN the LIF neurons' weights and leaks move too, the integrators' leaks and threshold never, and the
  // best model comes from those epochs
  const snn::NetworkParams q = run.current_params();
  EXPECT_NE(q.layers[0].w_ff.topRows(18), L0.w_ff.topRows(18));
  EXPECT_NE(q.readout.w.leftCols(18), init.readout.w.leftCols(18));
  EXPECT_NE(q.layers[0].leak_i.head(18), L0.leak_i.head(18));
  EXPECT_EQ(q.layers[0].leak_i.tail(6), L0.leak_i.tail(6));
  EXPECT_EQ(q.layers[0].threshold.tail(6), L0.threshold.tail(6));
  EXPECT_GT(run.best_epoch(), 30);
  EXPECT_EQ(run.history().size(), 33u);
}

TEST(Training, TheSeparatePathKeepsTheIntegratorsAndTrainsTheRestWithoutTheIntegral) {
  // GIVEN the integrator recipe with integral_path=separate
  TrainConfig cfg = integrator_config();
  cfg.separate_integral_path = true;
  Training run(cfg, integral_task(cfg, 4, 1500, 1), integral_task(cfg, 2, 900, 2), initial_params(cfg));
  while (run.in_integrator_phase()) run.run_epoch();
  const snn::NetworkParams after_phase = run.current_params();
  // WHEN the other neurons train
  while (!run.done()) run.run_epoch();
  // THEN the integrators' rows and readout columns are as the phase left them, the rest moved
  const snn::NetworkParams q = run.current_params();
  EXPECT_EQ(q.layers[0].w_ff.bottomRows(6), after_phase.layers[0].w_ff.bottomRows(6));
  EXPECT_EQ(q.readout.w.rightCols(6), after_phase.readout.w.rightCols(6));
  EXPECT_NE(q.layers[0].w_ff.topRows(18), after_phase.layers[0].w_ff.topRows(18));
  EXPECT_NE(q.readout.w.leftCols(18), after_phase.readout.w.leftCols(18));
  // AND the best model comes from those epochs
  EXPECT_GT(run.best_epoch(), 30);
}

TEST(Training, TheIntegratorPhaseNeedsIntegratorsAndTheSequenceStartRemoval) {
  // GIVEN the integrator recipe with the integral removed at every step
  TrainConfig cfg = integrator_config();
  RawParams raw;
  auto put = [&](const std::string& k, const std::string& v) { raw[k] = RawParam{v, {"r.xml", 7}}; };
  put("network", "controller");
  put("integral_removal", "full");
  put("integrator_epochs", "5");
  // WHEN the recipe is read THEN it is refused, naming the key that fixes it
  EXPECT_THAT([&] { make_config(raw, "r.xml"); },
              ThrowsMessage<Error>(AllOf(HasSubstr("integral_removal=initial"), HasSubstr("r.xml"))));
  // AND so does the separate path
  raw.erase("integrator_epochs");
  put("integral_path", "separate");
  EXPECT_THAT([&] { make_config(raw, "r.xml"); },
              ThrowsMessage<Error>(HasSubstr("integral_removal=initial")));
  // AND a network without integrator neurons is refused when training is set up
  cfg.integrators = 0;
  EXPECT_THAT(
      [&] {
        Training run(cfg, integral_task(cfg, 1, 600, 1), integral_task(cfg, 1, 600, 2), initial_params(cfg));
      },
      ThrowsMessage<Error>(HasSubstr("needs integrator neurons")));
}

TEST(Training, FineTuningKeepsTheNetworksOwnScalesAndSaysWhichDifferedFromTheRecipe) {
  // GIVEN a network trained with a gyro.x scale of 0.2 and a roll output scale of 0.04, and a recipe
  // that says 0.01 and 0.05 (as the online recipe does for a network trained with estimator.xml)
  TrainConfig cfg = small_config();
  snn::NetworkParams p = initial_params(cfg);
  p.input_scale[0] = 0.2f;
  p.output_scale[1] = 0.04f;
  p.name = "first_round";
  cfg.columns.input_scales[0] = 0.01f;
  cfg.columns.output_scales[1] = 0.05f;
  // WHEN the recipe adopts the network's scales
  const std::string note = adopt_scales_of(p, cfg);
  // THEN the note names both with both values, and the data and the trained blob use the network's
  EXPECT_THAT(note, HasSubstr("gyro.x 0.2 (recipe 0.01)"));
  EXPECT_THAT(note, HasSubstr("stateEstimate.roll 0.04 (recipe 0.05)"));
  EXPECT_EQ(cfg.columns.input_scales[0], 0.2f);
  EXPECT_EQ(cfg.columns.output_scales[1], 0.04f);
  EXPECT_EQ(cfg.model_name, "first_round");
  cfg.epochs = 1;
  Training run(cfg, delay_task(cfg, 1, 400, 1), delay_task(cfg, 1, 400, 2), p);
  while (!run.done()) run.run_epoch();
  const snn::NetworkParams out = run.best_params();
  EXPECT_EQ(out.input_scale[0], 0.2f);
  EXPECT_EQ(out.output_scale[1], 0.04f);
  EXPECT_EQ(out.name, "first_round");
  // AND a network whose scales are the recipe's gives no note
  EXPECT_EQ(adopt_scales_of(out, cfg), "");
}

}  // namespace
}  // namespace snnpilot::trainer
