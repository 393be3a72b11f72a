#include "demo_parts.hpp"

#include <cmath>
#include <cstdio>

#include <fmt/printf.h>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"

namespace snnpilot::pipeline::demo {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {
      {"final", "SNN (time-shifted & augm.)", true, true, 3.03, 0.77, 145},
      {"augmented", "SNN (augmented)", false, true, 3.10, 0.95, 130},
      {"shifted", "SNN (time-shifted)", true, false, 3.24, 0.92, 145},
      {"baseline", "SNN (baseline)", false, false, 3.14, 1.16, 135},
  };
  return v;
}

std::string sizes_str(const std::vector<int>& s) {
  std::string o;
  for (std::size_t k = 0; k < s.size(); ++k) o += (k ? "-" : "") + std::to_string(s[k]);
  return o;
}

std::int64_t dense_ops(const snn::NetworkParams& p) {
  std::int64_t n = p.readout.w.size();
  for (auto& l : p.layers) n += l.w_ff.size() + l.w_in.size() + l.w_rec.size();
  return n;
}

void require(const std::string& file, const std::string& stage) {
  if (!fs::exists(file))
    throw Error("`" + file + "` is missing: it is written by the `" + stage +
                "` stage (run `snnpilot demo --from " + stage + "` or without --from)");
}

std::string cell(const char* printf_format, double v) {
  return std::isfinite(v) ? fmt::sprintf(printf_format, v) : "n/a";
}

bool held(const StepTestRun& r) {
  return !r.crashed && std::fabs(r.final_x_m) < 0.25 && r.max_abs_x_error_m < 1.5;
}

void write_text(const std::string& path, const std::string& text) {
  files::write_file_atomically(path, text);
}

std::string read_text(const std::string& path) {
  return files::read_file(path, files::kMaxTextBytes, "a report file");
}

}  // namespace snnpilot::pipeline::demo
