#include "snnpilot/recorder/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"

namespace snnpilot::recorder {

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}
}  // namespace

int NumericCsv::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

NumericCsv read_numeric_csv(const std::string& path) {
  files::check_input_file(path, files::kMaxCsvBytes, "a CSV file");
  std::ifstream in(path);
  if (!in) throw Error(SourceLocation{path, 0}, "cannot open the CSV file");
  NumericCsv csv;
  csv.path = path;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    for (auto f : split(line)) csv.header.emplace_back(f);
    break;
  }
  if (csv.header.empty())
    throw Error(SourceLocation{path, line_no}, "empty file: expected a header row of column names");
  for (std::size_t i = 0; i < csv.header.size(); ++i) {
    if (csv.header[i].empty())
      throw Error(SourceLocation{path, line_no},
                  "column " + std::to_string(i + 1) + " of the header has no name");
  }
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const auto fields = split(line);
    if (fields.size() != csv.header.size()) {
      throw Error(SourceLocation{path, line_no}, "expected " + std::to_string(csv.header.size()) +
                                                     " fields (as in the header), found " +
                                                     std::to_string(fields.size()));
    }
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const auto f = fields[i];
      double v = 0;
      const char* b = f.data();
      const char* e = f.data() + f.size();
      if (!f.empty() && *b == '+') ++b;
      const auto [p, ec] = std::from_chars(b, e, v);
      if (f.empty() || ec != std::errc() || p != e || !std::isfinite(v)) {
        throw Error(SourceLocation{path, line_no}, "column " + std::to_string(i + 1) + " (`" + csv.header[i] +
                                                       "`): \"" + std::string(f) +
                                                       "\" is not a finite number");
      }
      row[i] = v;
    }
    csv.rows.push_back(std::move(row));
    csv.line_of_row.push_back(line_no);
  }
  return csv;
}

}  // namespace snnpilot::recorder
