// One training run on a task with a known answer reduces the loss; checkpoints resume exactly; a blob
// of another network kind is refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "snnpilot/common/error.hpp"
#include "snnpilot/snn/init.hpp"
#include "snnpilot/trainer/training.hpp"

namespace snnpilot::trainer {
namespace {

using ::testing::HasSubstr;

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

TrainConfig small_config() {
  RawParams raw;
  auto put = [&](const std::string& k, const std::string& v) { raw[k] = RawParam{v, {"test", 0}}; };
  put("network", "estimator");
  put("layer_sizes", "24,24");
  put("integral_removal", "none");
  put("seq_len", "200");
  put("train_stride", "50");
  put("validation_stride", "200");
  put("skip_steps", "20");
  put("loss_mse", "1");
  put("loss_pearson", "0");
  put("lr", "5e-3");
  put("optimizer", "adam");
  put("batch", "8");
  put("batches_per_epoch", "4");
  put("epochs", "40");
  put("threads", "2");
  put("seed", "3");
  return make_config(raw, "test");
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
  const auto path =
      (std::filesystem::temp_directory_path() / ("snnpilot_ckpt_" + std::to_string(::getpid()))).string();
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
  try {
    Training run(cfg, delay_task(cfg, 1, 400, 1), delay_task(cfg, 1, 400, 2), ctrl);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("controller network"));
    EXPECT_THAT(e.what(), HasSubstr("trains a estimator"));
  }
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

}  // namespace
}  // namespace snnpilot::trainer
