// Datasets from flight CSVs (columns, scaling, target shift, integral removal, windows) and recipes,
// including every "does not fit" error: each names the file and what is wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "scratch.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/trainer/recipe.hpp"
#include "snnpilot/trainer/training.hpp"

namespace snnpilot::trainer {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// An empty folder for the running test (tests/common/scratch.hpp).
struct TempDir {
  fs::path path =
      snnpilot::test::scratch_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
};

// A controller-style log at 500 Hz: columns timestamp, a, b, out, outI; row r: timestamp = 2r ms, a = r,
// b = 2r, out = 10r, outI = r.
void write_csv(const fs::path& p, int rows, bool nan_row = false) {
  fs::create_directories(p.parent_path());
  std::ofstream f(p);
  f << "timestamp,a,b,out,outI\n";
  for (int r = 0; r < rows; ++r) {
    if (nan_row && r == 3)
      f << 2 * r << ",1,nan,3,4\n";
    else
      f << 2 * r << "," << r << "," << 2 * r << "," << 10 * r << "," << r << "\n";
  }
}

ColumnRecipe small_recipe() {
  ColumnRecipe r;
  r.inputs = {"a", "b"};
  r.input_scales = {1.0f, 0.5f};
  r.outputs = {"out"};
  r.output_scales = {0.1f};
  r.subtract = {"outI"};
  r.integral = IntegralRemoval::full;
  r.target_shift = 2;
  r.origin = "test recipe";
  return r;
}

TEST(Data, ColumnsScalingShiftAndIntegralRemoval) {
  // GIVEN a flight of 20 rows and a recipe with target shift 2 and the integral removed at every step
  TempDir d;
  write_csv(d.path / "Train" / "f0.csv", 20);
  const FlightSet s = FlightSet::load((d.path / "Train").string(), small_recipe());
  ASSERT_EQ(s.flights().size(), 1u);
  const Flight& f = s.flights()[0];
  // THEN the aligned length is 20 − 2, inputs are scaled, targets are (out − outI)(t + 2) × 0.1
  EXPECT_EQ(f.length(), 18);
  EXPECT_FLOAT_EQ(f.inputs(0, 5), 5.0f);
  EXPECT_FLOAT_EQ(f.inputs(1, 5), 5.0f);  // 2·5 × 0.5
  EXPECT_FLOAT_EQ(f.targets(0, 5), 0.1f * (70.0f - 7.0f));
  // WHEN windows of 8 steps every 5 samples are cut THEN they start at 0, 5, 10
  const auto w = s.windows(8, 5, "Train");
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[2].start, 10);
  // AND a batch holds step t of sequence b at column t·B + b
  SequenceBatch<float> b;
  s.fill(w, 8, b);
  EXPECT_EQ(b.inputs.cols(), 24);
  EXPECT_FLOAT_EQ(b.inputs(0, 3 * 3 + 2), 13.0f);  // sequence 2 starts at 10, step 3
}

TEST(Data, DerivativeTermsAreTakenAtTheirOwnShift) {
  // GIVEN a flight of 20 rows (out = 10·r, its term a = r) and a target shift of 4, with `a` named as a
  // derivative term at shift 1, and the integral removed at every step
  TempDir d;
  write_csv(d.path / "Train" / "f0.csv", 20);
  ColumnRecipe r = small_recipe();
  r.target_shift = 4;
  r.derivative = {"2 * a"};
  r.derivative_shift = 1;
  const FlightSet s = FlightSet::load((d.path / "Train").string(), r);
  const Flight& f = s.flights()[0];
  // THEN target(t) = (out − outI)(t + 4) − 2·a(t + 4) + 2·a(t + 1), scaled by 0.1: at t = 5,
  // (90 − 9) − 18 + 12 = 75
  EXPECT_EQ(f.length(), 16);
  EXPECT_FLOAT_EQ(f.targets(0, 5), 0.1f * 75.0f);
  // AND a derivative shift beyond the target shift shortens the flight by the larger one
  r.derivative_shift = 6;
  r.target_shift = 0;
  const FlightSet s6 = FlightSet::load((d.path / "Train").string(), r);
  EXPECT_EQ(s6.flights()[0].length(), 14);
  EXPECT_FLOAT_EQ(s6.flights()[0].targets(0, 5), 0.1f * ((50.0f - 5.0f) - 10.0f + 22.0f));
  // AND a derivative term naming no column of the file is refused with the file and the column
  r.derivative = {"nope"};
  try {
    FlightSet::load((d.path / "Train").string(), r);
    FAIL() << "a missing derivative column was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("f0.csv"), std::string::npos) << e.what();
  }
}

