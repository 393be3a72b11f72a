// bridge_serial over a pseudo-terminal pair: the test plays the other end of the UART byte for byte.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <mutex>

#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/protocol/deck_uart.h"
#include "snnpilot/serial/serial_port.hpp"
#include "test_util.hpp"

using namespace snnpilot;
using namespace snnpilot::framework;
using namespace std::chrono_literals;

namespace {

/// A stand-in controller: torque = 10 × gyro, integral = thrust / 1000, same seq as the imu.
class EchoController : public Component {
 public:
  static ParamTable parameters() { return {}; }

 protected:
  void on_configure() override {
    pub_ = create_publisher<msg::TorqueCommand>("torque", QosProfile::Command);
    create_subscription<msg::AttitudeSetpoint>(
        "setpoint", QosProfile::Command, [this](const msg::AttitudeSetpoint& s) { thrust_ = s.thrust(); });
    create_subscription<msg::Imu>("imu", QosProfile::Sensor, [this](const msg::Imu& m) {
      msg::TorqueCommand t;
      t.seq(m.seq());
      t.roll(10 * m.gyro_x_dps());
      t.pitch(10 * m.gyro_y_dps());
      t.yaw(10 * m.gyro_z_dps());
      t.integral_roll(thrust_ / 1000);
      pub_.publish(t);
    });
  }

 private:
  Publisher<msg::TorqueCommand> pub_;
  float thrust_ = 0;
};
SNNPILOT_REGISTER_COMPONENT(EchoController, "test_echo_controller", "test");

struct Pty {
  int master = -1, slave = -1;
  std::string slave_name;
  Pty() {
    char name[256];
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    slave_name = name;
  }
  ~Pty() {
    ::close(master);
    ::close(slave);
  }
};

PipelineSpec spec_with(const std::string& device, const std::string& role, bool with_echo, int timeout_us) {
  PipelineSpec spec;
  spec.vehicle = test::unique_vehicle("serial");
  spec.components.push_back(component_from_args(
      "bridge_serial", "bridge",
      {"device=" + device, "role=" + role, "reply_timeout_us=" + std::to_string(timeout_us)}, {}));
  if (with_echo) spec.components.push_back(component_from_args("test_echo_controller", "echo", {}, {}));
  return spec;
}

/// bridge_serial as the deck on the slave end of a pty, started (with the echo controller behind it or
/// not), and the test as the Crazyflie on the master end: its port and a parser of the deck's replies.
struct DeckRig {
  Pty pty;
  Container c;
  serial::SerialPort cf;
  SnnDeckParser parser;
  DeckRig(bool with_echo, int timeout_us) : c(spec_with(pty.slave_name, "deck", with_echo, timeout_us)) {
    c.start();
    cf = serial::SerialPort::from_fd(::dup(pty.master), SNN_DECK_BAUD, "master");
    snn_deck_parser_init(&parser, SNN_DECK_REPLY_FRAME_LEN);
  }
};

double status_value(Component* c, const std::string& name) {
  const auto status = c->status();  // keep the temporary alive for the loop
  for (const auto& v : status.values())
    if (std::string(v.name().c_str()) == name) return v.value();
  return -1;
}

/// Reads one reply frame from the master side within `timeout`.
bool read_reply(serial::SerialPort& port, SnnDeckParser& parser, SnnDeckReplyFrame& out,
                std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  std::uint8_t b, frame[SNN_DECK_MAX_FRAME_LEN];
  while (std::chrono::steady_clock::now() < end) {
    if (port.read_some(&b, 1, 1ms) != 1) continue;
    if (snn_deck_parser_push(&parser, b, frame))
      return snn_deck_decode_reply(frame, SNN_DECK_REPLY_FRAME_LEN, &out);
  }
  return false;
}

SnnDeckCfFrame cf_frame(int i) {
  SnnDeckCfFrame f{};
  f.thrust = 30000.f + static_cast<float>(i % 100);
  f.roll_deg = 1.f;
  f.gyro_x_dps = static_cast<float>(i % 1000) * 0.5f;
  f.gyro_y_dps = -static_cast<float>(i % 700);
  f.gyro_z_dps = 3.f;
  f.acc_z_g = 1.f;
  return f;
}

}  // namespace

