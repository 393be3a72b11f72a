// estimator_snn, controller_snn and merged_snn over real Fast DDS in one process: stepping per seq,
// the split and merged pipelines, hot weight reload (every rejection kind, the swap between steps, late
// joiners, signatures), stale input; `snnpilot weights push` and `snnpilot fly` as real processes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "blobs.hpp"
#include "process.hpp"
#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeEstimate.h"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/WeightBlob.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/snn_control/snn_component.hpp"
#include "snnpilot/snn_control/snn_controllers.hpp"
#include "snnpilot/snn_control/weights_check.hpp"
#include "test_components.hpp"
#include "test_util.hpp"

using namespace snnpilot;
using namespace snnpilot::framework;
using namespace std::chrono_literals;
using snn::NetworkKind;
using test::eventually;
using ::testing::HasSubstr;

namespace {

Imu imu_at(std::uint64_t seq) {
  // Deterministic flight-like numbers (deg/s, g).
  const double t = 0.002 * double(seq);
  Imu m;
  m.seq = seq;
  m.stamp_ns = static_cast<std::int64_t>(seq) * 2'000'000;
  m.gyro_x_dps = static_cast<float>(80 * std::sin(6.0 * t));
  m.gyro_y_dps = static_cast<float>(-60 * std::sin(4.0 * t + 1));
  m.gyro_z_dps = static_cast<float>(30 * std::cos(2.0 * t));
  m.acc_x_g = static_cast<float>(0.2 * std::sin(3.0 * t));
  m.acc_y_g = static_cast<float>(-0.2 * std::cos(3.0 * t));
  m.acc_z_g = static_cast<float>(1.0 + 0.1 * std::sin(9.0 * t));
  return m;
}

AttitudeSetpoint setpoint_at(std::uint64_t seq, float thrust = 36000) {
  AttitudeSetpoint s;
  s.seq = seq;
  s.stamp_ns = static_cast<std::int64_t>(seq) * 2'000'000;
  s.roll_deg = (seq / 250) % 2 ? 10.0f : -10.0f;
  s.pitch_deg = 3.0f;
  s.yaw_rate_dps = 20.0f;
  s.thrust = thrust;
  return s;
}

msg::WeightBlob weight_msg(const std::vector<std::uint8_t>& bytes) {
  msg::WeightBlob m;
  const auto r = snn::validate_blob(bytes);
  if (r.contents) {
    m.model_name(r.contents->model_name);
    m.kind(r.contents->kind ? std::string(snn::to_string(*r.contents->kind)) : "");
    m.version(r.contents->model_version);
  }
  m.data(bytes);
  return m;
}

double status_value(Component* c, const std::string& name) {
  const auto s = c->status();
  for (const auto& v : s.values())
    if (std::string(v.name().c_str()) == name) return v.value();
  return -1;
}

std::string last_error(Component* c) {
  return std::string(c->status().last_error().c_str());
}

snn_control::SnnComponent* snn_of(Component* c) {
  return dynamic_cast<snn_control::SnnComponent*>(c);
}

/// One pipeline in this process plus the test's own senders and collectors on the same participant.
struct Rig {
  PipelineSpec spec;
  Container container;
  test::Sender<msg::Imu> imu{QosProfile::Sensor, "imu"};
  test::Sender<msg::AttitudeSetpoint> setpoint{QosProfile::Command, "setpoint"};
  test::Sender<msg::WeightBlob> weights{QosProfile::Weights, "weights"};
  test::Collector<msg::TorqueCommand> torque{QosProfile::Command, "torque"};
  test::Collector<msg::AttitudeEstimate> attitude{QosProfile::Sensor, "attitude"};

  explicit Rig(std::vector<ComponentSpec> comps, const std::string& vehicle = test::unique_vehicle("snn"))
      : spec(make_spec(std::move(comps), vehicle)), container(spec) {}

  static PipelineSpec make_spec(std::vector<ComponentSpec> comps, const std::string& vehicle) {
    PipelineSpec s;
    s.vehicle = vehicle;
    s.components = std::move(comps);
    return s;
  }

  ComponentContext ctx(const std::string& name) {
    ComponentContext c;
    c.participant = container.participant();
    c.name = name;
    c.type = "test";
    c.vehicle = spec.vehicle;
    return c;
  }

