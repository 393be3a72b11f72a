// commander: attitude setpoints from a profile, closing the position/altitude loops on `pose`.
// One setpoint per pose, with the pose's seq (the lockstep loop relies on it).
#include <cstdint>
#include <optional>
#include <string>

#include "snnpilot/commander/commander.hpp"
#include "snnpilot/common/param_binding.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Pose.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/sim/simulator.hpp"

namespace snnpilot::commander {
namespace {

using namespace framework;

struct CommanderComponentParams {
  std::string profile = "hover";  // step | hover | manual | position | a CSV file
  std::uint64_t seed = 1;         // of the manual pilot
  std::string sim_config;         // its hover thrust is the base thrust ("": config/crazyflie_teensy.xml)
  /// The profiles' and loops' parameters: commander_param_table(), read by commander_params_from (which
  /// also checks them against each other).
  CommanderParams commander;
};

const ParamBinding<CommanderComponentParams>& commander_component_binding() {
  static const CommanderComponentParams d;
  static const ParamBinding<CommanderComponentParams> b = [] {
    ParamBinding<CommanderComponentParams> t;
    t.bind(&CommanderComponentParams::profile,
           param_string("profile", d.profile,
                        "step | hover | manual | position | a CSV file t,roll,pitch,yaw_rate[,thrust]"))
        .bind(&CommanderComponentParams::seed,
              param_int("seed", d.seed, "", 0, 1e15, "seed of the manual pilot"))
        .bind(
            &CommanderComponentParams::sim_config,
            param_string("sim_config", d.sim_config,
                         "simulator XML whose hover thrust is the base thrust when thrust_base is 0 (empty: "
                         "config/crazyflie_teensy.xml)"));
    for (const auto& spec : commander_param_table()) t.declare(spec);
    return t;
  }();
  return b;
}

/// Every parameter, the commander's through commander_params_from.
CommanderComponentParams read_params(const ParamSet& set) {
  CommanderComponentParams p = commander_component_binding().read(set);
  p.commander = commander_params_from(set);
  return p;
}

class CommanderComponent : public Component {
 public:
  static ParamTable parameters() { return commander_component_binding().table(); }

 protected:
  void on_configure() override {
    p_ = read_params(params());
    const CommanderParams& cp = p_.commander;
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
  CommanderComponentParams p_;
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
