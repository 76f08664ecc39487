#include "supervisor/journal.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "test_util.hpp"

using namespace iterum;

namespace {
roles::TrialData record(int trial, int n) {
  roles::TrialData d;
  d.trial = trial;
  d.applied_update_trial = trial - 1;
  d.held_actuations = 3;
  d.wall_time_s = 0.125;
  for (auto* v : {&d.reference_m, &d.reference_offset_m, &d.rbf_offset_m, &d.position_m, &d.feedback_V,
                  &d.feedforward_V, &d.control_V}) {
    *v = Eigen::VectorXd::Random(n);
  }
  d.estimates = Eigen::MatrixXd::Random(n, 4);
  return d;
}
}  // namespace

TEST(Journal, RecordsRoundTripBitForBit) {
  const auto d = record(7, 101);
  const auto e = supervisor::deserialize(supervisor::serialize(d));
  EXPECT_EQ(e.trial, 7);
  EXPECT_EQ(e.applied_update_trial, 6);
  EXPECT_EQ(e.held_actuations, 3);
  EXPECT_EQ(e.wall_time_s, 0.125);
  EXPECT_EQ(e.position_m, d.position_m);  // exact: bits, not text
  EXPECT_EQ(e.control_V, d.control_V);
  EXPECT_EQ(e.estimates, d.estimates);
  std::string bytes = supervisor::serialize(d);
  EXPECT_THROW(supervisor::deserialize(bytes.substr(0, bytes.size() - 1)), supervisor::JournalError);
  EXPECT_THROW(supervisor::deserialize("garbage"), supervisor::JournalError);
  // A corrupt estimates shape is a bad record, not an attempt to allocate terabytes.
  const std::size_t rows_at = bytes.size() - static_cast<std::size_t>(d.estimates.size()) * sizeof(double) - 16;
  for (const std::int64_t rows : {std::int64_t{1} << 31, std::int64_t{1} << 40, std::int64_t{102}}) {
    std::string bad = bytes;
    std::memcpy(bad.data() + rows_at, &rows, sizeof rows);
    EXPECT_THROW(supervisor::deserialize(bad), supervisor::JournalError) << rows;
  }
}

TEST(Journal, ResumesTheEventsOfTheSameExperimentOnly) {
  const std::string dir = test::scratch_dir("journal");
  std::filesystem::remove_all(dir);
  {
    supervisor::SupervisorJournal j(dir, 42, 0, 99);
    EXPECT_FALSE(j.resumed());
    EXPECT_EQ(j.run_id(), 99u);  // fresh
    j.record(record(1, 5));
    j.learned(1);
    j.record(record(2, 5));
  }
  // A crash in the middle of writing an event: the cut line did not happen.
  std::ofstream(dir + "/state/journal.txt", std::ios::app) << "learn 2";
  supervisor::SupervisorJournal j(dir, 42, 0, 1234);
  ASSERT_TRUE(j.resumed());
  EXPECT_EQ(j.run_id(), 99u);  // adopted from the journal
  ASSERT_EQ(j.events().size(), 3u);
  EXPECT_EQ(j.events()[1].kind, supervisor::JournalEvent::Kind::kLearn);
  EXPECT_EQ(j.events()[2].trial, 2);
  EXPECT_EQ(j.load(2).position_m.size(), 5);
  EXPECT_THROW(supervisor::SupervisorJournal(dir, 43, 0, 1), supervisor::JournalError);   // another experiment
  EXPECT_THROW(supervisor::SupervisorJournal(dir, 42, 77, 1), supervisor::JournalError);  // another run
  std::filesystem::remove_all(dir);
}