  /// Starts the pipeline and the test components; waits until the streams are matched.
  void start(int imu_readers = 1, int setpoint_readers = 1) {
    container.start();
    for (Component* t : std::initializer_list<Component*>{&imu, &setpoint, &weights, &torque, &attitude}) {
      ASSERT_TRUE(
          t->configure(ctx(std::string("test_") + std::to_string(reinterpret_cast<std::uintptr_t>(t) % 9973)))
              .ok);
      ASSERT_TRUE(t->activate().ok);
    }
    ASSERT_TRUE(imu.pub.wait_for_matched(imu_readers, 5s));
    ASSERT_TRUE(setpoint.pub.wait_for_matched(setpoint_readers, 5s));
  }

  /// Sends the inputs of one seq, setpoint first or imu first.
  void send(std::uint64_t seq, bool setpoint_first = true, std::optional<Imu> imu_override = std::nullopt,
            float thrust = 36000) {
    const Imu m = imu_override ? *imu_override : imu_at(seq);
    const AttitudeSetpoint s = setpoint_at(seq, thrust);
    if (setpoint_first) setpoint.send(to_msg(s));
    imu.send(to_msg(m));
    if (!setpoint_first) setpoint.send(to_msg(s));
  }

  ~Rig() {
    for (Component* t : std::initializer_list<Component*>{&imu, &setpoint, &weights, &torque, &attitude})
      t->shutdown();
    container.stop();
  }
};

/// Sends seq after seq from a thread (about 1 kHz) until stopped.
struct Stream {
  Rig& rig;
  std::atomic<bool> run{true};
  std::atomic<std::uint64_t> next{0};
  std::thread th;
  explicit Stream(Rig& r, std::uint64_t first = 0) : rig(r), next(first) {
    th = std::thread([this] {
      while (run) {
        rig.send(next);
        next.fetch_add(1);
        std::this_thread::sleep_for(1ms);
      }
    });
  }
  void stop() {
    run = false;
    if (th.joinable()) th.join();
  }
  ~Stream() { stop(); }
};

ComponentSpec snn_spec(const std::string& type, const std::string& name, const std::string& model,
                       std::vector<std::string> extra = {}) {
  std::vector<std::string> p = {"model=" + model, "imu_deadline_ms=0"};
  for (auto& e : extra) p.push_back(e);
  return component_from_args(type, name, p, {});
}

/// A merged blob v1 (seed 1) in a fresh folder for `tag`: the file a merged_snn starts flying.
std::string merged_v1_file(const std::string& tag) {
  return test::write_to(test::temp_dir(tag), "m.snnw", test::blob(NetworkKind::merged, 1, 1));
}

/// Torques seq 0..n-1 exactly once each, in order.
void expect_every_seq_once(const std::vector<msg::TorqueCommand>& t, std::uint64_t n) {
  ASSERT_EQ(t.size(), n);
  for (std::uint64_t k = 0; k < n; ++k) ASSERT_EQ(t[k].seq(), k) << "torque " << k;
}

}  // namespace

TEST(SnnComponents, MergedStepsOncePerSeqWhicheverInputComesFirstAndMatchesTheLibrary) {
  // GIVEN merged_snn flying a merged blob v1
  const auto model = merged_v1_file("merged");
  Rig rig({snn_spec("merged_snn", "snn", model)});
  rig.start();
  // WHEN 300 seqs arrive, the setpoint before the imu on even seqs and after it on odd ones
  constexpr std::uint64_t kN = 300;
  for (std::uint64_t s = 0; s < kN; ++s) rig.send(s, s % 2 == 0);
  ASSERT_TRUE(eventually([&] { return rig.torque.count() >= kN; }));
  std::this_thread::sleep_for(50ms);
  // THEN one torque per seq, in order, stamped with the weights version and the model name ...
  const auto got = rig.torque.got();
  expect_every_seq_once(got, kN);
  // ... equal to the library's MergedSnnController on the same inputs
  snn_control::MergedSnnController ref(snn_control::load_network_file(model, NetworkKind::merged));
  int nonzero = 0;
  for (std::uint64_t s = 0; s < kN; ++s) {
    const TorqueCommand r = ref.step(imu_at(s), setpoint_at(s));
    ASSERT_EQ(got[s].roll(), r.roll) << s;
    ASSERT_EQ(got[s].pitch(), r.pitch) << s;
    ASSERT_EQ(got[s].yaw(), r.yaw) << s;
    EXPECT_EQ(got[s].weights_version(), 1u);
    EXPECT_EQ(got[s].source(), "merged-s1");
    EXPECT_EQ(got[s].thrust(), 36000.0f);
    nonzero += r.roll != 0;
  }
  EXPECT_GT(nonzero, 100);
  // ... and status carries the spiking activity and step time
  Component* c = rig.container.find("snn");
  ASSERT_TRUE(eventually([&] { return status_value(c, "steps") == double(kN); }));
  EXPECT_GT(status_value(c, "activity_pct"), 1.0);
  EXPECT_GT(status_value(c, "synaptic_ops_per_step"), 100.0);
  EXPECT_GT(status_value(c, "step_us_mean"), 0.0);
  EXPECT_EQ(status_value(c, "weights_version"), 1.0);
  std::printf("merged_snn: activity %.1f %%, %.0f synaptic ops/step, step %.2f us mean, %.2f us max\n",
              status_value(c, "activity_pct"), status_value(c, "synaptic_ops_per_step"),
              status_value(c, "step_us_mean"), status_value(c, "step_us_max"));
}

