// One table, several renderings: fixed-width text for a terminal, Markdown and HTML for a report. The
// columns say their header and text width once; the rows are cells already formatted as text.
//
//   Table t({{"controller", -12}, {"RMSE [deg]", 10}});
//   t.add_row({"PID", "2.72"});
//   std::cout << t.text();          // "controller   RMSE [deg]\nPID                2.72\n"
//   report << t.markdown() << t.html();
#pragma once

#include <string>
#include <vector>

namespace snnpilot {

struct TableColumn {
  std::string header;  ///< Markdown and HTML header
  /// Width in the text rendering: > 0 right-aligned, < 0 left-aligned, 0 left out of the text.
  int text_width = 0;
  std::string text_header = {};  ///< the text rendering's header (empty: `header`)
  std::string html_header = {};  ///< the HTML header (empty: `header`)
};

class Table {
 public:
  explicit Table(std::vector<TableColumn> columns);

  /// One row, a cell per column; std::invalid_argument when the count differs.
  void add_row(std::vector<std::string> cells);

  /// The header and the rows, columns padded to their widths and separated by one space, each line
  /// starting with `indent`; columns of width 0 are left out.
  std::string text(const std::string& indent = "") const;
  /// `| a | b |`, the `|---|` rule, then a line per row; an empty cell or header is `| |`.
  std::string markdown() const;
  /// `<table>` with a header row and a row per row; cells and headers escaped.
  std::string html() const;

 private:
  std::vector<TableColumn> columns_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace snnpilot