TEST(Data, InitialIntegralRemovalSubtractsTheSequenceStart) {
  // GIVEN the paper's variant: the integral's value at the first step of each sequence is subtracted
  TempDir d;
  write_csv(d.path / "f0.csv", 20);
  ColumnRecipe r = small_recipe();
  r.integral = IntegralRemoval::initial;
  r.target_shift = 0;
  const FlightSet s = FlightSet::load(d.path.string(), r);
  SequenceBatch<float> b;
  s.fill({{0, 4}}, 5, b);
  // THEN target(step 2 of the window at 4) = (out(6) − outI(4)) × 0.1
  EXPECT_FLOAT_EQ(b.targets(0, 2), 0.1f * (60.0f - 4.0f));
}

TEST(Data, AnIntegralCanBeASumOfWeightedColumns) {
  // GIVEN the integral of output 0 written as outI + 2.5 · b (the rate PID's integral plus the attitude
  // PID's times the rate loop's kp, as the controller recipes write it)
  TempDir d;
  write_csv(d.path / "f0.csv", 20);
  ColumnRecipe r = small_recipe();
  r.subtract = {"outI + 2.5 * b"};
  r.target_shift = 0;
  const FlightSet full = FlightSet::load(d.path.string(), r);
  // THEN the integral removed at every step is the sum: out(6) − (outI(6) + 2.5 · b(6))
  EXPECT_FLOAT_EQ(full.flights()[0].targets(0, 6), 0.1f * (60.0f - (6.0f + 2.5f * 12.0f)));
  // AND with the sequence-start removal the integral part alone is its change since the window's start
  r.integral = IntegralRemoval::initial;
  const FlightSet init = FlightSet::load(d.path.string(), r);
  SequenceBatch<float> b;
  init.fill({{0, 4}}, 5, b, TargetPart::integral);
  EXPECT_FLOAT_EQ(b.targets(0, 2), 0.1f * ((6.0f + 2.5f * 12.0f) - (4.0f + 2.5f * 8.0f)));
  EXPECT_FLOAT_EQ(b.targets(0, 0), 0.0f);
  // AND the integral part alone is refused without the sequence-start removal
  r.integral = IntegralRemoval::full;
  EXPECT_THROW(FlightSet::load(d.path.string(), r).fill({{0, 4}}, 5, b, TargetPart::integral), Error);
  // AND malformed sums are refused, naming the term
  EXPECT_EQ(parse_integral("").size(), 0u);
  EXPECT_EQ(parse_integral(" a + -3e2*b ").size(), 2u);
  EXPECT_DOUBLE_EQ(parse_integral("a + -3e2*b")[1].gain, -300.0);
  for (const char* bad : {"a +", "x * b", "2 * ", "a b", "+ a"}) {
    try {
      parse_integral(bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("integral"), std::string::npos) << e.what();
    }
  }
}