TEST(SnnComponents, StepModeDenseFliesTheLibrarysDenseTorquesAddingEveryWeight) {
  // GIVEN two merged_snn flying the same blob: one with step_mode=dense, one on the default event path
  // (its torque on another topic)
  const auto model = merged_v1_file("dense");
  Rig rig({snn_spec("merged_snn", "dense", model, {"step_mode=dense"}),
           component_from_args("merged_snn", "event", {"model=" + model, "imu_deadline_ms=0"},
                               {"torque=torque_event"})});
  rig.start(2, 2);
  // WHEN 200 seqs arrive
  constexpr std::uint64_t kN = 200;
  for (std::uint64_t s = 0; s < kN; ++s) rig.send(s);
  ASSERT_TRUE(eventually([&] { return rig.torque.count() >= kN; }));
  Component* dense = rig.container.find("dense");
  Component* event = rig.container.find("event");
  ASSERT_TRUE(eventually([&] {
    return status_value(dense, "steps") == double(kN) && status_value(event, "steps") == double(kN);
  }));
  std::this_thread::sleep_for(300ms);  // a status flush after the last step
  // THEN the dense one's torques are the library's dense step's, one per seq ...
  const auto got = rig.torque.got();
  expect_every_seq_once(got, kN);
  snn_control::MergedSnnController ref(snn_control::load_network_file(model, NetworkKind::merged),
                                       snn::StepMode::dense);
  for (std::uint64_t s = 0; s < kN; ++s) {
    const TorqueCommand r = ref.step(imu_at(s), setpoint_at(s));
    ASSERT_EQ(got[s].roll(), r.roll) << s;
    ASSERT_EQ(got[s].pitch(), r.pitch) << s;
    ASSERT_EQ(got[s].yaw(), r.yaw) << s;
  }
  // ... and it adds every weight on every step, more than the event path touches
  EXPECT_GT(status_value(dense, "synaptic_ops_per_step"), status_value(event, "synaptic_ops_per_step"));
  EXPECT_GT(status_value(event, "synaptic_ops_per_step"), 0.0);
}

TEST(SnnComponents, SplitPipelineFliesEstimatorIntoControllerOverTheAttitudeTopic) {
  // GIVEN estimator_snn → attitude → controller_snn
  const std::string dir = test::temp_dir("split");
  const auto est = test::write_to(dir, "e.snnw", test::blob(NetworkKind::estimator, 3, 4));
  const auto ctl = test::write_to(dir, "c.snnw", test::blob(NetworkKind::controller, 4, 7));
  Rig rig({snn_spec("estimator_snn", "est", est), snn_spec("controller_snn", "ctl", ctl)});
  rig.start(2, 2);
  // WHEN 200 seqs arrive (a thrust-0 stretch in the middle: motors off)
  constexpr std::uint64_t kN = 200;
  // (in lockstep, as the simulator bridge runs: seq s+1 goes out when torque s is back)
  for (std::uint64_t s = 0; s < kN; ++s) {
    rig.send(s, s % 3 == 0, std::nullopt, s >= 100 && s < 110 ? 0.0f : 36000.0f);
    ASSERT_TRUE(eventually([&] { return rig.torque.count() >= s + 1; }))
        << "no torque for seq " << s << "; status: " << last_error(rig.container.find("ctl"));
  }
  ASSERT_TRUE(eventually([&] { return rig.torque.count() >= kN && rig.attitude.count() >= kN; }))
      << rig.torque.count() << " torques, " << rig.attitude.count() << " attitudes";
  std::this_thread::sleep_for(50ms);
  // THEN the estimator published one attitude per seq (v4), the controller one torque per seq (v7) ...
  const auto torques = rig.torque.got();
  expect_every_seq_once(torques, kN);
  const auto att = rig.attitude.got();
  ASSERT_EQ(att.size(), kN);
  // ... equal to the library's SplitSnnController (same step, same estimate)
  snn_control::SplitSnnController ref(snn_control::load_network_file(est, NetworkKind::estimator),
                                      snn_control::load_network_file(ctl, NetworkKind::controller));
  for (std::uint64_t s = 0; s < kN; ++s) {
    const TorqueCommand r = ref.step(imu_at(s), setpoint_at(s, s >= 100 && s < 110 ? 0.0f : 36000.0f));
    ASSERT_EQ(att[s].seq(), s);
    ASSERT_EQ(att[s].roll_deg(), ref.last_estimate().roll_deg) << s;
    ASSERT_EQ(torques[s].roll(), r.roll) << s;
    ASSERT_EQ(torques[s].yaw(), r.yaw) << s;
    EXPECT_EQ(att[s].weights_version(), 4u);
    EXPECT_EQ(torques[s].weights_version(), 7u);
  }
  EXPECT_EQ(torques[105].roll(), 0.0f);  // thrust 0: reset, zero torque
}

