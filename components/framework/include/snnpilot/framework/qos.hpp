// Named QoS profiles: every topic of the project uses one of these, never ad-hoc QoS.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>

#include "snnpilot/common/enum_names.hpp"

namespace snnpilot::framework {

enum class QosProfile {
  Sensor,   // 500 Hz streams (imu, pose): best-effort, keep-last 1 — a late sample is worth nothing
  Command,  // setpoints, torques, samples: reliable, keep-last `kCommandDepth`, volatile
  Weights,  // parameter blobs: reliable, TRANSIENT_LOCAL, keep-last 1 — late joiners get the newest
  Status,   // ComponentStatus: reliable, TRANSIENT_LOCAL, keep-last 1 per component
  Record,   // training samples: reliable, TRANSIENT_LOCAL, keep-last `kRecordDepth` — a recorder or
            // trainer that was cut off or restarted catches up on everything still in the writer's history
};
inline constexpr EnumName<QosProfile> kQosProfileNames[] = {{QosProfile::Sensor, "sensor"},
                                                            {QosProfile::Command, "command"},
                                                            {QosProfile::Weights, "weights"},
                                                            {QosProfile::Status, "status"},
                                                            {QosProfile::Record, "record"}};

constexpr int kCommandDepth = 16;
constexpr int kRecordDepth = 15000;  // 30 s at 500 Hz: the longest outage a reader catches up on

/// The weights writer's flow controller, on every participant: a blob goes out in slices of at most
/// kWeightsFlowBytes every kWeightsFlowPeriodMs (32 MiB/s: a 336 KiB merged network in 3 periods, the
/// 64 MiB largest blob in 2 s), so no blob holds the 500 Hz topics back. A profile file's own
/// `snnpilot.weights` writer (config/dds_two_hosts.xml) replaces it with its own throughput controller.
constexpr const char* kWeightsFlowController = "snnpilot_weights_flow";
constexpr int kWeightsFlowBytes = 131072;
constexpr int kWeightsFlowPeriodMs = 4;
/// Adds the weights flow controller to a participant's QoS.
void add_weights_flow_controller(eprosima::fastdds::dds::DomainParticipantQos& q);

const char* to_string(QosProfile p);
/// The profile of that name in kQosProfileNames; throws Error, listing the names, otherwise.
QosProfile qos_from_string(const std::string& s);

/// The code defaults of each profile. A Fast DDS XML profile file may override them with
/// <data_writer profile_name="snnpilot.sensor"> / <data_reader profile_name="snnpilot.sensor"> etc.
eprosima::fastdds::dds::DataWriterQos default_writer_qos(QosProfile p);
eprosima::fastdds::dds::DataReaderQos default_reader_qos(QosProfile p);
/// The weights profile's memory for the bounded WeightBlob (idl/WeightBlob.idl): history reserved as
/// samples come, data-sharing off. In the defaults, and applied by Participant over a profile XML's QoS.
template <class EndpointQos>  // DataWriterQos or DataReaderQos
void bounded_blob_memory(EndpointQos& q) {
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
  q.data_sharing().off();
}

/// Name of the XML profile that overrides `p` ("snnpilot.sensor").
std::string xml_profile_name(QosProfile p);

}  // namespace snnpilot::framework
