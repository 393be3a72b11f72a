// The step-test stage's figures: Fig. 4 (attitude steps), Fig. 3 (position step), Fig. 2 (delay analysis).
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "demo_parts.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/flight/json.hpp"
#include "snnpilot/flight/svg_plot.hpp"
#include "snnpilot/pipeline/learn.hpp"
#include "snnpilot/recorder/dataset.hpp"
#include "snnpilot/replay/replay.hpp"
#include "snnpilot/snn/blob.hpp"

namespace snnpilot::pipeline::demo {

namespace {
// Causal moving mean over `n` columns (the first columns average what there is).
constexpr int kDelayAverageSteps = 4;
snn::Matrix moving_mean(const snn::Matrix& x, int n) {
  snn::Matrix y(x.rows(), x.cols());
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    double sum = 0;
    for (Eigen::Index t = 0; t < x.cols(); ++t) {
      sum += x(r, t);
      if (t >= n) sum -= x(r, t - n);
      y(r, t) = static_cast<float>(sum / double(std::min<Eigen::Index>(t + 1, n)));
    }
  }
  return y;
}

// A 300 px panel over flight time with a fixed y range.
flight::PlotOptions time_panel(const std::string& title, const std::string& y_label, double y_min,
                               double y_max) {
  flight::PlotOptions po;
  po.title = title;
  po.x_label = "time [s]";
  po.y_label = y_label;
  po.y_min = y_min;
  po.y_max = y_max;
  po.height_px = 300;
  return po;
}

}  // namespace

// Fig. 4: one panel per controller, the runs overlaid, the mean bold; stacked in one SVG.
void write_steptest_figures(const std::vector<Eval>& evals, const Paths& p) {
  std::vector<std::string> panels;
  const char* letters = "ABCDE";
  for (std::size_t k = 0; k < evals.size(); ++k) {
    const auto& runs = evals[k].step.runs;
    std::vector<flight::Series> s;
    std::vector<std::vector<double>> est;
    for (const auto& r : runs) {
      s.push_back({"", r.roll.t_s, r.roll.est_deg, "#d7191c", 1.0, 0.35});
      est.push_back(r.roll.est_deg);
    }
    s.push_back({"mean (estimated roll)", runs[0].roll.t_s, flight::mean_response(est), "#d7191c", 2.5, 1.0});
    s.push_back({"setpoint", runs[0].roll.t_s, runs[0].roll.setpoint_deg, "#555555", 1.5, 1.0, true});
    const std::string title = std::string(1, letters[k]) + ") " + evals[k].label + ": roll step response, " +
                              std::to_string(runs.size()) + " runs (RMSE " +
                              cell("%.2f", evals[k].step.metrics.est_roll.rmse_deg) + " deg)";
    panels.push_back(flight::svg_line_plot(s, time_panel(title, "roll [deg]", -18, 18)));
    write_text((p.report / ("steptest_" + std::to_string(k) + ".svg")).string(), panels.back());
  }
  write_text((p.report / "steptest.svg").string(), flight::stack_svgs(panels, 900, 300));
}

// Fig. 3: x of the 10 runs, SNN on top, PID below.
void write_position_figure(const StepTestResult& snn, const StepTestResult& pid, const Paths& p) {
  std::vector<std::string> panels;
  for (const auto* r : {&snn, &pid}) {
    std::vector<flight::Series> s;
    for (const auto& run : r->runs) s.push_back({"", run.roll.t_s, run.x_m, "#2c7bb6", 1.2, 0.6});
    s.push_back({"x setpoint", r->runs[0].roll.t_s, r->runs[0].x_sp_m, "#555555", 1.5, 1.0, true});
    const std::string title = (r == &snn ? "SNN (time-shifted & augm.)" : std::string("PID")) +
                              ": position step, " + std::to_string(r->runs.size()) + " runs";
    panels.push_back(flight::svg_line_plot(s, time_panel(title, "x [m]", -0.4, 1.4)));
  }
  write_text((p.report / "position.svg").string(), flight::stack_svgs(panels, 900, 300));
}

