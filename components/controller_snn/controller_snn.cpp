// controller_snn: setpoint, imu (gyro) and attitude → torque, with a controller .snnw (README.md).
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/snn_control/snn_component.hpp"

namespace snnpilot::snn_control {
namespace {

class ControllerSnn : public SnnComponent {
 public:
  ControllerSnn() : SnnComponent(snn::NetworkKind::controller, true) {}
  static ParamTable parameters() { return common_parameters(); }
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(ControllerSnn, "controller_snn",
                            "controller SNN: setpoint + imu + attitude -> torque; hot-swaps `weights`");

}  // namespace snnpilot::snn_control
