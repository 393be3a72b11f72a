#include "snnpilot/flight/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace snnpilot::flight {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_finite(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  return n ? s / n : kNaN;
}

double std_dev(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double m = 0;
  for (double x : v) m += x;
  m /= double(v.size());
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size()));  // population SD, as numpy's np.std
}

// First sample in [tr.begin, tr.end) where y has gone past `level` in the direction of the step.
std::size_t first_crossing(const std::vector<double>& y, const Transition& tr, double level) {
  const double dir = tr.to > tr.from ? 1.0 : -1.0;
  for (std::size_t i = tr.begin; i < tr.end && i < y.size(); ++i)
    if (dir * (y[i] - level) >= 0) return i;
  return static_cast<std::size_t>(-1);
}
}  // namespace

std::vector<Transition> find_transitions(const std::vector<double>& sp) {
  std::vector<Transition> out;
  for (std::size_t i = 1; i < sp.size(); ++i) {
    if (sp[i] != sp[i - 1]) {
      if (!out.empty()) out.back().end = i;
      out.push_back({i, sp.size(), sp[i - 1], sp[i]});
    }
  }
  return out;
}

double rise_time_s(const std::vector<double>& t, const std::vector<double>& y, const Transition& tr) {
  const double d = tr.to - tr.from;
  const std::size_t i10 = first_crossing(y, tr, tr.from + 0.1 * d);
  const std::size_t i90 = first_crossing(y, tr, tr.from + 0.9 * d);
  if (i10 == std::size_t(-1) || i90 == std::size_t(-1)) return kNaN;
  return t[i90] - t[i10];
}

double time_to_half_s(const std::vector<double>& t, const std::vector<double>& y, const Transition& tr) {
  const std::size_t i = first_crossing(y, tr, tr.from + 0.5 * (tr.to - tr.from));
  return i == std::size_t(-1) ? kNaN : t[i] - t[tr.begin];
}

double overshoot_pct(const std::vector<double>& y, const Transition& tr) {
  const double d = tr.to - tr.from;
  if (d == 0) return 0;
  const double dir = d > 0 ? 1.0 : -1.0;
  double worst = 0;
  for (std::size_t i = tr.begin; i < tr.end && i < y.size(); ++i)
    worst = std::max(worst, dir * (y[i] - tr.to));
  return 100.0 * worst / std::fabs(d);
}

double rmse(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n == 0) return kNaN;
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / double(n));
}

double plateau_error_deg(const std::vector<double>& t, const std::vector<double>& y, const Transition& tr,
                         double window_s) {
  const std::size_t end = std::min({tr.end, y.size(), t.size()});
  if (end <= tr.begin) return kNaN;
  const double t_end = t[end - 1];
  // Half a sample of slack so that the window holds window_s / dt samples despite rounding in t.
  const double dt = end - 1 > tr.begin ? (t_end - t[tr.begin]) / double(end - 1 - tr.begin) : 0.0;
  double s = 0;
  int n = 0;
  for (std::size_t i = end; i-- > tr.begin && t[i] > t_end - window_s + 0.5 * dt;) {
    s += y[i] - tr.to;
    ++n;
  }
  return n ? s / n : kNaN;
}

std::vector<double> mean_response(const std::vector<std::vector<double>>& runs) {
  if (runs.empty()) return {};
  std::vector<double> m(runs.front().size(), 0.0);
  for (const auto& r : runs)
    for (std::size_t i = 0; i < m.size() && i < r.size(); ++i) m[i] += r[i];
  for (double& x : m) x /= double(runs.size());
  return m;
}

StepTestMetrics step_test_metrics(const std::vector<StepRun>& runs) {
  StepTestMetrics out;
  out.runs = static_cast<int>(runs.size());
  if (runs.empty()) return out;
  const std::size_t n = runs.front().t_s.size();
  for (const auto& r : runs) {
    if (r.t_s.size() != n || r.setpoint_deg.size() != n || r.true_deg.size() != n || r.est_deg.size() != n)
      throw std::invalid_argument("step_test_metrics: runs of different lengths (align them first)");
  }
  const auto transitions = find_transitions(runs.front().setpoint_deg);
  out.transitions = static_cast<int>(transitions.size());
  auto fill = [&](SignalMetrics& m, std::vector<double> StepRun::*signal) {
    std::vector<std::vector<double>> all;
    for (const auto& r : runs) all.push_back(r.*signal);
    const auto mean = mean_response(all);
    std::vector<double> rise_all, half_all, over_all;
    for (const auto& r : runs) {
      const auto& y = r.*signal;
      m.rmse_per_run.push_back(rmse(y, r.setpoint_deg));
      std::vector<double> diff(n);
      for (std::size_t i = 0; i < n; ++i) diff[i] = y[i] - mean[i];
      m.sd_per_run.push_back(std_dev(diff));
      std::vector<double> rise_run, over_run;
      for (const auto& tr : transitions) {
        rise_run.push_back(rise_time_s(r.t_s, y, tr));
        half_all.push_back(time_to_half_s(r.t_s, y, tr));
        over_run.push_back(overshoot_pct(y, tr));
      }
      m.rise_per_run.push_back(mean_finite(rise_run));
      m.overshoot_per_run.push_back(mean_finite(over_run));
      rise_all.insert(rise_all.end(), rise_run.begin(), rise_run.end());
      over_all.insert(over_all.end(), over_run.begin(), over_run.end());
    }
    for (const auto& tr : transitions) {
      std::vector<double> per_run;
      for (const auto& r : runs) per_run.push_back(plateau_error_deg(r.t_s, r.*signal, tr));
      m.plateau_per_hold_deg.push_back(mean_finite(per_run));
      if (std::isfinite(m.plateau_per_hold_deg.back()))
        m.plateau_max_abs_deg = std::max(m.plateau_max_abs_deg, std::fabs(m.plateau_per_hold_deg.back()));
    }
    m.rmse_deg = mean_finite(m.rmse_per_run);
    m.avg_sd_deg = mean_finite(m.sd_per_run);
    m.rise_time_s = mean_finite(rise_all);
    m.time_to_half_s = mean_finite(half_all);
    m.overshoot_pct = mean_finite(over_all);
  };
  fill(out.true_roll, &StepRun::true_deg);
  fill(out.est_roll, &StepRun::est_deg);
  return out;
}

}  // namespace snnpilot::flight
