// merged_snn: imu + setpoint → torque, with a merged .snnw (README.md).
#include "snnpilot/snn_control/snn_component.hpp"

SNNPILOT_REGISTER_SNN_COMPONENT(merged, "merged_snn",
                                "merged SNN: imu + setpoint -> torque; hot-swaps `weights`");
