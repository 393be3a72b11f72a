// controller_snn: setpoint, imu (gyro) and attitude → torque, with a controller .snnw (README.md).
#include "snnpilot/snn_control/snn_component.hpp"

SNNPILOT_REGISTER_SNN_COMPONENT(controller, "controller_snn",
                                "controller SNN: setpoint + imu + attitude -> torque; hot-swaps `weights`");
