// A node's foreign writers (foreign_writers.hpp) told: each new sighting once in its log
// and as a ForeignWriter sample (iterum run shows it on the terminal at once, the
// supervisor puts it into summary.json and the report), every sighting again with its
// count at the node's end.
#pragma once

#include <cstdint>
#include <string>

#include "components/dds.hpp"
#include "components/foreign_writers.hpp"
#include "iterumPubSubTypes.h"

namespace iterum::nodes {

class ForeignReports {
 public:
  ForeignReports(dds::Participant& p, std::string role)
      : w_(p.writer<msg::ForeignWriterPubSubType>(dds::kForeignWriterTopic, dds::TopicKind::kLatched)),
        role_(std::move(role)) {}
  // c's new sightings, from the node's thread. Under dds.foreign_writers: fail, once a
  // foreign sample was dropped: why the node must stop ("" : go on).
  std::string report(std::uint64_t run, WriterCensus& c);
  // Every sighting of c with its count so far (the node's end).
  void final_counts(std::uint64_t run, const WriterCensus& c);
  void flush() { w_.wait_acked(1.0); }

 private:
  void publish(std::uint64_t run, const WriterCensus& c, const ForeignSighting& s);
  dds::Writer<msg::ForeignWriter> w_;
  std::string role_;
  msg::ForeignWriter m_;
};

}  // namespace iterum::nodes
