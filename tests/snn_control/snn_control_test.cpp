// snn_control without DDS: column binding by name, the merged and split Controllers, thrust-0 resets,
// activity figures, and the weight checks (every rejection kind, Ed25519 signatures).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <cmath>
#include <limits>

#include "blobs.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/snn/merge.hpp"
#include "snnpilot/snn_control/snn_controllers.hpp"
#include "snnpilot/snn_control/weights_check.hpp"

using namespace snnpilot;
using namespace snnpilot::snn_control;
using snn::NetworkKind;
using ::testing::HasSubstr;

namespace {

Imu imu_at(std::uint64_t seq, snn::Rng& rng) {
  Imu m;
  m.seq = seq;
  m.gyro_x_dps = static_cast<float>(rng.uniform(-200, 200));
  m.gyro_y_dps = static_cast<float>(rng.uniform(-200, 200));
  m.gyro_z_dps = static_cast<float>(rng.uniform(-200, 200));
  m.acc_x_g = static_cast<float>(rng.uniform(-0.4, 0.4));
  m.acc_y_g = static_cast<float>(rng.uniform(-0.4, 0.4));
  m.acc_z_g = static_cast<float>(rng.uniform(0.6, 1.4));
  return m;
}

AttitudeSetpoint setpoint_at(std::uint64_t seq, snn::Rng& rng, float thrust = 36000) {
  AttitudeSetpoint s;
  s.seq = seq;
  s.roll_deg = static_cast<float>(rng.uniform(-15, 15));
  s.pitch_deg = static_cast<float>(rng.uniform(-15, 15));
  s.yaw_rate_dps = static_cast<float>(rng.uniform(-90, 90));
  s.thrust = thrust;
  return s;
}

std::shared_ptr<const snn::CompiledNetwork> net(NetworkKind k, std::uint64_t seed,
                                                std::uint64_t version = 1) {
  return snn::CompiledNetwork::compile(test::tuned(k, seed, version));
}

}  // namespace

TEST(Columns, EveryInputColumnReadsTheMessageFieldOfItsName) {
  // GIVEN messages whose every field holds a distinct number
  Imu imu;
  imu.gyro_x_dps = 1, imu.gyro_y_dps = 2, imu.gyro_z_dps = 3, imu.acc_x_g = 4, imu.acc_y_g = 5,
  imu.acc_z_g = 6;
  AttitudeSetpoint sp;
  sp.roll_deg = 7, sp.pitch_deg = 8, sp.yaw_rate_dps = 9, sp.thrust = 10;
  AttitudeEstimate est;
  est.roll_deg = 11, est.pitch_deg = 12;
  const std::map<std::string, float> by_name = {{"gyro.x", 1},
                                                {"gyro.y", 2},
                                                {"gyro.z", 3},
                                                {"acc.x", 4},
                                                {"acc.y", 5},
                                                {"acc.z", 6},
                                                {"controller.roll", 7},
                                                {"controller.pitch", 8},
                                                {"controller.yawRate", 9},
                                                {"stateEstimate.roll", 11},
                                                {"stateEstimate.pitch", 12}};
  for (auto kind : {NetworkKind::estimator, NetworkKind::controller, NetworkKind::merged}) {
    const auto& spec = snn::network_spec(kind);
    // WHEN the binding of the kind gathers the network input
    const auto b = ColumnBinding::for_spec(spec);
    std::vector<float> x(spec.inputs.size(), -1);
    b.gather(imu, sp, &est, x);
    // THEN the column named N holds the field N (the controller lists pitch before roll: no position
    // assumption would get both right)
    for (const auto& c : spec.inputs) EXPECT_EQ(x[spec.input_index(c.name)], by_name.at(c.name)) << c.name;
  }
}

