// Foreign writers (components/foreign_writers.hpp): which samples a node uses by their
// writer's participant, what it counts and reports, the dds.foreign_writers default, and
// the report's lines from summary.json (supervisor/report.hpp's domain_facts).
#include "components/foreign_writers.hpp"

#include <gtest/gtest.h>

#include "components/node_support.hpp"
#include "core/config.hpp"
#include "supervisor/report.hpp"
#include "test_util.hpp"

namespace nodes = iterum::nodes;
namespace idds = iterum::dds;
using iterum::config::ForeignWriterPolicy;
using nodes::WriterCensus;
using iterum::test::ScratchDir;
using iterum::test::source_dir;

namespace {
idds::PeerId peer(std::uint8_t last) {
  idds::PeerId p{};
  p[0] = 0x01;
  p[1] = 0x0f;
  p[11] = last;
  return p;
}
const auto kPlant = peer(1), kProbe = peer(7), kOtherProbe = peer(8);
const auto no_role = [](const idds::PeerId&) { return false; };
}  // namespace

TEST(WriterCensus, UsesTheExpectedPeersSamplesAndCountsEveryOtherOnePerParticipant) {
  WriterCensus c("iterum/measurement", "plant", ForeignWriterPolicy::kWarn);
  c.expect(kPlant);
  EXPECT_TRUE(c.admit(kPlant, 1));
  EXPECT_FALSE(c.news());
  EXPECT_FALSE(c.admit(kProbe, 2));
  EXPECT_FALSE(c.admit(kProbe, 3));
  EXPECT_FALSE(c.admit(kOtherProbe, 3));
  EXPECT_TRUE(c.admit(kPlant, 3));  // the plant's samples are still used
  EXPECT_TRUE(c.news());
  EXPECT_EQ(c.foreign_samples(), 3u);
  const auto news = c.take_news();
  ASSERT_EQ(news.size(), 2u);
  EXPECT_EQ(news[0].participant, kProbe);
  EXPECT_EQ(news[0].samples, 2u);
  EXPECT_EQ(news[0].first_trial, 2);  // where it was first seen, not the latest
  EXPECT_EQ(news[1].participant, kOtherProbe);
  EXPECT_EQ(news[1].samples, 1u);
  // Told once: more samples of the same participants are counted, not news.
  EXPECT_FALSE(c.news());
  EXPECT_FALSE(c.admit(kProbe, 4));
  EXPECT_FALSE(c.news());
  EXPECT_TRUE(c.take_news().empty());
  EXPECT_EQ(c.sightings()[0].samples, 3u);
}

TEST(WriterCensus, BeforeThePeerIsKnownEverySampleIsForeign) {
  WriterCensus c("iterum/actuation", "controller", ForeignWriterPolicy::kWarn);
  EXPECT_FALSE(c.knows_expected());
  EXPECT_FALSE(c.admit(kPlant, 0));
  c.expect(kPlant);
  EXPECT_TRUE(c.knows_expected());
  EXPECT_TRUE(c.admit(kPlant, 1));
}

TEST(WriterCensus, AReplacedPeerIsForeignOnceTheNewOneIsExpectedOnly) {
  WriterCensus c("iterum/actuation", "controller", ForeignWriterPolicy::kWarn);
  const auto old_controller = peer(2), new_controller = peer(3);
  c.expect(old_controller);
  c.expect_only(new_controller);
  EXPECT_FALSE(c.admit(old_controller, 2));  // its queued actuations are never applied
  EXPECT_TRUE(c.admit(new_controller, 2));
  // expect() keeps the earlier peers (a restarted supervisor's update after the old one's).
  WriterCensus u("iterum/learning_update", "supervisor", ForeignWriterPolicy::kWarn);
  u.expect(old_controller);
  u.expect(new_controller);
  EXPECT_TRUE(u.admit(old_controller, 1));
  EXPECT_TRUE(u.admit(new_controller, 1));
}

