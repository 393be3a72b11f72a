// estimator_snn: imu (+ setpoint for thrust-0 resets) → attitude, with an estimator .snnw (README.md).
#include "snnpilot/snn_control/snn_component.hpp"

SNNPILOT_REGISTER_SNN_COMPONENT(
    estimator, "estimator_snn",
    "estimator SNN: imu + setpoint (thrust-0 reset) -> attitude; hot-swaps `weights`");
