#include "snnpilot/expert/fallback.hpp"

#include <algorithm>
#include <cmath>

namespace snnpilot::expert {

const ParamTable& fallback_param_table() {
  static const ParamTable t = {
      param_double("fallback.limit_dps", 35.0, "deg/s", 1.0, 2000.0,
                   "rate error (shadow expert's rate setpoint - gyro) beyond which the expert may take over"),
      param_int("fallback.engage_steps", 25, "steps", 1, 5000,
                "consecutive 2 ms steps over the limit before the expert takes over"),
      param_int("fallback.release_steps", 250, "steps", 1, 50000,
                "consecutive 2 ms steps under the limit before control is handed back"),
      param_bool("fallback.include_yaw", false,
                 "also watch the yaw-rate error (the SNN is not told the yaw angle)"),
  };
  return t;
}

FallbackRule fallback_rule_from(const ParamSet& set) {
  FallbackRule r;
  r.limit_dps = static_cast<float>(set.get_double("fallback.limit_dps"));
  r.engage_steps = static_cast<int>(set.get_int("fallback.engage_steps"));
  r.release_steps = static_cast<int>(set.get_int("fallback.release_steps"));
  r.include_yaw = set.get_bool("fallback.include_yaw");
  return r;
}

bool FallbackMonitor::update(const FallbackRule& rule, float error_dps) {
  last_error_dps = error_dps;
  if (std::isnan(error_dps)) {
    engaged_steps += engaged ? 1 : 0;
    return engaged;
  }
  if (error_dps > rule.limit_dps) {
    ++over_steps;
    ++over;
    longest_over = std::max(longest_over, over);
    under = 0;
  } else {
    ++under;
    over = 0;
  }
  if (!engaged && over >= rule.engage_steps) {
    engaged = true;
    ++engagements;
  } else if (engaged && under >= rule.release_steps) {
    engaged = false;
  }
  engaged_steps += engaged ? 1 : 0;
  return engaged;
}

}  // namespace snnpilot::expert
