// The online loop with real processes and the default pipelines: a weak first-round network flies
// pipelines/air.xml (lockstep, so the run is deterministic on the air side and fast), pipelines/ground.xml
// (default parameters) fine-tunes it from what it flew and sends it back up; the swapped network flies the
// step test better than the one it replaced. Then the same with two vehicles feeding one trainer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "process.hpp"
#include "snnpilot/snn/blob.hpp"
#include "test_util.hpp"

using namespace snnpilot;
using namespace snnpilot::test;
using namespace std::chrono_literals;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

// The step test's figures on seeds 1..10 (not the trainer's check seeds, 50001...).
struct StepFigures {
  double rmse = -1;
  long long engagements = -1;
  int crashes = -1;
};
StepFigures steptest(const std::string& model, const fs::path& dir, const std::string& tag) {
  Process p({snnpilot_binary(), "steptest", "--controller", "snn", "--model", model, "--runs", "10", "--svg",
             (dir / (tag + ".svg")).string()},
            (dir / ("steptest_" + tag)).string());
  const auto code = p.wait_for(120s);
  EXPECT_TRUE(code.has_value() && *code == 0) << p.out() << p.err();
  StepFigures f;
  std::smatch m;
  const std::string out = p.out();
  if (std::regex_search(out, m, std::regex("\n  estimated +([0-9.]+)"))) f.rmse = std::stod(m[1].str());
  if (std::regex_search(out, m, std::regex("would have engaged ([0-9]+) times")))
    f.engagements = std::stoll(m[1].str());
  if (std::regex_search(out, m, std::regex("crashes ([0-9]+) of"))) f.crashes = std::stoi(m[1].str());
  return f;
}

// The network after the loop flies the step test better than before: lower RMSE, no more fallback
// engagements, no more crashes.
void expect_better(const StepFigures& start, const StepFigures& end) {
  EXPECT_LT(end.rmse, start.rmse);
  EXPECT_LE(end.engagements, start.engagements);
  EXPECT_LE(end.crashes, start.crashes);
}

// The highest version the air log says was swapped in (1: none).
std::uint64_t last_swapped(const std::string& air_log) {
  std::uint64_t v = 1;
  const std::regex re("v([0-9]+) swapped in");
  for (auto it = std::sregex_iterator(air_log.begin(), air_log.end(), re); it != std::sregex_iterator(); ++it)
    v = std::max<std::uint64_t>(v, std::stoull((*it)[1].str()));
  return v;
}

class OnlineLoop : public ::testing::Test {
 protected:
  // The weak first-round network, made once (scripts/first-round-network: about half a minute).
  static void SetUpTestSuite() {
    const fs::path dir = fresh_dir("snnpilot_online_loop_", "first_round").parent_path() / "first_round_net";
    fs::remove_all(dir);
    Process p({source_path("scripts/first-round-network"), dir.string()}, (dir.string() + "_log"),
              {"SNNPILOT=" + snnpilot_binary()});
    const auto code = p.wait_for(300s);
    ASSERT_TRUE(code.has_value() && *code == 0) << p.out() << p.err();
    first_round_ = (dir / "merged.snnw").string();
  }
  static std::string first_round_;

  // pipelines/air.xml in lockstep for `seconds` with the first-round network, on `vehicle`.
  std::unique_ptr<Process> air(const std::string& vehicle, const fs::path& dir, int seconds) {
    return std::make_unique<Process>(
        std::vector<std::string>{snnpilot_binary(), "run", source_path("pipelines/air.xml"), "--vehicle",
                                 vehicle, "--set", "snn.model=" + first_round_, "--set",
                                 "bridge.mode=lockstep", "--set",
                                 "bridge.seconds=" + std::to_string(seconds)},
        (dir / ("air_" + vehicle)).string());
  }
};
std::string OnlineLoop::first_round_;

}  // namespace

