// The integration task (pipeline/integrator_task.hpp): its data, what each variant trains, that the fixed
// integrators learn the integral, the CSV and SVG it writes, and `snnpilot integrator-task`'s refusals.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/pipeline/integrator_task.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace snnpilot;
using pipeline::IntegratorTaskOptions;

namespace {

using snnpilot::test::run_cli;
using RunResult = snnpilot::test::CliResult;

using pipeline::testing::fresh_dir;

IntegratorTaskOptions tiny() {
  return {.epochs = 3,
          .seeds = 1,
          .neurons = 4,
          .steps = 60,
          .train_sequences = 32,
          .validation_sequences = 8,
          .batch = 8,
          .batches_per_epoch = 2,
          .threads = 1};
}

bool same_bits(const trainer::Vec<float>& a, const trainer::Vec<float>& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index k = 0; k < a.size(); ++k)
    if (std::memcmp(&a[k], &b[k], sizeof(float)) != 0) return false;
  return true;
}

}  // namespace

TEST(IntegratorTask, TargetsAreTheRunningIntegralWithinOneAndTheSeedFixesTheData) {
  // GIVEN the task's data for a seed
  const auto d = pipeline::integrator_task_data(2, 200, 5, 0.3, 0.5, 7);
  ASSERT_EQ(d.inputs.rows(), 2);
  ASSERT_EQ(d.inputs.cols(), 200 * 5);
  // THEN every target is the sum of the inputs so far in its sequence (layout t·count + b), within ±1
  for (int b = 0; b < 5; ++b)
    for (int c = 0; c < 2; ++c) {
      double sum = 0;
      for (int t = 0; t < 200; ++t) {
        sum += d.inputs(c, t * 5 + b);
        EXPECT_NEAR(d.targets(c, t * 5 + b), sum, 1e-5);
        EXPECT_LE(std::abs(d.targets(c, t * 5 + b)), 1.0f);
      }
    }
  // AND the integral moves: it is not a constant
  EXPECT_GT(d.targets.cwiseAbs().maxCoeff(), 0.3f);
  // AND the same seed gives the same data, another seed other data
  EXPECT_EQ(d.inputs, pipeline::integrator_task_data(2, 200, 5, 0.3, 0.5, 7).inputs);
  EXPECT_NE(d.inputs, pipeline::integrator_task_data(2, 200, 5, 0.3, 0.5, 8).inputs);
}

TEST(IntegratorTask, FixedKeepsIntegratorLeaksAndThresholdBitForBitFreeTrainsThem) {
  // GIVEN a tiny configuration
  const auto r = pipeline::run_integrator_task(tiny());
  ASSERT_EQ(r.runs.size(), 2u);
  const auto& fixed = r.runs[0];
  const auto& free = r.runs[1];
  ASSERT_EQ(fixed.variant, "fixed");
  ASSERT_EQ(free.variant, "free");
  // THEN both variants start from the same weights
  EXPECT_EQ(fixed.initial.layers[0].w_ff, free.initial.layers[0].w_ff);
  EXPECT_EQ(fixed.initial.readout, free.initial.readout);
  // AND the fixed variant's leaks and thresholds are bit-unchanged, its weights trained
  const auto& fi = fixed.initial.layers[0];
  const auto& ft = fixed.trained.layers[0];
  EXPECT_TRUE(same_bits(fi.leak_i, ft.leak_i));
  EXPECT_TRUE(same_bits(fi.leak_v, ft.leak_v));
  EXPECT_TRUE(same_bits(fi.threshold, ft.threshold));
  EXPECT_NE(fi.w_ff, ft.w_ff);
  EXPECT_NE(fixed.initial.readout, fixed.trained.readout);
  // AND the free variant's leaks and thresholds changed
  const auto& pi = free.initial.layers[0];
  const auto& pt = free.trained.layers[0];
  EXPECT_NE(pi.leak_i, pt.leak_i);
  EXPECT_NE(pi.leak_v, pt.leak_v);
  EXPECT_NE(pi.threshold, pt.threshold);
  EXPECT_NE(pi.w_ff, pt.w_ff);
  // AND one validation MSE per epoch, finite
  for (const auto& run : r.runs) {
    ASSERT_EQ(run.val_mse.size(), 3u);
    for (double v : run.val_mse) EXPECT_TRUE(std::isfinite(v));
  }
}

