// Maps each generated message type to its generated PubSubType (fastddsgen output, build tree).
#pragma once

#include "snnpilot/msg/AttitudeEstimatePubSubTypes.h"
#include "snnpilot/msg/AttitudeSetpointPubSubTypes.h"
#include "snnpilot/msg/ComponentStatusPubSubTypes.h"
#include "snnpilot/msg/ImuPubSubTypes.h"
#include "snnpilot/msg/PosePubSubTypes.h"
#include "snnpilot/msg/TorqueCommandPubSubTypes.h"
#include "snnpilot/msg/TrainingSamplePubSubTypes.h"
#include "snnpilot/msg/WeightBlobPubSubTypes.h"
#include "snnpilot/msg/WeightVerdictPubSubTypes.h"

namespace snnpilot::framework {

template <class T>
struct PubSubTypeOf;  // undefined for types that are not topic types

#define SNNPILOT_TOPIC_TYPE(T)                   \
  template <>                                    \
  struct PubSubTypeOf<::snnpilot::msg::T> {      \
    using type = ::snnpilot::msg::T##PubSubType; \
  };
SNNPILOT_TOPIC_TYPE(Imu)
SNNPILOT_TOPIC_TYPE(AttitudeSetpoint)
SNNPILOT_TOPIC_TYPE(AttitudeEstimate)
SNNPILOT_TOPIC_TYPE(TorqueCommand)
SNNPILOT_TOPIC_TYPE(Pose)
SNNPILOT_TOPIC_TYPE(TrainingSample)
SNNPILOT_TOPIC_TYPE(WeightBlob)
SNNPILOT_TOPIC_TYPE(WeightVerdict)
SNNPILOT_TOPIC_TYPE(ComponentStatus)
#undef SNNPILOT_TOPIC_TYPE

}  // namespace snnpilot::framework