TEST(SnnComponents, EveryBadBlobIsRejectedWithItsReasonWhileTorquesKeepComingFromTheOldVersion) {
  // GIVEN merged_snn v1 with a steady stream of inputs
  Rig rig({snn_spec("merged_snn", "snn", merged_v1_file("bad"))});
  rig.start();
  ASSERT_TRUE(rig.weights.pub.wait_for_matched(1, 5s));
  auto* snn = snn_of(rig.container.find("snn"));
  ASSERT_NE(snn, nullptr);
  Stream stream(rig);
  struct Case {
    const char* what;
    std::vector<std::uint8_t> bytes;
    const char* reason;
  };
  auto truncated = test::blob(NetworkKind::merged, 1, 2);
  truncated.resize(truncated.size() / 3);
  auto magic = test::blob(NetworkKind::merged, 1, 2);
  magic[1] = 'X';
  const std::vector<Case> cases = {
      {"truncated", truncated, "truncated"},
      {"wrong magic", magic, "magic"},
      {"wrong shapes", test::smaller(NetworkKind::merged, 1, 2), "shape"},
      {"NaN", test::with_nan(test::blob(NetworkKind::merged, 1, 2)), "non-finite"},
      {"bad checksum", test::with_bad_checksum(test::blob(NetworkKind::merged, 1, 2)), "checksum"},
      {"not newer", test::blob(NetworkKind::merged, 2, 1), "stale version"},
      {"other kind", test::blob(NetworkKind::estimator, 1, 2), "holds the estimator network"},
  };
  // WHEN each bad blob arrives on `weights`
  for (std::size_t k = 0; k < cases.size(); ++k) {
    rig.weights.send(weight_msg(cases[k].bytes));
    // THEN it is rejected, status and the log say why, and v1 keeps flying
    ASSERT_TRUE(eventually([&] { return snn->blobs_rejected() == k + 1; })) << cases[k].what;
    EXPECT_THAT(last_error(rig.container.find("snn")), HasSubstr(cases[k].reason)) << cases[k].what;
    EXPECT_THAT(last_error(rig.container.find("snn")), HasSubstr("still flying v1")) << cases[k].what;
    EXPECT_EQ(snn->weights_version(), 1u);
  }
  const std::uint64_t sent_before = stream.next;
  ASSERT_TRUE(eventually([&] { return rig.torque.count() > sent_before + 20; }));
  stream.stop();
  ASSERT_TRUE(eventually([&] { return rig.torque.count() == stream.next; }));
  const auto got = rig.torque.got();
  expect_every_seq_once(got, stream.next);
  for (const auto& t : got) ASSERT_EQ(t.weights_version(), 1u) << t.seq();
  EXPECT_EQ(snn->blobs_accepted(), 0u);
}