TEST(IntegratorTask, FixedIntegratorsLearnTheIntegral) {
  // GIVEN a small but real configuration
  const IntegratorTaskOptions o{.epochs = 60,
                                .seeds = 1,
                                .steps = 100,
                                .train_sequences = 64,
                                .validation_sequences = 16,
                                .lr = 0.02,
                                .threads = 1};
  // WHEN trained
  const auto r = pipeline::run_integrator_task(o);
  const auto& fixed = r.runs[0];
  // THEN the untrained network is far from the integral and the trained one below a fifth of its loss
  EXPECT_GT(fixed.initial_mse, 0.5 * r.target_variance);
  EXPECT_LT(fixed.val_mse.back(), fixed.initial_mse / 5) << r.table;
  EXPECT_LT(r.summary[0].best_mean, fixed.initial_mse / 5) << r.table;
}

TEST(IntegratorTask, WritesOneCsvRowPerEpochVariantAndSeedAndTheSvg) {
  // GIVEN a tiny configuration with two seeds and an output folder that does not exist yet
  const fs::path dir = fresh_dir("integrator_task") / "out";
  IntegratorTaskOptions o = tiny();
  o.seeds = 2;
  o.out = dir.string();
  // WHEN run
  const auto r = pipeline::run_integrator_task(o);
  // THEN the CSV has the header and (epochs + 1) × 2 variants × 2 seeds rows (epoch 0: before training)
  ASSERT_EQ(r.csv, (dir / "integrator_task.csv").string());
  std::ifstream f(r.csv);
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  EXPECT_EQ(line, "epoch,variant,seed,val_mse");
  int rows = 0, fixed_rows = 0;
  while (std::getline(f, line)) {
    ++rows;
    std::stringstream s(line);
    std::string epoch, variant, seed, mse;
    ASSERT_TRUE(std::getline(s, epoch, ',') && std::getline(s, variant, ',') && std::getline(s, seed, ',') &&
                std::getline(s, mse))
        << line;
    EXPECT_TRUE(variant == "fixed" || variant == "free") << line;
    EXPECT_TRUE(seed == "1" || seed == "2") << line;
    EXPECT_TRUE(std::isfinite(std::stod(mse))) << line;
    const int e = std::stoi(epoch);
    EXPECT_TRUE(e >= 0 && e <= 3) << line;
    fixed_rows += variant == "fixed";
  }
  EXPECT_EQ(rows, 4 * 2 * 2);
  EXPECT_EQ(fixed_rows, 4 * 2);
  // AND the SVG is a plot with both variants in its legend
  std::ifstream g(r.svg);
  std::stringstream svg;
  svg << g.rdbuf();
  EXPECT_NE(svg.str().find("<svg"), std::string::npos);
  EXPECT_NE(svg.str().find("fixed"), std::string::npos);
  EXPECT_NE(svg.str().find("free"), std::string::npos);
  // AND the table names both variants
  EXPECT_NE(r.table.find("fixed"), std::string::npos);
  EXPECT_NE(r.table.find("free"), std::string::npos);
}

TEST(IntegratorTask, RefusesBadOptionsNamingThem) {
  IntegratorTaskOptions o = tiny();
  o.neurons = 5;
  try {
    pipeline::run_integrator_task(o);
    FAIL() << "odd neuron count accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--neurons"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("even"), std::string::npos) << e.what();
  }
  o = tiny();
  o.epochs = 0;
  EXPECT_THROW(pipeline::run_integrator_task(o), Error);
}

TEST(IntegratorTaskCommand, RefusesBadOptionsWithAClearMessage) {
  const fs::path dir = fresh_dir("integrator_task_cli");
  const std::string out = " --out " + (dir / "o").string();
  // --epochs 0, --neurons -1, an odd --neurons: a non-zero exit naming the option
  RunResult r = run_cli("integrator-task --epochs 0" + out);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--epochs"), std::string::npos) << r.out;
  r = run_cli("integrator-task --neurons -1" + out);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--neurons"), std::string::npos) << r.out;
  r = run_cli("integrator-task --neurons 7" + out);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("even"), std::string::npos) << r.out;
  // AND --out naming an existing file is refused, the file left as it was
  const fs::path file = dir / "taken.txt";
  std::ofstream(file) << "keep me\n";
  r = run_cli("integrator-task --epochs 1 --out " + file.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("is a file"), std::string::npos) << r.out;
  std::ifstream f(file);
  std::string kept;
  std::getline(f, kept);
  EXPECT_EQ(kept, "keep me");
  // AND without --out it says it is required; --help explains the options
  r = run_cli("integrator-task --epochs 1");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
  r = run_cli("integrator-task --help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--out", "--epochs", "--seeds", "--neurons", "--steps", "fixed"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt << "\n" << r.out;
}
