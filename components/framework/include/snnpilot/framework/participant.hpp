// One DomainParticipant per process, shared by every component in it.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "snnpilot/framework/qos.hpp"

namespace snnpilot::framework {

/// How to create the participant: which Fast DDS XML profile file, which participant profile in it,
/// which domain. An empty profiles_file means Fast DDS defaults (shared memory + UDPv4).
struct DdsConfig {
  std::string profiles_file;
  std::string participant_profile;  // empty: the first <participant> profile in profiles_file
  int domain_id = 0;
};

/// Reads $SNNPILOT_DOMAIN_ID (0..232) or returns `fallback`.
int domain_from_env(int fallback = 0);

class Participant {
 public:
  /// Creates the participant; a bad profile file or a failing creation throws Error with the reason.
  /// `listener` (optional, outliving the participant) hears discovery from the start.
  explicit Participant(const DdsConfig& config,
                       eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* dds() { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  const DdsConfig& config() const { return config_; }

  /// The topic `name` of type PubSubType (registering the type once); shared by all components.
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    return topic_impl(name, []() -> eprosima::fastdds::dds::TopicDataType* { return new PubSubType(); });
  }

  /// Writer/reader QoS of a named profile: the XML override if the profile file has one, else the default.
  eprosima::fastdds::dds::DataWriterQos writer_qos(QosProfile p);
  eprosima::fastdds::dds::DataReaderQos reader_qos(QosProfile p);

 private:
  eprosima::fastdds::dds::Topic* topic_impl(const std::string& name,
                                            eprosima::fastdds::dds::TopicDataType* (*make)());
  DdsConfig config_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

/// The first <participant profile_name="..."> of a Fast DDS XML file; throws Error (file, line) when the file
/// is malformed or has none.
std::string first_participant_profile(const std::string& profiles_file);

}  // namespace snnpilot::framework