TEST(SnnComponents, ANewerBlobIsSwappedInBetweenStepsAndTorquesSwitchVersionWithNoGap) {
  // GIVEN merged_snn v1 stepping a steady stream
  Rig rig({snn_spec("merged_snn", "snn", merged_v1_file("swap"))});
  rig.start();
  ASSERT_TRUE(rig.weights.pub.wait_for_matched(1, 5s));
  auto* snn = snn_of(rig.container.find("snn"));
  Stream stream(rig);
  ASSERT_TRUE(eventually([&] { return rig.torque.count() > 50; }));
  // WHEN a valid v2 (other weights, same shapes) arrives mid-stream
  rig.weights.send(weight_msg(test::blob(NetworkKind::merged, 2, 2)));
  ASSERT_TRUE(eventually([&] { return snn->blobs_accepted() == 1; }));
  const std::uint64_t after = stream.next;
  ASSERT_TRUE(eventually([&] { return rig.torque.count() > after + 50; }));
  stream.stop();
  ASSERT_TRUE(eventually([&] { return rig.torque.count() == stream.next; }));
  // THEN every seq has a torque, the version switches from 1 to 2 once and never goes back
  const auto got = rig.torque.got();
  expect_every_seq_once(got, stream.next);
  int switches = 0;
  for (std::size_t k = 1; k < got.size(); ++k) {
    ASSERT_GE(got[k].weights_version(), got[k - 1].weights_version()) << k;
    switches += got[k].weights_version() != got[k - 1].weights_version();
  }
  EXPECT_EQ(switches, 1);
  EXPECT_EQ(got.front().weights_version(), 1u);
  EXPECT_EQ(got.back().weights_version(), 2u);
  EXPECT_EQ(got.back().source(), "merged-s2");
  Component* c = rig.container.find("snn");
  ASSERT_TRUE(eventually([&] { return status_value(c, "weights_version") == 2.0; }));
  std::printf("validation of a 150-150-130 merged blob off the step path: %.2f ms\n",
              status_value(c, "validation_ms"));
}

TEST(SnnComponents, ALateJoinerStartsWithTheLatestBlob) {
  // GIVEN v2 then v3 published on `weights` before any SNN exists (reliable, TRANSIENT_LOCAL, depth 1)
  const std::string dir = test::temp_dir("late");
  const auto model = test::write_to(dir, "m.snnw", test::blob(NetworkKind::merged, 1, 1));
  const std::string vehicle = test::unique_vehicle("late");
  auto participant = std::make_shared<Participant>(DdsConfig{});
  test::Sender<msg::WeightBlob> trainer(QosProfile::Weights, "weights");
  ComponentContext ctx;
  ctx.participant = participant;
  ctx.name = "trainer";
  ctx.type = "test";
  ctx.vehicle = vehicle;
  ASSERT_TRUE(trainer.configure(ctx).ok);
  ASSERT_TRUE(trainer.activate().ok);
  ASSERT_TRUE(trainer.send(weight_msg(test::blob(NetworkKind::merged, 2, 2))));
  ASSERT_TRUE(trainer.send(weight_msg(test::blob(NetworkKind::merged, 3, 3))));
  // WHEN merged_snn starts later from its v1 file
  Rig rig({snn_spec("merged_snn", "snn", model)}, vehicle);
  rig.start();
  auto* snn = snn_of(rig.container.find("snn"));
  // THEN it swaps in v3 (the newest) and flies it
  ASSERT_TRUE(eventually([&] { return snn->blobs_accepted() == 1u; }));
  EXPECT_EQ(snn->weights_version(), 3u);
  for (std::uint64_t s = 0; s < 10; ++s) rig.send(s);
  ASSERT_TRUE(eventually([&] { return rig.torque.count() >= 10; }));
  for (const auto& t : rig.torque.got()) EXPECT_EQ(t.weights_version(), 3u);
  trainer.shutdown();
}

