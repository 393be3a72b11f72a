// Reading numeric CSV files with errors that name the file, line and column. Used for
// flight logs (ours and the real Crazyflie's) and setpoint profiles.
#pragma once

#include <string>
#include <vector>

namespace snnpilot::recorder {

/// A CSV file of numbers with a header row.
struct NumericCsv {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // every row has header.size() values
  std::vector<int> line_of_row;           // 1-based line number of each row in the file

  /// Index of a column, or -1.
  int column(const std::string& name) const;
};

/// Reads `path`: a header of names, then rows of numbers separated by commas (blank lines skipped,
/// CRLF accepted). A missing file, an empty header, a row with the wrong number of fields or a field
/// that is not a finite number throws snnpilot::Error "path:line: column N (`name`): ...".
NumericCsv read_numeric_csv(const std::string& path);

}  // namespace snnpilot::recorder
