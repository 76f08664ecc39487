#include "components/qos.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>

#include "components/security.hpp"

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
    case TopicKind::kWatchedTrialData:
      // Readers only. KEEP_LAST: a full KEEP_ALL reader would stop acknowledging, and the
      // controller's KEEP_ALL writer would then block on a watcher that fell behind.
      h.kind = KEEP_LAST_HISTORY_QOS;
      h.depth = 1;
      limits.max_samples = 2;
      limits.max_instances = 1;
      limits.max_samples_per_instance = 2;
      limits.allocated_samples = 1;
      break;
    case TopicKind::kLatched:
      h.kind = KEEP_LAST_HISTORY_QOS;
      h.depth = 4;
      limits.max_samples = 64;
      limits.max_instances = 16;
      limits.max_samples_per_instance = 4;
      limits.allocated_samples = 4;
      break;
    case TopicKind::kFollowed:
      // As kLatched for its writers; its reader keeps every sample until taken (iterum
      // run takes them every 20 ms; the supervisor's status may change several times in that).
      h.kind = KEEP_ALL_HISTORY_QOS;
      limits.max_samples = 1024;  // Fast DDS: at least max_instances * max_samples_per_instance
      limits.max_instances = 16;
      limits.max_samples_per_instance = 64;
      limits.allocated_samples = 16;
      break;
    case TopicKind::kEvents:
      // A few per run (a learning-guard event at most per trial): KEEP_ALL bounded.
      h.kind = KEEP_ALL_HISTORY_QOS;
      limits.max_samples = 64;
      limits.max_instances = 1;
      limits.max_samples_per_instance = 64;
      limits.allocated_samples = 4;
      break;
  }
}
}  // namespace

// Latched topics keep their latest value for late joiners; trial records keep the last
// 16 (history below) so a restarted supervisor receives the records it had not yet
// journaled; servo samples are never replayed.
namespace {
DurabilityQosPolicyKind durability(TopicKind kind) {
  return kind == TopicKind::kServo ? VOLATILE_DURABILITY_QOS : TRANSIENT_LOCAL_DURABILITY_QOS;
}
}  // namespace

DataWriterQos writer_qos(TopicKind kind) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = kMaxBlocking;
  q.durability().kind = durability(kind);
  history(q.resource_limits(), q.history(), kind);
  q.reliable_writer_qos().times.heartbeatPeriod = kHeartbeatPeriod;
  q.reliable_writer_qos().times.nackResponseDelay = kNackResponseDelay;
  q.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Data sharing off (Fast DDS' default is automatic): the servo samples, the only bounded
  // types, would otherwise use it between processes of one host, with either transport
  // (so "udp" would not be UDP), and their round trip was slower with it: median RTT
  // 1.0-1.5 x that without over five runs, lockstep step 1.15-1.25 x (BENCHMARKS.md).
  q.data_sharing().off();
  return q;
}

DataReaderQos reader_qos(TopicKind kind) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = durability(kind);
  history(q.resource_limits(), q.history(), kind);
  q.reliable_reader_qos().times.heartbeatResponseDelay = kHeartbeatResponseDelay;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.data_sharing().off();  // as writer_qos
  return q;
}

DataReaderQos servo_reader_qos(const std::string& address, int port) {
  DataReaderQos q = reader_qos(TopicKind::kServo);
  eprosima::fastrtps::rtps::Locator_t at;
  at.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(at, address);
  at.port = static_cast<uint32_t>(port);
  q.endpoint().unicast_locator_list.push_back(at);
  return q;
}

DomainParticipantQos participant_qos(const config::DdsConfig& cfg, const std::string& name, const std::string& role) {
  const bool use_xml_default = !cfg.profiles_file.empty();
  DomainParticipantQos q = use_xml_default ? DomainParticipantFactory::get_instance()->get_default_participant_qos()
                                           : PARTICIPANT_QOS_DEFAULT;
  q.name(name);
  // A node started in place of a killed one takes another id (iterum run does this): with
  // the dead one's id it would get the dead one's shared-memory ports, which the other
  // nodes still write to, and its discovery could stall there (seen: often).
  if (cfg.participant_id >= 0) q.wire_protocol().participant_id = cfg.participant_id;
  if (cfg.security.enabled) apply_security(q, cfg.security, role);
  if (use_xml_default) return q;
  q.transport().use_builtin_transports = false;
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(8 * 1024 * 1024);  // trial records are hundreds of KB
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  for (const auto& a : cfg.interfaces) udp->interfaceWhiteList.emplace_back(a);
  udp->sendBufferSize = 4 * 1024 * 1024;  // large samples: see FASTDDS-NOTES
  udp->receiveBufferSize = 4 * 1024 * 1024;
  if (cfg.transport == config::Transport::kSharedMemoryAndUdp) q.transport().user_transports.push_back(shm);
  q.transport().user_transports.push_back(udp);
  q.transport().send_socket_buffer_size = 4 * 1024 * 1024;
  q.transport().listen_socket_buffer_size = 4 * 1024 * 1024;
  // Discovery repairs fast too, so a node that starts late is matched within ms.
  auto& disc = q.wire_protocol().builtin.discovery_config;
  disc.leaseDuration = {10, 0};
  disc.leaseDuration_announcementperiod = {1, 0};
  apply_discovery(q, cfg);
  return q;
}

void apply_discovery(DomainParticipantQos& q, const config::DdsConfig& cfg) {
  using eprosima::fastrtps::rtps::IPLocator;
  using eprosima::fastrtps::rtps::Locator_t;
  auto& builtin = q.wire_protocol().builtin;
  switch (cfg.discovery) {
    case config::Discovery::kMulticast:
      break;
    case config::Discovery::kUnicast:
      // Multicast off: our own addresses are the only metatraffic locators (a set
      // unicast list suppresses the default multicast one); peers are asked directly,
      // at every participant id's well-known port.
      for (const auto& a : cfg.interfaces) {
        Locator_t l;
        IPLocator::setIPv4(l, a);
        builtin.metatrafficUnicastLocatorList.push_back(l);
        q.wire_protocol().default_unicast_locator_list.push_back(l);
      }
      for (const auto& a : cfg.peers) {
        Locator_t l;
        IPLocator::setIPv4(l, a);
        builtin.initialPeersList.push_back(l);
      }
      break;
    case config::Discovery::kServer: {
      builtin.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
      eprosima::fastdds::rtps::RemoteServerAttributes server;
      eprosima::fastrtps::rtps::get_server_client_default_guidPrefix(cfg.server_id, server.guidPrefix);
      Locator_t l;
      IPLocator::setIPv4(l, cfg.server_address);
      l.port = static_cast<uint32_t>(cfg.server_port);
      server.metatrafficUnicastLocatorList.push_back(l);
      builtin.discovery_config.m_DiscoveryServers.push_back(server);
      break;
    }
  }
}

}  // namespace iterum::dds