TEST(SnnComponents, TheBlobItFliesIsOnWeightsFlyingAtStartAndAfterEverySwap) {
  // GIVEN merged_snn flying its v1 file, and a reader of `weights_flying` that joins after it started
  const std::string dir = test::temp_dir("flying");
  const auto v1 = test::blob(NetworkKind::merged, 1, 1);
  const auto model = test::write_to(dir, "m.snnw", v1);
  const std::string vehicle = test::unique_vehicle("flying");
  Rig rig({snn_spec("merged_snn", "snn", model)}, vehicle);
  rig.start();
  auto* snn = snn_of(rig.container.find("snn"));
  auto participant = std::make_shared<Participant>(DdsConfig{});
  ComponentContext ctx;
  ctx.participant = participant;
  ctx.type = "test";
  ctx.vehicle = vehicle;
  ctx.name = "ground";
  test::Collector<msg::WeightBlob> ground(QosProfile::Weights, "weights_flying");
  ASSERT_TRUE(ground.configure(ctx).ok);
  ASSERT_TRUE(ground.activate().ok);
  // THEN it gets v1's bytes at once (TRANSIENT_LOCAL), kind and version named
  ASSERT_TRUE(eventually([&] { return ground.count() >= 1; }));
  EXPECT_EQ(ground.got().back().version(), 1u);
  EXPECT_EQ(ground.got().back().kind(), "merged");
  EXPECT_EQ(ground.got().back().data(), v1);
  // WHEN v2 arrives on `weights` and is swapped in, and a wrong-kind v3 is rejected
  ctx.name = "trainer";
  test::Sender<msg::WeightBlob> trainer(QosProfile::Weights, "weights");
  ASSERT_TRUE(trainer.configure(ctx).ok);
  ASSERT_TRUE(trainer.activate().ok);
  ASSERT_TRUE(trainer.pub.wait_for_matched(1, 5s));
  const auto v2 = test::blob(NetworkKind::merged, 2, 2);
  ASSERT_TRUE(trainer.send(weight_msg(v2)));
  ASSERT_TRUE(eventually([&] { return snn->blobs_accepted() == 1u; }));
  ASSERT_TRUE(trainer.send(weight_msg(test::blob(NetworkKind::controller, 3, 3))));
  ASSERT_TRUE(eventually([&] { return snn->blobs_rejected() == 1u; }));
  // THEN `weights_flying` carries v2 (what flies), and never the rejected one
  ASSERT_TRUE(eventually([&] { return !ground.got().empty() && ground.got().back().version() == 2u; }));
  EXPECT_EQ(ground.got().back().data(), v2);
  std::this_thread::sleep_for(200ms);
  for (const auto& b : ground.got()) EXPECT_NE(b.version(), 3u);
  trainer.shutdown();
  ground.shutdown();
}

TEST(SnnComponents, NanImuAndAStoppedStreamAreStaleInputWithANeutralFlaggedTorque) {
  // GIVEN merged_snn with a 40 ms imu deadline, flying
  const std::string dir = test::temp_dir("stale");
  const auto model = test::write_to(dir, "m.snnw", test::blob(NetworkKind::merged, 1, 1));
  Rig rig({component_from_args("merged_snn", "snn", {"model=" + model, "imu_deadline_ms=40"}, {})});
  rig.start();
  Component* c = rig.container.find("snn");
  auto* snn = snn_of(c);
  for (std::uint64_t s = 0; s < 20; ++s) rig.send(s);
  ASSERT_TRUE(eventually([&] { return rig.torque.count() >= 20; }));
  EXPECT_FALSE(snn->stale());
  // WHEN seq 20's imu has a NaN gyro
  Imu bad = imu_at(20);
  bad.gyro_x_dps = std::numeric_limits<float>::quiet_NaN();
  rig.send(20, true, bad);
  ASSERT_TRUE(eventually([&] { return rig.torque.count() >= 21; }));
  // THEN its torque is neutral and flagged stale, and status and the log say why
  auto t = rig.torque.got()[20];
  EXPECT_EQ(t.seq(), 20u);
  EXPECT_EQ(t.flags() & kTorqueStaleInput, kTorqueStaleInput);
  EXPECT_EQ(t.roll(), 0.0f);
  EXPECT_EQ(t.pitch(), 0.0f);
  EXPECT_EQ(t.yaw(), 0.0f);
  EXPECT_EQ(t.thrust(), 36000.0f);
  EXPECT_EQ(t.weights_version(), 1u);
  EXPECT_TRUE(snn->stale());
  EXPECT_THAT(last_error(c), HasSubstr("stale input: imu seq 20: gyro.x = nan"));
  ASSERT_TRUE(eventually([&] { return status_value(c, "stale_input") == 1.0; }));
  // WHEN a good imu follows, THEN the state clears and torques are unflagged again
  rig.send(21);
  ASSERT_TRUE(eventually([&] { return rig.torque.count() >= 22; }));
  EXPECT_EQ(rig.torque.got()[21].flags() & kTorqueStaleInput, 0u);
  EXPECT_FALSE(snn->stale());
  // WHEN the imu stream stops
  ASSERT_TRUE(eventually([&] { return snn->stale(); }, 2000ms));
  // THEN the deadline puts it in stale input, and a neutral stale torque repeats the last seq
  EXPECT_THAT(last_error(c), HasSubstr("imu stream stopped"));
  ASSERT_TRUE(eventually([&] { return rig.torque.count() >= 23; }));
  t = rig.torque.got()[22];
  EXPECT_EQ(t.seq(), 21u);
  EXPECT_EQ(t.flags() & kTorqueStaleInput, kTorqueStaleInput);
  EXPECT_EQ(t.roll(), 0.0f);
}