TEST(ControllerJournal, TrialsRoundTripBitForBitAndBelongToOneRun) {
  const std::string dir = test::scratch_dir("controller_journal");
  std::filesystem::remove_all(dir);
  supervisor::ControllerJournal j(dir, 77);
  roles::LearningUpdate u;
  u.apply_to_trial = 3;
  u.based_on_trial = 2;
  u.reference_offset_m = Eigen::VectorXd::LinSpaced(5, -1e-6, 1e-6);
  u.pid_gains = Eigen::Vector3d(1.5, 2.5, 0.125);
  const Eigen::VectorXd y = Eigen::VectorXd::Random(5);
  EXPECT_FALSE(j.has(3));
  j.completed(3, u, y);
  ASSERT_TRUE(j.has(3));
  roles::LearningUpdate back;
  Eigen::VectorXd y_back;
  j.load(3, back, y_back);
  EXPECT_EQ(back.apply_to_trial, 3);
  EXPECT_EQ(back.based_on_trial, 2);
  EXPECT_EQ(back.reference_offset_m, u.reference_offset_m);
  EXPECT_EQ(back.feedforward_V.size(), 0);  // empty stays empty: "no adjustment"
  EXPECT_EQ(back.pid_gains, u.pid_gains);
  EXPECT_EQ(y_back, y);
  // Another run's controller must not replay it; a missing or cut file is an error.
  supervisor::ControllerJournal other(dir, 78);
  EXPECT_THROW(other.load(3, back, y_back), supervisor::JournalError);
  EXPECT_THROW(j.load(4, back, y_back), supervisor::JournalError);
  const std::string f = dir + "/controller_003.bin";
  std::filesystem::resize_file(f, std::filesystem::file_size(f) - 3);
  EXPECT_THROW(j.load(3, back, y_back), supervisor::JournalError);
  std::filesystem::remove_all(dir);
}

// The learning law's state goes with each learn event, so a replay can be checked against
// it bit for bit (NaN included: the tuner's step metrics hold NaN for a step never risen).
TEST(Journal, KeepsTheLawStateOfEachLearnEventToCheckAReplay) {
  const std::string dir = test::scratch_dir("journal-state");
  std::filesystem::remove_all(dir);
  supervisor::SupervisorJournal j(dir, 42, 0, 99);
  const std::vector<double> state{1.5, -2.0, std::nan("")};
  j.record(record(1, 5));
  j.learned(1, state);
  j.record(record(2, 5));
  j.learned(2);  // a law without state: nothing saved
  ASSERT_TRUE(j.law_state(1).has_value());
  EXPECT_EQ(j.law_state(1)->size(), 3u);
  EXPECT_FALSE(j.law_state(2).has_value());
  EXPECT_TRUE(j.state_matches(1, state));
  EXPECT_FALSE(j.state_matches(1, {1.5, -2.0, 0.0}));
  EXPECT_FALSE(j.state_matches(1, {1.5, -2.0}));
  EXPECT_TRUE(j.state_matches(2, {7.0}));  // nothing saved: nothing to contradict
  std::ofstream(dir + "/state/law_001.bin", std::ios::binary | std::ios::trunc) << "12345";
  EXPECT_THROW(j.law_state(1), supervisor::JournalError);  // not a whole number of doubles
  std::filesystem::remove_all(dir);
}

// A replay ends where the journal does: the records learned from are let go, the last one
// not learned from is kept (learn_pending), and a record and its learn event written as one
// append read back as two events. The digest is read without opening the journal.
TEST(Journal, ReplayKeepsOnlyTheRecordNotYetLearnedFrom) {
  const std::string dir = test::scratch_dir("journal-replay");
  std::filesystem::remove_all(dir);
  const auto cfg = config::load_config(test::source_dir() + "/configs/ch6_pure_ilc_none.yaml",
                                       config::parse_overrides({"trajectory.duration_s=0.02"}));
  const int n = cfg.samples_per_trial();
  EXPECT_FALSE(supervisor::journal_digest(dir).has_value());
  auto on_time = [n](int trial) {  // no late actuations: learned from
    roles::TrialData d = record(trial, n);
    d.held_actuations = 0;
    return d;
  };
  {
    supervisor::SupervisorJournal j(dir, cfg.digest, 0, 99);
    j.record_and_learned(on_time(1), {});
    j.record_and_learned(on_time(2), {});
    j.record(on_time(3));
  }
  EXPECT_EQ(supervisor::journal_digest(dir), cfg.digest);
  const supervisor::SupervisorJournal j(dir, cfg.digest, 0, 1);
  ASSERT_EQ(j.events().size(), 5u);
  EXPECT_EQ(j.events()[3].kind, supervisor::JournalEvent::Kind::kLearn);
  EXPECT_EQ(j.events()[3].trial, 2);
  supervisor::Experiment exp(cfg, "", nullptr);
  const auto r = supervisor::replay_journal(exp, j);
  EXPECT_EQ(r.last_recorded, 3);
  EXPECT_TRUE(r.learn_pending);
  ASSERT_EQ(r.records.size(), 1u);
  EXPECT_EQ(r.records.begin()->first, 3);
  EXPECT_EQ(r.latest.apply_to_trial, 3);  // learned from trial 2
  EXPECT_EQ(r.latest.based_on_trial, 2);
  EXPECT_EQ(exp.trials().size(), 3u);
  std::filesystem::remove_all(dir);
}
