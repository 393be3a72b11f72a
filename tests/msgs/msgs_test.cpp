// Every generated topic type goes through Fast-CDR (the PubSubType's serialize/deserialize, as the
// middleware does it) and comes back unchanged: fields, sequences, bounds.
#include <gtest/gtest.h>

#include <random>

#include "snnpilot/framework/type_support.hpp"

using namespace snnpilot;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

template <class T>
T roundtrip(const T& in, std::uint32_t* wire_size = nullptr) {
  typename framework::PubSubTypeOf<T>::type support;
  T copy = in;
  const std::uint32_t size = support.getSerializedSizeProvider(&copy)();
  SerializedPayload_t payload(size);
  EXPECT_TRUE(support.serialize(&copy, &payload)) << support.getName();
  EXPECT_LE(payload.length, size);
  if (wire_size) *wire_size = payload.length;
  T out;
  EXPECT_TRUE(support.deserialize(&payload, &out)) << support.getName();
  return out;
}

// Distinct values per field so a swapped or dropped field shows.
float f(int i) {
  return 0.25f * static_cast<float>(i) - 3.0f;
}

}  // namespace

TEST(Msgs, TypeNamesFollowRos2Convention) {
  framework::PubSubTypeOf<msg::Imu>::type imu;
  EXPECT_STREQ(imu.getName(), "snnpilot::msg::dds_::Imu_");
  framework::PubSubTypeOf<msg::WeightBlob>::type blob;
  EXPECT_STREQ(blob.getName(), "snnpilot::msg::dds_::WeightBlob_");
}

TEST(Msgs, ImuRoundTrip) {
  msg::Imu m;
  m.seq(123456789012ULL);
  m.stamp_ns(-42);
  m.gyro_x_dps(f(1));
  m.gyro_y_dps(f(2));
  m.gyro_z_dps(f(3));
  m.acc_x_g(f(4));
  m.acc_y_g(f(5));
  m.acc_z_g(f(6));
  EXPECT_EQ(roundtrip(m), m);
}

TEST(Msgs, SetpointEstimateTorquePoseRoundTrip) {
  msg::AttitudeSetpoint sp;
  sp.seq(7);
  sp.stamp_ns(8);
  sp.roll_deg(10.f);
  sp.pitch_deg(-5.f);
  sp.yaw_rate_dps(30.f);
  sp.thrust(36000.f);
  EXPECT_EQ(roundtrip(sp), sp);

  msg::AttitudeEstimate est;
  est.seq(9);
  est.roll_deg(f(1));
  est.pitch_deg(f(2));
  est.yaw_deg(f(3));
  est.source("estimator");
  est.weights_version(17);
  EXPECT_EQ(roundtrip(est), est);

  msg::TorqueCommand t;
  t.seq(10);
  t.roll(-32768.f);
  t.pitch(32767.f);
  t.yaw(f(3));
  t.integral_roll(f(4));
  t.integral_pitch(f(5));
  t.thrust(f(6));
  t.source("merged");
  t.weights_version(99);
  t.flags(0x5);
  EXPECT_EQ(roundtrip(t), t);

  msg::Pose p;
  p.seq(11);
  p.x_m(1.0);
  p.y_m(-2.0);
  p.z_m(0.5);
  p.vx_mps(0.1);
  p.qw(0.70710678118654752);
  p.qz(0.70710678118654752);
  p.roll_deg(1.f);
  p.rate_z_dps(-3.f);
  EXPECT_EQ(roundtrip(p), p);
}

