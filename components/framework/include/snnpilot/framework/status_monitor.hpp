// Watching a DDS domain: every component's ComponentStatus, on every vehicle, found by discovery.
//
// A StatusMonitor owns its own participant. Whenever discovery reports a writer of ComponentStatus (on
// any topic: rt/<vehicle>/status, or a remapped one), it subscribes to that topic, and keeps the newest
// status of each component (vehicle, name) with the time it arrived. `snnpilot status` prints it; tests
// read it. Nothing here publishes.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "snnpilot/framework/participant.hpp"
#include "snnpilot/msg/ComponentStatus.h"

namespace snnpilot::framework {

/// The newest status of one component, as received.
struct ObservedStatus {
  std::string vehicle;  ///< the topic's namespace: rt/<vehicle>/status
  std::string topic;    ///< the DDS topic it came on
  msg::ComponentStatus status;
  std::chrono::steady_clock::time_point received;
};

class StatusMonitor {
 public:
  /// Called on a DDS thread for every status received (after the table is updated).
  using Callback = std::function<void(const ObservedStatus&)>;

  /// `vehicles`: only these namespaces (empty: all). Throws Error when the participant cannot be made.
  explicit StatusMonitor(const DdsConfig& dds, std::vector<std::string> vehicles = {},
                         Callback on_status = {});
  ~StatusMonitor();
  StatusMonitor(const StatusMonitor&) = delete;
  StatusMonitor& operator=(const StatusMonitor&) = delete;

  /// The newest status of every component seen, sorted by vehicle, then name.
  std::vector<ObservedStatus> snapshot() const;
  /// Status topics subscribed to so far.
  std::vector<std::string> topics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The value `name` of a status, or NaN when it has none.
double status_value(const msg::ComponentStatus& s, const std::string& name);

/// A table of `rows` (one per component: vehicle/name, type, state, counters, age, values) and, below
/// it, each component's last error. `now` dates the age column.
std::string format_status_table(const std::vector<ObservedStatus>& rows,
                                std::chrono::steady_clock::time_point now);
/// One line for one status: vehicle/name, state, counters, values, and the last error when present.
std::string format_status_line(const ObservedStatus& row);

}  // namespace snnpilot::framework
