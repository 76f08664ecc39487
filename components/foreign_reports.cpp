#include "components/foreign_reports.hpp"

#include <cstdio>

namespace iterum::nodes {

void ForeignReports::publish(std::uint64_t run, const WriterCensus& c, const ForeignSighting& s) {
  m_.run_id(run);
  m_.role(role_);
  m_.topic(c.topic());
  m_.writer(dds::peer_text(s.participant));
  m_.expected(c.expected_role());
  m_.first_trial(static_cast<std::uint32_t>(s.first_trial));
  m_.samples(s.samples);
  m_.policy(config::foreign_writer_policy_name(c.policy()));
  w_.write(m_);
}

std::string ForeignReports::report(std::uint64_t run, WriterCensus& c) {
  if (c.news()) {
    for (const auto& s : c.take_news()) {
      std::fprintf(stderr, "iterum %s: warning: %s; an open domain trusts every participant (SECURITY.md)\n",
                   role_.c_str(), sighting_text(c, s).c_str());
      publish(run, c, s);
    }
  }
  if (c.policy() != config::ForeignWriterPolicy::kFail || !c.any_foreign_sample()) return "";
  for (const auto& s : c.sightings()) {
    if (s.samples) return "saw a " + sighting_text(c, s) + " (dds.foreign_writers: fail)";
  }
  return "saw a foreign writer on " + c.topic() + " (dds.foreign_writers: fail)";
}

void ForeignReports::final_counts(std::uint64_t run, const WriterCensus& c) {
  for (const auto& s : c.sightings()) publish(run, c, s);
}

}  // namespace iterum::nodes
