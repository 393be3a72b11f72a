// merged_snn: imu + setpoint → torque, with a merged .snnw (README.md).
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/snn_control/snn_component.hpp"

namespace snnpilot::snn_control {
namespace {

class MergedSnn : public SnnComponent {
 public:
  MergedSnn() : SnnComponent(snn::NetworkKind::merged, false) {}
  static ParamTable parameters() { return common_parameters(); }
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(MergedSnn, "merged_snn",
                            "merged SNN: imu + setpoint -> torque; hot-swaps `weights`");

}  // namespace snnpilot::snn_control
