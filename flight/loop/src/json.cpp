#include "snnpilot/flight/json.hpp"

#include <cmath>
#include <filesystem>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"

namespace snnpilot::flight {

namespace {
Json number(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}
}  // namespace

JsonObject& JsonObject::set(const std::string& k, double v) {
  j_[k] = number(v);
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, long long v) {
  j_[k] = v;
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, bool v) {
  j_[k] = v;
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, const std::string& v) {
  j_[k] = v;
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, const std::vector<double>& v) {
  Json a = Json::array();
  for (double x : v) a.push_back(number(x));
  j_[k] = std::move(a);
  return *this;
}
JsonObject& JsonObject::set(const std::string& k, const JsonObject& v) {
  j_[k] = v.j_;
  return *this;
}

std::string JsonObject::str() const {
  // Invalid UTF-8 in a string (a path) is written as U+FFFD instead of throwing.
  return j_.dump(2, ' ', false, Json::error_handler_t::replace);
}

void JsonObject::write(const std::string& path) const {
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  files::write_file_atomically(path, str() + "\n");
}

Json read_json(const std::string& path) {
  const std::string text = files::read_file(path, files::kMaxTextBytes, "a JSON file");
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw Error(SourceLocation{path, 0}, "not JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  }
}

double json_number(const Json& object, const std::string& key) {
  if (!object.is_object()) return NAN;
  const auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<double>() : NAN;
}

}  // namespace snnpilot::flight