TEST(SnnComponents, WithAPublicKeyOnlyBlobsSignedByItAreFlown) {
  const std::string dir = test::temp_dir("sig");
  const auto trusted = snn_control::generate_key(), other = snn_control::generate_key();
  snn_control::save_key_pair(dir + "/trusted", trusted);
  const std::string pub = dir + "/trusted.pub";
  const auto v1 = test::blob(NetworkKind::merged, 1, 1);
  // GIVEN a key configured: an unsigned model file fails configure with the reason
  {
    Rig rig({snn_spec("merged_snn", "snn", test::write_to(dir, "u.snnw", v1), {"public_key=" + pub})});
    try {
      rig.container.start();
      FAIL() << "configure passed with an unsigned model";
    } catch (const std::exception& e) {
      EXPECT_THAT(e.what(), HasSubstr("unsigned"));
    }
  }
  // ... a signed one flies
  Rig rig({snn_spec("merged_snn", "snn", test::write_to(dir, "s.snnw", snn_control::sign_blob(v1, trusted)),
                    {"public_key=" + pub})});
  rig.start();
  ASSERT_TRUE(rig.weights.pub.wait_for_matched(1, 5s));
  Component* c = rig.container.find("snn");
  auto* snn = snn_of(c);
  // WHEN an unsigned v2 arrives, THEN it is rejected as unsigned
  rig.weights.send(weight_msg(test::blob(NetworkKind::merged, 2, 2)));
  ASSERT_TRUE(eventually([&] { return snn->blobs_rejected() == 1; }));
  EXPECT_THAT(last_error(c), HasSubstr("unsigned"));
  // WHEN v2 signed by another key arrives, THEN it is rejected naming the key
  rig.weights.send(weight_msg(snn_control::sign_blob(test::blob(NetworkKind::merged, 2, 2), other)));
  ASSERT_TRUE(eventually([&] { return snn->blobs_rejected() == 2; }));
  EXPECT_THAT(last_error(c), HasSubstr("signed by key " + snn_control::to_hex(other.public_key.id)));
  // WHEN v2 signed by the trusted key but altered afterwards arrives, THEN the signature fails
  auto altered = snn_control::sign_blob(test::blob(NetworkKind::merged, 2, 2), trusted);
  altered[snn::validate_blob(altered).contents->tensors.back().offset + 8] ^= 1;  // one weight bit
  test::fix_checksum(altered);
  rig.weights.send(weight_msg(altered));
  ASSERT_TRUE(eventually([&] { return snn->blobs_rejected() == 3; }));
  EXPECT_THAT(last_error(c), HasSubstr("does not verify"));
  EXPECT_EQ(snn->weights_version(), 1u);
  // WHEN v2 signed by the trusted key arrives, THEN it flies
  rig.weights.send(weight_msg(snn_control::sign_blob(test::blob(NetworkKind::merged, 2, 2), trusted)));
  ASSERT_TRUE(eventually([&] { return snn->blobs_accepted() == 1; }));
  EXPECT_EQ(snn->weights_version(), 2u);
}

TEST(SnnComponents, ABadModelFileFailsConfigureWithTheReason) {
  const std::string dir = test::temp_dir("cfg");
  const auto bad =
      test::write_to(dir, "bad.snnw", test::with_bad_checksum(test::blob(NetworkKind::merged, 1, 1)));
  const auto est = test::write_to(dir, "e.snnw", test::blob(NetworkKind::estimator, 1, 1));
  for (const auto& [file, reason] :
       {std::pair{bad, "checksum"}, std::pair{est, "holds the estimator network"},
        std::pair{dir + "/missing.snnw", "cannot read the model"}}) {
    Rig rig({snn_spec("merged_snn", "snn", file)});
    try {
      rig.container.start();
      FAIL() << file;
    } catch (const std::exception& e) {
      EXPECT_THAT(e.what(), HasSubstr(reason)) << file;
    }
  }
}

