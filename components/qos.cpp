#include "components/qos.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

namespace iterum::dds {
using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

namespace {
// Reliable repair in milliseconds, not the default 3 s heartbeat period: a lost packet
// in lockstep stalls the whole loop until the writer's next heartbeat.
const Duration_t kHeartbeatPeriod{0, 10'000'000};     // 10 ms
const Duration_t kNackResponseDelay{0, 0};            // repair at once
const Duration_t kHeartbeatResponseDelay{0, 0};       // NACK at once
const Duration_t kMaxBlocking{1, 0};                  // one attempt; write_within retries

void history(ResourceLimitsQosPolicy& limits, HistoryQosPolicy& h, TopicKind kind) {
  switch (kind) {
    case TopicKind::kServo:
      // KEEP_ALL bounded: a writer blocks (max_blocking_time) before it drops anything.
      // A sample leaves the writer's history only when acknowledged, and acks follow
      // heartbeats (every 10 ms): at several thousand steps per second on a loaded
      // machine, a few hundred samples may wait for their ack. 40-byte samples: 4096
      // of them are 160 KB, preallocated in part.
      h.kind = KEEP_ALL_HISTORY_QOS;
      limits.max_samples = 4096;
      limits.max_instances = 1;
      limits.max_samples_per_instance = 4096;
      limits.allocated_samples = 512;
      break;
    case TopicKind::kTrialData:
      h.kind = KEEP_ALL_HISTORY_QOS;
      limits.max_samples = 16;
      limits.max_instances = 1;
      limits.max_samples_per_instance = 16;
      limits.allocated_samples = 2;
      break;
    case TopicKind::kLatched:
      h.kind = KEEP_LAST_HISTORY_QOS;
      h.depth = 4;
      limits.max_samples = 64;
      limits.max_instances = 16;
      limits.max_samples_per_instance = 4;
      limits.allocated_samples = 4;
      break;
  }
}
}  // namespace

DataWriterQos writer_qos(TopicKind kind) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = kMaxBlocking;
  q.durability().kind = kind == TopicKind::kLatched ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
  history(q.resource_limits(), q.history(), kind);
  q.reliable_writer_qos().times.heartbeatPeriod = kHeartbeatPeriod;
  q.reliable_writer_qos().times.nackResponseDelay = kNackResponseDelay;
  q.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return q;
}

DataReaderQos reader_qos(TopicKind kind) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = kind == TopicKind::kLatched ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
  history(q.resource_limits(), q.history(), kind);
  q.reliable_reader_qos().times.heartbeatResponseDelay = kHeartbeatResponseDelay;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return q;
}

DomainParticipantQos participant_qos(const std::string& name, bool use_xml_default, bool shared_memory) {
  DomainParticipantQos q = use_xml_default ? DomainParticipantFactory::get_instance()->get_default_participant_qos()
                                           : PARTICIPANT_QOS_DEFAULT;
  q.name(name);
  if (use_xml_default) return q;
  q.transport().use_builtin_transports = false;
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(8 * 1024 * 1024);  // trial records are hundreds of KB
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->sendBufferSize = 4 * 1024 * 1024;  // large samples: see FASTDDS-NOTES
  udp->receiveBufferSize = 4 * 1024 * 1024;
  if (shared_memory) q.transport().user_transports.push_back(shm);
  q.transport().user_transports.push_back(udp);
  q.transport().send_socket_buffer_size = 4 * 1024 * 1024;
  q.transport().listen_socket_buffer_size = 4 * 1024 * 1024;
  // Discovery repairs fast too, so a node that starts late is matched within ms.
  q.wire_protocol().builtin.discovery_config.leaseDuration = {10, 0};
  q.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod = {1, 0};
  return q;
}

}  // namespace iterum::dds
