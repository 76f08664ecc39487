// The supervisor node: owns the run (RunControl), learns between trials, writes the
// results. It journals every record it learns from; restarted on the same results
// directory it replays the journal and resumes where it died (the others wait at the
// barrier). Phases: replay the journal; start (or resume) the run; take the trials'
// records and learn from them; finish (the summary says how the run ended).
#include <map>
#include <memory>
#include <random>

#include "components/foreign_reports.hpp"
#include "components/messages.hpp"
#include "components/node_support.hpp"
#include "components/sample_checks.hpp"
#include "supervisor/experiment.hpp"
#include "supervisor/journal.hpp"

namespace iterum::nodes {
namespace {
using dds::TopicKind;

// Replay: the same records through the same Experiment, in the same order.
supervisor::JournalReplay replay(supervisor::Experiment& exp, supervisor::SupervisorJournal& journal,
                                 const std::string& out_dir) {
  supervisor::JournalReplay r = supervisor::replay_journal(exp, journal);
  if (journal.resumed()) {
    log::info("resuming run {} after trial {} from {}/state", journal.run_id(), r.last_recorded, out_dir);
  }
  return r;
}

std::uint64_t fresh_run_id() {
  return std::random_device{}() | (static_cast<std::uint64_t>(std::random_device{}()) << 32) | 1;
}

// What a failing run leaves: every finished trial's files, and a summary saying why.
struct Finish {
  supervisor::Experiment& exp;
  Clock::time_point t0;
  std::string status = "failed";
  ~Finish() {
    try {
      exp.finish("distributed", seconds_since(t0), status);
    } catch (const std::exception& e) {
      log::error("cannot write the summary: {}", e.what());
    }
  }
};

// The experiment's reports: its log lines (the node's log) and each learning-guard
// event as a RunEvent sample, with the very sentence the log has, once the run is joined
// (events of replayed trials went out from the supervisor that recorded them).
class SupervisorObserver final : public supervisor::LogObserver {
 public:
  using LogObserver::LogObserver;
  void connect(EventPublisher* events, std::uint64_t run) {
    events_ = events;
    run_ = run;
  }
  void guard_event(const supervisor::GuardEvent& e, const std::string& text) override {
    LogObserver::guard_event(e, text);
    if (events_) events_->publish(run_, e.trial, msg::EVENT_LEARNING_GUARD, text);
  }
  void result(const std::string& text) override {
    LogObserver::result(text);
    if (events_) events_->publish(run_, 0, msg::EVENT_LAW_RESULT, text);
  }

 private:
  EventPublisher* events_ = nullptr;
  std::uint64_t run_ = 0;
};

class SupervisorNode {
 public:
  explicit SupervisorNode(const NodeOptions& opt)
      : opt_(opt),
        cfg_(*opt.config),
        stop_(*opt.stop),
        t_start_(Clock::now()),
        observer_(cfg_),
        exp_(cfg_, opt.out_dir, &observer_),
        journal_(opt.out_dir, cfg_.digest, opt.run_id, fresh_run_id()),
        run_(journal_.run_id()),
        replayed_(replay(exp_, journal_, opt.out_dir)),
        d_(cfg_, "supervisor"),
        rc_w_(d_.part.writer<msg::RunControlPubSubType>(dds::kRunControlTopic, TopicKind::kLatched)),
        upd_w_(d_.part.writer<msg::LearningUpdatePubSubType>(dds::kLearningUpdateTopic, TopicKind::kLatched)),
        rec_r_(d_.part.reader<msg::TrialRecordPubSubType>(dds::kTrialRecordTopic, TopicKind::kTrialData)),
        peers_(d_.part, run_, cfg_.dds.stall_timeout_s, cfg_.dds.controller_resume_s),
        events_(d_.part, "supervisor"),
        rec_census_(dds::kTrialRecordTopic, "controller", cfg_.dds.foreign_writers),
        foreign_(d_.part, "supervisor"),
        foreign_r_(d_.part.reader<msg::ForeignWriterPubSubType>(dds::kForeignWriterTopic, TopicKind::kLatched)) {}
  Outcome run();
  std::uint64_t dropped() const { return dropped_; }
  // Its last word, for the launcher's verdict (the servo nodes wait for its updates, not
  // its status): NODE_FAILED, waiting for the peer it gave up on (the plant that stopped),
  // so the verdict follows the chain to that peer, whichever of them exited first.
  void leave_failure_status(const std::string& why) {
    if (!peers_.blamed().empty()) d_.status.waiting(peers_.blamed().c_str());
    foreign_.flush();
    d_.status.publish_failure(run_, why);
  }

 private:
  void start_run();
  Outcome learn_and_publish(const roles::TrialData& from);
  Outcome record_trials();
  void finish();
  // Foreign writers on the trial records, told as they appear; under dds.foreign_writers:
  // fail, why the run must stop ("" : go on).
  std::string foreign_writers(int trial) {
    census_matched(rec_census_, rec_r_, trial, peers_);
    const std::string why = foreign_.report(run_, rec_census_);
    return why.empty() ? "" : "the supervisor " + why;
  }
  // What every node saw of the domain (their ForeignWriter samples, their dropped counts),
  // for summary.json and the report.
  supervisor::DomainHealth domain_health();

