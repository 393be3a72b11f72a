// Field-for-field copies between the plain message structs the libraries use (snnpilot/types/messages.hpp,
// no DDS) and the generated topic types (snnpilot/msg/*.h). Components call these and nothing else, so a
// field added to one side and not the other shows up here.
#pragma once

#include <string>

#include "snnpilot/msg/AttitudeEstimate.h"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "snnpilot/msg/Imu.h"
#include "snnpilot/msg/Pose.h"
#include "snnpilot/msg/TorqueCommand.h"
#include "snnpilot/msg/TrainingSample.h"
#include "snnpilot/types/messages.hpp"

namespace snnpilot::framework {

msg::Imu to_msg(const Imu& m);
Imu from_msg(const msg::Imu& m);

msg::AttitudeSetpoint to_msg(const AttitudeSetpoint& m);
AttitudeSetpoint from_msg(const msg::AttitudeSetpoint& m);

msg::AttitudeEstimate to_msg(const AttitudeEstimate& m, const std::string& source,
                             std::uint64_t weights_version);
AttitudeEstimate from_msg(const msg::AttitudeEstimate& m);

msg::TorqueCommand to_msg(const TorqueCommand& m, const std::string& source);
TorqueCommand from_msg(const msg::TorqueCommand& m);

msg::Pose to_msg(const Pose& m);
Pose from_msg(const msg::Pose& m);

msg::TrainingSample to_msg(const TrainingSample& m, const std::string& flown_by);
TrainingSample from_msg(const msg::TrainingSample& m);

}  // namespace snnpilot::framework