TEST(SnnComponents, WeightsPushFromARealProcessIsSwappedIn) {
  // GIVEN merged_snn v1 in this process
  const std::string dir = test::temp_dir("push");
  const auto model = test::write_to(dir, "m.snnw", test::blob(NetworkKind::merged, 1, 1));
  const auto v2 = test::write_to(dir, "v2.snnw", test::blob(NetworkKind::merged, 2, 2));
  Rig rig({snn_spec("merged_snn", "snn", model)});
  rig.start();
  auto* snn = snn_of(rig.container.find("snn"));
  // WHEN `snnpilot weights push v2.snnw` runs as its own process
  test::Process push({std::string(SNNPILOT_BINARY_DIR) + "/bin/snnpilot", "weights", "push", v2, "--vehicle",
                      rig.spec.vehicle, "--wait-s", "10"},
                     dir + "/push");
  const auto code = push.wait_for(20s);
  // THEN it exits 0 having been acknowledged, and the component flies v2
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << push.out() << push.err();
  EXPECT_THAT(push.out(), HasSubstr("1 subscriber(s), all acknowledged"));
  EXPECT_THAT(push.out(), HasSubstr("snn: swapped in, flying v2"));
  ASSERT_TRUE(eventually([&] { return snn->weights_version() == 2u; }));
}

TEST(SnnComponents, APushTheReceiverRefusesExitsNonZeroWithItsReason) {
  // GIVEN merged_snn flying v2, and blobs it must not take: an older version and a controller network
  const std::string dir = test::temp_dir("push_refused");
  const auto model = test::write_to(dir, "m.snnw", test::blob(NetworkKind::merged, 1, 2));
  const auto v1 = test::write_to(dir, "v1.snnw", test::blob(NetworkKind::merged, 2, 1));
  const auto ctrl = test::write_to(dir, "c.snnw", test::blob(NetworkKind::controller, 3, 3));
  Rig rig({snn_spec("merged_snn", "snn", model)});
  rig.start();
  auto* snn = snn_of(rig.container.find("snn"));
  const std::string bin = std::string(SNNPILOT_BINARY_DIR) + "/bin/snnpilot";
  const std::pair<std::string, std::string> cases[] = {
      {v1, "snn: REJECTED (stale version), still flying v2"},
      {ctrl, "no subscriber flies a controller network: nothing took it"}};
  for (const auto& [file, want] : cases) {
    // WHEN `snnpilot weights push` sends it
    test::Process push({bin, "weights", "push", file, "--vehicle", rig.spec.vehicle, "--wait-s", "10"},
                       dir + "/push");
    const auto code = push.wait_for(20s);
    // THEN it was delivered, but the command says the receiver did not take it, and exits 2
    ASSERT_TRUE(code.has_value()) << file;
    EXPECT_EQ(*code, 2) << push.out() << push.err();
    EXPECT_THAT(push.out(), HasSubstr("all acknowledged")) << file;
    EXPECT_THAT(push.out(), HasSubstr(want)) << push.out();
  }
  // AND the component still flies v2
  EXPECT_EQ(snn->weights_version(), 2u);
}

TEST(SnnCli, FlyAndSteptestRunEndToEndWithSnnControllersAndReportActivity) {
  const std::string dir = test::temp_dir("fly");
  const auto m = test::write_to(dir, "m.snnw", test::blob(NetworkKind::merged, 1, 1));
  const auto e = test::write_to(dir, "e.snnw", test::blob(NetworkKind::estimator, 1, 1));
  const auto c = test::write_to(dir, "c.snnw", test::blob(NetworkKind::controller, 1, 1));
  const std::string bin = std::string(SNNPILOT_BINARY_DIR) + "/bin/snnpilot";
  test::Process fly({bin, "fly", "--controller", "snn", "--model", m, "--seconds", "2"}, dir + "/fly");
  ASSERT_EQ(fly.wait_for(30s), std::optional<int>(0)) << fly.err();
  EXPECT_THAT(fly.out(), HasSubstr("fly: controller merged-s1"));
  EXPECT_THAT(fly.out(), HasSubstr("snn merged v1: activity"));
  test::Process step({bin, "steptest", "--controller", "split", "--estimator", e, "--model", c, "--runs", "1",
                      "--svg", dir + "/s.svg"},
                     dir + "/step");
  ASSERT_EQ(step.wait_for(30s), std::optional<int>(0)) << step.err();
  EXPECT_THAT(step.out(), HasSubstr("snn estimator v1: activity"));
  EXPECT_THAT(step.out(), HasSubstr("snn controller v1: activity"));
  test::Process wrong({bin, "fly", "--controller", "split", "--model", c}, dir + "/wrong");
  EXPECT_EQ(wrong.wait_for(30s), std::optional<int>(1));
  EXPECT_THAT(wrong.err(), HasSubstr("--controller split needs --estimator EST.snnw"));
  EXPECT_THAT(wrong.err(), HasSubstr("--model CTRL.snnw"));
}
