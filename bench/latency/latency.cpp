// snnpilot_latency: IMU -> torque round trip over Fast DDS, the way the 500 Hz loop uses it.
//
// The pinger publishes `setpoint` and `imu` for step k (the real message types) and waits for the
// `torque` of step k; the time from writing the imu to taking the torque is the latency. The other end is
//   --mode raw        bare DataReader listeners (imu and setpoint, as the SNN reads) that write the torque
//                     as soon as both messages of a seq are in (the SNN's pairing, nothing else): the floor,
//                     Fast DDS alone
//   --mode component  a registered component (default `bench_echo`; e.g. `merged_snn -p model=F`) run in
//                     the component framework, as a pipeline runs it
// --transport intra (one process, one participant) | shm (two processes, default profile) | udp (two
// processes, UDP-only profile). --rate 500 paces the pings; --rate 0 sends the next ping as soon as the
// torque arrived (flat out). A ping without its torque within --timeout-ms counts as lost.
//
// --open-loop sends at --rate without waiting for the torques (e.g. --rate 10000: the loss check); a seq
// whose torque never comes back is lost. --blob F pushes the weight blob F (re-versioned each time) every
// --blob-every-ms on `weights` while the stream runs: the delivery time is write -> the far side has it
// (raw: its listener's ack on `blob_ack`; component: the first torque computed with the new version, so
// validation and the swap are included). A step is late when its torque arrives more than --late-us
// after the step was due; each late step is put down to one cause: its round trip (imu write -> torque
// taken) took more than one period, or the pinger woke more than --wake-late-us after the step was due,
// or the pinger was still busy with an earlier step when this one fell due (behind: waiting for a late
// torque, or woken late for the step before), or none of these alone (other). Blob rows also count the steps
// due inside a blob window (one period before a blob's write until its delivery + --blob-window-ms) apart
// from the rest, so a blob's own effect shows against the background rate. --spin-us S makes the pinger sleep
// until S us before a step and spin the rest (0: sleep_until alone; default 200: fewer late wake-ups,
// RESULTS.md). --table runs the whole benchmark (README.md) and writes markdown and JSON.
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <signal.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>

#include "snnpilot/common/error.hpp"
#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/ComponentStatus.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/WeightBlob.h"
#include "snnpilot/snn/blob.hpp"

using namespace snnpilot;
using namespace snnpilot::framework;
using namespace eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

namespace {

/// Echo component: one torque per imu, same seq (the framework's own overhead, no computation).
class BenchEcho : public Component {
 public:
  static ParamTable parameters() {
    return {param_bool("inline", false, "inline dispatch of imu (SubscribeOptions::inline_dispatch)")};
  }

 protected:
  void on_configure() override {
    pub_ = create_publisher<msg::TorqueCommand>("torque", QosProfile::Command);
    SubscribeOptions o;
    o.qos = QosProfile::Sensor;
    o.inline_dispatch = params().get_bool("inline");
    create_subscription<msg::Imu>(
        "imu",
        [this](const msg::Imu& m) {
          msg::TorqueCommand t;
          t.seq(m.seq());
          t.roll(m.gyro_x_dps());
          t.source("bench_echo");
          pub_.publish(t);
        },
        o);
    // The setpoints reach it too (as they reach the SNN), and are dropped.
    create_subscription<msg::AttitudeSetpoint>("setpoint", QosProfile::Command,
                                               [](const msg::AttitudeSetpoint&) {});
  }

 private:
  framework::Publisher<msg::TorqueCommand> pub_;
};
SNNPILOT_REGISTER_COMPONENT(BenchEcho, "bench_echo", "benchmark: one torque per imu with the same seq");

struct Options {
  std::string mode = "raw", transport = "intra", role = "ping", vehicle, component = "bench_echo", json;
  std::string profiles, blob;
  std::vector<std::string> params;
  double rate_hz = 500, timeout_ms = 50, blob_every_ms = 500, late_us = 2000, wake_late_us = 500,
         blob_window_ms = 50, spin_us = 200;
  long steps = 100000, warmup = 200;
  int domain = -1;
  bool open_loop = false;
  // --table
  bool table = false;
  std::string model, out = "latency_table";
  long loss_steps = 100000, blob_steps = 10000;
  std::vector<std::string> transports{"intra", "shm", "udp"};
  std::vector<std::string> sections{"500", "flat", "loss", "blob"};
};

std::string profile_file(const Options& o) {
  if (!o.profiles.empty()) return o.profiles;
  return std::string(SNNPILOT_SOURCE_DIR) +
         (o.transport == "udp" ? "/config/dds_udp.xml" : "/config/dds_default.xml");
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

/// Raw echo: answers a seq once both its imu and its setpoint are here (the SNN steps on the pair, so the
/// floor does the same exchange), in whichever listener thread completes the pair. A small ring by seq, one
/// mutex: the least a pairing receiver does.
struct RawPair {
  static constexpr std::size_t kRing = 1024;
  struct Slot {
    std::uint64_t seq = ~0ull;
    bool imu = false, setpoint = false;
    float gyro_x = 0;
  };
  std::mutex m;
  std::vector<Slot> ring = std::vector<Slot>(kRing);
  DataWriter* out = nullptr;
  void arrived(std::uint64_t seq, bool is_imu, float gyro_x) {
    bool done = false;
    {
      std::lock_guard<std::mutex> lock(m);
      Slot& s = ring[seq % kRing];
      if (s.seq != seq) s = Slot{seq};
      (is_imu ? s.imu : s.setpoint) = true;
      if (is_imu) s.gyro_x = gyro_x;
      done = s.imu && s.setpoint;
      if (done) s = Slot{};
    }
    if (!done) return;
    msg::TorqueCommand t;
    t.seq(seq);
    t.roll(gyro_x);
    t.source("raw_echo");
    out->write(&t);
  }
};

struct RawEcho : DataReaderListener {
  RawPair* pair = nullptr;
  void on_data_available(DataReader* r) override {
    msg::Imu m;
    SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) pair->arrived(m.seq(), true, m.gyro_x_dps());
  }
};

struct RawSink : DataReaderListener {
  RawPair* pair = nullptr;
  void on_data_available(DataReader* r) override {
    msg::AttitudeSetpoint m;
    SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) pair->arrived(m.seq(), false, 0.0f);
  }
};

