#include "snnpilot/common/error.hpp"

namespace snnpilot {

std::string SourceLocation::str() const {
  if (file.empty()) return "";
  if (line <= 0) return file;
  return file + ":" + std::to_string(line);
}

Error::Error(const std::string& message) : std::runtime_error(message), message_(message) {}

Error::Error(const SourceLocation& where, const std::string& message)
    : std::runtime_error(where.str().empty() ? message : where.str() + ": " + message),
      where_(where),
      message_(message) {}

}  // namespace snnpilot