TEST_F(OnlineLoop, TheGroundTrainerImprovesTheNetworkTheDroneFliesAndItIsSwappedInWithoutAMissedStep) {
  const fs::path dir = fresh_dir("snnpilot_online_loop_", "one");
  const std::string vehicle = unique_vehicle("loop");
  const StepFigures start = steptest(first_round_, dir, "start");
  ASSERT_GT(start.rmse, 0);
  // GIVEN the ground pipeline with its default parameters (only its folders moved here)
  Process ground({snnpilot_binary(), "run", source_path("pipelines/ground.xml"), "--vehicle", vehicle,
                  "--set", "trainer.dataset_dir=" + (dir / "online").string(), "--set",
                  "recorder.out=" + (dir / "ground").string()},
                 (dir / "ground").string());
  // WHEN the air flies the weak network for 110 simulated seconds (rounds at 30, 60 and 90 s of samples)
  auto a = air(vehicle, dir, 110);
  const auto code = a->wait_for(170s);
  ground.signal(SIGINT);
  ASSERT_TRUE(ground.wait_for(30s).has_value());
  ASSERT_TRUE(code.has_value()) << a->err();
  ASSERT_EQ(*code, 0) << a->err();

  // THEN the trainer published at least one round, the drone swapped it in, and no step was missed
  const std::string glog = ground.err(), alog = a->err();
  EXPECT_THAT(glog, HasSubstr("flies \"merged\" v1"));
  ASSERT_THAT(glog, HasSubstr("published model version 2")) << glog;
  const std::uint64_t swapped = last_swapped(alog);
  ASSERT_GE(swapped, 2u) << alog;
  EXPECT_THAT(alog, HasSubstr("simulated 55000 steps, 0 misses"));
  // AND the network it flies at the end (the trainer's last published model, if the drone swapped it in)
  // flies the step test on other seeds than the trainer's check better, with no more fallback engagements
  const std::string model = (dir / "online" / "model.snnw").string();
  const std::uint64_t published = snn::load_blob_file(model).version;
  ASSERT_EQ(published, swapped) << "the last published version was not swapped in before the flight ended";
  const StepFigures end = steptest(model, dir, "end");
  expect_better(start, end);
  std::printf(
      "[ figures ] online loop, one vehicle: v1 -> v%llu in a 110 s lockstep flight (rounds accepted %zu, "
      "rejected %zu); step test seeds 1-10: RMSE %.3f -> %.3f deg, fallback engagements %lld -> %lld, "
      "crashes %d -> %d\n",
      static_cast<unsigned long long>(swapped), count_of(glog, "published model version"),
      count_of(glog, "candidate rejected"), start.rmse, end.rmse, start.engagements, end.engagements,
      start.crashes, end.crashes);
}

TEST_F(OnlineLoop, TwoVehiclesFeedOneTrainerAndBothFlyTheFleetModel) {
  const fs::path dir = fresh_dir("snnpilot_online_loop_", "fleet");
  const std::string a = unique_vehicle("fla"), b = unique_vehicle("flb");
  const StepFigures start = steptest(first_round_, dir, "start");
  // GIVEN one ground for two vehicles: ground.xml on vehicle a with its trainer serving a and b (a fleet
  // model, the default), and b's commander
  Process ground({snnpilot_binary(), "run", source_path("pipelines/ground.xml"), "--vehicle", a, "--set",
                  "trainer.dataset_dir=" + (dir / "online").string(), "--set",
                  "recorder.out=" + (dir / "ground").string(), "--set", "trainer.vehicles=" + a + ", " + b},
                 (dir / "ground").string());
  Process commander({snnpilot_binary(), "component", "commander", "--vehicle", b, "--dds",
                     source_path("config/dds_one_host.xml"), "--param", "profile=step", "--param", "seed=2",
                     "--remap", "setpoint=setpoint_ground"},
                    (dir / "commander_b").string());
  // WHEN both fly the weak network (each sends 30 s of samples per 60 s of flight: a round a minute)
  auto air_a = air(a, dir, 110);
  auto air_b = air(b, dir, 110);
  const auto ca = air_a->wait_for(300s);
  const auto cb = air_b->wait_for(60s);
  ground.signal(SIGINT);
  commander.signal(SIGINT);
  ASSERT_TRUE(ground.wait_for(30s).has_value());
  commander.wait_for(10s);
  ASSERT_TRUE(ca.has_value() && *ca == 0) << air_a->err();
  ASSERT_TRUE(cb.has_value() && *cb == 0) << air_b->err();

  // THEN each vehicle's samples went to its own folder, one model was trained on both, and both swapped
  // it in
  const std::string glog = ground.err();
  EXPECT_TRUE(fs::exists(dir / "online" / a / "Train"));
  EXPECT_TRUE(fs::exists(dir / "online" / b / "Train"));
  ASSERT_THAT(glog, HasSubstr("published model version 2 to " + a + ", " + b)) << glog;
  const std::uint64_t sa = last_swapped(air_a->err()), sb = last_swapped(air_b->err());
  EXPECT_GE(sa, 2u) << air_a->err();
  EXPECT_GE(sb, 2u) << air_b->err();
  EXPECT_THAT(air_a->err(), HasSubstr("simulated 55000 steps, 0 misses"));
  EXPECT_THAT(air_b->err(), HasSubstr("simulated 55000 steps, 0 misses"));
  // AND the fleet model flies the step test better than the network both started with
  const std::string model = (dir / "online" / "model.snnw").string();
  const StepFigures end = steptest(model, dir, "end");
  expect_better(start, end);
  std::printf(
      "[ figures ] online loop, two vehicles, one fleet model: a v1 -> v%llu, b v1 -> v%llu, model v%llu; "
      "step "
      "test seeds 1-10: RMSE %.3f -> %.3f deg, fallback engagements %lld -> %lld\n",
      static_cast<unsigned long long>(sa), static_cast<unsigned long long>(sb),
      static_cast<unsigned long long>(snn::load_blob_file(model).version), start.rmse, end.rmse,
      start.engagements, end.engagements);
}