/// Raw blob receiver: acks each whole blob at once on `blob_ack` (seq = version).
struct RawBlobAck : DataReaderListener {
  DataWriter* out = nullptr;
  void on_data_available(DataReader* r) override {
    msg::WeightBlob b;
    SampleInfo info;
    while (r->take_next_sample(&b, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      msg::TorqueCommand t;
      t.seq(b.version());
      t.weights_version(b.version());
      t.thrust(static_cast<float>(b.data().size()));
      t.source("blob_ack");
      out->write(&t);
    }
  }
};

/// The pinger's torque listener: stamps the arrival of each seq, and of the first torque of each
/// weights version (component mode blob runs).
struct PongListener : DataReaderListener {
  std::mutex m;
  std::condition_variable cv;
  std::uint64_t last_seq = ~0ull;
  Clock::time_point at;
  std::vector<std::int64_t>* arrival_ns = nullptr;  // per seq, 0: not (yet) received
  std::uint64_t last_version = 0;
  std::map<std::uint64_t, std::int64_t> version_first_ns;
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
        if (arrival_ns && t.seq() < arrival_ns->size() && (*arrival_ns)[t.seq()] == 0)
          (*arrival_ns)[t.seq()] = now.time_since_epoch().count();
        if (t.weights_version() != last_version) {
          last_version = t.weights_version();
          version_first_ns.emplace(t.weights_version(), now.time_since_epoch().count());
        }
      }
      cv.notify_all();
    }
  }
};

