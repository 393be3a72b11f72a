// hello_talker / hello_listener: the smallest pipeline (pipelines/hello.xml). The talker publishes Imu
// messages on `chatter`; the listener prints what it received (a sequence number not above the last one is
// counted as repeated, not received) and ends the run after `expect` messages.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "snnpilot/framework/hello_listener_params.hpp"
#include "snnpilot/framework/hello_talker_params.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/Imu.h"

namespace snnpilot::framework {
namespace {

class HelloTalker : public ComponentWith<TalkerParams, talker_binding> {
 protected:
  void on_configure() override {
    pub_ = create_publisher<msg::Imu>(p_.topic, QosProfile::Command);
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / p_.rate_hz));
    create_timer(period, [this] { tick(); });
  }

  void on_shutdown() override {
    std::printf("%s: published %llu messages\n", name().c_str(), static_cast<unsigned long long>(seq_));
    std::fflush(stdout);
  }

 private:
  void tick() {
    const std::uint64_t count = p_.count;
    if (count != 0 && seq_ >= count) return;
    msg::Imu m;
    m.seq(seq_);
    m.stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count());
    // A slow rotation about x and gravity on z: recognisable numbers in the listener's output.
    m.gyro_x_dps(static_cast<float>(10.0 * std::sin(0.1 * static_cast<double>(seq_))));
    m.acc_z_g(1.0f);
    if (pub_.publish(m)) ++seq_;
    set_status_value("sent", static_cast<double>(seq_));
  }

  Publisher<msg::Imu> pub_;
  std::uint64_t seq_ = 0;
};

class HelloListener : public ComponentWith<ListenerParams, listener_binding> {
 protected:
  void on_configure() override {
    create_subscription<msg::Imu>(p_.topic, QosProfile::Command,
                                  [this](const msg::Imu& m) { on_message(m); });
    const double timeout = p_.timeout_s;
    if (timeout > 0) {
      create_timer(std::chrono::nanoseconds(static_cast<std::int64_t>(timeout * 1e9)), [this] {
        if (!done_) {
          report_error("timed out after " + std::to_string(got_) + " of " + std::to_string(p_.expect) +
                       " messages");
          request_shutdown(3);
        }
      });
    }
  }

 private:
  void on_message(const msg::Imu& m) {
    // One talker's sequence numbers only grow: a number seen already is another talker's (reported by
    // the framework as a second writer) or a repeat, and is not a new message.
    if (got_ > 0 && m.seq() <= last_seq_) {
      ++repeated_;
      set_status_value("repeated", static_cast<double>(repeated_));
      return;
    }
    last_seq_ = m.seq();
    ++got_;
    set_status_value("received", static_cast<double>(got_));
    if (!p_.quiet) {
      std::printf("%s: received seq=%llu gyro.x=%.3f deg/s acc.z=%.2f g\n", name().c_str(),
                  static_cast<unsigned long long>(m.seq()), m.gyro_x_dps(), m.acc_z_g());
      std::fflush(stdout);
    }
    const std::uint64_t expect = p_.expect;
    if (!done_ && expect != 0 && got_ >= expect) {
      done_ = true;
      std::printf("%s: received %llu messages, done\n", name().c_str(),
                  static_cast<unsigned long long>(got_));
      std::fflush(stdout);
      request_shutdown(0);
    }
  }

  std::uint64_t got_ = 0, last_seq_ = 0, repeated_ = 0;
  bool done_ = false;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(HelloTalker, "hello_talker", "publishes Imu messages on `chatter` at rate_hz");
SNNPILOT_REGISTER_COMPONENT(HelloListener, "hello_listener",
                            "prints the Imu messages on `chatter`; ends the run after `expect` of them");

}  // namespace snnpilot::framework