TEST(Msgs, TrainingSampleRoundTripEveryField) {
  msg::TrainingSample s;
  s.seq(1);
  s.stamp_ns(2);
  s.flight_id(3);
  s.timestamp(f(0));
  s.gyro_x(f(1));
  s.gyro_y(f(2));
  s.gyro_z(f(3));
  s.acc_x(f(4));
  s.acc_y(f(5));
  s.acc_z(f(6));
  s.controller_roll(f(7));
  s.controller_pitch(f(8));
  s.controller_rollRate(f(9));
  s.controller_pitchRate(f(10));
  s.controller_yawRate(f(11));
  s.controller_actuatorThrust(f(12));
  s.stateEstimate_roll(f(13));
  s.stateEstimate_pitch(f(14));
  s.stateEstimate_yaw(f(15));
  s.pid_attitude_roll_output(f(16));
  s.pid_attitude_pitch_output(f(17));
  s.pid_attitude_yaw_output(f(18));
  s.pid_attitude_roll_outI(f(19));
  s.pid_attitude_pitch_outI(f(20));
  s.pid_attitude_yaw_outI(f(21));
  s.pid_rate_roll_output(f(22));
  s.pid_rate_pitch_output(f(23));
  s.pid_rate_yaw_output(f(24));
  s.pid_rate_roll_outP(f(25));
  s.pid_rate_pitch_outP(f(26));
  s.pid_rate_yaw_outP(f(27));
  s.pid_rate_roll_outI(f(28));
  s.pid_rate_pitch_outI(f(29));
  s.pid_rate_yaw_outI(f(30));
  s.pid_rate_roll_outD(f(31));
  s.pid_rate_pitch_outD(f(32));
  s.pid_rate_yaw_outD(f(33));
  s.flown_by("expert");
  const auto out = roundtrip(s);
  EXPECT_EQ(out, s);
  EXPECT_FLOAT_EQ(out.pid_rate_yaw_outD(), f(33));
}

TEST(Msgs, WeightBlobUnboundedSequenceRoundTrip) {
  // GIVEN a blob as large as a full merged network and then some (1 MiB of pseudo-random bytes)
  msg::WeightBlob b;
  b.seq(5);
  b.model_name("merged");
  b.kind("merged");
  b.version(1234);
  std::mt19937 rng(1);
  std::vector<std::uint8_t> bytes(1 << 20);
  for (auto& x : bytes) x = static_cast<std::uint8_t>(rng());
  b.data(bytes);
  // WHEN it is serialised and read back THEN every byte is there
  std::uint32_t wire = 0;
  const auto out = roundtrip(b, &wire);
  EXPECT_EQ(out, b);
  EXPECT_EQ(out.data().size(), bytes.size());
  EXPECT_GT(wire, bytes.size());
  // AND an empty blob round-trips too
  b.data().clear();
  EXPECT_EQ(roundtrip(b), b);
}

TEST(Msgs, ComponentStatusAtItsBounds) {
  // GIVEN a status with every bounded member full: strings at their bound, 32 values
  msg::ComponentStatus s;
  s.seq(1);
  s.name(std::string(64, 'n'));
  s.type(std::string(64, 't'));
  s.state(msg::ACTIVE);
  s.received(1);
  s.published(2);
  s.errors(3);
  s.last_error(std::string(256, 'e'));
  for (int i = 0; i < 32; ++i) {
    msg::StatusValue v;
    v.name(std::string(48, static_cast<char>('a' + i % 26)));
    v.value(i * 0.5);
    s.values().push_back(v);
  }
  // THEN it fits the type's maximum size and comes back unchanged
  framework::PubSubTypeOf<msg::ComponentStatus>::type support;
  std::uint32_t wire = 0;
  EXPECT_EQ(roundtrip(s, &wire), s);
  EXPECT_LE(wire, support.m_typeSize);
  EXPECT_EQ(std::string(roundtrip(s).last_error().c_str()).size(), 256u);
  // AND a bounded string silently keeps only its bound (fixed_string): longer text is cut, not overflowed
  msg::ComponentStatus t;
  t.name(std::string(100, 'x'));
  EXPECT_EQ(std::string(t.name().c_str()).size(), 64u);
}

TEST(Msgs, TruncatedPayloadIsRejectedNotCrashed) {
  // GIVEN a serialised TorqueCommand cut short
  msg::TorqueCommand t;
  t.source("merged");
  framework::PubSubTypeOf<msg::TorqueCommand>::type support;
  SerializedPayload_t payload(support.getSerializedSizeProvider(&t)());
  ASSERT_TRUE(support.serialize(&t, &payload));
  payload.length = 10;
  // THEN deserialising it fails cleanly
  msg::TorqueCommand out;
  EXPECT_FALSE(support.deserialize(&payload, &out));
}
