#include "snnpilot/framework/qos.hpp"

#include <cstdint>

#include "snnpilot/common/error.hpp"

namespace snnpilot::framework {

using namespace eprosima::fastdds::dds;

const char* to_string(QosProfile p) {
  return name_of(kQosProfileNames, p);
}

QosProfile qos_from_string(const std::string& s) {
  if (const auto p = value_of(kQosProfileNames, s)) return *p;
  throw Error("unknown QoS profile `" + s + "` (known: " + names_joined(kQosProfileNames) + ")");
}

std::string xml_profile_name(QosProfile p) {
  return std::string("snnpilot.") + to_string(p);
}

namespace {
// Reliability, durability and a KEEP_LAST history of `depth`.
template <class Qos>
void keep_last(Qos& q, ReliabilityQosPolicyKind reliability, DurabilityQosPolicyKind durability,
               std::int32_t depth) {
  q.reliability().kind = reliability;
  q.durability().kind = durability;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
}

template <class Qos>
void fill(Qos& q, QosProfile p) {
  switch (p) {
    case QosProfile::Sensor:
      keep_last(q, BEST_EFFORT_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 1);
      break;
    case QosProfile::Command:
      keep_last(q, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, kCommandDepth);
      break;
    case QosProfile::Weights:
    case QosProfile::Status:
      keep_last(q, RELIABLE_RELIABILITY_QOS, TRANSIENT_LOCAL_DURABILITY_QOS, 1);
      break;
    case QosProfile::Record:
      // KEEP_LAST, not KEEP_ALL: a full KEEP_ALL history would block the 500 Hz writer; this one drops
      // the oldest sample only after kRecordDepth unacknowledged ones (30 s of outage).
      keep_last(q, RELIABLE_RELIABILITY_QOS, TRANSIENT_LOCAL_DURABILITY_QOS, kRecordDepth);
      q.resource_limits().max_instances = 1;
      q.resource_limits().max_samples = kRecordDepth;
      q.resource_limits().max_samples_per_instance = kRecordDepth;
      q.resource_limits().allocated_samples = 256;  // grows as needed
      break;
  }
}
}  // namespace

DataWriterQos default_writer_qos(QosProfile p) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  fill(q, p);
  if (p == QosProfile::Record) {
    // Repair after an outage goes one ACKNACK (≤ 256 samples) per heartbeat: the default 3 s period
    // would repair ~85 samples/s, less than the 500 Hz the writer adds. 20 ms repairs up to ~12 k/s.
    q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20'000'000);
  }
  if (p == QosProfile::Weights) {
    // A blob is large and rare: it goes out from a background thread, in slices (the participant's
    // weights flow controller), so it never holds up a 500 Hz writer.
    q.publish_mode().kind = ASYNCHRONOUS_PUBLISH_MODE;
    q.publish_mode().flow_controller_name = kWeightsFlowController;
    bounded_blob_memory(q);
  }
  return q;
}

DataReaderQos default_reader_qos(QosProfile p) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  fill(q, p);
  if (p == QosProfile::Weights) bounded_blob_memory(q);
  return q;
}

void add_weights_flow_controller(DomainParticipantQos& q) {
  auto f = std::make_shared<eprosima::fastdds::rtps::FlowControllerDescriptor>();
  f->name = kWeightsFlowController;  // a string literal: the descriptor keeps the pointer
  f->scheduler = eprosima::fastdds::rtps::FlowControllerSchedulerPolicy::FIFO;
  f->max_bytes_per_period = kWeightsFlowBytes;
  f->period_ms = kWeightsFlowPeriodMs;
  q.flow_controllers().push_back(std::move(f));
}

}  // namespace snnpilot::framework
