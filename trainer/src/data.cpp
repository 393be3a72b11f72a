#include "snnpilot/trainer/data.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "snnpilot/common/error.hpp"
#include "snnpilot/recorder/csv.hpp"

namespace snnpilot::trainer {
namespace {

std::string join(const std::vector<std::string>& v, std::size_t max_items = 40) {
  std::string s;
  for (std::size_t k = 0; k < v.size() && k < max_items; ++k) s += (k ? ", " : "") + v[k];
  if (v.size() > max_items) s += ", …";
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\n\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\n\r") - b + 1);
}

}  // namespace

std::vector<IntegralTerm> parse_integral(const std::string& expression) {
  std::vector<IntegralTerm> terms;
  if (trim(expression).empty()) return terms;
  std::size_t at = 0;
  while (at <= expression.size()) {
    const std::size_t plus = std::min(expression.find('+', at), expression.size());
    const std::string term = trim(expression.substr(at, plus - at));
    IntegralTerm t;
    const std::size_t star = term.find('*');
    t.column = trim(star == std::string::npos ? term : term.substr(star + 1));
    if (star != std::string::npos) {
      const std::string g = trim(term.substr(0, star));
      char* end = nullptr;
      t.gain = std::strtod(g.c_str(), &end);
      if (g.empty() || *end != '\0' || !std::isfinite(t.gain))
        throw Error("integral `" + expression + "`: `" + g + "` in term `" + term +
                    "` is not a finite gain (write `gain * column`)");
    }
    if (t.column.empty() || t.column.find_first_of(" \t*") != std::string::npos)
      throw Error("integral `" + expression + "`: term `" + term +
                  "` is not `column` or `gain * column` (terms are joined by +)");
    terms.push_back(t);
    at = plus + 1;
  }
  return terms;
}

Flight FlightSet::make_flight(const std::string& path, const std::vector<std::string>& header,
                              const std::vector<std::vector<double>>& rows,
                              const std::vector<int>& line_of_row, const ColumnRecipe& r) {
  auto column = [&](const std::string& name, const std::string& role) {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return static_cast<int>(k);
    throw Error(SourceLocation{path, 1}, "no column `" + name + "`, which the recipe" +
                                             (r.origin.empty() ? "" : " (" + r.origin + ")") + " uses as " +
                                             role + "; the file's columns: " + join(header));
  };
  const int n_in = static_cast<int>(r.inputs.size());
  const int n_out = static_cast<int>(r.outputs.size());
  std::vector<int> ci, co;
  for (int k = 0; k < n_in; ++k) ci.push_back(column(r.inputs[k], "input " + std::to_string(k)));
  for (int k = 0; k < n_out; ++k) co.push_back(column(r.outputs[k], "output " + std::to_string(k)));
  // Per output, (gain, column index) of each term of its expression (parse_integral's form; none past
  // the list's end).
  using Terms = std::vector<std::vector<std::pair<double, int>>>;
  auto resolve = [&](const std::vector<std::string>& expressions, const std::string& role) {
    Terms terms(static_cast<std::size_t>(n_out));
    for (int k = 0; k < n_out && k < static_cast<int>(expressions.size()); ++k)
      for (const IntegralTerm& t : parse_integral(expressions[static_cast<std::size_t>(k)]))
        terms[static_cast<std::size_t>(k)].emplace_back(t.gain, column(t.column, role + std::to_string(k)));
    return terms;
  };
  const Terms cs = r.integral != IntegralRemoval::none ? resolve(r.subtract, "the integral of output ")
                                                       : Terms(static_cast<std::size_t>(n_out));
  const Terms ds = resolve(r.derivative, "a derivative term of output ");
  const int shift = std::max(0, r.target_shift);
  const int dshift = std::max(0, r.derivative_shift);
  const int n = std::max(0, static_cast<int>(rows.size()) - std::max(shift, dshift));
  Flight f;
  f.path = path;
  f.inputs.resize(n_in, n);
  f.targets.resize(n_out, n);
  if (r.integral == IntegralRemoval::initial) f.integral.resize(n_out, n);
  auto value = [&](std::size_t row, int col, const std::string& name) {
    const double x = rows[row][static_cast<std::size_t>(col)];
    if (!std::isfinite(x)) {
      const int line = row < line_of_row.size() ? line_of_row[row] : 0;
      throw Error(SourceLocation{path, line}, "column `" + name + "` holds a non-finite value (" +
                                                  std::to_string(x) + "); drop or repair the row");
    }
    return x;
  };
  for (int t = 0; t < n; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    const auto to = static_cast<std::size_t>(t + shift);
    for (int k = 0; k < n_in; ++k)
      f.inputs(k, t) = static_cast<float>(value(ti, ci[k], r.inputs[k]) * r.input_scales[k]);
    for (int k = 0; k < n_out; ++k) {
      double y = value(to, co[k], r.outputs[k]);
      for (const auto& [gain, col] : ds[static_cast<std::size_t>(k)]) {
        const auto& name = header[static_cast<std::size_t>(col)];
        y += gain * (value(static_cast<std::size_t>(t + dshift), col, name) - value(to, col, name));
      }
      double integ = 0.0;
      for (const auto& [gain, col] : cs[static_cast<std::size_t>(k)])
        integ += gain * value(to, col, header[static_cast<std::size_t>(col)]);
      if (r.integral == IntegralRemoval::full) y -= integ;
      f.targets(k, t) = static_cast<float>(y * r.output_scales[k]);
      if (r.integral == IntegralRemoval::initial)
        f.integral(k, t) = static_cast<float>(integ * r.output_scales[k]);
    }
  }
  return f;
}

FlightSet FlightSet::load(const std::string& folder, const ColumnRecipe& recipe) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw Error(SourceLocation{folder, 0},
                "no such folder (a dataset has Train/, Validation/ and Test/ folders of "
                "flight CSVs, as a recording writes them)");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.is_regular_file() && e.path().extension() == ".csv") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error(SourceLocation{folder, 0}, "no .csv flight logs in this folder");
  FlightSet set(recipe);
  set.set_origin(folder);
  for (const auto& path : files) {
    const recorder::NumericCsv csv = recorder::read_numeric_csv(path);
    recorder::check_timestamps(csv);
    set.add(make_flight(path, csv.header, csv.rows, csv.line_of_row, recipe));
  }
  return set;
}