TEST(Columns, OutputsLandInTheFieldsOfTheirNamesAndYawIsNotNegated) {
  // GIVEN the controller's outputs 1, 2, 3 in spec order and the estimator's 4, 5
  const auto& cs = snn::network_spec(NetworkKind::controller);
  TorqueCommand t;
  std::vector<float> y = {1, 2, 3};
  ColumnBinding::for_spec(cs).scatter(y, &t, nullptr);
  EXPECT_EQ(t.roll, y[cs.output_index("pid_rate.roll_output")]);
  EXPECT_EQ(t.pitch, y[cs.output_index("pid_rate.pitch_output")]);
  EXPECT_EQ(t.yaw, y[cs.output_index("pid_rate.yaw_output")]);  // pid_rate.yaw_output as is
  const auto& es = snn::network_spec(NetworkKind::estimator);
  AttitudeEstimate e;
  std::vector<float> ye = {4, 5};
  ColumnBinding::for_spec(es).scatter(ye, nullptr, &e);
  EXPECT_EQ(e.pitch_deg, ye[es.output_index("stateEstimate.pitch")]);
  EXPECT_EQ(e.roll_deg, ye[es.output_index("stateEstimate.roll")]);
}

TEST(Columns, AnUnknownColumnNameIsAnErrorNamingIt) {
  snn::NetworkSpec spec = snn::network_spec(NetworkKind::estimator);
  spec.inputs[2].name = "gyro.w";
  try {
    ColumnBinding::for_spec(spec);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("`gyro.w`"));
  }
}

TEST(SnnControllers, MergedNetworkFliesLikeTheSplitPairItWasMergedFrom) {
  // GIVEN an estimator and a controller, their merge, and the two Controllers built from them
  const auto ep = test::tuned(NetworkKind::estimator, 11), cp = test::tuned(NetworkKind::controller, 12);
  SplitSnnController split(snn::CompiledNetwork::compile(ep), snn::CompiledNetwork::compile(cp));
  MergedSnnController merged(snn::CompiledNetwork::compile(snn::merge(ep, cp)));
  // (without take-off priming: the merged network primes as one, the pair stage by stage)
  split.estimator().stage().set_prime_steps(0);
  split.controller().stage().set_prime_steps(0);
  merged.stage().set_prime_steps(0);
  // WHEN both fly the same 3000 random steps
  snn::Rng rng(5);
  int agree = 0, spiking = 0;
  double max_torque = 0;
  constexpr int kSteps = 3000;
  for (int t = 0; t < kSteps; ++t) {
    const Imu imu = imu_at(t, rng);
    const AttitudeSetpoint sp = setpoint_at(t, rng);
    const TorqueCommand a = split.step(imu, sp), b = merged.step(imu, sp);
    ASSERT_EQ(a.seq, imu.seq);
    const double tol = 1e-3 * (1.0 + std::abs(a.roll) + std::abs(a.pitch) + std::abs(a.yaw));
    if (std::abs(a.roll - b.roll) <= tol && std::abs(a.pitch - b.pitch) <= tol &&
        std::abs(a.yaw - b.yaw) <= tol)
      ++agree;
    max_torque = std::max({max_torque, double(std::abs(a.roll)), double(std::abs(a.yaw))});
    spiking += merged.stage().last().total_spikes() > 0;
  }
  // THEN the torques agree to float rounding on all but the rare steps where a membrane within rounding
  // of its threshold spikes in one network only (snn_runtime's merge test; its effect decays in a few steps)
  std::printf("torques agree on %d of %d steps\n", agree, kSteps);
  EXPECT_GE(agree, kSteps * 97 / 100) << "agreeing steps";
  EXPECT_GT(max_torque, 1.0);       // not trivially zero
  EXPECT_GE(spiking, kSteps - 10);  // the networks spike (the first step or so may be silent)
}