TEST(Data, ErrorsNameTheFileAndTheProblem) {
  TempDir d;
  // GIVEN a missing folder THEN the error names it
  EXPECT_THAT([&] { FlightSet::load((d.path / "nope").string(), small_recipe()); },
              ThrowsMessage<Error>(AllOf(HasSubstr("nope"), HasSubstr("no such folder"))));
  // GIVEN a recipe column the file lacks THEN the error names the file, the column and the recipe
  write_csv(d.path / "A" / "f0.csv", 20);
  ColumnRecipe r = small_recipe();
  r.inputs[1] = "gyro.q";
  EXPECT_THAT([&] { FlightSet::load((d.path / "A").string(), r); },
              ThrowsMessage<Error>(
                  AllOf(HasSubstr("f0.csv:1"), HasSubstr("no column `gyro.q`"), HasSubstr("test recipe"))));
  // GIVEN a NaN in the data THEN the error names file, line and column
  write_csv(d.path / "B" / "f0.csv", 20, true);
  EXPECT_THAT([&] { FlightSet::load((d.path / "B").string(), small_recipe()); },
              ThrowsMessage<Error>(AllOf(HasSubstr("f0.csv:5"), HasSubstr("b"))));
  // GIVEN flights too short for one sequence THEN the error says how many samples are needed
  const FlightSet s = FlightSet::load((d.path / "A").string(), small_recipe());
  EXPECT_THAT([&] { s.windows(30, 5, (d.path / "A").string()); },
              ThrowsMessage<Error>(AllOf(HasSubstr("too few samples for one sequence"),
                                         HasSubstr("has 20 samples"), HasSubstr("= 32"))));
  // GIVEN an empty folder THEN it says there are no logs
  fs::create_directories(d.path / "C");
  EXPECT_THROW(FlightSet::load((d.path / "C").string(), small_recipe()), Error);
}

TEST(Recipe, DerivativeColumnsNeedOneWellFormedEntryPerOutput) {
  const std::string recipe = std::string(SNNPILOT_SOURCE_DIR) + "/trainer/recipes/controller_shifted.xml";
  // WHEN the controller's three outputs get two entries, or a term that is not `[gain *] column`
  // THEN the recipe is refused, naming the key and what it needs
  for (const char* bad : {"derivative_columns=pid_rate.roll_outD, pid_rate.pitch_outD",
                          "derivative_columns=pid_rate.roll_outD, x * pid_rate.pitch_outD, c"}) {
    EXPECT_THAT([&] { load_recipe(recipe, {bad}); }, ThrowsMessage<Error>(HasSubstr("derivative_columns")))
        << bad;
  }
  // AND an empty value turns the derivative terms off
  EXPECT_TRUE(load_recipe(recipe, {"derivative_columns="}).columns.derivative.empty());
}

TEST(Recipe, RepositoryRecipesLoadWithReferenceValues) {
  // GIVEN the repository's recipes
  const std::string dir = std::string(SNNPILOT_SOURCE_DIR) + "/trainer/recipes/";
  const TrainConfig e = load_recipe(dir + "estimator.xml");
  const TrainConfig c = load_recipe(dir + "controller.xml");
  const TrainConfig cs = load_recipe(dir + "controller_shifted.xml");
  // THEN they carry docs/method.md §2: scalings, shift, loss, integral removal, integrators
  EXPECT_EQ(e.kind, snn::NetworkKind::estimator);
  EXPECT_FLOAT_EQ(e.columns.input_scales[5], 0.3f);
  EXPECT_FLOAT_EQ(e.columns.input_scales[0], 0.2f);  // not the paper's 0.01: estimator.xml says why
  EXPECT_EQ(e.columns.target_shift, 2);
  EXPECT_EQ(e.loss.smooth_l1_weight, 1.0);
  EXPECT_EQ(c.kind, snn::NetworkKind::controller);
  EXPECT_EQ(c.columns.integral, IntegralRemoval::initial);
  EXPECT_TRUE(c.separate_integral_path);
  EXPECT_EQ(c.pid_integral.pairs, 2);  // the PID's integrals as hand-set pairs, with the expert's gains
  EXPECT_EQ(c.pid_integral.rate_ki, snn::PidIntegralOptions{}.rate_ki);
  EXPECT_EQ(c.pid_integral.yaw_rate_ki, snn::PidIntegralOptions{}.yaw_rate_ki);
  EXPECT_EQ(c.columns.subtract[0], "pid_rate.roll_outI+250*pid_attitude.roll_outI");
  EXPECT_EQ(c.columns.subtract[2], "pid_rate.yaw_outI");
  EXPECT_EQ(cs.pid_integral.pairs, 2);
  EXPECT_EQ(c.columns.target_shift, 0);
  EXPECT_EQ(cs.columns.target_shift, 8);  // the demo's time-shifted variants'
  // AND the rate PID's D part has its own shift: 0 in the baseline, 5 in the time-shifted variant
  ASSERT_EQ(cs.columns.derivative.size(), 3u);
  EXPECT_EQ(cs.columns.derivative[0], "pid_rate.roll_outD");
  EXPECT_EQ(cs.columns.derivative[1], "pid_rate.pitch_outD");
  EXPECT_EQ(c.columns.derivative, cs.columns.derivative);
  EXPECT_EQ(c.columns.derivative_shift, 0);
  EXPECT_EQ(cs.columns.derivative_shift, 5);
  EXPECT_EQ(c.loss.pearson_weight, 0.5);
  // AND both weigh the error's slow part
  for (const TrainConfig* r : {&c, &cs}) {
    EXPECT_EQ(r->loss.lowpass_weight, 3.0);
    EXPECT_EQ(r->loss.lowpass_tau_ms, 300.0);
  }
  EXPECT_EQ(c.integrators, 10);
  // WHEN a key is overridden from the command line THEN the override wins
  const TrainConfig o = load_recipe(dir + "controller.xml", {"epochs=3", "lr=0.01"});
  EXPECT_EQ(o.epochs, 3);
  EXPECT_DOUBLE_EQ(o.schedule.lr, 0.01);
}

