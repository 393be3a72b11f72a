// The latency driver's shared parts: its options, a measurement's result, the DDS endpoints both ends
// create, and small helpers. echo.cpp is the far end, ping.cpp the measuring end, table.cpp the whole
// benchmark, main.cpp the command line (its header says what is measured).
#pragma once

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
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include <fmt/format.h>

#include "snnpilot/common/error.hpp"
#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/ComponentStatus.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/WeightBlob.h"
#include "snnpilot/snn/blob.hpp"

namespace snnpilot::latency {

using namespace snnpilot::framework;
using namespace eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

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

inline std::string profile_file(const Options& o) {
  if (!o.profiles.empty()) return o.profiles;
  return std::string(SNNPILOT_SOURCE_DIR) +
         (o.transport == "udp" ? "/config/dds_udp.xml" : "/config/dds_default.xml");
}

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

inline std::atomic<bool> g_stop{false};

inline void wait_stop() {
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

inline double percentile(std::vector<double> v, double p) {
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

inline std::string num(double v, int prec = 1) {
  if (std::isnan(v)) return "null";
  return fmt::format("{:.{}f}", v, prec);
}

inline std::string rate_name(double hz) {
  return hz > 0 ? std::to_string(static_cast<int>(hz)) : "flat";
}

/// The far end: raw listeners or the component, until g_stop.
void run_echo(const Options& o, std::shared_ptr<Participant> participant);
/// The measuring end: one row's pings and what came back.
Result run_ping(const Options& o, std::shared_ptr<Participant> participant);
/// One measurement (a row) as flat JSON.
std::string row_json(const Options& o, Result& r);
/// `/proc/self/exe ARGS` in a child process; its pid.
pid_t spawn_self(std::vector<std::string> args);
/// --table: every row in a fresh process, then PREFIX.md and PREFIX.json.
int run_table(const Options& o);

}  // namespace snnpilot::latency
