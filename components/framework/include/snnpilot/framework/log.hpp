// Minimal logging to stderr: "[time] LEVEL name: message". Never called inside a 500 Hz step's hot path.
#pragma once

#include <string>

#include "snnpilot/common/enum_names.hpp"

namespace snnpilot::framework {

enum class LogLevel { Debug, Info, Warn, Error };
inline constexpr EnumName<LogLevel> kLogLevelNames[] = {{LogLevel::Debug, "debug"},
                                                        {LogLevel::Info, "info"},
                                                        {LogLevel::Warn, "warn"},
                                                        {LogLevel::Error, "error"}};

void log(LogLevel level, const std::string& who, const std::string& message);
/// Messages below this level are dropped (default Info; $SNNPILOT_LOG=debug|info|warn|error).
void set_log_level(LogLevel level);
LogLevel log_level();

}  // namespace snnpilot::framework
