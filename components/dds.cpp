#include "components/dds.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>

#include <algorithm>
#include <cstdio>

namespace iterum::dds {
using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

Participant::Participant(const config::DdsConfig& cfg, const std::string& role) {
  auto* factory = DomainParticipantFactory::get_instance();
  const bool xml = !cfg.profiles_file.empty();
  if (xml && factory->load_XML_profiles_file(cfg.profiles_file) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot load Fast DDS XML profiles from " + cfg.profiles_file);
  }
  participant_ = factory->create_participant(static_cast<DomainId_t>(cfg.domain_id), participant_qos(cfg, "iterum " + role, role));
  if (!participant_) throw DdsError("cannot create a DDS participant on domain " + std::to_string(cfg.domain_id));
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw DdsError("cannot create DDS publisher/subscriber");
}

Participant::~Participant() {
  if (participant_) {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

Topic* Participant::topic(const char* name, TopicDataType* type) {
  TypeSupport ts(type);
  if (!participant_->find_type(ts.get_type_name())) ts.register_type(participant_);
  auto* desc = participant_->lookup_topicdescription(name);
  if (desc) return dynamic_cast<Topic*>(desc);
  Topic* t = participant_->create_topic(name, ts.get_type_name(), TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError(std::string("cannot create topic ") + name);
  return t;
}

namespace {
// A match callback's remote endpoint into the set of those matched now: by the absolute
// count, not current_count_change (reading the status, matched(), resets that).
void track_match(std::set<std::array<std::uint8_t, 16>>& matched, const eprosima::fastrtps::rtps::InstanceHandle_t& h,
                 int current_count) {
  const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(h);
  std::array<std::uint8_t, 16> e{};
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), e.begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), e.begin() + 12);
  if (current_count > static_cast<int>(matched.size())) {
    matched.insert(e);
  } else if (current_count < static_cast<int>(matched.size())) {
    matched.erase(e);
  }
}
}  // namespace

void WriterMatches::on_publication_matched(DataWriter*, const PublicationMatchedStatus& s) {
  std::lock_guard<std::mutex> lock(m_);
  track_match(readers_, s.last_subscription_handle, s.current_count);
}

DataWriter* Participant::create_writer(const char* name, TopicDataType* type, TopicKind kind, WriterMatches* matches) {
  DataWriter* w = publisher_->create_datawriter(topic(name, type), writer_qos(kind), matches, StatusMask::publication_matched());
  if (!w) throw DdsError(std::string("cannot create a writer for ") + name);
  return w;
}

DataReader* Participant::create_reader(const char* name, TopicDataType* type, const DataReaderQos& qos,
                                       DataCallback* listener) {
  DataReader* r = subscriber_->create_datareader(topic(name, type), qos, listener, StatusMask::subscription_matched());
  if (!r) throw DdsError(std::string("cannot create a reader for ") + name);
  return r;
}

DataCallback* Participant::attach(DataReader* r, DataCallback* listener, std::function<void()> on_data) {
  listener->set(std::move(on_data));
  if (r->set_listener(listener, StatusMask::data_available() << StatusMask::subscription_matched()) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot attach a listener to the reader of " + r->get_topicdescription()->get_name());
  }
  return listener;
}

PeerId Participant::id() const {
  PeerId p{};
  const auto& prefix = participant_->guid().guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), p.begin());
  return p;
}

std::string peer_text(const PeerId& p) {
  std::string out;
  char b[4];
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::snprintf(b, sizeof b, i ? ".%02x" : "%02x", p[i]);
    out += b;
  }
  return out;
}

void DataCallback::on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& s) {
  std::lock_guard<std::mutex> lock(writers_m_);
  track_match(writers_, s.last_publication_handle, s.current_count);
}

std::vector<PeerId> DataCallback::writer_participants() const {
  std::lock_guard<std::mutex> lock(writers_m_);
  std::vector<PeerId> out;
  for (const auto& w : writers_) {
    PeerId p{};
    std::copy(w.begin(), w.begin() + 12, p.begin());
    out.push_back(p);
  }
  return out;
}

}  // namespace iterum::dds
