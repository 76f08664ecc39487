// Every QoS Iterum uses, in one place (DESIGN.md "QoS").
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>

#include "core/config.hpp"


namespace iterum::dds {

enum class TopicKind {
  kServo,      // Measurement, Actuation: one sample per period, never lost, never late-joined
  kTrialData,  // TrialRecord: large, once per trial, never lost
  kWatchedTrialData,  // a watcher's TrialRecord reader (iterum monitor --web): the newest only
  kLatched,    // LearningUpdate, RunControl, NodeStatus: the latest value survives for late joiners
  kFollowed,   // a reader of a latched topic that must see every sample (iterum run's trial figures)
  kEvents,     // RunEvent: one-shot, never lost, kept for late joiners
};

eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind kind);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind kind);
// A servo reader with a receive port (and so a receive thread) of its own: UDPv4 on
// address:port (realtime.servo_receive_port).
eprosima::fastdds::dds::DataReaderQos servo_reader_qos(const std::string& address, int port);

// A participant as the dds: section says: shared memory plus UDPv4 restricted to the
// configured interfaces (by default 127.0.0.1, so nothing leaves the machine: Fast DDS'
// builtin transports would also use the external interface), the configured discovery,
// and DDS Security for `role` when enabled. With a user's XML profiles file, its default
// participant profile is used, with only security added.
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const config::DdsConfig& cfg, const std::string& name,
                                                             const std::string& role);

// Multicast, unicast initial peers, or discovery-server client, per cfg.discovery.
void apply_discovery(eprosima::fastdds::dds::DomainParticipantQos& q, const config::DdsConfig& cfg);

}  // namespace iterum::dds