TEST(WriterCensus, PolicyIgnoreUsesEverySampleAndCountsNothing) {
  WriterCensus c("iterum/measurement", "plant", ForeignWriterPolicy::kIgnore);
  c.expect(kPlant);
  EXPECT_TRUE(c.admit(kProbe, 1));
  c.matched({kPlant, kProbe}, 100.0, 1, no_role);
  EXPECT_FALSE(c.news());
  EXPECT_EQ(c.foreign_samples(), 0u);
}

TEST(WriterCensus, AMatchedWriterOfAnotherParticipantIsForeignAfterTheGrace) {
  WriterCensus c("iterum/actuation", "controller", ForeignWriterPolicy::kWarn);
  c.expect(kPlant);
  c.matched({kPlant, kProbe}, 10.0, 1, no_role);
  EXPECT_FALSE(c.news());  // within the grace: a replaced peer's status may still come
  c.matched({kPlant, kProbe}, 10.0 + WriterCensus::kMatchGraceS - 0.1, 1, no_role);
  EXPECT_FALSE(c.news());
  c.matched({kPlant, kProbe}, 10.0 + WriterCensus::kMatchGraceS + 0.1, 2, no_role);
  ASSERT_TRUE(c.news());
  const auto news = c.take_news();
  ASSERT_EQ(news.size(), 1u);
  EXPECT_EQ(news[0].participant, kProbe);
  EXPECT_EQ(news[0].samples, 0u);  // matched, wrote nothing
  EXPECT_EQ(news[0].first_trial, 2);
  EXPECT_FALSE(c.any_foreign_sample());  // no sample: policy fail does not stop for it
  // A writer that went before its grace ran out starts again if it comes back.
  c.matched({kPlant, kOtherProbe}, 20.0, 2, no_role);
  c.matched({kPlant}, 21.0, 2, no_role);
  c.matched({kPlant, kOtherProbe}, 22.0, 2, no_role);
  c.matched({kPlant, kOtherProbe}, 22.0 + WriterCensus::kMatchGraceS - 0.1, 2, no_role);
  EXPECT_FALSE(c.news());
}

TEST(WriterCensus, AMatchedWriterOfTheExpectedRoleByItsStatusIsNoForeignOne) {
  WriterCensus c("iterum/actuation", "controller", ForeignWriterPolicy::kWarn);
  c.expect(kPlant);
  const auto resumed_controller = peer(4);
  const auto is_controller = [&](const idds::PeerId& p) { return p == resumed_controller; };
  c.matched({kPlant, resumed_controller}, 0.0, 1, is_controller);
  c.matched({kPlant, resumed_controller}, 100.0, 1, is_controller);
  EXPECT_FALSE(c.news());
  // Its samples still count only once the node expects it.
  EXPECT_FALSE(c.admit(resumed_controller, 1));
}

TEST(WriterCensus, AMatchedOnlySightingWithdrawnWhenItsStatusComesLate) {
  // A resumed controller's record writer matched, its status came after the grace (a
  // loaded host): the supervisor expects it then, and its records count.
  WriterCensus c("iterum/trial_record", "controller", ForeignWriterPolicy::kWarn);
  c.expect(kPlant);
  const auto late = peer(5);
  c.matched({late}, 0.0, 4, no_role);
  c.matched({late}, WriterCensus::kMatchGraceS + 0.1, 4, no_role);
  ASSERT_EQ(c.sightings().size(), 1u);
  EXPECT_FALSE(c.dropped_from(late));  // matched only: still to be judged by its status
  c.expect(late);
  EXPECT_TRUE(c.sightings().empty());
  EXPECT_TRUE(c.admit(late, 4));
  // The plant's way (a resumed controller replaces the dead one): the same.
  const auto resumed = peer(6);
  c.matched({late, resumed}, 100.0, 5, no_role);
  c.matched({late, resumed}, 100.0 + WriterCensus::kMatchGraceS + 0.1, 5, no_role);
  ASSERT_EQ(c.sightings().size(), 1u);
  c.expect_only(resumed);
  EXPECT_TRUE(c.sightings().empty());
  EXPECT_TRUE(c.admit(resumed, 5));
  // One whose samples were dropped stays foreign: its status cannot undo what was dropped.
  EXPECT_FALSE(c.admit(kProbe, 4));
  EXPECT_TRUE(c.dropped_from(kProbe));
  c.expect(kProbe);
  EXPECT_EQ(c.sightings().size(), 1u);
}