/// Blob acks (raw mode): version -> arrival.
struct AckListener : DataReaderListener {
  std::mutex m;
  std::map<std::uint64_t, std::int64_t> at_ns;
  void on_data_available(DataReader* r) override {
    msg::TorqueCommand t;
    SampleInfo info;
    while (r->take_next_sample(&t, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(m);
      at_ns.emplace(t.seq(), now_ns());
    }
  }
};

/// The far component's status: its own measurement of the SNN step (step_us_mean over 200 ms windows).
struct StatusListener : DataReaderListener {
  std::mutex m;
  std::vector<double> step_us_mean;
  double step_us_max = 0, inline_steps = 0, inline_fallbacks = 0, late_inputs = 0, incomplete = 0;
  void on_data_available(DataReader* r) override {
    msg::ComponentStatus s;
    SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(m);
      for (const auto& v : s.values()) {
        if (v.name() == "step_us_mean" && v.value() > 0) step_us_mean.push_back(v.value());
        if (v.name() == "step_us_max") step_us_max = std::max(step_us_max, v.value());
        if (v.name() == "inline_steps") inline_steps = v.value();
        if (v.name() == "inline_fallbacks") inline_fallbacks = v.value();
        if (v.name() == "late_inputs") late_inputs = v.value();
        if (v.name() == "incomplete_seqs") incomplete = v.value();
      }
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

template <class PST>
DataWriter* writer(Endpoints& e, const std::string& topic, QosProfile q) {
  auto* w = e.participant->publisher()->create_datawriter(e.participant->topic<PST>(topic),
                                                          e.participant->writer_qos(q));
  if (!w) throw Error("cannot create writer on " + topic);
  e.writers.push_back(w);
  return w;
}

template <class PST>
DataReader* reader(Endpoints& e, const std::string& topic, QosProfile q, DataReaderListener* l) {
  auto* r = e.participant->subscriber()->create_datareader(e.participant->topic<PST>(topic),
                                                           e.participant->reader_qos(q), l);
  if (!r) throw Error("cannot create reader on " + topic);
  e.readers.push_back(r);
  return r;
}

std::atomic<bool> g_stop{false};

void wait_stop() {
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

// The echo side of two-process runs (and of intra runs, in a thread of the same participant).
void run_echo(const Options& o, std::shared_ptr<Participant> participant) {
  if (o.mode == "raw") {
    Endpoints e(participant);
    RawPair pair;
    RawEcho echo;
    RawSink sink;
    echo.pair = sink.pair = &pair;
    RawBlobAck ack;
    const std::string imu = dds_topic_name(o.vehicle, "imu"), torque = dds_topic_name(o.vehicle, "torque");
    pair.out = writer<msg::TorqueCommandPubSubType>(e, torque, QosProfile::Command);
    ack.out =
        writer<msg::TorqueCommandPubSubType>(e, dds_topic_name(o.vehicle, "blob_ack"), QosProfile::Command);
    reader<msg::ImuPubSubType>(e, imu, QosProfile::Sensor, &echo);
    reader<msg::AttitudeSetpointPubSubType>(e, dds_topic_name(o.vehicle, "setpoint"), QosProfile::Command,
                                            &sink);
    reader<msg::WeightBlobPubSubType>(e, dds_topic_name(o.vehicle, "weights"), QosProfile::Weights, &ack);
    wait_stop();
    return;
  }
  PipelineSpec spec;
  spec.vehicle = o.vehicle;
  spec.components.push_back(component_from_args(o.component, "echo", o.params, {}));
  spec.dds.profiles_file = profile_file(o);
  spec.dds.domain_id = o.domain >= 0 ? o.domain : domain_from_env(0);
  Container c(std::move(spec));
  c.start();
  wait_stop();
  c.stop();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  const auto k = static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1))));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

struct Result {
  std::vector<double> rtt_us;
  long sent = 0, lost = 0, late = 0;
  double wall_s = 0, max_from_due_us = 0;
  // Paced runs, over every measured step: the pinger asleep at a step's due time and woken more than
  // --wake-late-us after it (woke_late, and the largest such delay); the pinger still busy with an earlier
  // step when this one fell due (behind); a round trip longer than one period (rtt_over).
  long woke_late = 0, behind = 0, rtt_over = 0;
  double max_wake_us = 0;
  // The late steps, each put down to one cause, in this order: its round trip > one period; else the
  // pinger woke late; else the pinger was behind; else other (e.g. a slow setpoint write, or a wake-up and
  // a round trip each under its threshold but together over --late-us).
  long late_rtt = 0, late_wake = 0, late_behind = 0, late_other = 0;
  // blobs
  long blobs_sent = 0, blobs_delivered = 0;
  std::size_t blob_bytes = 0;
  std::vector<double> blob_ms;
  // Steps due inside a blob window and the rest: how many, how many late, how many round trips > period.
  long in_steps = 0, in_late = 0, in_rtt_over = 0, out_steps = 0, out_late = 0, out_rtt_over = 0;
  // far component's status
  double step_us_mean = NAN, step_us_max = NAN, inline_steps = NAN, inline_fallbacks = NAN;
};

/// The blobs to push, prepared before the run (serialising 300 KB is not what is measured).
std::vector<msg::WeightBlob> prepare_blobs(const Options& o, long count) {
  std::vector<msg::WeightBlob> out;
  if (o.blob.empty() || count <= 0) return out;
  snn::NetworkParams p = snn::read_blob(snn::read_file_bytes(o.blob));
  const std::uint64_t base = p.version;
  for (long i = 1; i <= count; ++i) {
    p.version = base + static_cast<std::uint64_t>(i);
    msg::WeightBlob b;
    b.seq(static_cast<std::uint64_t>(i));
    b.model_name(p.name.substr(0, 64));
    b.kind(std::string(snn::to_string(p.kind)));
    b.version(p.version);
    b.data(snn::write_blob(p));
    out.push_back(std::move(b));
  }
  return out;
}

/// Sleeps until `t`; with `spin_us` > 0 sleeps until that long before `t` and spins the rest (the
/// kernel's wake-up from a sleep is often late by more than a 500 Hz budget allows on a loaded VM).
void wait_until(Clock::time_point t, double spin_us) {
  if (spin_us <= 0) {
    std::this_thread::sleep_until(t);
    return;
  }
  std::this_thread::sleep_until(t - std::chrono::nanoseconds(static_cast<std::int64_t>(spin_us * 1000)));
  while (Clock::now() < t) {
  }
}

Result run_ping(const Options& o, std::shared_ptr<Participant> participant) {
  Endpoints e(participant);
  PongListener pong;
  AckListener acks;
  StatusListener status;
  const std::string imu = dds_topic_name(o.vehicle, "imu"), sp = dds_topic_name(o.vehicle, "setpoint"),
                    torque = dds_topic_name(o.vehicle, "torque");
  auto* imu_w = writer<msg::ImuPubSubType>(e, imu, QosProfile::Sensor);
  auto* sp_w = writer<msg::AttitudeSetpointPubSubType>(e, sp, QosProfile::Command);
  auto* torque_r = reader<msg::TorqueCommandPubSubType>(e, torque, QosProfile::Command, &pong);
  reader<msg::ComponentStatusPubSubType>(e, dds_topic_name(o.vehicle, "status"), QosProfile::Status, &status);
  const long total = o.steps + o.warmup;
  const auto period = o.rate_hz > 0 ? std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / o.rate_hz))
                                    : std::chrono::nanoseconds(0);
  // Blobs: one every blob_every_ms of the measured part.
  const double measured_s = period.count() > 0 ? static_cast<double>(o.steps) * 1e-9 * period.count() : 0;
  std::vector<msg::WeightBlob> blobs =
      prepare_blobs(o, static_cast<long>(measured_s * 1000.0 / o.blob_every_ms));
  DataWriter* blob_w = nullptr;
  if (!blobs.empty()) {
    blob_w = writer<msg::WeightBlobPubSubType>(e, dds_topic_name(o.vehicle, "weights"), QosProfile::Weights);
    reader<msg::TorqueCommandPubSubType>(e, dds_topic_name(o.vehicle, "blob_ack"), QosProfile::Command,
                                         &acks);
  }
  // Wait until the echo side matched both ways.
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  for (;;) {
    PublicationMatchedStatus ps, ss_w, bs;
    imu_w->get_publication_matched_status(ps);
    sp_w->get_publication_matched_status(ss_w);
    if (blob_w) blob_w->get_publication_matched_status(bs);
    SubscriptionMatchedStatus ss;
    torque_r->get_subscription_matched_status(ss);
    if (ps.current_count > 0 && ss_w.current_count > 0 && ss.current_count > 0 &&
        (!blob_w || bs.current_count > 0))
      break;
    if (Clock::now() > deadline) throw Error("the echo side never matched");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  Result r;
  std::vector<std::int64_t> sent_ns(static_cast<std::size_t>(total), 0),
      due_ns(static_cast<std::size_t>(total), 0), arrival_ns(static_cast<std::size_t>(total), 0),
      woke_ns(static_cast<std::size_t>(total), 0);
  std::vector<char> was_behind(static_cast<std::size_t>(total), 0);
  {
    std::lock_guard<std::mutex> lock(pong.m);
    pong.arrival_ns = &arrival_ns;
  }
  std::vector<std::int64_t> blob_write_ns(blobs.size(), 0);
  std::atomic<std::size_t> next_blob{0};  // blobs written so far (by blob_thread)
  std::atomic<bool> stop_blobs{false};
  std::thread blob_thread;
  r.rtt_us.reserve(static_cast<std::size_t>(o.steps));
  auto next = Clock::now();
  const auto t0 = Clock::now();
  for (long k = 0; k < total; ++k) {
    if (period.count() > 0) {
      // Behind: the step fell due while the pinger was still busy with an earlier one (its late torque,
      // or a late wake-up for it); this step's wake-up says nothing about the scheduler then.
      was_behind[static_cast<std::size_t>(k)] = Clock::now() >= next;
      wait_until(next, o.spin_us);
      woke_ns[static_cast<std::size_t>(k)] = now_ns();
      due_ns[static_cast<std::size_t>(k)] = next.time_since_epoch().count();
      next += period;
    }
    if (k == o.warmup && !blobs.empty()) {
      // The blobs come from a thread of their own, as `weights push` or the trainer sends them from
      // another process: writing one serialises and copies it (tens of ms for 64 MiB), which the 500 Hz
      // loop of a drone never does.
      const auto first =
          Clock::now() + std::chrono::microseconds(static_cast<std::int64_t>(o.blob_every_ms * 500));
      blob_thread = std::thread([&, first] {
        auto at = first;
        for (std::size_t i = 0; i < blobs.size() && !stop_blobs.load(); ++i) {
          while (Clock::now() < at && !stop_blobs.load())
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
          if (stop_blobs.load()) break;
          blob_write_ns[i] = now_ns();
          blob_w->write(&blobs[i]);
          next_blob = i + 1;
          at += std::chrono::microseconds(static_cast<std::int64_t>(o.blob_every_ms * 1000));
        }
      });
    }
    msg::AttitudeSetpoint s;
    s.seq(static_cast<std::uint64_t>(k));
    s.thrust(36000);
    sp_w->write(&s);
    msg::Imu m;
    m.seq(static_cast<std::uint64_t>(k));
    m.gyro_x_dps(static_cast<float>(k % 100) * 0.1f);
    m.acc_z_g(1);
    const auto sent = Clock::now();
    sent_ns[static_cast<std::size_t>(k)] = sent.time_since_epoch().count();
    if (period.count() == 0) due_ns[static_cast<std::size_t>(k)] = sent_ns[static_cast<std::size_t>(k)];
    imu_w->write(&m);
    if (o.open_loop) continue;
    std::unique_lock<std::mutex> lock(pong.m);
    pong.cv.wait_for(lock, std::chrono::microseconds(static_cast<std::int64_t>(o.timeout_ms * 1000)),
                     [&] { return pong.last_seq == static_cast<std::uint64_t>(k); });
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  stop_blobs = true;
  if (blob_thread.joinable()) blob_thread.join();
  // Stragglers (open loop, the last blob's verdict).
  std::this_thread::sleep_for(std::chrono::milliseconds(o.open_loop || !blobs.empty() ? 1000 : 50));
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // one more status period
  {
    std::lock_guard<std::mutex> lock(pong.m);
    pong.arrival_ns = nullptr;
  }
  // Blob delivery (first: the windows it opens classify the steps below).
  r.blobs_sent = static_cast<long>(next_blob);
  if (!blobs.empty()) r.blob_bytes = blobs[0].data().size();
  // Window of blob i: from one period before its write (the step whose period it was written in) to its
  // delivery + --blob-window-ms; an undelivered blob's window runs until the next blob is due.
  std::vector<std::pair<std::int64_t, std::int64_t>> windows;
  const auto margin_ns = static_cast<std::int64_t>(o.blob_window_ms * 1e6);
  for (std::size_t i = 0; i < next_blob; ++i) {
    const std::uint64_t v = blobs[i].version();
    std::int64_t got = 0;
    if (o.mode == "raw") {
      std::lock_guard<std::mutex> lock(acks.m);
      if (auto it = acks.at_ns.find(v); it != acks.at_ns.end()) got = it->second;
    } else {
      std::lock_guard<std::mutex> lock(pong.m);
      if (auto it = pong.version_first_ns.find(v); it != pong.version_first_ns.end()) got = it->second;
    }
    windows.emplace_back(
        blob_write_ns[i] - period.count(),
        got ? got + margin_ns : blob_write_ns[i] + static_cast<std::int64_t>(o.blob_every_ms * 1e6));
    if (got == 0) continue;
    ++r.blobs_delivered;
    r.blob_ms.push_back(1e-6 * static_cast<double>(got - blob_write_ns[i]));
  }
  auto in_window = [&](std::int64_t t) {
    for (const auto& [a, b] : windows)
      if (t >= a && t <= b) return true;
    return false;
  };
  const auto limit_ns = static_cast<std::int64_t>(o.timeout_ms * 1e6);
  const double period_us = 1e-3 * static_cast<double>(period.count());
  for (long k = o.warmup; k < total; ++k) {
    const auto i = static_cast<std::size_t>(k);
    ++r.sent;
    const bool paced = period.count() > 0;
    const bool behind = paced && was_behind[i];
    const double wake_us = paced ? 1e-3 * static_cast<double>(woke_ns[i] - due_ns[i]) : 0;
    const bool woke_late = paced && !behind && wake_us > o.wake_late_us;
    if (paced && !behind) r.max_wake_us = std::max(r.max_wake_us, wake_us);
    r.woke_late += woke_late;
    r.behind += behind;
    const bool windowed = !windows.empty() && in_window(due_ns[i]);
    (windowed ? r.in_steps : r.out_steps) += 1;
    // Closed loop: a torque later than the timeout was given up on (lost), as the loop would.
    if (arrival_ns[i] == 0 || (!o.open_loop && arrival_ns[i] - sent_ns[i] > limit_ns)) {
      ++r.lost;
      continue;
    }
    const double rtt = 1e-3 * static_cast<double>(arrival_ns[i] - sent_ns[i]);
    r.rtt_us.push_back(rtt);
    const bool rtt_over = paced && rtt > period_us;
    r.rtt_over += rtt_over;
    const double from_due = 1e-3 * static_cast<double>(arrival_ns[i] - due_ns[i]);
    r.max_from_due_us = std::max(r.max_from_due_us, from_due);
    const bool late = paced && from_due > o.late_us;
    (windowed ? r.in_rtt_over : r.out_rtt_over) += rtt_over;
    (windowed ? r.in_late : r.out_late) += late;
    if (!late) continue;
    ++r.late;
    if (rtt_over)
      ++r.late_rtt;
    else if (woke_late)
      ++r.late_wake;
    else if (behind)
      ++r.late_behind;
    else
      ++r.late_other;
  }
  {
    std::lock_guard<std::mutex> lock(status.m);
    if (!status.step_us_mean.empty()) {
      double s = 0;
      for (double v : status.step_us_mean) s += v;
      r.step_us_mean = s / static_cast<double>(status.step_us_mean.size());
      r.step_us_max = status.step_us_max;
      r.inline_steps = status.inline_steps;
      r.inline_fallbacks = status.inline_fallbacks;
    }
  }
  return r;
}

std::string num(double v, int prec = 1) {
  if (std::isnan(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::string rate_name(double hz) {
  return hz > 0 ? std::to_string(static_cast<int>(hz)) : "flat";
}

/// One measurement (a row) as flat JSON.
// A number rounded to `prec` decimals as the row reports it (NaN: null).
nlohmann::ordered_json rounded(double v, int prec = 1) {
  if (!std::isfinite(v)) return nullptr;
  const double scale = std::pow(10.0, prec);
  return std::round(v * scale) / scale;
}

std::string row_json(const Options& o, Result& r) {
  const auto& v = r.rtt_us;
  const auto max_of = [](const std::vector<double>& x) {
    return x.empty() ? NAN : *std::max_element(x.begin(), x.end());
  };
  const nlohmann::ordered_json j = {{"mode", o.mode == "raw" ? "raw" : o.component},
                                    {"transport", o.transport},
                                    {"rate_hz", o.rate_hz},
                                    {"open_loop", o.open_loop},
                                    {"steps", o.steps},
                                    {"sent", r.sent},
                                    {"received", v.size()},
                                    {"p50_us", rounded(percentile(v, 0.5))},
                                    {"p99_us", rounded(percentile(v, 0.99))},
                                    {"p999_us", rounded(percentile(v, 0.999))},
                                    {"max_us", rounded(max_of(v))},
                                    {"lost", r.lost},
                                    {"late", r.late},
                                    {"late_us", o.late_us},
                                    {"max_from_due_us", rounded(r.max_from_due_us)},
                                    {"spin_us", rounded(o.spin_us, 0)},
                                    {"wake_late_us", rounded(o.wake_late_us, 0)},
                                    {"woke_late", r.woke_late},
                                    {"max_wake_us", rounded(r.max_wake_us)},
                                    {"behind", r.behind},
                                    {"rtt_over_period", r.rtt_over},
                                    {"late_rtt", r.late_rtt},
                                    {"late_wake", r.late_wake},
                                    {"late_behind", r.late_behind},
                                    {"late_other", r.late_other},
                                    {"blob_window_ms", rounded(o.blob_window_ms, 0)},
                                    {"in_window_steps", r.in_steps},
                                    {"in_window_late", r.in_late},
                                    {"in_window_rtt_over", r.in_rtt_over},
                                    {"out_window_steps", r.out_steps},
                                    {"out_window_late", r.out_late},
                                    {"out_window_rtt_over", r.out_rtt_over},
                                    {"wall_s", rounded(r.wall_s, 2)},
                                    {"step_us_mean", rounded(r.step_us_mean, 2)},
                                    {"step_us_max", rounded(r.step_us_max, 1)},
                                    {"inline_steps", rounded(r.inline_steps, 0)},
                                    {"inline_fallbacks", rounded(r.inline_fallbacks, 0)},
                                    {"blobs_sent", r.blobs_sent},
                                    {"blobs_delivered", r.blobs_delivered},
                                    {"blob_bytes", r.blob_bytes},
                                    {"blob_p50_ms", rounded(percentile(r.blob_ms, 0.5), 2)},
                                    {"blob_max_ms", rounded(max_of(r.blob_ms), 2)}};
  return j.dump();
}

int run_one(Options& o) {
  if (o.vehicle.empty()) o.vehicle = "lat" + std::to_string(::getpid());
  DdsConfig cfg;
  cfg.profiles_file = profile_file(o);
  cfg.domain_id = o.domain >= 0 ? o.domain : domain_from_env(0);
  if (o.role == "echo") {
    signal(SIGTERM, [](int) { g_stop = true; });
    signal(SIGINT, [](int) { g_stop = true; });
    run_echo(o, o.mode == "raw" ? std::make_shared<Participant>(cfg) : nullptr);
    return 0;
  }
  prctl(PR_SET_TIMERSLACK, 1000UL);  // 1 us: a 10 kHz schedule with the default 50 us slack drifts
  auto participant = std::make_shared<Participant>(cfg);
  pid_t child = -1;
  std::thread echo_thread;
  if (o.transport == "intra") {
    if (o.mode == "raw") {
      echo_thread = std::thread([&] { run_echo(o, participant); });
    } else {
      // The component runs in this process on the same participant.
      echo_thread = std::thread([&] {
        PipelineSpec spec;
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
        wait_stop();
        c->shutdown();
      });
    }
  } else {
    std::vector<std::string> args{"/proc/self/exe", "--role",      "echo",      "--mode",
                                  o.mode,           "--transport", o.transport, "--vehicle",
                                  o.vehicle,        "--component", o.component};
    if (o.domain >= 0) args.insert(args.end(), {"--domain", std::to_string(o.domain)});
    if (!o.profiles.empty()) args.insert(args.end(), {"--profiles", o.profiles});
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
  auto stop_echo = [&] {
    g_stop = true;
    if (echo_thread.joinable()) echo_thread.join();
    if (child > 0) {
      kill(child, SIGTERM);
      waitpid(child, nullptr, 0);
      child = -1;
    }
  };
  Result r;
  try {
    r = run_ping(o, participant);
  } catch (...) {
    stop_echo();
    throw;
  }
  stop_echo();
  auto& v = r.rtt_us;
  std::printf(
      "latency: mode %-10s transport %-5s rate %5s%s steps %ld  p50 %7.1f us  p99 %7.1f us  p99.9 %7.1f us  "
      "max %8.1f us  lost %ld  late %ld",
      o.mode == "raw" ? "raw" : o.component.c_str(), o.transport.c_str(), rate_name(o.rate_hz).c_str(),
      o.open_loop ? " open" : "", o.steps, percentile(v, 0.5), percentile(v, 0.99), percentile(v, 0.999),
      v.empty() ? NAN : *std::max_element(v.begin(), v.end()), r.lost, r.late);
  if (o.rate_hz > 0)
    std::printf(
        " (rtt > period %ld, woke late %ld, behind %ld, other %ld)  all steps: woke > %.0f us late %ld "
        "(max %.0f us), rtt > period %ld%s",
        r.late_rtt, r.late_wake, r.late_behind, r.late_other, o.wake_late_us, r.woke_late, r.max_wake_us,
        r.rtt_over, o.spin_us > 0 ? ("  spin " + num(o.spin_us, 0) + " us").c_str() : "");
  if (!std::isnan(r.step_us_mean)) std::printf("  step %.1f us (max %.0f)", r.step_us_mean, r.step_us_max);
  if (r.blobs_sent > 0) {
    std::printf("  blobs %ld/%ld of %zu B in p50 %.2f ms max %.2f ms", r.blobs_delivered, r.blobs_sent,
                r.blob_bytes, percentile(r.blob_ms, 0.5),
                r.blob_ms.empty() ? NAN : *std::max_element(r.blob_ms.begin(), r.blob_ms.end()));
    std::printf(
        "  in blob windows: %ld steps, %ld late, %ld rtt > period; outside: %ld steps, %ld late, %ld "
        "rtt > period",
        r.in_steps, r.in_late, r.in_rtt_over, r.out_steps, r.out_late, r.out_rtt_over);
  }
  std::printf("  (%.1f s)\n", r.wall_s);
  std::fflush(stdout);
  if (!o.json.empty()) std::ofstream(o.json) << row_json(o, r) << "\n";
  return r.rtt_us.empty() ? 1 : 0;
}

// ---- --table ------------------------------------------------------------------------------------------

/// A number of a row's JSON (null, absent or not JSON: NaN).
double field(const std::string& json, const std::string& key) {
  const auto j = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

/// Runs one row in a fresh process (a clean participant each time); its JSON, or "" on failure.
std::string run_row(const Options& base, const std::vector<std::string>& extra, const std::string& tag) {
  const std::string json = base.out + "." + tag + ".json";
  std::vector<std::string> args{"/proc/self/exe", "--json", json};
  if (base.domain >= 0) args.insert(args.end(), {"--domain", std::to_string(base.domain)});
  args.insert(args.end(), extra.begin(), extra.end());
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> a;
    for (auto& s : args) a.push_back(s.data());
    a.push_back(nullptr);
    execv("/proc/self/exe", a.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream f(json);
  std::string line;
  std::getline(f, line);
  if (line.empty()) std::fprintf(stderr, "latency: row %s failed (exit %d)\n", tag.c_str(), status);
  return line;
}

int run_table(const Options& o) {
  if (o.model.empty())
    throw Error("--table needs --model F.snnw (make one: snnpilot weights init --kind merged)");
  auto has = [&](const char* section) {
    return std::find(o.sections.begin(), o.sections.end(), section) != o.sections.end();
  };
  const std::string model_param = "model=" + o.model;
  // (each row writes its JSON beside the table: the folder must exist before the first row)
  if (const auto dir = std::filesystem::path(o.out).parent_path(); !dir.empty())
    std::filesystem::create_directories(dir);
  const std::string load_before = loadavg();
  // Every row is paced the same way and judged by the same thresholds.
  const std::vector<std::string> pacing{"--spin-us",      num(o.spin_us, 0),
                                        "--wake-late-us", num(o.wake_late_us, 0),
                                        "--late-us",      num(o.late_us, 0)};
  const std::string wake_mode =
      o.spin_us > 0 ? "sleep_until the step - " + num(o.spin_us, 0) + " us, then spin" : "sleep_until";
  const std::string late_name = "late > " + num(o.late_us, 0) + " us",
                    wake_name = "woke > " + num(o.wake_late_us, 0) + " us late";
  std::vector<std::string> rows_json;
  std::ostringstream md;
  auto cell = [](double v, int prec = 1) { return std::isnan(v) ? std::string("-") : num(v, prec); };
  auto per_1000 = [&](double n, double of) { return of > 0 ? cell(1000.0 * n / of, 2) : std::string("-"); };
  std::vector<double> rates;
  if (has("500")) rates.push_back(500.0);
  if (has("flat")) rates.push_back(0.0);
  // (transport, path, json) of the 500 Hz rows, for the late-by-cause table
  std::vector<std::tuple<std::string, std::string, std::string>> paced_rows;
  if (!rates.empty()) {
    md << "## IMU -> torque latency (" << o.steps << " steps per row; load average before: " << load_before
       << "; pinger wake-up: " << wake_mode << ")\n\n"
       << "| transport | rate | path | p50 us | p99 us | p99.9 us | max us | lost | " << late_name
       << " after due | pipeline/raw p50 | SNN step us (mean/max) |\n"
       << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  }
  for (const auto& t : o.transports) {
    for (double rate : rates) {
      std::vector<std::string> common{"--transport", t,         "--rate",
                                      num(rate, 0),  "--steps", std::to_string(o.steps)};
      common.insert(common.end(), pacing.begin(), pacing.end());
      std::vector<std::string> raw = common, comp = common;
      raw.insert(raw.end(), {"--mode", "raw"});
      comp.insert(comp.end(), {"--mode", "component", "--component", "merged_snn", "-p", model_param});
      const std::string tag = t + "_" + rate_name(rate);
      const std::string jr = run_row(o, raw, tag + "_raw"), jc = run_row(o, comp, tag + "_snn");
      rows_json.push_back(jr.empty() ? "null" : jr);
      rows_json.push_back(jc.empty() ? "null" : jc);
      const double ratio = field(jc, "p50_us") / field(jr, "p50_us");
      for (const auto* j : {&jr, &jc}) {
        const bool is_raw = j == &jr;
        const std::string path = is_raw ? "raw Fast DDS" : "merged_snn";
        if (rate > 0) paced_rows.emplace_back(t, path, *j);
        md << "| " << t << " | " << rate_name(rate) << " | " << path << " | " << cell(field(*j, "p50_us"))
           << " | " << cell(field(*j, "p99_us")) << " | " << cell(field(*j, "p999_us")) << " | "
           << cell(field(*j, "max_us")) << " | " << cell(field(*j, "lost"), 0) << " | "
           << (rate > 0 ? cell(field(*j, "late"), 0) : "-") << " | " << (is_raw ? "" : cell(ratio, 2))
           << " | "
           << (is_raw ? "" : cell(field(*j, "step_us_mean"), 1) + " / " + cell(field(*j, "step_us_max"), 0))
           << " |\n";
      }
    }
  }
  if (!paced_rows.empty()) {
    md << "\n## Late 500 Hz steps by cause (the rows above; each late step counted once, in this order: its "
          "round trip (imu write -> torque taken) > one period (2000 us); else the pinger "
       << wake_name
       << " after the step was due; else the pinger was still busy with an earlier step when this one fell "
          "due (behind: a late torque or a late wake-up before it); else other. The last three columns "
          "count every measured step.)\n\n"
       << "| transport | path | " << late_name << " after due | of which: round trip > 2000 us | pinger "
       << wake_name << " | pinger behind | other | all steps: pinger " << wake_name
       << " | max wake-up delay us | all steps: round trip > 2000 us |\n"
       << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& [t, path, j] : paced_rows)
      md << "| " << t << " | " << path << " | " << cell(field(j, "late"), 0) << " | "
         << cell(field(j, "late_rtt"), 0) << " | " << cell(field(j, "late_wake"), 0) << " | "
         << cell(field(j, "late_behind"), 0) << " | " << cell(field(j, "late_other"), 0) << " | "
         << cell(field(j, "woke_late"), 0) << " | " << cell(field(j, "max_wake_us")) << " | "
         << cell(field(j, "rtt_over_period"), 0) << " |\n";
  }
  const std::string src = SNNPILOT_SOURCE_DIR;
  if (has("loss")) {
    md << "\n## Loss at 10 kHz (open loop, " << o.loss_steps
       << " steps, paced by sleep_until alone; lost = imu sent whose torque never came back; shipped QoS, "
          "and the same QoS with a "
          "1000-deep history, bench/latency/dds_deep_*.xml)\n\n"
       << "| transport | QoS | path | sent | lost | p50 us | p99 us | max us "
          "|\n|---|---|---|---:|---:|---:|---:|---:|\n";
    for (const auto& t : o.transports) {
      if (t == "intra") continue;
      for (const bool deep : {false, true}) {
        for (const bool raw : {true, false}) {
          std::vector<std::string> a{
              "--transport", t, "--rate", "10000", "--open-loop", "--steps", std::to_string(o.loss_steps)};
          // paced by sleep_until alone: spinning ahead of a 100 us period would be a busy loop
          a.insert(a.end(), {"--spin-us", "0"});
          if (deep) a.insert(a.end(), {"--profiles", src + "/bench/latency/dds_deep_" + t + ".xml"});
          if (raw)
            a.insert(a.end(), {"--mode", "raw"});
          else
            a.insert(a.end(), {"--mode", "component", "--component", "merged_snn", "-p", model_param});
          const std::string j = run_row(o, a, t + "_10k_" + (deep ? "deep_" : "") + (raw ? "raw" : "snn"));
          rows_json.push_back(j.empty() ? "null" : j);
          md << "| " << t << " | " << (deep ? "depth 1000" : "shipped") << " | "
             << (raw ? "raw Fast DDS" : "merged_snn") << " | " << cell(field(j, "sent"), 0) << " | "
             << cell(field(j, "lost"), 0) << " | " << cell(field(j, "p50_us")) << " | "
             << cell(field(j, "p99_us")) << " | " << cell(field(j, "max_us")) << " |\n";
        }
      }
    }
  }
  if (has("blob") && !o.blob.empty()) {
    const std::vector<std::pair<std::string, std::string>> links{
        {"shm", ""}, {"udp", src + "/config/dds_udp.xml"}, {"udp", src + "/config/dds_flow.xml"}};
    std::vector<std::tuple<std::string, std::string, std::string, std::string>> blob_rows;
    for (const auto& [t, prof] : links) {
      for (const bool raw : {true, false}) {
        std::vector<std::string> a{"--transport",      t,
                                   "--rate",           "500",
                                   "--steps",          std::to_string(o.blob_steps),
                                   "--blob",           o.blob,
                                   "--blob-every-ms",  num(o.blob_every_ms, 0),
                                   "--blob-window-ms", num(o.blob_window_ms, 0)};
        a.insert(a.end(), pacing.begin(), pacing.end());
        if (!prof.empty()) a.insert(a.end(), {"--profiles", prof});
        if (raw)
          a.insert(a.end(), {"--mode", "raw"});
        else
          a.insert(a.end(), {"--mode", "component", "--component", "merged_snn", "-p", model_param});
        const std::string pname = prof.empty() ? "dds_default.xml" : prof.substr(prof.rfind('/') + 1);
        const std::string j = run_row(o, a, t + "_blob_" + pname + "_" + (raw ? "raw" : "snn"));
        rows_json.push_back(j.empty() ? "null" : j);
        blob_rows.emplace_back(t, pname, raw ? "raw Fast DDS" : "merged_snn", j);
      }
    }
    md << "\n## Weight blob during a 500 Hz stream (" << o.blob_steps << " steps, a blob every "
       << num(o.blob_every_ms, 0)
       << " ms; raw: write -> far listener's ack; merged_snn: write -> first torque of the new version, "
          "validation included)\n\n"
       << "| transport | profile | path | blob bytes | delivered | p50 ms | max ms | lost | " << late_name
       << " after due (rtt / woke / behind / other) | max us after due |\n"
       << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& [t, pname, path, j] : blob_rows)
      md << "| " << t << " | " << pname << " | " << path << " | " << cell(field(j, "blob_bytes"), 0) << " | "
         << cell(field(j, "blobs_delivered"), 0) << "/" << cell(field(j, "blobs_sent"), 0) << " | "
         << cell(field(j, "blob_p50_ms"), 2) << " | " << cell(field(j, "blob_max_ms"), 2) << " | "
         << cell(field(j, "lost"), 0) << " | " << cell(field(j, "late"), 0) << " ("
         << cell(field(j, "late_rtt"), 0) << " / " << cell(field(j, "late_wake"), 0) << " / "
         << cell(field(j, "late_behind"), 0) << " / " << cell(field(j, "late_other"), 0) << ") | "
         << cell(field(j, "max_from_due_us")) << " |\n";
    md << "\n## 500 Hz steps inside blob windows and outside (the blob rows above; a window runs from one "
          "period before a blob's write to its delivery + "
       << num(o.blob_window_ms, 0)
       << " ms; a step is inside when it fell due inside one; rates per 1000 steps)\n\n"
       << "| transport | profile | path | steps inside | " << late_name
       << " inside | per 1000 | steps outside | " << late_name
       << " outside | per 1000 | round trip > 2000 us inside | per 1000 | round trip > 2000 us outside | per "
          "1000 |\n"
       << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& [t, pname, path, j] : blob_rows) {
      const double in = field(j, "in_window_steps"), out = field(j, "out_window_steps");
      md << "| " << t << " | " << pname << " | " << path << " | " << cell(in, 0) << " | "
         << cell(field(j, "in_window_late"), 0) << " | " << per_1000(field(j, "in_window_late"), in) << " | "
         << cell(out, 0) << " | " << cell(field(j, "out_window_late"), 0) << " | "
         << per_1000(field(j, "out_window_late"), out) << " | " << cell(field(j, "in_window_rtt_over"), 0)
         << " | " << per_1000(field(j, "in_window_rtt_over"), in) << " | "
         << cell(field(j, "out_window_rtt_over"), 0) << " | "
         << per_1000(field(j, "out_window_rtt_over"), out) << " |\n";
    }
  }
  const std::string load_after = loadavg();
  md << "\nload average after: " << load_after << "; " << std::thread::hardware_concurrency() << " CPUs\n";
  std::ofstream(o.out + ".md") << md.str();
  std::ofstream js(o.out + ".json");
  js << "{\"load_before\":\"" << load_before << "\",\"load_after\":\"" << load_after
     << "\",\"spin_us\":" << num(o.spin_us, 0) << ",\"rows\":[\n";
  for (std::size_t i = 0; i < rows_json.size(); ++i)
    js << rows_json[i] << (i + 1 < rows_json.size() ? ",\n" : "\n");
  js << "]}\n";
  std::cout << "\n" << md.str() << "\nwrote " << o.out << ".md and " << o.out << ".json\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"IMU -> torque round-trip latency over Fast DDS (raw floor or through a component)"};
  app.add_option("--mode", o.mode, "raw | component")->check(CLI::IsMember({"raw", "component"}));
  app.add_option("--transport", o.transport, "intra | shm | udp")
      ->check(CLI::IsMember({"intra", "shm", "udp"}));
  app.add_option("--rate", o.rate_hz, "pings per second (0: flat out)");
  app.add_option("--steps", o.steps, "measured round trips (per row with --table)");
  app.add_option("--warmup", o.warmup, "round trips before measuring");
  app.add_option("--timeout-ms", o.timeout_ms, "a torque later than this counts as lost (closed loop)");
  app.add_flag("--open-loop", o.open_loop, "send at --rate without waiting for each torque (loss check)");
  app.add_option("--component", o.component, "component type at the far end (mode component)");
  app.add_option("-p,--param", o.params, "its parameters, key=value");
  app.add_option("--blob", o.blob, ".snnw to push (re-versioned) on `weights` during the run");
  app.add_option("--blob-every-ms", o.blob_every_ms, "period of the blob pushes");
  app.add_option("--late-us", o.late_us, "a torque later than this after its step was due is late (us)");
  app.add_option("--wake-late-us", o.wake_late_us,
                 "the pinger woke late: more than this after the step was due (us)");
  app.add_option("--spin-us", o.spin_us,
                 "sleep until this long before each step, spin the rest (us; 0: sleep_until alone)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--blob-window-ms", o.blob_window_ms,
                 "a blob's window ends this long after its delivery (ms)");
  app.add_option("--profiles", o.profiles, "Fast DDS XML profiles file (default: by --transport)");
  app.add_option("--json", o.json, "write the figures as JSON");
  app.add_option("--domain", o.domain, "DDS domain");
  app.add_option("--vehicle", o.vehicle, "topic namespace (default: unique per run)");
  app.add_option("--role", o.role, "internal: ping | echo")->check(CLI::IsMember({"ping", "echo"}));
  app.add_flag("--table", o.table, "run the whole benchmark table (README.md)");
  app.add_option("--model", o.model, "--table: merged .snnw the merged_snn rows fly");
  app.add_option("--out", o.out, "--table: output prefix (writes PREFIX.md, PREFIX.json)");
  app.add_option("--loss-steps", o.loss_steps, "--table: steps of the 10 kHz loss rows");
  app.add_option("--blob-steps", o.blob_steps, "--table: steps of the blob rows (needs --blob)");
  app.add_option("--transports", o.transports, "--table: which transports")->delimiter(',');
  app.add_option("--sections", o.sections, "--table: which tables: 500, flat, loss, blob")
      ->delimiter(',')
      ->check(CLI::IsMember({"500", "flat", "loss", "blob"}));
  CLI11_PARSE(app, argc, argv);
  try {
    if (o.table) return run_table(o);
    return run_one(o);
  } catch (const std::exception& e) {
    std::cerr << "latency: error: " << e.what() << "\n";
    return 1;
  }
}
