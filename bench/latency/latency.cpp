// snnpilot_latency: IMU -> torque round trip over Fast DDS, the way the 500 Hz loop uses it.
//
// The pinger publishes `setpoint` and `imu` for step k (the sizes of the real messages) and waits for the
// `torque` of step k; the time from writing the imu to taking the torque is the latency. The other end is
//   --mode raw        a bare DataReader listener that writes the torque at once (the floor: Fast DDS alone)
//   --mode component  a registered component (default `bench_echo`; e.g. `merged_snn --param model=F`) run
//                     in the component framework, as a pipeline runs it
// --transport intra (one process, one participant) | shm (two processes, default profile) | udp (two
// processes, UDP-only profile). --rate 500 paces the pings; --rate 0 sends the next ping as soon as the
// torque arrived (flat out). A ping without its torque within --timeout-ms counts as lost.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include "snnpilot/common/error.hpp"
#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"

using namespace snnpilot;
using namespace snnpilot::framework;
using namespace eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

namespace {

/// Echo component: one torque per imu, same seq (the framework's own overhead, no computation).
class BenchEcho : public Component {
 public:
  static ParamTable parameters() { return {}; }

 protected:
  void on_configure() override {
    pub_ = create_publisher<msg::TorqueCommand>("torque", QosProfile::Command);
    create_subscription<msg::Imu>("imu", QosProfile::Sensor, [this](const msg::Imu& m) {
      msg::TorqueCommand t;
      t.seq(m.seq());
      t.roll(m.gyro_x_dps());
      t.source("bench_echo");
      pub_.publish(t);
    });
  }

 private:
  framework::Publisher<msg::TorqueCommand> pub_;
};
SNNPILOT_REGISTER_COMPONENT(BenchEcho, "bench_echo", "benchmark: one torque per imu with the same seq");

struct Options {
  std::string mode = "raw", transport = "intra", role = "ping", vehicle, component = "bench_echo", json;
  std::vector<std::string> params;
  double rate_hz = 500, timeout_ms = 50;
  long steps = 100000, warmup = 200;
  int domain = -1;
};

std::string profile_file(const std::string& transport) {
  return std::string(SNNPILOT_SOURCE_DIR) +
         (transport == "udp" ? "/config/dds_udp.xml" : "/config/dds_default.xml");
}

/// Raw echo: take the imu in the listener thread, write the torque immediately.
struct RawEcho : DataReaderListener {
  DataWriter* out = nullptr;
  void on_data_available(DataReader* r) override {
    msg::Imu m;
    SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      msg::TorqueCommand t;
      t.seq(m.seq());
      t.roll(m.gyro_x_dps());
      t.source("raw_echo");
      out->write(&t);
    }
  }
};