TEST(SnnControllers, ThrustZeroResetsTheNetworkAndCommandsZeroTorque) {
  // GIVEN a merged controller that has flown 500 steps, and a fresh one
  const auto n = net(NetworkKind::merged, 21);
  MergedSnnController flown(n), fresh(n);
  snn::Rng rng(3);
  for (int t = 0; t < 500; ++t) flown.step(imu_at(t, rng), setpoint_at(t, rng));
  // WHEN one step has thrust 0 (motors off)
  const TorqueCommand off = flown.step(imu_at(500, rng), setpoint_at(500, rng, 0.0f));
  // THEN it commands zero torque with the running version ...
  EXPECT_EQ(off.roll, 0);
  EXPECT_EQ(off.pitch, 0);
  EXPECT_EQ(off.yaw, 0);
  EXPECT_EQ(off.weights_version, 1u);
  // ... and from then on flies exactly as a network started from zero state
  snn::Rng r1(9), r2(9);
  for (int t = 501; t < 800; ++t) {
    const TorqueCommand a = flown.step(imu_at(t, r1), setpoint_at(t, r1));
    const TorqueCommand b = fresh.step(imu_at(t, r2), setpoint_at(t, r2));
    ASSERT_EQ(a.roll, b.roll) << t;
    ASSERT_EQ(a.yaw, b.yaw) << t;
  }
}

TEST(SnnControllers, TheFirstStepOfAFlightPrimesTheNetworkOnItsInput) {
  // GIVEN a merged controller, and its network stepped by hand from the zero state
  const auto n = net(NetworkKind::merged, 21);
  MergedSnnController primed(n), cold(n);
  cold.stage().set_prime_steps(0);
  snn::Rng rng(3);
  const Imu imu = imu_at(0, rng);
  const AttitudeSetpoint sp = setpoint_at(0, rng);
  std::vector<float> x(static_cast<std::size_t>(n->n_inputs())), y(static_cast<std::size_t>(n->n_outputs()));
  primed.stage().binding().gather(imu, sp, nullptr, x);
  snn::NetworkState st = n->make_state();
  for (int k = 0; k < snn::kTakeoffPrimeSteps; ++k) n->step_event(st, x, y);
  n->clear_integrators(st);
  n->step_event(st, x, y);
  TorqueCommand by_hand;
  primed.stage().binding().scatter(y, &by_hand, nullptr);
  // WHEN the controllers take their first step
  const TorqueCommand a = primed.step(imu, sp), c = cold.step(imu, sp);
  // THEN the primed one commands what the primed-by-hand network outputs, the unprimed one does not,
  // and only the flight's step is counted
  EXPECT_FLOAT_EQ(a.roll, by_hand.roll);
  EXPECT_FLOAT_EQ(a.pitch, by_hand.pitch);
  EXPECT_FLOAT_EQ(a.yaw, by_hand.yaw);
  EXPECT_NE(c.roll, a.roll);
  EXPECT_EQ(primed.stage().totals().steps, 1u);
  EXPECT_TRUE(primed.stage().primed());
  // AND thrust 0 makes the next flight prime again
  primed.step(imu_at(1, rng), setpoint_at(1, rng, 0.0f));
  EXPECT_FALSE(primed.stage().primed());
  EXPECT_FLOAT_EQ(primed.step(imu, sp).roll, by_hand.roll);
}

TEST(SnnControllers, SplitThrustZeroResetsBothNetworks) {
  const auto e = net(NetworkKind::estimator, 31), c = net(NetworkKind::controller, 32);
  SplitSnnController flown(e, c), fresh(e, c);
  snn::Rng rng(3);
  for (int t = 0; t < 300; ++t) flown.step(imu_at(t, rng), setpoint_at(t, rng));
  flown.step(imu_at(300, rng), setpoint_at(300, rng, 0.0f));
  snn::Rng r1(4), r2(4);
  for (int t = 301; t < 500; ++t) {
    const TorqueCommand a = flown.step(imu_at(t, r1), setpoint_at(t, r1));
    const TorqueCommand b = fresh.step(imu_at(t, r2), setpoint_at(t, r2));
    ASSERT_EQ(a.pitch, b.pitch) << t;
    ASSERT_EQ(flown.last_estimate().roll_deg, fresh.last_estimate().roll_deg) << t;
  }
}

