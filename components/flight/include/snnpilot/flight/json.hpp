// A tiny JSON object builder for the figures commands write with --json (numbers, strings, arrays,
// nested objects; keys keep their insertion order). Non-finite numbers become null.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace snnpilot::flight {

class JsonObject {
 public:
  JsonObject& set(const std::string& key, double v);
  JsonObject& set(const std::string& key, long long v);
  JsonObject& set(const std::string& key, int v) { return set(key, static_cast<long long>(v)); }
  JsonObject& set(const std::string& key, bool v);
  JsonObject& set(const std::string& key, const std::string& v);
  JsonObject& set(const std::string& key, const char* v) { return set(key, std::string(v)); }
  JsonObject& set(const std::string& key, const std::vector<double>& v);
  JsonObject& set(const std::string& key, const JsonObject& v);
  std::string str(int indent = 0) const;
  /// Writes to `path`; throws snnpilot::Error if it cannot.
  void write(const std::string& path) const;

 private:
  std::vector<std::pair<std::string, std::string>> items_;  // key, JSON text
};

}  // namespace snnpilot::flight
