// Every QoS Iterum uses, in one place (DESIGN.md "QoS").
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>


namespace iterum::dds {

enum class TopicKind {
  kServo,      // Measurement, Actuation: one sample per period, never lost, never late-joined
  kTrialData,  // TrialRecord: large, once per trial, never lost
  kLatched,    // LearningUpdate, RunControl, NodeStatus: the latest value survives for late joiners
};

eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind kind);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind kind);

// Participant for a localhost run: shared memory plus UDPv4 restricted to 127.0.0.1, so
// no discovery or data leaves the machine (Fast DDS' builtin transports would also use
// the external interface). With a user's XML profiles file, its default participant
// profile is used unchanged.
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const std::string& name, bool use_xml_default,
                                                             bool shared_memory);

}  // namespace iterum::dds