/// The pinger's torque listener: stamps the arrival of each seq.
struct PongListener : DataReaderListener {
  std::mutex m;
  std::condition_variable cv;
  std::uint64_t last_seq = ~0ull;
  Clock::time_point at;
  void on_data_available(DataReader* r) override {
    msg::TorqueCommand t;
    SampleInfo info;
    while (r->take_next_sample(&t, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto now = Clock::now();
      {
        std::lock_guard<std::mutex> lock(m);
        last_seq = t.seq();
        at = now;
      }
      cv.notify_all();
    }
  }
};

struct Endpoints {
  explicit Endpoints(std::shared_ptr<Participant> p) : participant(std::move(p)) {}
  std::shared_ptr<Participant> participant;
  std::vector<DataWriter*> writers;
  std::vector<DataReader*> readers;
  ~Endpoints() {
    for (auto* r : readers) {
      r->set_listener(nullptr);
      participant->subscriber()->delete_datareader(r);
    }
    for (auto* w : writers) participant->publisher()->delete_datawriter(w);
  }
};

DataWriter* writer(Endpoints& e, const std::string& topic, QosProfile q, TopicDataType* (*)(), Topic* t) {
  auto* w = e.participant->publisher()->create_datawriter(t, e.participant->writer_qos(q));
  if (!w) throw Error("cannot create writer on " + topic);
  e.writers.push_back(w);
  return w;
}

DataReader* reader(Endpoints& e, const std::string& topic, QosProfile q, Topic* t, DataReaderListener* l) {
  auto* r = e.participant->subscriber()->create_datareader(t, e.participant->reader_qos(q), l);
  if (!r) throw Error("cannot create reader on " + topic);
  e.readers.push_back(r);
  return r;
}

std::atomic<bool> g_stop{false};

// The echo side of two-process runs (and of intra runs, in a thread of the same participant).
void run_echo(const Options& o, std::shared_ptr<Participant> participant) {
  if (o.mode == "raw") {
    Endpoints e(participant);
    RawEcho echo;
    const std::string imu = dds_topic_name(o.vehicle, "imu"), torque = dds_topic_name(o.vehicle, "torque");
    echo.out = writer(e, torque, QosProfile::Command, nullptr,
                      participant->topic<msg::TorqueCommandPubSubType>(torque));
    reader(e, imu, QosProfile::Sensor, participant->topic<msg::ImuPubSubType>(imu), &echo);
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return;
  }
  PipelineSpec spec;
  spec.vehicle = o.vehicle;
  spec.components.push_back(component_from_args(o.component, "echo", o.params, {}));
  spec.dds.profiles_file = profile_file(o.transport);
  spec.dds.domain_id = o.domain >= 0 ? o.domain : domain_from_env(0);
  Container c(std::move(spec));
  c.start();
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  c.stop();
}

struct Result {
  std::vector<double> rtt_us;
  long lost = 0;
  double wall_s = 0;
};

Result run_ping(const Options& o, std::shared_ptr<Participant> participant) {
  Endpoints e(participant);
  PongListener pong;
  const std::string imu = dds_topic_name(o.vehicle, "imu"), sp = dds_topic_name(o.vehicle, "setpoint"),
                    torque = dds_topic_name(o.vehicle, "torque");
  auto* imu_w = writer(e, imu, QosProfile::Sensor, nullptr, participant->topic<msg::ImuPubSubType>(imu));
  auto* sp_w =
      writer(e, sp, QosProfile::Command, nullptr, participant->topic<msg::AttitudeSetpointPubSubType>(sp));
  reader(e, torque, QosProfile::Command, participant->topic<msg::TorqueCommandPubSubType>(torque), &pong);
  // Wait until the echo side matched both ways.
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  for (;;) {
    PublicationMatchedStatus ps;
    imu_w->get_publication_matched_status(ps);
    SubscriptionMatchedStatus ss;
    e.readers[0]->get_subscription_matched_status(ss);
    if (ps.current_count > 0 && ss.current_count > 0) break;
    if (Clock::now() > deadline) throw Error("the echo side never matched");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  Result r;
  r.rtt_us.reserve(static_cast<std::size_t>(o.steps));
  const auto period = o.rate_hz > 0 ? std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / o.rate_hz))
                                    : std::chrono::nanoseconds(0);
  auto next = Clock::now();
  const auto t0 = Clock::now();
  for (long k = 0; k < o.steps + o.warmup; ++k) {
    if (period.count() > 0) {
      std::this_thread::sleep_until(next);
      next += period;
    }
    msg::AttitudeSetpoint s;
    s.seq(static_cast<std::uint64_t>(k));
    s.thrust(36000);
    sp_w->write(&s);
    msg::Imu m;
    m.seq(static_cast<std::uint64_t>(k));
    m.gyro_x_dps(static_cast<float>(k % 100));
    m.acc_z_g(1);
    const auto sent = Clock::now();
    imu_w->write(&m);
    std::unique_lock<std::mutex> lock(pong.m);
    const bool got =
        pong.cv.wait_for(lock, std::chrono::microseconds(static_cast<std::int64_t>(o.timeout_ms * 1000)),
                         [&] { return pong.last_seq == static_cast<std::uint64_t>(k); });
    if (k < o.warmup) continue;
    if (!got) {
      ++r.lost;
      continue;
    }
    r.rtt_us.push_back(std::chrono::duration<double, std::micro>(pong.at - sent).count());
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return NAN;
  const auto k = static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1))));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"IMU -> torque round-trip latency over Fast DDS (raw floor or through a component)"};
  app.add_option("--mode", o.mode, "raw | component")->check(CLI::IsMember({"raw", "component"}));
  app.add_option("--transport", o.transport, "intra | shm | udp")
      ->check(CLI::IsMember({"intra", "shm", "udp"}));
  app.add_option("--rate", o.rate_hz, "pings per second (0: flat out)");
  app.add_option("--steps", o.steps, "measured round trips");
  app.add_option("--timeout-ms", o.timeout_ms, "a torque later than this counts as lost");
  app.add_option("--component", o.component, "component type at the far end (mode component)");
  app.add_option("-p,--param", o.params, "its parameters, key=value");
  app.add_option("--json", o.json, "write the figures as JSON");
  app.add_option("--domain", o.domain, "DDS domain");
  app.add_option("--vehicle", o.vehicle, "topic namespace (default: unique per run)");
  app.add_option("--role", o.role, "internal: ping | echo")->check(CLI::IsMember({"ping", "echo"}));
  CLI11_PARSE(app, argc, argv);
  try {
    if (o.vehicle.empty()) o.vehicle = "lat" + std::to_string(::getpid());
    DdsConfig cfg;
    cfg.profiles_file = profile_file(o.transport);
    cfg.domain_id = o.domain >= 0 ? o.domain : domain_from_env(0);
    if (o.role == "echo") {
      signal(SIGTERM, [](int) { g_stop = true; });
      signal(SIGINT, [](int) { g_stop = true; });
      run_echo(o, o.mode == "raw" ? std::make_shared<Participant>(cfg) : nullptr);
      return 0;
    }
    auto participant = std::make_shared<Participant>(cfg);
    pid_t child = -1;
    std::thread echo_thread;
    if (o.transport == "intra") {
      if (o.mode == "raw") {
        echo_thread = std::thread([&] { run_echo(o, participant); });
      } else {
        // The component runs in this process's container on the same participant.
        echo_thread = std::thread([&] {
          PipelineSpec spec;
          spec.vehicle = o.vehicle;
          spec.components.push_back(component_from_args(o.component, "echo", o.params, {}));
          ComponentContext ctx;
          const auto* info = ComponentRegistry::instance().find(o.component);
          auto c = info->create();
          ctx.participant = participant;
          ctx.name = "echo";
          ctx.type = o.component;
          ctx.vehicle = o.vehicle;
          ctx.params = spec.components[0].params;
          auto t = c->configure(ctx);
          if (!t.ok || !c->activate().ok) {
            std::cerr << "latency: component failed: " << t.error << "\n";
            std::exit(1);
          }
          while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
          c->shutdown();
        });
      }
    } else {
      std::vector<std::string> args{"/proc/self/exe", "--role",      "echo",      "--mode",
                                    o.mode,           "--transport", o.transport, "--vehicle",
                                    o.vehicle,        "--component", o.component};
      if (o.domain >= 0) args.insert(args.end(), {"--domain", std::to_string(o.domain)});
      for (const auto& p : o.params) args.insert(args.end(), {"--param", p});
      child = fork();
      if (child == 0) {
        std::vector<char*> a;
        for (auto& s : args) a.push_back(s.data());
        a.push_back(nullptr);
        execv("/proc/self/exe", a.data());
        _exit(127);
      }
    }
    Result r = run_ping(o, participant);
    g_stop = true;
    if (echo_thread.joinable()) echo_thread.join();
    if (child > 0) {
      kill(child, SIGTERM);
      waitpid(child, nullptr, 0);
    }
    auto v = r.rtt_us;
    const double p50 = percentile(v, 0.5), p99 = percentile(v, 0.99), p999 = percentile(v, 0.999),
                 mx = v.empty() ? NAN : *std::max_element(v.begin(), v.end());
    std::printf(
        "latency: mode %-9s transport %-5s rate %6s  steps %ld  p50 %7.1f us  p99 %7.1f us  p99.9 %7.1f us  "
        "max %8.1f us  lost %ld  (%.1f s)\n",
        o.mode == "raw" ? "raw" : o.component.c_str(), o.transport.c_str(),
        o.rate_hz > 0 ? std::to_string(static_cast<int>(o.rate_hz)).c_str() : "flat", o.steps, p50, p99, p999,
        mx, r.lost, r.wall_s);
    if (!o.json.empty()) {
      std::ofstream j(o.json);
      j << "{\"mode\":\"" << (o.mode == "raw" ? "raw" : o.component) << "\",\"transport\":\"" << o.transport
        << "\",\"rate_hz\":" << o.rate_hz << ",\"steps\":" << o.steps << ",\"p50_us\":" << p50
        << ",\"p99_us\":" << p99 << ",\"p999_us\":" << p999 << ",\"max_us\":" << mx << ",\"lost\":" << r.lost
        << ",\"wall_s\":" << r.wall_s << "}\n";
    }
    return r.rtt_us.empty() ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "latency: error: " << e.what() << "\n";
    return 1;
  }
}
