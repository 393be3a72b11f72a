// The measuring end of a latency row: paced (or flat-out) pings of imu and setpoint, the torques taken
// back, the blob pushes, and the row's figures.
#include "latency.hpp"

namespace snnpilot::latency {
namespace {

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
      at_ns.emplace(t.seq(), framework::steady_ns());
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

// A number rounded to `prec` decimals as the row reports it (NaN: null).
nlohmann::ordered_json rounded(double v, int prec = 1) {
  if (!std::isfinite(v)) return nullptr;
  const double scale = std::pow(10.0, prec);
  return std::round(v * scale) / scale;
}

/// The pinger's endpoints and the listeners of its readers.
struct Pinger {
  explicit Pinger(std::shared_ptr<Participant> participant) : e(std::move(participant)) {}
  Endpoints e;
  PongListener pong;
  AckListener acks;
  StatusListener status;
  DataWriter *imu_w = nullptr, *sp_w = nullptr, *blob_w = nullptr;
  DataReader* torque_r = nullptr;
};

/// Per step, warm-up included: when its imu was written, when it fell due, when its torque arrived (0: not
/// received), when the pinger woke for it, and whether the pinger was behind when it fell due.
struct Trace {
  explicit Trace(long total)
      : sent_ns(static_cast<std::size_t>(total), 0),
        due_ns(static_cast<std::size_t>(total), 0),
        arrival_ns(static_cast<std::size_t>(total), 0),
        woke_ns(static_cast<std::size_t>(total), 0),
        was_behind(static_cast<std::size_t>(total), 0) {}
  std::vector<std::int64_t> sent_ns, due_ns, arrival_ns, woke_ns;
  std::vector<char> was_behind;
};

/// The blob thread and what it records: the write time of each blob, how many it has written.
struct BlobPush {
  explicit BlobPush(std::size_t count) : write_ns(count, 0) {}
  std::vector<std::int64_t> write_ns;
  std::atomic<std::size_t> written{0};
  std::atomic<bool> stop{false};
  std::thread thread;
};

/// Creates the imu and setpoint writers and the torque and status readers, prepares the blobs (one every
/// blob_every_ms of the measured part) and, when there are any, creates the weights writer and the blob
/// ack reader. Returns the blobs.
std::vector<msg::WeightBlob> open_endpoints(const Options& o, Pinger& p, std::chrono::nanoseconds period) {
  const std::string imu = dds_topic_name(o.vehicle, "imu"), sp = dds_topic_name(o.vehicle, "setpoint"),
                    torque = dds_topic_name(o.vehicle, "torque");
  p.imu_w = writer<msg::ImuPubSubType>(p.e, imu, QosProfile::Sensor);
  p.sp_w = writer<msg::AttitudeSetpointPubSubType>(p.e, sp, QosProfile::Command);
  p.torque_r = reader<msg::TorqueCommandPubSubType>(p.e, torque, QosProfile::Command, &p.pong);
  reader<msg::ComponentStatusPubSubType>(p.e, dds_topic_name(o.vehicle, "status"), QosProfile::Status,
                                         &p.status);
  const double measured_s = period.count() > 0 ? static_cast<double>(o.steps) * 1e-9 * period.count() : 0;
  std::vector<msg::WeightBlob> blobs =
      prepare_blobs(o, static_cast<long>(measured_s * 1000.0 / o.blob_every_ms));
  if (!blobs.empty()) {
    p.blob_w =
        writer<msg::WeightBlobPubSubType>(p.e, dds_topic_name(o.vehicle, "weights"), QosProfile::Weights);
    reader<msg::TorqueCommandPubSubType>(p.e, dds_topic_name(o.vehicle, "blob_ack"), QosProfile::Command,
                                         &p.acks);
  }
  return blobs;
}

/// Waits (at most 20 s) until the echo side matched both ways, then 300 ms more.
void wait_matched(const Pinger& p) {
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  for (;;) {
    PublicationMatchedStatus ps, ss_w, bs;
    p.imu_w->get_publication_matched_status(ps);
    p.sp_w->get_publication_matched_status(ss_w);
    if (p.blob_w) p.blob_w->get_publication_matched_status(bs);
    SubscriptionMatchedStatus ss;
    p.torque_r->get_subscription_matched_status(ss);
    if (ps.current_count > 0 && ss_w.current_count > 0 && ss.current_count > 0 &&
        (!p.blob_w || bs.current_count > 0))
      break;
    if (Clock::now() > deadline) throw Error("the echo side never matched");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
}

/// Starts the blob thread: the first blob half a blob period from now, then one every blob_every_ms, until
/// all are written or `push.stop`.
void start_blob_thread(const Options& o, DataWriter* blob_w, std::vector<msg::WeightBlob>& blobs,
                       BlobPush& push) {
  // The blobs come from a thread of their own, as `weights push` or the trainer sends them from
  // another process: writing one serialises and copies it (tens of ms for 64 MiB), which the 500 Hz
  // loop of a drone never does.
  const auto first =
      Clock::now() + std::chrono::microseconds(static_cast<std::int64_t>(o.blob_every_ms * 500));
  push.thread = std::thread([&, blob_w, first] {
    auto at = first;
    for (std::size_t i = 0; i < blobs.size() && !push.stop.load(); ++i) {
      while (Clock::now() < at && !push.stop.load())
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (push.stop.load()) break;
      push.write_ns[i] = framework::steady_ns();
      blob_w->write(&blobs[i]);
      push.written = i + 1;
      at += std::chrono::microseconds(static_cast<std::int64_t>(o.blob_every_ms * 1000));
    }
  });
}

/// The pings: warm-up and measured steps, each paced (period > 0) or flat out, setpoint then imu, then
/// (closed loop) waiting for its torque; the blob thread starts with the first measured step. Sets
/// r.wall_s; stops and joins the blob thread.
void ping_steps(const Options& o, Pinger& p, std::vector<msg::WeightBlob>& blobs,
                std::chrono::nanoseconds period, Trace& tr, BlobPush& push, Result& r) {
  const long total = o.steps + o.warmup;
  auto next = Clock::now();
  const auto t0 = Clock::now();
  for (long k = 0; k < total; ++k) {
    if (period.count() > 0) {
      // Behind: the step fell due while the pinger was still busy with an earlier one (its late torque,
      // or a late wake-up for it); this step's wake-up says nothing about the scheduler then.
      tr.was_behind[static_cast<std::size_t>(k)] = Clock::now() >= next;
      wait_until(next, o.spin_us);
      tr.woke_ns[static_cast<std::size_t>(k)] = framework::steady_ns();
      tr.due_ns[static_cast<std::size_t>(k)] = next.time_since_epoch().count();
      next += period;
    }
    if (k == o.warmup && !blobs.empty()) start_blob_thread(o, p.blob_w, blobs, push);
    msg::AttitudeSetpoint s;
    s.seq(static_cast<std::uint64_t>(k));
    s.thrust(36000);
    p.sp_w->write(&s);
    msg::Imu m;
    m.seq(static_cast<std::uint64_t>(k));
    m.gyro_x_dps(static_cast<float>(k % 100) * 0.1f);
    m.acc_z_g(1);
    const auto sent = Clock::now();
    tr.sent_ns[static_cast<std::size_t>(k)] = sent.time_since_epoch().count();
    if (period.count() == 0) tr.due_ns[static_cast<std::size_t>(k)] = tr.sent_ns[static_cast<std::size_t>(k)];
    p.imu_w->write(&m);
    if (o.open_loop) continue;
    std::unique_lock<std::mutex> lock(p.pong.m);
    p.pong.cv.wait_for(lock, std::chrono::microseconds(static_cast<std::int64_t>(o.timeout_ms * 1000)),
                       [&] { return p.pong.last_seq == static_cast<std::uint64_t>(k); });
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  push.stop = true;
  if (push.thread.joinable()) push.thread.join();
}

/// Time spans [from, to] in steady-clock ns.
using Windows = std::vector<std::pair<std::int64_t, std::int64_t>>;

/// Blob delivery: fills the blob figures of `r` and returns each written blob's window, from one period
/// before its write (the step whose period it was written in) to its delivery + --blob-window-ms; an
/// undelivered blob's window runs until the next blob is due.
Windows blob_windows(const Options& o, Pinger& p, const std::vector<msg::WeightBlob>& blobs,
                     const BlobPush& push, std::chrono::nanoseconds period, Result& r) {
  r.blobs_sent = static_cast<long>(push.written);
  if (!blobs.empty()) r.blob_bytes = blobs[0].data().size();
  Windows windows;
  const auto margin_ns = static_cast<std::int64_t>(o.blob_window_ms * 1e6);
  for (std::size_t i = 0; i < push.written; ++i) {
    const std::uint64_t v = blobs[i].version();
    std::int64_t got = 0;
    if (o.mode == "raw") {
      std::lock_guard<std::mutex> lock(p.acks.m);
      if (auto it = p.acks.at_ns.find(v); it != p.acks.at_ns.end()) got = it->second;
    } else {
      std::lock_guard<std::mutex> lock(p.pong.m);
      if (auto it = p.pong.version_first_ns.find(v); it != p.pong.version_first_ns.end()) got = it->second;
    }
    windows.emplace_back(
        push.write_ns[i] - period.count(),
        got ? got + margin_ns : push.write_ns[i] + static_cast<std::int64_t>(o.blob_every_ms * 1e6));
    if (got == 0) continue;
    ++r.blobs_delivered;
    r.blob_ms.push_back(1e-6 * static_cast<double>(got - push.write_ns[i]));
  }
  return windows;
}

/// The measured steps' figures: round trips, lost, late (and its cause), wake-up delays, behind, and the
/// counts inside and outside the blob windows.
void classify_steps(const Options& o, const Trace& tr, const Windows& windows,
                    std::chrono::nanoseconds period, Result& r) {
  const long total = o.steps + o.warmup;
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
    const bool behind = paced && tr.was_behind[i];
    const double wake_us = paced ? 1e-3 * static_cast<double>(tr.woke_ns[i] - tr.due_ns[i]) : 0;
    const bool woke_late = paced && !behind && wake_us > o.wake_late_us;
    if (paced && !behind) r.max_wake_us = std::max(r.max_wake_us, wake_us);
    r.woke_late += woke_late;
    r.behind += behind;
    const bool windowed = !windows.empty() && in_window(tr.due_ns[i]);
    (windowed ? r.in_steps : r.out_steps) += 1;
    // Closed loop: a torque later than the timeout was given up on (lost), as the loop would.
    if (tr.arrival_ns[i] == 0 || (!o.open_loop && tr.arrival_ns[i] - tr.sent_ns[i] > limit_ns)) {
      ++r.lost;
      continue;
    }
    const double rtt = 1e-3 * static_cast<double>(tr.arrival_ns[i] - tr.sent_ns[i]);
    r.rtt_us.push_back(rtt);
    const bool rtt_over = paced && rtt > period_us;
    r.rtt_over += rtt_over;
    const double from_due = 1e-3 * static_cast<double>(tr.arrival_ns[i] - tr.due_ns[i]);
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
}

/// The far component's own figures from its status (left NaN when it sent no step_us_mean).
void read_status(StatusListener& status, Result& r) {
  std::lock_guard<std::mutex> lock(status.m);
  if (status.step_us_mean.empty()) return;
  double s = 0;
  for (double v : status.step_us_mean) s += v;
  r.step_us_mean = s / static_cast<double>(status.step_us_mean.size());
  r.step_us_max = status.step_us_max;
  r.inline_steps = status.inline_steps;
  r.inline_fallbacks = status.inline_fallbacks;
}

}  // namespace

Result run_ping(const Options& o, std::shared_ptr<Participant> participant) {
  Pinger p(participant);
  const auto period = o.rate_hz > 0 ? std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / o.rate_hz))
                                    : std::chrono::nanoseconds(0);
  std::vector<msg::WeightBlob> blobs = open_endpoints(o, p, period);
  wait_matched(p);
  Result r;
  Trace tr(o.steps + o.warmup);
  {
    std::lock_guard<std::mutex> lock(p.pong.m);
    p.pong.arrival_ns = &tr.arrival_ns;
  }
  BlobPush push(blobs.size());
  r.rtt_us.reserve(static_cast<std::size_t>(o.steps));
  ping_steps(o, p, blobs, period, tr, push, r);
  // Stragglers (open loop, the last blob's verdict).
  std::this_thread::sleep_for(std::chrono::milliseconds(o.open_loop || !blobs.empty() ? 1000 : 50));
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // one more status period
  {
    std::lock_guard<std::mutex> lock(p.pong.m);
    p.pong.arrival_ns = nullptr;
  }
  // Blob delivery first: the windows it opens classify the steps.
  const auto windows = blob_windows(o, p, blobs, push, period, r);
  classify_steps(o, tr, windows, period, r);
  read_status(p.status, r);
  return r;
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

}  // namespace snnpilot::latency