TEST(SerialBridge, DeckRoleAnswers10000FramesAt500HzWithNoneLost) {
  // GIVEN bridge_serial as the deck on one end of a pty and the test as the Crazyflie on the other
  // (Timeouts are generous: CI shares two cores with other tests; a late reply must not be read as the
  // next frame's.)
  DeckRig deck(true, 100000);
  // WHEN 10,000 frames go out at 500 Hz (each waits for its reply, as the Crazyflie does)
  int answered = 0, wrong = 0;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < 10000; ++i) {
    std::this_thread::sleep_until(next);
    next += 2ms;
    const auto f = cf_frame(i);
    std::uint8_t w[SNN_DECK_CF_FRAME_LEN];
    snn_deck_encode_cf(&f, w);
    ASSERT_TRUE(deck.cf.write_all(w, sizeof(w)));
    SnnDeckReplyFrame r{};
    if (!read_reply(deck.cf, deck.parser, r, 500ms)) continue;
    ++answered;
    if (r.torque_x != static_cast<int16_t>(std::lround(10 * f.gyro_x_dps)) ||
        r.torque_y != static_cast<int16_t>(std::lround(10 * f.gyro_y_dps)) ||
        r.integral_x != static_cast<int16_t>(std::lround(f.thrust / 1000)))
      ++wrong;
  }
  // THEN every frame got its own reply, with the torque computed from that frame
  EXPECT_EQ(answered, 10000);
  EXPECT_EQ(wrong, 0);
  auto* bridge = deck.c.find("bridge");
  EXPECT_EQ(status_value(bridge, "bad_checksum"), 0);
  EXPECT_EQ(bridge->published_count(), 20000u);  // imu + setpoint per frame
  deck.c.stop();
}

TEST(SerialBridge, DeckRoleRefusesGarbageCorruptAndOutOfRangeFrames) {
  DeckRig deck(true, 20000);
  std::uint8_t w[SNN_DECK_CF_FRAME_LEN];
  // GIVEN garbage, a corrupted frame and a frame with a NaN gyro
  const std::uint8_t garbage[] = {0x9A, 0x01, 0x02, 0x9A, 0x33, 0x44, 0x55};
  ASSERT_TRUE(deck.cf.write_all(garbage, sizeof(garbage)));
  auto f = cf_frame(1);
  snn_deck_encode_cf(&f, w);
  w[10] ^= 0x40;
  ASSERT_TRUE(deck.cf.write_all(w, sizeof(w)));
  f.gyro_x_dps = std::nanf("");
  snn_deck_encode_cf(&f, w);
  ASSERT_TRUE(deck.cf.write_all(w, sizeof(w)));
  SnnDeckReplyFrame r{};
  // THEN none is answered
  EXPECT_FALSE(read_reply(deck.cf, deck.parser, r, 200ms));
  // AND the next good frame is
  f = cf_frame(7);
  snn_deck_encode_cf(&f, w);
  ASSERT_TRUE(deck.cf.write_all(w, sizeof(w)));
  ASSERT_TRUE(read_reply(deck.cf, deck.parser, r, 500ms));
  EXPECT_EQ(r.torque_x, static_cast<int16_t>(std::lround(10 * f.gyro_x_dps)));
  auto* bridge = deck.c.find("bridge");
  // (status values refresh every 100 ms)
  ASSERT_TRUE(test::eventually(
      [&] { return status_value(bridge, "out_of_range") == 1 && status_value(bridge, "frames_in") == 1; },
      2s));
  EXPECT_GE(status_value(bridge, "bad_checksum"), 1);
  EXPECT_GT(status_value(bridge, "skipped_bytes"), 0);
  EXPECT_EQ(status_value(bridge, "frames_in"), 1);
  deck.c.stop();
}

TEST(SerialBridge, DeckRoleSendsNothingRatherThanStaleTorque) {
  // GIVEN a deck bridge with no controller behind it (no torque ever arrives)
  DeckRig deck(false, 1500);
  for (int i = 0; i < 20; ++i) {
    auto f = cf_frame(i);
    std::uint8_t w[SNN_DECK_CF_FRAME_LEN];
    snn_deck_encode_cf(&f, w);
    ASSERT_TRUE(deck.cf.write_all(w, sizeof(w)));
    std::this_thread::sleep_for(2ms);
  }
  // THEN no reply comes back, and every step is counted late
  SnnDeckReplyFrame r{};
  EXPECT_FALSE(read_reply(deck.cf, deck.parser, r, 200ms));
  auto* bridge = deck.c.find("bridge");
  EXPECT_TRUE(test::eventually([&] { return status_value(bridge, "late_replies") == 20; }, 2s))
      << status_value(bridge, "late_replies");
  deck.c.stop();
}