TEST(Recipe, BadValuesNameFileLineAndRange) {
  TempDir d;
  const fs::path p = d.path / "r.xml";
  {
    std::ofstream f(p);
    f << "<recipe>\n  <param name=\"network\" value=\"estimator\"/>\n  <param name=\"seq_len\" "
         "value=\"5\"/>\n</recipe>\n";
  }
  // GIVEN seq_len below its minimum on line 3 THEN the error names the file, line 3 and the key
  EXPECT_THAT([&] { load_recipe(p.string()); },
              ThrowsMessage<Error>(AllOf(HasSubstr("r.xml:3"), HasSubstr("seq_len"))));
  // GIVEN an unknown key from the command line THEN it is named with its source
  {
    std::ofstream f(p);
    f << "<recipe>\n  <param name=\"network\" value=\"estimator\"/>\n</recipe>\n";
  }
  EXPECT_THAT(
      [&] { load_recipe(p.string(), {"sequence_length=100"}); },
      ThrowsMessage<Error>(AllOf(HasSubstr("--set sequence_length=100"), HasSubstr("unknown parameter"))));
  // GIVEN input columns that are not the network's THEN the error says which one the runtime expects
  EXPECT_THAT([&] { load_recipe(p.string(), {"inputs=gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.q"}); },
              ThrowsMessage<Error>(AllOf(HasSubstr("acc.q"), HasSubstr("acc.z"))));
  // GIVEN synaptic time constants that are not `lo, hi` THEN the error names the key and the form
  for (const char* bad : {"synapse_tau_ms=100", "synapse_tau_ms=300,100", "synapse_tau_ms=4, 5, 6"}) {
    EXPECT_THAT([&] { load_recipe(p.string(), {bad}); }, ThrowsMessage<Error>(HasSubstr("`lo, hi`"))) << bad;
  }
  // AND a time constant out of range or not a number is named by its position, text and range
  EXPECT_THAT([&] { load_recipe(p.string(), {"synapse_tau_ms=2,100"}); },
              ThrowsMessage<Error>(AllOf(HasSubstr("--set synapse_tau_ms=2,100"),
                                         HasSubstr("item 1 of 2, `2`"), HasSubstr("[4, 1e+06] ms"))));
  EXPECT_THAT([&] { load_recipe(p.string(), {"synapse_tau_ms=4,x"}); },
              ThrowsMessage<Error>(AllOf(HasSubstr("item 2 of 2, `x`"), HasSubstr("expected a number"))));
  // GIVEN layers too large for a blob to hold THEN they are refused by size before anything is allocated
  EXPECT_THAT([&] { load_recipe(p.string(), {"layer_sizes=100000,100000"}); },
              ThrowsMessage<Error>(HasSubstr("more than the 64 MiB a blob can hold")));
  // AND large ones that fit are accepted
  EXPECT_EQ(load_recipe(p.string(), {"layer_sizes=1000,1000"}).layer_sizes, (std::vector<int>{1000, 1000}));
}

