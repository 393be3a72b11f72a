// Errors that carry values and the fix. Thrown at configure time, never inside a 500 Hz step.
#pragma once

#include <stdexcept>
#include <string>

namespace snnpilot {

/// Where a bad value came from: a file and line, or a named source such as "command line".
struct SourceLocation {
  std::string file;  // empty when not from a file
  int line = 0;      // 0 when unknown

  std::string str() const;  // "file:line", "file" or ""
};

/// A configuration or input error. what() is "file:line: message" when the location is known.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  Error(const SourceLocation& where, const std::string& message);

  const SourceLocation& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

}  // namespace snnpilot