TEST(WriterCensus, RemembersAFewParticipantsAndCountsTheRest) {
  WriterCensus c("iterum/trial_record", "controller", ForeignWriterPolicy::kWarn);
  for (std::uint8_t i = 0; i < WriterCensus::kMaxForeign + 3; ++i) EXPECT_FALSE(c.admit(peer(static_cast<std::uint8_t>(100 + i)), 1));
  EXPECT_EQ(c.sightings().size(), WriterCensus::kMaxForeign);
  EXPECT_EQ(c.foreign_samples(), WriterCensus::kMaxForeign + 3);
}

TEST(WriterCensus, ItsTextNamesTopicParticipantExpectedRoleAndCount) {
  WriterCensus c("iterum/actuation", "controller", ForeignWriterPolicy::kWarn);
  c.admit(kProbe, 2);
  c.admit(kProbe, 2);
  EXPECT_EQ(nodes::sighting_text(c, c.sightings()[0]),
            "foreign writer on iterum/actuation: participant 01.0f.00.00.00.00.00.00.00.00.00.07, not the controller's "
            "(2 samples dropped, first in trial 2)");
  EXPECT_EQ(idds::peer_text(kPlant), "01.0f.00.00.00.00.00.00.00.00.00.01");
}

TEST(StatusSenders, NamesTheParticipantsOfARolesStatusesInTheRun) {
  nodes::StatusSenders s(42);
  iterum::msg::NodeStatus st;
  st.role("supervisor");
  st.run_id(42);
  s.saw(st, kPlant);
  st.run_id(41);  // another run's supervisor
  s.saw(st, kProbe);
  EXPECT_TRUE(s.speaks_as("supervisor", kPlant));
  EXPECT_FALSE(s.speaks_as("supervisor", kProbe));
  EXPECT_FALSE(s.speaks_as("controller", kPlant));
}

namespace {
// PeerStatuses' part for admit_by_status: a status that names `late` only after `after` asks.
struct Statuses {
  idds::PeerId late{};
  int after = 0;
  int asked = 0;
  bool speaks_as(const std::string& role, const idds::PeerId& p) {
    return role == "supervisor" && p == late && ++asked > after;
  }
};
}  // namespace

TEST(AdmitByStatus, AcceptsAReplacedPeerWhoseStatusComesAfterItsFirstSample) {
  WriterCensus c("iterum/learning_update", "supervisor", ForeignWriterPolicy::kWarn);
  c.expect(kPlant);
  std::atomic<bool> stop{false};
  Statuses restarted{peer(5), 3};
  EXPECT_TRUE(nodes::admit_by_status(c, peer(5), 4, restarted, stop));
  EXPECT_TRUE(c.is_expected(peer(5)));
  EXPECT_FALSE(c.news());
}

TEST(AdmitByStatus, DropsASenderWithoutSuchAStatusAndDoesNotWaitForItAgain) {
  WriterCensus c("iterum/learning_update", "supervisor", ForeignWriterPolicy::kWarn);
  c.expect(kPlant);
  std::atomic<bool> stop{false};
  Statuses none{peer(9), 0};
  const auto t0 = nodes::Clock::now();
  EXPECT_FALSE(nodes::admit_by_status(c, kProbe, 2, none, stop));
  EXPECT_GE(nodes::seconds_since(t0), nodes::kStatusGraceS);
  const auto t1 = nodes::Clock::now();
  EXPECT_FALSE(nodes::admit_by_status(c, kProbe, 2, none, stop));
  EXPECT_LT(nodes::seconds_since(t1), 0.5);  // judged already
  EXPECT_EQ(c.foreign_samples(), 2u);
}

