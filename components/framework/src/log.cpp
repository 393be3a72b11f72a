#include "snnpilot/framework/log.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace snnpilot::framework {
namespace {

LogLevel initial_level() {
  const char* e = std::getenv("SNNPILOT_LOG");
  if (!e) return LogLevel::Info;
  if (!std::strcmp(e, "debug")) return LogLevel::Debug;
  if (!std::strcmp(e, "warn")) return LogLevel::Warn;
  if (!std::strcmp(e, "error")) return LogLevel::Error;
  return LogLevel::Info;
}

LogLevel& level_ref() {
  static LogLevel level = initial_level();
  return level;
}

const char* name(LogLevel l) {
  switch (l) {
    case LogLevel::Debug:
      return "debug";
    case LogLevel::Info:
      return "info";
    case LogLevel::Warn:
      return "warn";
    case LogLevel::Error:
      return "error";
  }
  return "?";
}

}  // namespace

void set_log_level(LogLevel level) {
  level_ref() = level;
}
LogLevel log_level() {
  return level_ref();
}

void log(LogLevel level, const std::string& who, const std::string& message) {
  if (level < level_ref()) return;
  static std::mutex mutex;
  using namespace std::chrono;
  const double t = duration<double>(system_clock::now().time_since_epoch()).count();
  std::lock_guard<std::mutex> lock(mutex);
  std::fprintf(stderr, "[%.3f] %-5s %s: %s\n", t, name(level), who.c_str(), message.c_str());
}

}  // namespace snnpilot::framework