// Fig. 2: Pearson r between each SNN's output at t + d and the expert's target at t, d = 0…12, over the
// clean Test flights; below, a short stretch of the baseline's roll output shifted by 0, 6 and 12.
std::string write_delay_analysis(const Paths& p, int max_shift) {
  std::vector<std::vector<TrainingSample>> flights;
  for (const auto& e : fs::directory_iterator(fs::path(p.data_clean()) / "Test"))
    if (e.path().extension() == ".csv") flights.push_back(recorder::read_flight_csv(e.path().string()));
  if (flights.empty()) throw Error("delay analysis: no Test flights in " + p.data_clean());
  std::vector<TrainingSample> rows;
  for (auto& f : flights) rows.insert(rows.end(), f.begin(), f.end());
  const char* colors[] = {"#d7191c", "#fdae61", "#2c7bb6", "#1a9641"};
  std::vector<flight::Series> top;
  flight::JsonObject j;
  std::ostringstream txt;
  snn::Matrix base_out, base_target;
  for (std::size_t k = 0; k < variants().size(); ++k) {
    const auto& v = variants()[k];
    const auto net = snn::CompiledNetwork::compile(load_blob_or_explain(p.pruned(v.key)));
    // Open loop per flight (state reset between flights), then concatenated.
    snn::Matrix out(net->n_outputs(), static_cast<Eigen::Index>(rows.size()));
    Eigen::Index col = 0;
    for (const auto& f : flights) {
      const snn::Matrix o = replay::run_open_loop(*net, f);
      out.middleCols(col, o.cols()) = o;
      col += o.cols();
    }
    const snn::Matrix target = replay::logged_targets(net->params().spec(), rows);
    std::vector<std::string> names;
    for (const auto& o : net->params().spec().outputs) names.push_back(o.name);
    const auto d_raw = replay::delay_analysis(out, target, rows, names, max_shift);
    // The expert's estimator runs at 250 Hz, so its rate-PID target alternates from one 2 ms step to the
    // next (and the D term carries the gyro's vibration noise): r per shift then zig-zags with the shift's
    // parity. Both series get the same causal 4-step (8 ms) mean, which leaves their relative delay as it
    // is; the unaveraged figures stay in delay.json (`mean_r_unaveraged`).
    const auto d = replay::delay_analysis(moving_mean(out, kDelayAverageSteps),
                                          moving_mean(target, kDelayAverageSteps), rows, names, max_shift);
    flight::Series s;
    s.label = v.label;
    for (std::size_t i = 0; i < d.shifts.size(); ++i) {
      s.x.push_back(d.shifts[i]);
      s.y.push_back(d.mean[i]);
    }
    s.color = colors[k];
    s.width = 2;
    top.push_back(s);
    flight::JsonObject jv;
    jv.set("mean_r", d.mean).set("best_shift", d.best_shift).set("average_steps", kDelayAverageSteps);
    jv.set("mean_r_unaveraged", d_raw.mean).set("best_shift_unaveraged", d_raw.best_shift);
    j.set(v.key, jv);
    txt << v.label << ": best shift " << d.best_shift << " steps (" << 2 * d.best_shift << " ms), r";
    for (double r : d.mean) txt << " " << cell("%.3f", r);
    txt << "\n";
    if (v.key == "baseline") {
      base_out = moving_mean(out, kDelayAverageSteps);
      base_target = moving_mean(target, kDelayAverageSteps);
    }
  }
  flight::PlotOptions po;
  po.title =
      "Delay analysis: Pearson r of the SNN output at t + d and the PID target at t (Test flights; "
      "both averaged over 8 ms)";
  po.x_label = "shift d [steps of 2 ms]";
  po.y_label = "Pearson r (mean over roll, pitch, yaw)";
  po.height_px = 320;
  std::vector<std::string> panels{flight::svg_line_plot(top, po)};
  // Bottom: 0.6 s of roll from the middle of the first Test flight.
  const Eigen::Index n = base_out.cols();
  const Eigen::Index len = std::min<Eigen::Index>(300, n / 2), t0 = std::max<Eigen::Index>(0, n / 4);
  std::vector<flight::Series> bottom;
  flight::Series tg{"PID target (roll, 8 ms mean)"};
  tg.color = "#000000";
  tg.width = 2;
  for (Eigen::Index t = 0; t < len; ++t) {
    tg.x.push_back(0.002 * double(t));
    tg.y.push_back(base_target(0, t0 + t));
  }
  bottom.push_back(tg);
  const char* sc[] = {"#d7191c", "#1a9641", "#2c7bb6"};
  int si = 0;
  for (int d : {0, 6, 12}) {
    flight::Series s{"baseline SNN, d = " + std::to_string(d)};
    s.color = sc[si++];
    for (Eigen::Index t = 0; t < len && t0 + t + d < n; ++t) {
      s.x.push_back(0.002 * double(t));
      s.y.push_back(base_out(0, t0 + t + d));
    }
    bottom.push_back(s);
  }
  flight::PlotOptions pb;
  pb.title = "Baseline SNN roll output shifted by d vs the PID target (both averaged over 8 ms)";
  pb.x_label = "time [s]";
  pb.y_label = "roll torque (pid_rate units)";
  pb.height_px = 320;
  panels.push_back(flight::svg_line_plot(bottom, pb));
  write_text((p.report / "delay.svg").string(), flight::stack_svgs(panels, 900, 320));
  j.write((p.report / "delay.json").string());
  std::printf("delay analysis (Pearson r for shifts 0..%d):\n%s", max_shift, txt.str().c_str());
  return txt.str();
}

}  // namespace snnpilot::pipeline::demo