  const NodeOptions& opt_;
  const config::ExperimentConfig& cfg_;
  const std::atomic<bool>& stop_;
  const Clock::time_point t_start_;
  SupervisorObserver observer_;
  supervisor::Experiment exp_;
  supervisor::SupervisorJournal journal_;
  const std::uint64_t run_;
  supervisor::JournalReplay replayed_;  // built before the participant: a resumed supervisor joins ready
  NodeDomain d_;
  dds::Writer<msg::RunControl> rc_w_;
  dds::Writer<msg::LearningUpdate> upd_w_;
  dds::Reader<msg::TrialRecord> rec_r_;
  PeerWatch peers_;
  EventPublisher events_;
  WriterCensus rec_census_;
  ForeignReports foreign_;
  dds::Reader<msg::ForeignWriter> foreign_r_;
  std::map<std::string, supervisor::ForeignWriterSeen> foreign_seen_;  // by node, topic and writer
  std::unique_ptr<Every> heartbeat_;  // last: stopped before the members above go
  std::uint64_t dropped_ = 0;
  msg::RunControl rc_;
  msg::LearningUpdate um_;
  std::string last_why_;  // a reason is reported once, not every trial
};

void SupervisorNode::start_run() {
  rc_.run_id(run_);
  rc_.command(msg::RUN_START);
  rc_.trials(static_cast<uint32_t>(cfg_.trials));
  rc_.samples_per_trial(static_cast<uint32_t>(cfg_.samples_per_trial()));
  rc_.config_digest(std::to_string(cfg_.digest));
  rc_.protocol_version(msg::NODE_PROTOCOL_VERSION);
  rc_.axes(static_cast<uint32_t>(cfg_.axes()));
  rc_.sample_time_s(cfg_.sample_time_s);
  rc_w_.write(rc_);
  to_message(replayed_.latest, run_, um_);  // the initial update, or the last one learned before a restart
  upd_w_.write(um_);
  d_.status.publish(run_, msg::NODE_RUNNING, replayed_.last_recorded, journal_.resumed() ? "resumed" : "");
  observer_.connect(&events_, run_);  // from here on, guard events go out as samples
  // Its heartbeat, also while it learns: the others tell a supervisor that is slow to
  // answer from one that is gone.
  heartbeat_ = heartbeat(d_.status, cfg_);
}

Outcome SupervisorNode::learn_and_publish(const roles::TrialData& from) {
  if (cfg_.supervisor.artificial_delay_s > 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(cfg_.supervisor.artificial_delay_s));
  }
  std::string why;
  auto u = exp_.learn(from, from.trial + 1, &why);  // a guard event goes out through observer_
  if (!u) {
    // Never leave the loop without an update for the next trial: the last good one again.
    if (why != last_why_) {
      log::warn("trial {} not learned from ({}); the last good update stays", from.trial, why);
    }
    last_why_ = why;
    u = exp_.last_good_update(from.trial + 1);
  }
  to_message(*u, run_, um_);
  if (!upd_w_.write_within(um_, cfg_.dds.trial_timeout_s)) return Outcome::failed("cannot publish the learning update");
  log::debug("the update for trial {} published (learned from trial {})", from.trial + 1, from.trial);
  journal_.learned(from.trial, exp_.law_state());
  return {};
}

// A record is the next one (lockstep), or any newer one (real time); older ones are the
// durable history a restarted supervisor receives again: already journaled.
Outcome SupervisorNode::record_trials() {
  const bool realtime = cfg_.timing == config::TimingMode::kRealtime;
  const auto n = static_cast<std::size_t>(cfg_.samples_per_trial());
  int& last_recorded = replayed_.last_recorded;
  auto record_ok = [&](const msg::TrialRecord& s) {
    return s.run_id() == run_ &&
           (static_cast<int>(s.trial()) == last_recorded + 1 || (realtime && static_cast<int>(s.trial()) > last_recorded));
  };
  auto already_have = [&](const msg::TrialRecord& s) {
    return s.run_id() == run_ && static_cast<int>(s.trial()) <= last_recorded;
  };
  // The controller's (a resumed one too, by its status), or foreign: dropped.
  auto from_controller = [&] {
    return admit_by_status(rec_census_, rec_r_.last_sender(), last_recorded + 1, peers_, stop_);
  };
  const std::function<std::string()> watchdog = [&] {
    if (std::string why = foreign_writers(last_recorded + 1); !why.empty()) {
      d_.status.waiting("");  // its own finding: no one else to blame
      return why;
    }
    return peers_.check();
  };
  msg::TrialRecord rec;
  roles::TrialData d, newest;
  while (last_recorded < cfg_.trials) {
    d_.status.waiting("controller");
    if (auto o = wait_for(
            rec_r_, rec,
            [&](const msg::TrialRecord& s) {
              if (!from_controller()) return Sample::kDrop;
              if (already_have(s)) return Sample::kSkip;
              // Malformed (wrong length, non-finite): dropped and counted, never learned from.
              return record_ok(s) && checks::to_trial(s, n, cfg_.axes(), d) ? Sample::kUse : Sample::kDrop;
            },
            cfg_.dds.trial_timeout_s, stop_, "trial record " + std::to_string(last_recorded + 1) + " from the controller",
            dropped_, watchdog);
        !o.ok()) {
      return o;
    }
    bool have_newest = false;
    bool first = true;  // the record wait_for took: its sender is judged
    do {  // real time: drain every record that has queued up, learn from the newest
      if (!first && !from_controller()) {
        ++dropped_;
        continue;
      }
      first = false;
      if (already_have(rec)) continue;
      if (!record_ok(rec) || !checks::to_trial(rec, n, cfg_.axes(), d)) {
        ++dropped_;
        continue;
      }
      journal_.record(d);
      const auto fig = exp_.record(d);
      last_recorded = d.trial;
      newest = d;
      have_newest = true;
      // The trial's figures: iterum run's progress line shows them.
      d_.status.update([&](msg::NodeStatus& st) {
        st.e_max(fig.metrics.e_max);
        st.e_rms(fig.metrics.e_rms);
        st.held_actuations(static_cast<unsigned long long>(fig.held_actuations));  // the trial's (real time)
        st.dropped(dropped_);
      });
      d_.status.publish(run_, msg::NODE_RUNNING, last_recorded, "");
    } while (realtime && rec_r_.take(rec));
    d_.status.waiting("");  // learning
    if (have_newest && last_recorded < cfg_.trials) {
      if (auto o = learn_and_publish(newest); !o.ok()) return o;
    }
  }
  return {};
}

supervisor::DomainHealth SupervisorNode::domain_health() {
  supervisor::DomainHealth h;
  h.policy = config::foreign_writer_policy_name(cfg_.dds.foreign_writers);
  h.dropped_warn = cfg_.dds.dropped_samples_warn;
  const auto seen = [&](const std::string& node, const std::string& topic, const std::string& writer,
                        const std::string& expected, int first_trial, std::uint64_t samples) {
    auto& f = foreign_seen_[node + " " + topic + " " + writer];
    f.node = node;
    f.topic = topic;
    f.writer = writer;
    f.expected = expected;
    f.first_trial = first_trial;
    f.samples = std::max(f.samples, samples);  // each report counts so far
  };
  foreign_writers(replayed_.last_recorded);  // its own last sightings, told
  for (const auto& s : rec_census_.sightings()) {
    seen("supervisor", rec_census_.topic(), dds::peer_text(s.participant), rec_census_.expected_role(), s.first_trial,
         s.samples);
  }
  msg::ForeignWriter f;
  // The other nodes' reports, and a replaced supervisor's; its own come back too, but its
  // census above is the word on them (a sighting withdrawn when the peer's status came late).
  const dds::PeerId me = d_.part.id();
  while (foreign_r_.take(f)) {
    if (f.run_id() == run_ && foreign_r_.last_sender() != me) {
      seen(f.role(), f.topic(), f.writer(), f.expected(), static_cast<int>(f.first_trial()), f.samples());
    }
  }
  for (const auto& [key, f] : foreign_seen_) h.foreign_writers.push_back(f);
  h.dropped = peers_.dropped();
  h.dropped["supervisor"] = dropped_;
  return h;
}

void SupervisorNode::finish() {
  foreign_.final_counts(run_, rec_census_);
  foreign_.flush();
  heartbeat_.reset();
  d_.status.waiting("");
  rc_.command(msg::RUN_STOP);
  rc_w_.write(rc_);
  upd_w_.wait_acked(2.0);
  rc_w_.wait_acked(2.0);
  d_.status.publish(run_, msg::NODE_DONE, cfg_.trials, "");
  events_.flush();
  d_.status.flush();
}

Outcome SupervisorNode::run() {
  start_run();
  // A learning step the previous supervisor died in the middle of.
  if (replayed_.learn_pending && replayed_.last_recorded < cfg_.trials) {
    if (auto o = learn_and_publish(replayed_.records.at(replayed_.last_recorded)); !o.ok()) return o;
  }
  replayed_.records.clear();
  Finish summary{exp_, t_start_};  // written when this returns, however it does
  const Outcome o = record_trials();
  exp_.set_domain_health(domain_health());
  switch (o.kind()) {
    case Outcome::Kind::kOk: summary.status = "complete"; break;
    case Outcome::Kind::kFailed: summary.status = "failed: " + o.why(); break;
    case Outcome::Kind::kInterrupted: summary.status = "interrupted"; break;
  }
  if (o.ok()) finish();
  return o;
}

}  // namespace

int run_supervisor_node(const NodeOptions& opt) { return run_node<SupervisorNode>(opt); }

}  // namespace iterum::nodes