TEST(SnnControllers, ReportActivitySynapticOpsAndStepTime) {
  MergedSnnController m(net(NetworkKind::merged, 41));
  snn::Rng rng(1);
  for (int t = 0; t < 200; ++t) m.step(imu_at(t, rng), setpoint_at(t, rng));
  const auto r = activity_report(m.stage());
  EXPECT_EQ(r.steps, 200u);
  EXPECT_GT(r.activity, 0.02);
  EXPECT_LT(r.activity, 0.6);
  EXPECT_GT(r.ops_per_step, 100);
  EXPECT_GT(r.step_us_mean, 0);
  EXPECT_GE(r.step_us_max, r.step_us_mean);
}

TEST(SnnControllers, NonFiniteImuIsFlaggedStaleAndTorqueStaysFinite) {
  MergedSnnController m(net(NetworkKind::merged, 41));
  snn::Rng rng(1);
  Imu imu = imu_at(0, rng);
  imu.gyro_y_dps = std::numeric_limits<float>::quiet_NaN();
  const TorqueCommand t = m.step(imu, setpoint_at(0, rng));
  EXPECT_TRUE(t.flags & kTorqueStaleInput);
  EXPECT_TRUE(std::isfinite(t.roll) && std::isfinite(t.pitch) && std::isfinite(t.yaw));
  char why[128];
  EXPECT_TRUE(imu_problem(imu, {}, why, sizeof why));
  EXPECT_THAT(why, HasSubstr("gyro.y = nan"));
  imu.gyro_y_dps = 2000;  // saturated: a real reading
  EXPECT_FALSE(imu_problem(imu, {}, why, sizeof why));
  imu.gyro_y_dps = 2500;
  EXPECT_TRUE(imu_problem(imu, {}, why, sizeof why));
  EXPECT_THAT(why, HasSubstr("gyro.y = 2500 outside +-2100"));
}

TEST(SnnControllers, AWrongKindOfNetworkIsRefusedWithTheFix) {
  EXPECT_THROW(MergedSnnController(net(NetworkKind::controller, 1)), Error);
  const std::string dir = test::temp_dir("kind");
  const auto f = test::write_to(dir, "e.snnw", test::blob(NetworkKind::estimator, 1, 1));
  try {
    load_network_file(f, NetworkKind::merged);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds the estimator network, but the merged network is needed"));
  }
}

// ---- weight checks ------------------------------------------------------------------------------------

struct BadBlobCase {
  const char* name;
  std::vector<std::uint8_t> (*make)();
  const char* reason;  // what the verdict must say
};

const BadBlobCase kBadBlobs[] = {
    {"truncated",
     [] {
       auto b = test::blob(NetworkKind::merged, 1, 2);
       b.resize(b.size() / 2);
       return b;
     },
     "truncated"},
    {"wrong_magic",
     [] {
       auto b = test::blob(NetworkKind::merged, 1, 2);
       b[0] = 'X';
       return b;
     },
     "magic"},
    {"wrong_shapes", [] { return test::smaller(NetworkKind::merged, 1, 2); }, "shape"},
    {"nan", [] { return test::with_nan(test::blob(NetworkKind::merged, 1, 2)); }, "non-finite"},
    {"bad_checksum", [] { return test::with_bad_checksum(test::blob(NetworkKind::merged, 1, 2)); },
     "checksum"},
    {"stale_version", [] { return test::blob(NetworkKind::merged, 2, 1); }, "stale version"},
    {"wrong_kind", [] { return test::blob(NetworkKind::controller, 1, 2); }, "holds the controller network"},
};

class BadBlob : public ::testing::TestWithParam<BadBlobCase> {};

