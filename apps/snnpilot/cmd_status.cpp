// snnpilot status: the components on a DDS domain and their status, once or followed live.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <thread>

#include "cli.hpp"
#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/status_monitor.hpp"

namespace {

using namespace snnpilot;
using Clock = std::chrono::steady_clock;

// The profile pipelines/air.xml and ground.xml use (shared memory only): a participant without it would not
// discover them.
const char* const kPipelinesProfile = SNNPILOT_SOURCE_DIR "/config/dds_one_host.xml";

struct StatusOptions {
  std::vector<std::string> vehicles;
  std::string dds = kPipelinesProfile;
  int domain = -1;
  double wait_s = 3.0;
  bool follow = false;
  double seconds = 0.0;
};

std::atomic<bool> g_interrupted{false};

void run_status(const StatusOptions& o) {
  framework::DdsConfig cfg;
  cfg.profiles_file = framework::resolve_profiles_file(o.dds, "");
  cfg.domain_id = o.domain >= 0 ? o.domain : framework::domain_from_env(0);

  std::mutex out;
  const auto start = Clock::now();
  std::atomic<bool> printing{false};
  framework::StatusMonitor monitor(cfg, o.vehicles, [&](const framework::ObservedStatus& s) {
    if (!printing.load()) return;
    std::lock_guard<std::mutex> lock(out);
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    std::printf("[%7.1f s] %s\n", t, framework::format_status_line(s).c_str());
    std::fflush(stdout);
  });
  g_interrupted = false;
  auto previous = std::signal(SIGINT, [](int) { g_interrupted = true; });
  auto sleep_until = [&](Clock::time_point t) {
    while (Clock::now() < t && !g_interrupted) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  };
  // Every component publishes its status at 1 Hz (and TRANSIENT_LOCAL keeps the last): a few seconds
  // find them all.
  sleep_until(Clock::now() +
              std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.wait_s)));
  const auto rows = monitor.snapshot();
  std::string where = "DDS domain " + std::to_string(cfg.domain_id);
  for (std::size_t k = 0; k < o.vehicles.size(); ++k)
    where += (k == 0 ? " (vehicle " : ", ") + o.vehicles[k] + (k + 1 == o.vehicles.size() ? ")" : "");
  {
    std::lock_guard<std::mutex> lock(out);
    if (rows.empty()) {
      std::printf(
          "no component on %s within %.1f s (is a pipeline running, on the same --domain? with another --dds "
          "profile, e.g. config/dds_default.xml?)\n",
          where.c_str(), o.wait_s);
    } else {
      std::printf("%zu component(s) on %s:\n%s", rows.size(), where.c_str(),
                  framework::format_status_table(rows, Clock::now()).c_str());
    }
    std::fflush(stdout);
  }
  if (o.follow) {
    {
      std::lock_guard<std::mutex> lock(out);
      std::printf("following (a line per status received; Ctrl-C ends)\n");
      std::fflush(stdout);
    }
    printing = true;
    if (o.seconds > 0)
      sleep_until(Clock::now() +
                  std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds)));
    else
      sleep_until(Clock::time_point::max());
    printing = false;
  }
  std::signal(SIGINT, previous);
  if (rows.empty() && monitor.snapshot().empty()) cli::set_exit_code(2);
}

SNNPILOT_CLI_COMMANDS(12, "status", [](CLI::App& root) {
  auto o = std::make_shared<StatusOptions>();
  auto* c = root.add_subcommand(
      "status",
      "List the components on a DDS domain (every vehicle, found by discovery) with their state, counters, "
      "values and last error; --follow prints every status as it arrives. Exit 2 when none is found");
  c->add_option("--vehicle", o->vehicles, "only this vehicle namespace (repeatable; default: all)");
  c->add_option("--dds", o->dds,
                "Fast DDS XML profiles file the pipelines run with (default config/dds_one_host.xml, as "
                "air.xml and ground.xml; config/dds_two_hosts.xml across machines)");
  c->add_option("--domain", o->domain, "DDS domain id (default $SNNPILOT_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232));
  c->add_option("--wait-s", o->wait_s, "listen this long before printing the table (s)")
      ->check(cli::finite_range(0.1, 600.0));
  c->add_flag("-f,--follow", o->follow, "after the table, print every status received");
  c->add_option("--seconds", o->seconds, "with --follow: stop after this long (s; default: until Ctrl-C)")
      ->check(cli::finite_range(0.0, 1e7));
  c->callback([o] { run_status(*o); });
});

}  // namespace