TEST(ForeignWriterConfig, WarnsOnAnOpenDomainAndFailsWithSecurityByDefault) {
  using iterum::config::load_config;
  using iterum::config::parse_overrides;
  const std::string cfg = source_dir() + "/configs/ch3_ilc_pmlm.yaml";
  EXPECT_EQ(load_config(cfg, parse_overrides({"dds.domain_id=7"})).dds.foreign_writers, ForeignWriterPolicy::kWarn);
  EXPECT_EQ(load_config(cfg, parse_overrides({"dds.foreign_writers=fail"})).dds.foreign_writers, ForeignWriterPolicy::kFail);
  EXPECT_EQ(load_config(cfg, parse_overrides({"dds.foreign_writers=ignore"})).dds.foreign_writers,
            ForeignWriterPolicy::kIgnore);
  const ScratchDir dir("foreign_writers_pki");
  const std::string pki = dir.dir;
  const auto secured = load_config(cfg, parse_overrides({"dds.security.enabled=true", "dds.security.pki_dir=" + pki}));
  EXPECT_EQ(secured.dds.foreign_writers, ForeignWriterPolicy::kFail);
  EXPECT_EQ(load_config(cfg, parse_overrides({"dds.security.enabled=true", "dds.security.pki_dir=" + pki,
                                              "dds.foreign_writers=warn"}))
                .dds.foreign_writers,
            ForeignWriterPolicy::kWarn);
  EXPECT_EQ(load_config(cfg, parse_overrides({"dds.domain_id=7"})).dds.dropped_samples_warn, 10);
  EXPECT_THROW(load_config(cfg, parse_overrides({"dds.foreign_writers=maybe"})), iterum::config::ConfigError);
  EXPECT_THROW(load_config(cfg, parse_overrides({"dds.dropped_samples_warn=-1"})), iterum::config::ConfigError);
}

TEST(DomainFacts, TheReportSaysWhoWroteWhereAndWhoDroppedTooMuch) {
  const auto summary = nlohmann::json::parse(R"({
    "foreign_writers": {"policy": "warn", "count": 1, "writers": [
      {"node": "plant", "topic": "iterum/actuation", "writer": "01.0f.07", "expected": "controller",
       "first_seen_trial": 1, "samples_dropped": 120}]},
    "dropped_samples": {"warn_above": 10, "by_node": {"controller": 0, "plant": 120, "supervisor": 3},
                        "above_threshold": ["plant"]}})");
  const auto facts = iterum::supervisor::domain_facts(summary);
  ASSERT_EQ(facts.size(), 2u);
  EXPECT_EQ(facts[0].first, "foreign writers");
  EXPECT_EQ(facts[0].second,
            "the plant saw participant 01.0f.07 on iterum/actuation (not the controller's; 120 samples dropped, first in "
            "trial 1) (dds.foreign_writers: warn; an open domain trusts every participant: SECURITY.md)");
  EXPECT_EQ(facts[1].second, "controller 0, plant 120, supervisor 3; above dds.dropped_samples_warn (10): plant");
  const auto clean = nlohmann::json::parse(R"({
    "foreign_writers": {"policy": "warn", "count": 0, "writers": []},
    "dropped_samples": {"warn_above": 10, "by_node": {"controller": 0}, "above_threshold": []}})");
  const auto none = iterum::supervisor::domain_facts(clean);
  ASSERT_EQ(none.size(), 2u);
  EXPECT_EQ(none[0].second.rfind("none (dds.foreign_writers: warn", 0), 0u) << none[0].second;
  EXPECT_EQ(none[1].second, "controller 0");
  EXPECT_TRUE(iterum::supervisor::domain_facts(nlohmann::json::object()).empty());  // in process: no domain
}
