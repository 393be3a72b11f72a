// snnpilot replay LOG.csv --model MODEL: a network run open loop on a logged flight, and the paper's delay
// analysis (Pearson correlation of its torques with the logged PID targets for shifts 0…12 steps).
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/pipeline/learn.hpp"
#include "snnpilot/recorder/dataset.hpp"
#include "snnpilot/replay/replay.hpp"

namespace {

using namespace snnpilot;

struct ReplayOptions {
  std::string log;
  std::string model;
  int max_shift = 12;
  std::string out;  ///< optional CSV: per row, the network's outputs beside their logged targets
};

/// timestamp, then for each output `NAME` (the network's, Crazyflie units) and `target:NAME` (the log's).
void write_outputs_csv(const std::string& path, const std::vector<TrainingSample>& rows,
                       const std::vector<std::string>& names, const snn::Matrix& out,
                       const snn::Matrix& target) {
  std::ostringstream f;
  f << "timestamp";
  for (auto& n : names) f << "," << n << ",target:" << n;
  f << "\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    f << rows[i].timestamp;
    for (Eigen::Index k = 0; k < out.rows(); ++k)
      f << "," << out(k, static_cast<Eigen::Index>(i)) << "," << target(k, static_cast<Eigen::Index>(i));
    f << "\n";
  }
  files::write_file_atomically(path, f.str());
}

void run_replay(const ReplayOptions& o) {
  const auto net = snn::CompiledNetwork::compile(pipeline::load_blob_or_explain(o.model));
  const auto& spec = net->params().spec();
  if (spec.kind == snn::NetworkKind::estimator)
    std::cout << "replay: an estimator: correlating with the logged stateEstimate.* instead of PID outputs\n";
  recorder::ReadReport report;
  const auto rows = recorder::read_flight_csv(o.log, &report);
  for (auto& m : report.missing)
    std::cout << "replay: column `" << m << "` missing in " << o.log << " (read as 0)\n";
  const snn::Matrix out = replay::run_open_loop(*net, rows);
  const snn::Matrix target = replay::logged_targets(spec, rows);
  std::vector<std::string> names;
  for (std::size_t k = 0; k < spec.outputs.size(); ++k)
    names.push_back(spec.outputs[k].name +
                    (k < spec.target_subtract.size() && !spec.target_subtract[k].empty() ? "-outI" : ""));
  const auto d = replay::delay_analysis(out, target, rows, names, o.max_shift);
  std::cout << "replay: " << rows.size() << " rows of " << o.log << " (" << d.steps
            << " with thrust > 0, log period " << replay::log_period_s(rows) * 1e3 << " ms), model \""
            << net->params().name << "\" version " << net->version() << "\n";
  std::cout << "Pearson r of the network's output at t + shift with the logged target at t:\n" << d.table();
  std::cout << "best shift: " << d.best_shift << " steps (" << d.best_shift * 2 << " ms)\n";
  if (!o.out.empty()) {
    write_outputs_csv(o.out, rows, names, out, target);
    std::cout << "outputs and targets per row: " << o.out << "\n";
  }
}

}  // namespace

SNNPILOT_CLI_COMMANDS(61, "replay", [](CLI::App& root) {
  auto o = std::make_shared<ReplayOptions>();
  auto* c = root.add_subcommand(
      "replay", "run a network open loop on a logged flight; Pearson r with the PID per delay");
  c->add_option("log", o->log, "flight log (CSV, Crazyflie log names)")->required()->check(CLI::ExistingFile);
  c->add_option("--model", o->model, "network (.snnw)")->required()->check(CLI::ExistingFile);
  c->add_option("--max-shift", o->max_shift, "largest shift, in 2 ms steps")
      ->check(CLI::Range(0, 500))
      ->capture_default_str();
  c->add_option("--out", o->out,
                "write a CSV: timestamp, then each output and its logged target (target:NAME) per row");
  c->callback([o] { run_replay(*o); });
});
