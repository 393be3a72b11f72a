// Minimal logging to stderr: "[time] LEVEL name: message". Never called inside a 500 Hz step's hot path.
#pragma once

#include <string>

namespace snnpilot::framework {

enum class LogLevel { Debug, Info, Warn, Error };

void log(LogLevel level, const std::string& who, const std::string& message);
/// Messages below this level are dropped (default Info; $SNNPILOT_LOG=debug|info|warn|error).
void set_log_level(LogLevel level);
LogLevel log_level();

}  // namespace snnpilot::framework
