#include "snnpilot/flight/json.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"

namespace snnpilot::flight {

namespace {
std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

JsonObject& JsonObject::set(const std::string& k, double v) {
  items_.emplace_back(k, number(v));
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, long long v) {
  items_.emplace_back(k, std::to_string(v));
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, bool v) {
  items_.emplace_back(k, v ? "true" : "false");
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, const std::string& v) {
  items_.emplace_back(k, quote(v));
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + number(v[i]);
  items_.emplace_back(k, s + "]");
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, const JsonObject& v) {
  items_.emplace_back(k, v.str(1));
  return *this;
}

std::string JsonObject::str(int indent) const {
  const std::string pad(2 * (indent + 1), ' '), end_pad(2 * indent, ' ');
  std::string s = "{\n";
  for (std::size_t i = 0; i < items_.size(); ++i) {
    std::string value = items_[i].second;
    // Re-indent nested objects.
    std::string nested;
    for (char c : value) {
      nested += c;
      if (c == '\n') nested += end_pad;
    }
    s += pad + quote(items_[i].first) + ": " + nested + (i + 1 < items_.size() ? ",\n" : "\n");
  }
  return s + end_pad + "}";
}

void JsonObject::write(const std::string& path) const {
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  files::write_file_atomically(path, str() + "\n");
}

}  // namespace snnpilot::flight