TEST_P(BadBlob, IsRejectedWithItsReason) {
  // GIVEN a running merged network v1
  const auto running = test::tuned(NetworkKind::merged, 1, 1);
  // WHEN a bad blob is checked against it
  const auto v = check_weights(GetParam().make(), NetworkKind::merged, &running, nullptr);
  // THEN it is refused, the reason says why, and no network comes with it
  EXPECT_FALSE(v.ok);
  EXPECT_THAT(v.reason + " " + v.issue, HasSubstr(GetParam().reason));
  EXPECT_EQ(v.network, nullptr);
}

INSTANTIATE_TEST_SUITE_P(Weights, BadBlob, ::testing::ValuesIn(kBadBlobs),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Weights, ANewerValidBlobPassesWithACompiledNetwork) {
  const auto running = test::tuned(NetworkKind::merged, 1, 1);
  const auto v = check_weights(test::blob(NetworkKind::merged, 2, 5), NetworkKind::merged, &running, nullptr);
  ASSERT_TRUE(v.ok) << v.reason;
  EXPECT_EQ(v.version, 5u);
  ASSERT_NE(v.network, nullptr);
  EXPECT_EQ(v.network->version(), 5u);
}

TEST(Weights, WithAKeyOnlyABlobSignedByItPasses) {
  // GIVEN two key pairs and a component trusting the first
  const SecretKey trusted = generate_key(), other = generate_key();
  const auto running = test::tuned(NetworkKind::merged, 1, 1);
  const auto b = test::blob(NetworkKind::merged, 2, 2);
  const PublicKey* key = &trusted.public_key;
  // WHEN / THEN unsigned: refused, the fix named
  auto v = check_weights(b, NetworkKind::merged, &running, key);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.issue, "unsigned");
  EXPECT_THAT(v.reason, HasSubstr("sign it with the secret key"));
  // signed by another key: refused, both key ids named
  v = check_weights(sign_blob(b, other), NetworkKind::merged, &running, key);
  EXPECT_FALSE(v.ok);
  EXPECT_THAT(v.reason, HasSubstr(to_hex(other.public_key.id)));
  EXPECT_THAT(v.reason, HasSubstr(to_hex(trusted.public_key.id)));
  // signed by the trusted key, then one signature byte changed: refused
  auto s = sign_blob(b, trusted);
  auto tampered = s;
  tampered[tampered.size() - 1] ^= 1;
  v = check_weights(tampered, NetworkKind::merged, &running, key);
  EXPECT_FALSE(v.ok);
  EXPECT_THAT(v.reason, HasSubstr("does not verify"));
  // signed by the trusted key: passes (and signing twice replaces, not appends)
  v = check_weights(sign_blob(s, trusted), NetworkKind::merged, &running, key);
  EXPECT_TRUE(v.ok) << v.reason;
  // without a key, signatures are not required
  EXPECT_TRUE(check_weights(b, NetworkKind::merged, &running, nullptr).ok);
}

TEST(Weights, KeyFilesRoundTripAndABadOneNamesTheProblem) {
  const std::string dir = test::temp_dir("keys");
  const SecretKey k = generate_key();
  save_key_pair(dir + "/k", k);
  EXPECT_EQ(load_public_key(dir + "/k.pub").bytes, k.public_key.bytes);
  EXPECT_EQ(load_secret_key(dir + "/k.key").bytes, k.bytes);
  EXPECT_EQ(load_secret_key(dir + "/k.key").public_key.id, k.public_key.id);
  try {
    load_public_key(dir + "/k.key");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("give the .pub file"));
  }
  // AND the secret is its owner's only, and a key file saved with a byte-order mark still reads
  EXPECT_EQ(std::filesystem::status(dir + "/k.key").permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  std::ifstream in(dir + "/k.pub");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/bom.pub") << "\xEF\xBB\xBF" << text;
  EXPECT_EQ(load_public_key(dir + "/bom.pub").bytes, k.public_key.bytes);
}
