// The one interface every attitude controller implements: the expert (complementary filter + cascaded
// PID), and later the SNNs (merged, or estimator + controller). The in-process SimLoop and the DDS
// components call it the same way, so a controller plugs into both through one path.
#pragma once

#include <string_view>

#include "snnpilot/types/messages.hpp"

namespace snnpilot {

/// Maps (Imu, AttitudeSetpoint) for control step t to the TorqueCommand for step t, at 500 Hz.
/// step() must not allocate or throw (it runs inside the 500 Hz loop); it keeps its state between calls
/// and reset() returns it to the power-on state. The command's seq is the imu's seq.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Back to the power-on state (estimator, integrators, membranes).
  virtual void reset() = 0;
  /// One 500 Hz control step. Sub-rate work (the 250 Hz estimator) is gated on imu.seq.
  virtual TorqueCommand step(const Imu& imu, const AttitudeSetpoint& setpoint) = 0;
  /// Who flies: "expert" or a model name (recorded as flown_by).
  virtual std::string_view name() const = 0;
};

}  // namespace snnpilot