TEST(Recipe, ABadListItemIsNamedWithFileLineAndPosition) {
  TempDir d;
  const fs::path p = d.path / "r.xml";
  auto write = [&](const std::string& key, const std::string& value) {
    std::ofstream f(p);
    f << "<recipe>\n  <param name=\"network\" value=\"estimator\"/>\n  <param name=\"" << key << "\" value=\""
      << value << "\"/>\n</recipe>\n";
  };
  auto error = [&](const std::vector<std::string>& sets = {}) {
    try {
      load_recipe(p.string(), sets);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // GIVEN a layer size of 0 on line 3 THEN the error names the file, line 3, the key, the item and the range
  write("layer_sizes", "150, 0");
  EXPECT_THAT(error(), AllOf(HasSubstr("r.xml:3"), HasSubstr("`layer_sizes`"), HasSubstr("item 2 of 2, `0`"),
                             HasSubstr("[1, 100000] neurons")));
  // AND one that is not a whole number
  write("layer_sizes", "150,\n     1.5");
  EXPECT_THAT(error(),
              AllOf(HasSubstr("r.xml:3"), HasSubstr("item 2 of 2, `1.5`"), HasSubstr("expected an integer")));
  // GIVEN an input scale that is not a number THEN its position and text are named
  write("input_scales", "0.2, 0.2, x, 1.0, 1.0, 0.3");
  EXPECT_THAT(error(), AllOf(HasSubstr("r.xml:3"), HasSubstr("`input_scales`"), HasSubstr("item 3 of 6, `x`"),
                             HasSubstr("expected a number")));
  // AND a scale of 0 (a number, but no scale) names its position and the column it scales
  write("input_scales", "0.2, 0.2, 0, 1.0, 1.0, 0.3");
  EXPECT_THAT(error(), AllOf(HasSubstr("r.xml:3"), HasSubstr("item 3 (column `gyro.z`) is 0")));
  // AND too few scales for the network's columns are counted
  write("output_scales", "0.05");
  EXPECT_THAT(error(),
              AllOf(HasSubstr("r.xml:3"), HasSubstr("`output_scales` has 1 values but the network has 2")));
  // GIVEN a bad item from the command line THEN the error names the override
  write("layer_sizes", "150, 150");
  EXPECT_THAT(error({"layer_sizes=20,x"}),
              AllOf(HasSubstr("--set layer_sizes=20,x"), HasSubstr("item 2 of 2, `x`")));
  EXPECT_THAT(error({"input_scales=1,1,1,1,1,1e999"}), HasSubstr("item 6 of 6, `1e999`"));
}

TEST(Recipe, ListKeysReadAsTheyAreWritten) {
  TempDir d;
  const fs::path p = d.path / "r.xml";
  {
    std::ofstream f(p);
    f << "<recipe>\n  <param name=\"network\" value=\"estimator\"/>\n"
         "  <param name=\"input_scales\" value=\"0.2,0.2, 0.2,\n     1.0 , 1.0,\t0.3\"/>\n"
         "  <param name=\"freeze\" value=\" readout.w , leak_i\"/>\n</recipe>\n";
  }
  // GIVEN items with spaces, tabs and newlines around them THEN each is read trimmed
  const TrainConfig c = load_recipe(p.string(), {"layer_sizes= 20 , +10 ", "synapse_tau_ms=4, 100"});
  EXPECT_EQ(c.layer_sizes, (std::vector<int>{20, 10}));
  EXPECT_EQ(c.synapse_tau_ms, (std::vector<double>{4.0, 100.0}));
  EXPECT_EQ(c.freeze, (std::vector<std::string>{"readout.w", "leak_i"}));
  EXPECT_EQ(c.columns.input_scales, (std::vector<float>{0.2f, 0.2f, 0.2f, 1.0f, 1.0f, 0.3f}));
  // AND empty values are the network's defaults and no frozen tensors
  const TrainConfig e = load_recipe(p.string(), {"input_scales=", "freeze= ", "layer_sizes="});
  EXPECT_TRUE(e.freeze.empty());
  EXPECT_TRUE(e.layer_sizes.empty());
  EXPECT_TRUE(e.synapse_tau_ms.empty());
  ASSERT_EQ(e.columns.input_scales.size(), snn::network_spec(snn::NetworkKind::estimator).inputs.size());
  EXPECT_EQ(e.columns.input_scales[0], snn::network_spec(snn::NetworkKind::estimator).inputs[0].scale);
}

TEST(Recipe, HandSetPairsAreRefusedWhereTheyCannotBeWithTheFix) {
  // GIVEN the repository's recipes with pairs asked for on the wrong network, or untrained pairs on a path
  // that would train them
  const std::string dir = std::string(SNNPILOT_SOURCE_DIR) + "/trainer/recipes/";
  auto refused = [&](const std::string& recipe, const std::vector<std::string>& sets) {
    try {
      load_recipe(dir + recipe, sets);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // THEN each is refused, naming the key and what to do
  EXPECT_NE(refused("controller.xml", {"filter_pairs=2"}).find("filter_pairs is for estimator recipes"),
            std::string::npos);
  EXPECT_NE(refused("estimator.xml", {"pid_integral_pairs=1"}).find("pid_integral_pairs is for controller"),
            std::string::npos);
  EXPECT_NE(refused("controller.xml", {"integral_path=joint"}).find("use integral_path=separate"),
            std::string::npos);
  EXPECT_NE(refused("controller.xml", {"integrator_epochs=5"}).find("use integral_path=separate"),
            std::string::npos);
  EXPECT_NE(refused("estimator.xml", {"integrators=4", "filter_pairs=0"}).find("filter_pairs=N instead"),
            std::string::npos);
  // AND the controller with one pair per integral loads, and so does the paper's joint path without pairs
  EXPECT_EQ(refused("controller.xml", {"pid_integral_pairs=1"}), "accepted");
  EXPECT_EQ(
      refused("controller.xml", {"pid_integral_pairs=0", "integral_path=joint", "integral_removal=full"}),
      "accepted");
}

TEST(Recipe, SynapseTimeConstantsSpreadLogUniformlyOverTheLifNeurons) {
  // GIVEN the estimator recipe with time constants from 4 ms to 2 s
  const std::string dir = std::string(SNNPILOT_SOURCE_DIR) + "/trainer/recipes/";
  const TrainConfig c =
      load_recipe(dir + "estimator.xml", {"synapse_tau_ms=4, 2000", "filter_pairs=1", "layer_sizes=150,150"});
  // WHEN a fresh network is made
  const snn::NetworkParams p = initial_params(c);
  // THEN in every layer the LIF neurons' current leaks σ = exp(−2 ms/τ) run from τ = 4 ms to 2 s
  for (const auto& L : p.layers) {
    std::vector<double> taus;
    for (int k = 0; k < L.size(); ++k)
      if (!L.is_integrator(k)) taus.push_back(-2.0 / std::log(double(snn::sigmoid(L.leak_i[k]))));
    ASSERT_GT(taus.size(), 100u);
    EXPECT_NEAR(taus.front(), 4.0, 0.01);
    EXPECT_NEAR(taus.back(), 2000.0, 20.0);
    // log-spaced: constant ratio between neighbours
    const double r = taus[1] / taus[0];
    EXPECT_NEAR(taus[taus.size() / 2 + 1] / taus[taus.size() / 2], r, 1e-3 * r);
  }
  // AND the integrator neurons (the filter's 2 × 2 pairs) keep their fixed dynamics (their raw leaks are not
  // what runs)
  EXPECT_EQ(p.layers.back().integrator_count(), 4);
}

}  // namespace
}  // namespace snnpilot::trainer
