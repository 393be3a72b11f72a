#include "snnpilot/expert/fallback.hpp"

#include <algorithm>
#include <cmath>

namespace snnpilot::expert {

const ParamTable& fallback_param_table() {
  return fallback_binding().table();
}

FallbackRule fallback_rule_from(const ParamSet& set) {
  return fallback_binding().read(set);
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