TEST(SerialBridge, CrazyflieRolePublishesTheDecksReplies) {
  // GIVEN bridge_serial playing the Crazyflie; the test plays a deck that answers torque_x = 2 × gyro.x
  Pty pty;
  auto spec = spec_with(pty.slave_name, "crazyflie", false, 100000);
  const std::string vehicle = spec.vehicle;
  Container c(std::move(spec));
  c.start();
  std::atomic<bool> stop{false};
  struct Joiner {
    std::atomic<bool>& stop;
    std::thread t;
    ~Joiner() {
      stop = true;
      if (t.joinable()) t.join();
    }
  } deck{stop, std::thread([&] {
           auto port = serial::SerialPort::from_fd(::dup(pty.master), SNN_DECK_BAUD, "master");
           SnnDeckParser p;
           snn_deck_parser_init(&p, SNN_DECK_CF_FRAME_LEN);
           std::uint8_t b, frame[SNN_DECK_MAX_FRAME_LEN];
           while (!stop) {
             if (port.read_some(&b, 1, 5ms) != 1 || !snn_deck_parser_push(&p, b, frame)) continue;
             SnnDeckCfFrame f{};
             snn_deck_decode_cf(frame, SNN_DECK_CF_FRAME_LEN, &f);
             SnnDeckReplyFrame r{static_cast<int16_t>(2 * f.gyro_x_dps), 0, 0, 0,
                                 static_cast<int16_t>(f.roll_deg)};
             std::uint8_t w[SNN_DECK_REPLY_FRAME_LEN];
             snn_deck_encode_reply(&r, w);
             port.write_all(w, sizeof(w));
           }
         })};
  // A simulator stand-in publishes imu + setpoint per step and collects the torques.
  struct Sim : Component {
    static ParamTable parameters() { return {}; }
    Publisher<msg::Imu> imu;
    Publisher<msg::AttitudeSetpoint> sp;
    std::mutex m;
    std::vector<msg::TorqueCommand> got;
    void on_configure() override {
      imu = create_publisher<msg::Imu>("imu", QosProfile::Sensor);
      sp = create_publisher<msg::AttitudeSetpoint>("setpoint", QosProfile::Command);
      create_subscription<msg::TorqueCommand>("torque", QosProfile::Command,
                                              [this](const msg::TorqueCommand& t) {
                                                std::lock_guard<std::mutex> lock(m);
                                                got.push_back(t);
                                              });
    }
  } sim;
  ComponentContext ctx;
  ctx.participant = c.participant();
  ctx.name = "sim";
  ctx.vehicle = vehicle;
  ASSERT_TRUE(sim.configure(ctx).ok);
  ASSERT_TRUE(sim.activate().ok);
  ASSERT_TRUE(sim.imu.wait_for_matched(1, 5s));
  ASSERT_TRUE(sim.sp.wait_for_matched(1, 5s));
  // WHEN 500 steps are published, each after the previous torque came back (lockstep)
  for (int i = 0; i < 500; ++i) {
    msg::AttitudeSetpoint s;
    s.seq(i);
    s.roll_deg(5);
    s.thrust(36000);
    msg::Imu m;
    m.seq(i);
    m.gyro_x_dps(static_cast<float>(i % 100));
    ASSERT_TRUE(sim.sp.publish(s));
    ASSERT_TRUE(sim.imu.publish(m));
    ASSERT_TRUE(test::eventually(
        [&] {
          std::lock_guard<std::mutex> lock(sim.m);
          return sim.got.size() == static_cast<std::size_t>(i + 1);
        },
        5s))
        << "step " << i;
  }
  // THEN every step's torque is the deck's answer to that step
  sim.shutdown();
  for (int i = 0; i < 500; ++i) {
    EXPECT_EQ(sim.got[i].seq(), static_cast<std::uint64_t>(i));
    EXPECT_FLOAT_EQ(sim.got[i].roll(), static_cast<float>(2 * (i % 100)));
    EXPECT_FLOAT_EQ(sim.got[i].integral_pitch(), 5.f);
    EXPECT_STREQ(sim.got[i].source().c_str(), "deck");
  }
  c.stop();
}

TEST(SerialBridge, MissingDeviceFailsConfigureWithTheReason) {
  PipelineSpec spec = spec_with("/dev/ttyDOESNOTEXIST", "deck", false, 1500);
  Container c(std::move(spec));
  EXPECT_THAT([&] { c.start(); }, ::testing::ThrowsMessage<Error>(::testing::HasSubstr(
                                      "cannot open serial device /dev/ttyDOESNOTEXIST")));
  EXPECT_THROW(serial::baud_constant(12345), Error);
}
