#include "snnpilot/framework/log.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace snnpilot::framework {
namespace {

LogLevel initial_level() {
  const char* e = std::getenv("SNNPILOT_LOG");
  return e ? value_of(kLogLevelNames, e).value_or(LogLevel::Info) : LogLevel::Info;
}

LogLevel& level_ref() {
  static LogLevel level = initial_level();
  return level;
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
  std::fprintf(stderr, "[%.3f] %-5s %s: %s\n", t, name_of(kLogLevelNames, level), who.c_str(),
               message.c_str());
}

}  // namespace snnpilot::framework
