// Exceptions of snn_runtime. Messages carry the values and the fix. Nothing in a step throws.
#pragma once

#include <stdexcept>
#include <string>

namespace snnpilot::snn {

/// Base of every snn_runtime error.
class SnnError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parameters whose shapes do not fit the network (or each other).
class ShapeError : public SnnError {
 public:
  using SnnError::SnnError;
};

}  // namespace snnpilot::snn
