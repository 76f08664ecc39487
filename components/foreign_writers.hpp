// Foreign writers (SECURITY.md, "Foreign writers"): on every topic a node reads, which
// participant's writer is the peer it expects there (Measurement: the plant; Actuation,
// TrialRecord: the controller; LearningUpdate: the supervisor), known from the peer's
// status at the join. A sample from any other participant is foreign: dropped (never
// used, so a lockstep run stays deterministic) and counted; under dds.foreign_writers:
// fail the run fails. A writer of an unexpected participant that merely matched is
// discovery-level evidence, reported after a grace period (a replaced peer's writer
// matches before its status names it). Readers (monitors, the web monitor, a probe that
// only listens) are no writers and never count.
//
// Pure: no DDS entity; the node feeds it the sender of each sample (Reader::last_sender)
// and, now and then, the participants of the reader's matched writers.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "components/dds.hpp"
#include "core/config.hpp"

namespace iterum::nodes {

// A participant, not the expected peer, that wrote (or matched a writer) on a topic.
struct ForeignSighting {
  dds::PeerId participant{};
  int first_trial = 0;         // the trial in progress when first seen (0: before the first)
  std::uint64_t samples = 0;   // its samples dropped so far (0: matched only)
  bool reported = false;       // the node has said so (log, sample)
};

// The writers of one topic a node reads. admit() runs on the servo path (Fast DDS'
// receive thread): it allocates nothing and takes one lock no other thread holds for
// long (the node's thread takes it only when news() says there is something to report).
class WriterCensus {
 public:
  static constexpr std::size_t kMaxExpected = 8;  // peers over a run (each replacement adds one)
  static constexpr std::size_t kMaxForeign = 8;   // distinct foreign participants remembered
  // Matched-only writers of an unexpected participant are foreign after this long: a
  // replacement's writer matches as its participant starts, its first status for the run
  // comes once it joined (a resumed controller under load: 5.3 s seen).
  static constexpr double kMatchGraceS = 15.0;

  WriterCensus(std::string topic, std::string expected_role, config::ForeignWriterPolicy policy)
      : topic_(std::move(topic)), expected_role_(std::move(expected_role)), policy_(policy) {}
  const std::string& topic() const { return topic_; }
  const std::string& expected_role() const { return expected_role_; }
  config::ForeignWriterPolicy policy() const { return policy_; }

  // p writes this topic as the expected peer (from now on; earlier ones stay expected). A
  // sighting of p as matched only is withdrawn: its status came later than the grace.
  void expect(const dds::PeerId& p);
  // p replaces every expected peer (a controller resumed the run): only its samples count.
  // A matched-only sighting of p is withdrawn, as by expect().
  void expect_only(const dds::PeerId& p);
  bool is_expected(const dds::PeerId& p) const;
  bool knows_expected() const;
  // p's samples were dropped as foreign: judged for good (a lockstep run's data must not
  // depend on when a status arrived). A matched-only sighting can still turn out a peer.
  bool dropped_from(const dds::PeerId& p) const;

  // A sample from `sender` in trial `trial`: true to use it, false (foreign) to drop it.
  // Policy ignore: every sample is used and nothing is counted.
  bool admit(const dds::PeerId& sender, int trial);

  // The participants of the reader's matched writers at now_s (any monotonic seconds);
  // `peer_of_role` says whether a participant is a peer of the expected role by its status
  // (its writer is then no foreign one, even before expect() names it).
  template <class PeerOfRole>
  void matched(const std::vector<dds::PeerId>& writers, double now_s, int trial, PeerOfRole peer_of_role);

  // Something to report (a participant seen for the first time) since take_news().
  bool news() const { return news_.load(std::memory_order_relaxed); }
  // The sightings not reported yet, now marked reported.
  std::vector<ForeignSighting> take_news();
  // Every sighting so far (with its count).
  std::vector<ForeignSighting> sightings() const;
  // Foreign samples dropped (also those of participants beyond kMaxForeign).
  std::uint64_t foreign_samples() const;
  // A foreign sample was seen: under policy fail the run must stop.
  bool any_foreign_sample() const { return foreign_samples() > 0; }

 private:
  ForeignSighting* find_or_add(const dds::PeerId& p, int trial);  // with m_ held; nullptr: full
  void withdraw_matched_only(const dds::PeerId& p);                // with m_ held

  const std::string topic_, expected_role_;
  const config::ForeignWriterPolicy policy_;
  mutable std::mutex m_;
  std::array<dds::PeerId, kMaxExpected> expected_{};
  std::size_t n_expected_ = 0;
  std::array<ForeignSighting, kMaxForeign> foreign_{};
  std::size_t n_foreign_ = 0;
  std::uint64_t overflow_samples_ = 0;  // from participants beyond kMaxForeign
  std::atomic<bool> news_{false};
  // Matched writers of unexpected participants, since when (node thread only).
  struct Pending {
    dds::PeerId participant;
    double since_s;
  };
  std::vector<Pending> pending_;
};

template <class PeerOfRole>
void WriterCensus::matched(const std::vector<dds::PeerId>& writers, double now_s, int trial, PeerOfRole peer_of_role) {
  if (policy_ == config::ForeignWriterPolicy::kIgnore) return;
  std::vector<Pending> still;
  for (const auto& w : writers) {
    if (is_expected(w) || peer_of_role(w)) continue;
    double since = now_s;
    for (const auto& p : pending_) {
      if (p.participant == w) since = p.since_s;
    }
    if (now_s - since < kMatchGraceS) {
      still.push_back({w, since});
      continue;
    }
    std::lock_guard<std::mutex> lock(m_);
    find_or_add(w, trial);
  }
  pending_ = std::move(still);
}

// What a node's log and the ForeignWriter sample say of a sighting: "foreign writer on
// iterum/actuation: participant 01.0f..., not the controller's (12 samples dropped, first
// in trial 2)".
std::string sighting_text(const WriterCensus& c, const ForeignSighting& s);

}  // namespace iterum::nodes
