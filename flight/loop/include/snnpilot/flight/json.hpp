// JSON for the figures commands write with --json and read back (nlohmann::json underneath): an object
// builder whose keys keep their insertion order and whose non-finite numbers become null, and a bounded
// reader whose errors name the file and the byte.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace snnpilot::flight {

using Json = nlohmann::ordered_json;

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
  /// Indented by two spaces per level.
  std::string str() const;
  const Json& json() const { return j_; }
  /// Writes to `path` (its folder created); throws snnpilot::Error if it cannot.
  void write(const std::string& path) const;

 private:
  Json j_ = Json::object();
};

/// Parses a JSON file. Throws snnpilot::Error naming the file (and the byte of a syntax error) when it is
/// missing, not a regular file, larger than files::kMaxTextBytes or not JSON.
Json read_json(const std::string& path);

/// The number at `key` of `object` (null, absent or not a number: NaN).
double json_number(const Json& object, const std::string& key);

}  // namespace snnpilot::flight