std::vector<Window> FlightSet::windows(int seq_len, int stride, const std::string& what) const {
  std::vector<Window> w;
  stride = std::max(1, stride);
  int longest = -1;
  for (std::size_t f = 0; f < flights_.size(); ++f) {
    const int n = flights_[f].length();
    if (longest < 0 || n > flights_[static_cast<std::size_t>(longest)].length())
      longest = static_cast<int>(f);
    for (int s = 0; s + seq_len <= n; s += stride) w.push_back({static_cast<int>(f), s});
  }
  if (w.empty()) {
    const int shift = std::max(recipe_.target_shift, recipe_.derivative_shift);
    std::string detail =
        longest < 0
            ? std::string("it holds no flights")
            : "its longest flight (" + flights_[static_cast<std::size_t>(longest)].path + ") has " +
                  std::to_string(flights_[static_cast<std::size_t>(longest)].length() + shift) + " samples";
    throw Error(SourceLocation{what, 0},
                "too few samples for one sequence: " + detail + " but one sequence needs seq_len " +
                    std::to_string(seq_len) + " + shift " + std::to_string(shift) +
                    " (the larger of target_shift and derivative_shift) = " +
                    std::to_string(seq_len + shift) + "; record longer flights or lower seq_len");
  }
  return w;
}

void FlightSet::fill(const std::vector<Window>& windows, int seq_len, SequenceBatch<float>& batch,
                     TargetPart part) const {
  if (part != TargetPart::all && recipe_.integral != IntegralRemoval::initial)
    throw Error(SourceLocation{recipe_.origin, 0},
                "integral targets apart from the rest need integral_removal=initial (the integral columns' "
                "change since each sequence's start); this recipe removes `" +
                    std::string(recipe_.integral == IntegralRemoval::full ? "full" : "none") + "`");
  const int B = static_cast<int>(windows.size());
  const Eigen::Index cols = static_cast<Eigen::Index>(seq_len) * B;
  const auto n_in = static_cast<Eigen::Index>(recipe_.inputs.size());
  const auto n_out = static_cast<Eigen::Index>(recipe_.outputs.size());
  batch.steps = seq_len;
  batch.batch = B;
  if (batch.inputs.rows() != n_in || batch.inputs.cols() != cols) batch.inputs.resize(n_in, cols);
  if (batch.targets.rows() != n_out || batch.targets.cols() != cols) batch.targets.resize(n_out, cols);
  for (int b = 0; b < B; ++b) {
    const Flight& f = flights_.at(static_cast<std::size_t>(windows[static_cast<std::size_t>(b)].flight));
    const int s0 = windows[static_cast<std::size_t>(b)].start;
    for (int t = 0; t < seq_len; ++t) {
      const Eigen::Index c = static_cast<Eigen::Index>(t) * B + b;
      batch.inputs.col(c) = f.inputs.col(s0 + t);
      if (part == TargetPart::integral)
        batch.targets.col(c) = f.integral.col(s0 + t) - f.integral.col(s0);
      else if (part == TargetPart::without_integral)
        batch.targets.col(c) = f.targets.col(s0 + t) - f.integral.col(s0 + t);
      else
        batch.targets.col(c) = f.targets.col(s0 + t);
      if (part == TargetPart::all && recipe_.integral == IntegralRemoval::initial)
        batch.targets.col(c) -= f.integral.col(s0);
    }
  }
}

std::size_t FlightSet::samples() const {
  std::size_t n = 0;
  for (const auto& f : flights_) n += static_cast<std::size_t>(f.length());
  return n;
}

}  // namespace snnpilot::trainer
