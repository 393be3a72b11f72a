// commander: attitude setpoints from a profile, closing the position/altitude loops on `pose`.
// One setpoint per pose, with the pose's seq (the lockstep loop relies on it).
#include <cstdint>
#include <optional>
#include <string>

#include "snnpilot/commander/commander.hpp"
#include "snnpilot/commander/commander_component_params.hpp"  // CommanderComponentParams, from params.xml
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Pose.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/sim/simulator.hpp"

namespace snnpilot::commander {
namespace {

using namespace framework;

class CommanderComponent
    : public ComponentWith<CommanderComponentParams, commander_component_binding, commander_param_table> {
 protected:
  void on_configure() override {
    const CommanderParams cp = commander_params_from(params());
    const sim::Simulator sim(sim::load_sim_params(sim::config_files({p_.sim_config})));
    commander_.emplace(cp, make_profile(p_.profile, cp), sim.hover_command());
    pub_ = create_publisher<msg::AttitudeSetpoint>("setpoint", QosProfile::Command);
    create_subscription<msg::Pose>("pose", QosProfile::Sensor, [this](const msg::Pose& p) {
      const AttitudeSetpoint sp = commander_->step(state_, p.seq(), from_msg(p));
      pub_.publish(to_msg(sp));
    });
  }
  void on_activate() override { state_ = commander_->initial_state(p_.seed); }

 private:
  std::optional<Commander> commander_;
  CommanderState state_;
  Publisher<msg::AttitudeSetpoint> pub_;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(
    CommanderComponent, "commander",
    "setpoint profiles (step, hover, manual, position, CSV): subscribes pose, publishes "
    "setpoint");

}  // namespace snnpilot::commander
