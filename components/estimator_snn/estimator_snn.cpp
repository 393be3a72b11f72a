// estimator_snn: imu (+ setpoint for thrust-0 resets) → attitude, with an estimator .snnw (README.md).
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/snn_control/snn_component.hpp"

namespace snnpilot::snn_control {
namespace {

class EstimatorSnn : public SnnComponent {
 public:
  EstimatorSnn() : SnnComponent(snn::NetworkKind::estimator, false) {}
  static ParamTable parameters() { return common_parameters(); }
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(
    EstimatorSnn, "estimator_snn",
    "estimator SNN: imu + setpoint (thrust-0 reset) -> attitude; hot-swaps `weights`");

}  // namespace snnpilot::snn_control
