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

#include "latency.hpp"

namespace snnpilot::latency {

pid_t spawn_self(std::vector<std::string> args) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> a;
    for (auto& s : args) a.push_back(s.data());
    a.push_back(nullptr);
    execv("/proc/self/exe", a.data());
    _exit(127);
  }
  return pid;
}

namespace {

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
    child = spawn_self(std::move(args));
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

}  // namespace
}  // namespace snnpilot::latency

using namespace snnpilot::latency;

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
