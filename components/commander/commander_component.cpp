// commander: attitude setpoints from a profile, closing the position/altitude loops on `pose`.
// One setpoint per pose, with the pose's seq (the lockstep loop relies on it).
#include <optional>

#include "snnpilot/commander/commander.hpp"
#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Pose.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/sim/simulator.hpp"

namespace snnpilot::commander {
namespace {

using namespace framework;

class CommanderComponent : public Component {
 public:
  static ParamTable parameters() {
    ParamTable t = {
        param_string("profile", "hover",
                     "step | hover | manual | position | a CSV file t,roll,pitch,yaw_rate[,thrust]"),
        param_int("seed", 1, "", 0, 1e15, "seed of the manual pilot"),
        param_string("sim_config", "",
                     "simulator XML whose hover thrust is the base thrust when thrust_base is 0 (empty: "
                     "config/crazyflie_teensy.xml)"),
    };
    for (const auto& p : commander_param_table()) t.push_back(p);
    return t;
  }

 protected:
  void on_configure() override {
    const CommanderParams cp = commander_params_from(params());
    const sim::Simulator sim(sim::load_sim_params(sim::config_files({params().get_string("sim_config")})));
    commander_.emplace(cp, make_profile(params().get_string("profile"), cp), sim.hover_command());
    pub_ = create_publisher<msg::AttitudeSetpoint>("setpoint", QosProfile::Command);
    create_subscription<msg::Pose>("pose", QosProfile::Sensor, [this](const msg::Pose& p) {
      const AttitudeSetpoint sp = commander_->step(state_, p.seq(), from_msg(p));
      pub_.publish(to_msg(sp));
    });
  }
  void on_activate() override {
    state_ = commander_->initial_state(static_cast<std::uint64_t>(params().get_int("seed")));
  }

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
