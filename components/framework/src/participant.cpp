#include "snnpilot/framework/participant.hpp"

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>
#include <set>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/xml.hpp"

namespace snnpilot::framework {

using namespace eprosima::fastdds::dds;

int domain_from_env(int fallback) {
  const char* e = std::getenv("SNNPILOT_DOMAIN_ID");
  if (!e || !*e) return fallback;
  char* end = nullptr;
  const long v = std::strtol(e, &end, 10);
  if (*end != '\0' || v < 0 || v > 232)
    throw Error("SNNPILOT_DOMAIN_ID=\"" + std::string(e) + "\": expected an integer in [0, 232]");
  return static_cast<int>(v);
}

std::string first_participant_profile(const std::string& profiles_file) {
  auto doc = xml::load(profiles_file);
  // Fast DDS accepts <dds><profiles>...</profiles></dds> or <profiles> as the root.
  const tinyxml2::XMLElement* profiles = doc.root();
  if (std::string(profiles->Name()) == "dds") profiles = profiles->FirstChildElement("profiles");
  if (!profiles || std::string(profiles->Name()) != "profiles")
    throw Error(doc.at(doc.root()), "not a Fast DDS profiles file (expected <dds><profiles> or <profiles>)");
  const auto* p = profiles->FirstChildElement("participant");
  if (!p) throw Error(doc.at(profiles), "no <participant profile_name=\"...\"> profile in the file");
  return xml::required_attr(doc, p, "profile_name");
}

namespace {
// Fast DDS keeps loaded profiles for the life of the process; loading the same file twice is an error
// there, so remember what was loaded.
void load_profiles_once(const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(file)) return;
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
    throw Error({file, 0},
                "Fast DDS rejected this profiles file (see the Fast DDS log above for the element)");
  loaded.insert(file);
}
}  // namespace

namespace {
// $SNNPILOT_DDS_LOG=info|warning|error sets Fast DDS's own log verbosity (default: errors only).
void apply_dds_log_level() {
  const char* e = std::getenv("SNNPILOT_DDS_LOG");
  const std::string v = e ? e : "error";
  using eprosima::fastdds::dds::Log;
  if (v == "info")
    Log::SetVerbosity(Log::Kind::Info);
  else if (v == "warning")
    Log::SetVerbosity(Log::Kind::Warning);
  else
    Log::SetVerbosity(Log::Kind::Error);
}
}  // namespace

Participant::Participant(const DdsConfig& config, DomainParticipantListener* listener) : config_(config) {
  // Discovery callbacks only; statuses of entities stay with their own listeners.
  const StatusMask mask = StatusMask::none();
  apply_dds_log_level();
  auto* factory = DomainParticipantFactory::get_instance();
  if (config_.domain_id < 0 || config_.domain_id > 232)
    throw Error("DDS domain " + std::to_string(config_.domain_id) + " is out of range [0, 232]");
  DomainParticipantQos qos = PARTICIPANT_QOS_DEFAULT;
  if (!config_.profiles_file.empty()) {
    if (config_.participant_profile.empty())
      config_.participant_profile = first_participant_profile(config_.profiles_file);
    load_profiles_once(config_.profiles_file);
    if (factory->get_participant_qos_from_profile(config_.participant_profile, qos) !=
        ReturnCode_t::RETCODE_OK)
      throw Error({config_.profiles_file, 0}, "no participant profile `" + config_.participant_profile +
                                                  "` in this file (the <participant profile_name=...>)");
  }
  add_weights_flow_controller(qos);
  participant_ = factory->create_participant(config_.domain_id, qos, listener, mask);
  if (!participant_ && !config_.profiles_file.empty())
    throw Error({config_.profiles_file, 0},
                "cannot create a DDS participant with profile `" + config_.participant_profile +
                    "` on domain " + std::to_string(config_.domain_id) +
                    " (is the profile name right? with security on: are the certificates valid?)");
  if (!participant_)
    throw Error("cannot create a DDS participant on domain " + std::to_string(config_.domain_id));
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    factory->delete_participant(participant_);
    throw Error("cannot create the DDS publisher/subscriber");
  }
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Topic* Participant::topic_impl(const std::string& name, TopicDataType* (*make)()) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  TypeSupport type(make());
  const std::string type_name = type.get_type_name();
  if (!participant_->find_type(type_name).empty()) {
    // already registered by another topic of the same type
  } else if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw Error("cannot register DDS type " + type_name);
  }
  Topic* t = participant_->create_topic(name, type_name, TOPIC_QOS_DEFAULT);
  if (!t) throw Error("cannot create topic " + name + " of type " + type_name);
  topics_[name] = t;
  return t;
}

namespace {
// p's profile from the loaded XML file when there is one and it has it, else `q` (p's built-in QoS);
// load(name, qos) asks the publisher or subscriber for the profile.
template <class Qos, class Load>
Qos qos_from_profile_or(Qos q, QosProfile p, bool have_profiles_file, Load load) {
  if (have_profiles_file) {
    Qos from_xml;
    if (load(xml_profile_name(p), from_xml) == ReturnCode_t::RETCODE_OK) {
      q = from_xml;
      if (p == QosProfile::Weights) bounded_blob_memory(q);  // the defaults have it; an XML's may not
    }
  }
  return q;
}
}  // namespace

DataWriterQos Participant::writer_qos(QosProfile p) {
  return qos_from_profile_or(default_writer_qos(p), p, !config_.profiles_file.empty(),
                             [this](const std::string& name, DataWriterQos& q) {
                               return publisher_->get_datawriter_qos_from_profile(name, q);
                             });
}

DataReaderQos Participant::reader_qos(QosProfile p) {
  return qos_from_profile_or(default_reader_qos(p), p, !config_.profiles_file.empty(),
                             [this](const std::string& name, DataReaderQos& q) {
                               return subscriber_->get_datareader_qos_from_profile(name, q);
                             });
}

}  // namespace snnpilot::framework
