#include "snnpilot/common/table.hpp"

#include "snnpilot/common/markup.hpp"

#include <cstdlib>
#include <stdexcept>

namespace snnpilot {
namespace {

std::string padded(const std::string& s, int width) {
  const std::size_t w = static_cast<std::size_t>(std::abs(width));
  if (s.size() >= w) return s;
  const std::string pad(w - s.size(), ' ');
  return width < 0 ? s + pad : pad + s;
}

}  // namespace

std::string markup_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

Table::Table(std::vector<TableColumn> columns) : columns_(std::move(columns)) {}

void Table::add_row(std::vector<std::string> cells) {
  if (cells.size() != columns_.size())
    throw std::invalid_argument("Table::add_row: " + std::to_string(cells.size()) + " cells for " +
                                std::to_string(columns_.size()) + " columns");
  rows_.push_back(std::move(cells));
}

std::string Table::text(const std::string& indent) const {
  auto line = [&](auto cell_of) {
    std::string l = indent;
    bool first = true;
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      if (columns_[k].text_width == 0) continue;
      if (!first) l += ' ';
      l += padded(cell_of(k), columns_[k].text_width);
      first = false;
    }
    return l + "\n";
  };
  std::string out = line([&](std::size_t k) {
    return columns_[k].text_header.empty() ? columns_[k].header : columns_[k].text_header;
  });
  for (const auto& r : rows_) out += line([&](std::size_t k) { return r[k]; });
  return out;
}

std::string Table::markdown() const {
  std::string head = "|", rule = "|";
  auto cell_of = [](const std::string& s) { return s.empty() ? std::string(" |") : " " + s + " |"; };
  for (const auto& c : columns_) head += cell_of(c.header), rule += "---|";
  std::string out = head + "\n" + rule + "\n";
  for (const auto& r : rows_) {
    out += "|";
    for (const auto& cell : r) out += cell_of(cell);
    out += "\n";
  }
  return out;
}

std::string Table::html() const {
  std::string out = "<table><tr>";
  for (const auto& c : columns_)
    out += "<th>" + markup_escape(c.html_header.empty() ? c.header : c.html_header) + "</th>";
  out += "</tr>\n";
  for (const auto& r : rows_) {
    out += "<tr>";
    for (const auto& cell : r) out += "<td>" + markup_escape(cell) + "</td>";
    out += "</tr>\n";
  }
  return out + "</table>\n";
}

}  // namespace snnpilot
