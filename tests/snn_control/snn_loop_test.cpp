// The SNNs in the closed loop over Fast DDS: bridge_sim (lockstep) + commander + merged_snn, or
// + estimator_snn + controller_snn, fly exactly what the in-process SimLoop flies with the same networks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <map>

#include "blobs.hpp"
#include "snnpilot/flight/sim_loop.hpp"
#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/snn_control/snn_controllers.hpp"
#include "test_components.hpp"
#include "test_util.hpp"

using namespace snnpilot;
using namespace snnpilot::framework;
using namespace std::chrono_literals;
using snn::NetworkKind;

namespace {

const std::string kConfig = std::string(SNNPILOT_SOURCE_DIR) + "/config/crazyflie_teensy.xml";

std::vector<TorqueCommand> sim_loop_torques(Controller& c, std::uint64_t seed, int steps) {
  RawParams overrides;
  overrides["seed"] = RawParam{std::to_string(seed), {"test", 0}};
  const sim::Simulator sim(sim::load_sim_params({kConfig}, overrides));
  const auto cp = commander::default_commander_params();
  const commander::Commander cmd(cp, commander::make_profile("step", cp), sim.hover_command());
  flight::SimLoop loop(sim, cmd, c, seed, {});
  std::vector<TorqueCommand> out;
  for (int i = 0; i < steps; ++i) out.push_back(loop.step().controller);
  return out;
}

struct SnnTorqueLog : test::Collector<msg::TorqueCommand> {
  SnnTorqueLog() : Collector(QosProfile::Command, "torque") {}
  static ParamTable parameters() { return {}; }
};
SNNPILOT_REGISTER_COMPONENT(SnnTorqueLog, "test_snn_torque_log", "test");

bool same_bits(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_same_flight(std::vector<ComponentSpec> snns, int imu_subscribers, Controller& reference) {
  constexpr int kSteps = 600;  // 1.2 s of the step profile
  const auto ref = sim_loop_torques(reference, 3, kSteps);
  PipelineSpec spec;
  spec.vehicle = test::unique_vehicle("snnloop");
  spec.components.push_back(component_from_args("test_snn_torque_log", "torques", {}, {}));
  for (auto& s : snns) spec.components.push_back(std::move(s));
  spec.components.push_back(component_from_args("commander", "commander", {"seed=3", "profile=step"}, {}));
  spec.components.push_back(
      component_from_args("bridge_sim", "bridge",
                          {"seed=3", "seconds=" + std::to_string(kSteps * 0.002), "mode=lockstep",
                           "min_imu_subscribers=" + std::to_string(imu_subscribers)},
                          {}));
  Container c(std::move(spec));
  c.start();
  ASSERT_EQ(c.wait(60s, false), 0);
  const auto got = static_cast<SnnTorqueLog*>(c.find("torques"))->got();
  c.stop();
  std::map<std::uint64_t, TorqueCommand> by_seq;
  for (const auto& m : got)
    if (!(m.flags() & kTorqueStaleInput)) by_seq.emplace(m.seq(), from_msg(m));
  std::string missing;
  for (int k = 0; k < kSteps; ++k)
    if (!by_seq.count(k)) missing += " " + std::to_string(k);
  ASSERT_EQ(by_seq.size(), static_cast<std::size_t>(kSteps)) << "missing seqs:" << missing;
  int moving = 0;
  for (const auto& [seq, t] : by_seq) {
    const auto& r = ref[seq];
    ASSERT_TRUE(same_bits(t.roll, r.roll) && same_bits(t.pitch, r.pitch) && same_bits(t.yaw, r.yaw))
        << "step " << seq << ": roll " << t.roll << " vs " << r.roll;
    EXPECT_EQ(t.weights_version, r.weights_version);
    moving += t.roll != 0;
  }
  EXPECT_GT(moving, kSteps / 2);  // the networks did fly (an untrained network does not fly well)
}

}  // namespace

TEST(SnnLoop, MergedSnnOverDdsFliesBitIdenticalToTheSimLoop) {
  // GIVEN a merged network file, and the same network behind a Controller in the in-process SimLoop
  const std::string dir = test::temp_dir("loopm");
  const auto model = test::write_to(dir, "m.snnw", test::blob(NetworkKind::merged, 1, 3));
  snn_control::MergedSnnController ref(snn_control::load_network_file(model, NetworkKind::merged));
  // WHEN bridge_sim + commander + merged_snn fly it in lockstep, THEN every torque is the SimLoop's
  expect_same_flight({component_from_args("merged_snn", "snn", {"model=" + model}, {})}, 1, ref);
}

TEST(SnnLoop, SplitSnnOverDdsFliesBitIdenticalToTheSimLoop) {
  const std::string dir = test::temp_dir("loops");
  const auto est = test::write_to(dir, "e.snnw", test::blob(NetworkKind::estimator, 1, 2));
  const auto ctl = test::write_to(dir, "c.snnw", test::blob(NetworkKind::controller, 2, 5));
  snn_control::SplitSnnController ref(snn_control::load_network_file(est, NetworkKind::estimator),
                                      snn_control::load_network_file(ctl, NetworkKind::controller));
  expect_same_flight({component_from_args("estimator_snn", "est", {"model=" + est}, {}),
                      component_from_args("controller_snn", "ctl", {"model=" + ctl}, {})},
                     2, ref);
}

// The air pipeline's loop over DDS against the in-process SimLoop, with the shadow's attitude integrals
// running (the firmware fork's) or held while the network flies (the expert component then reads who flew
// the step before from the assurance's `torque`, its `flown`).
namespace {
void expect_assurance_like_the_sim_loop(bool held) {
  // GIVEN an (untrained) merged network, flown in the in-process SimLoop with the fallback applied
  const std::string dir = test::temp_dir(held ? "loopah" : "loopa");
  const auto model = test::write_to(dir, "m.snnw", test::blob(NetworkKind::merged, 1, 3));
  snn_control::MergedSnnController snn(snn_control::load_network_file(model, NetworkKind::merged));
  constexpr int kSteps = 600;
  RawParams overrides;
  overrides["seed"] = RawParam{"3", {"test", 0}};
  const sim::Simulator sim(sim::load_sim_params({kConfig}, overrides));
  const auto cp = commander::default_commander_params();
  const commander::Commander cmd(cp, commander::make_profile("step", cp), sim.hover_command());
  flight::SimLoopOptions o;
  o.fallback = true;
  o.hold_shadow_attitude_integral = held;
  flight::SimLoop loop(sim, cmd, snn, 3, o);
  std::vector<flight::StepRecord> ref;
  for (int i = 0; i < kSteps; ++i) ref.push_back(loop.step());
  // (that the rule matters here: the integrals differ from the fork's in this flight)
  {
    flight::SimLoopOptions other = o;
    other.hold_shadow_attitude_integral = !held;
    flight::SimLoop loop2(sim, cmd, snn, 3, other);
    int differ = 0;
    for (int i = 0; i < kSteps; ++i) differ += !same_bits(loop2.step().flown.roll, ref[i].flown.roll);
    EXPECT_GT(differ, 0);
  }
  // WHEN the air pipeline's loop flies it over DDS in lockstep: merged_snn -> torque_snn, the expert in
  // shadow -> torque_expert + sample, assurance -> torque -> bridge_sim
  PipelineSpec spec;
  spec.vehicle = test::unique_vehicle("assure");
  spec.components.push_back(component_from_args("test_snn_torque_log", "torques", {}, {}));
  spec.components.push_back(
      component_from_args("merged_snn", "snn", {"model=" + model}, {"torque=torque_snn"}));
  spec.components.push_back(component_from_args(
      "expert", "expert", {std::string("shadow_integrals=") + (held ? "held" : "running")},
      {"torque=torque_expert", "attitude=attitude_expert", "flown=torque"}));
  spec.components.push_back(component_from_args("assurance", "assurance", {}, {}));
  spec.components.push_back(component_from_args("commander", "commander", {"seed=3", "profile=step"}, {}));
  spec.components.push_back(component_from_args(
      "bridge_sim", "bridge",
      {"seed=3", "seconds=" + std::to_string(kSteps * 0.002), "mode=lockstep", "min_imu_subscribers=2"}, {}));
  Container c(std::move(spec));
  c.start();
  ASSERT_EQ(c.wait(60s, false), 0);
  const auto got = static_cast<SnnTorqueLog*>(c.find("torques"))->got();
  c.stop();
  // THEN every step flies the same command, and the expert took the same steps, flagged
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kSteps));
  int to_expert = 0;
  for (int k = 0; k < kSteps; ++k) {
    const auto t = from_msg(got[k]);
    const auto& r = ref[k].flown;
    ASSERT_EQ(t.seq, static_cast<std::uint64_t>(k));
    ASSERT_TRUE(same_bits(t.roll, r.roll) && same_bits(t.pitch, r.pitch) && same_bits(t.yaw, r.yaw))
        << "step " << k << ": roll " << t.roll << " vs " << r.roll;
    ASSERT_EQ((t.flags & kTorqueExpertFallback) != 0, ref[k].fell_back) << "step " << k;
    EXPECT_EQ(got[k].source() == "expert", ref[k].fell_back) << "step " << k;
    to_expert += ref[k].fell_back;
  }
  // (the untrained network both stays under and goes over the limit in this flight)
  EXPECT_GT(to_expert, 0);
  EXPECT_LT(to_expert, kSteps);
  std::printf(
      "[ figures ] assurance vs SimLoop fallback, shadow integrals %s: %d of %d steps to the expert, "
      "all identical\n",
      held ? "held" : "running", to_expert, kSteps);
}
}  // namespace

TEST(SnnLoop, AssuranceOverDdsHandsTheSameStepsToTheExpertAsTheSimLoopFallback) {
  expect_assurance_like_the_sim_loop(false);
}

TEST(SnnLoop, WithHeldShadowIntegralsTheExpertComponentHoldsThemLikeTheSimLoop) {
  expect_assurance_like_the_sim_loop(true);
}
