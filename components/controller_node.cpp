// The controller node: computes u_k from y_k; at each trial boundary publishes the
// trial's record and applies the learning update for the next trial (lockstep: waits for
// it; real time: takes the newest that has arrived, and answers the next trial meanwhile).
// Phases: join the run and match the plant and the supervisor; find where the run stands
// (a replacement controller replays its journal); take the first update and reach the
// plant; run the trials; finish.
#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <optional>

#include "components/controller_servo.hpp"
#include "components/foreign_reports.hpp"
#include "components/messages.hpp"
#include "components/node_support.hpp"
#include "components/plant_parts.hpp"
#include "components/realtime.hpp"
#include "components/sample_checks.hpp"
#include "core/roles.hpp"
#include "supervisor/journal.hpp"

namespace iterum::nodes {
namespace {
using dds::TopicKind;

// Real time, several plant nodes: their clocks start this long after the controller says
// when (NodeStatus.clock_start_ns), for the status to reach them all first.
constexpr unsigned long long kCommonStartLeadNs = 500'000'000ULL;

class ControllerNode {
 public:
  explicit ControllerNode(const NodeOptions& opt)
      : opt_(opt),
        cfg_(*opt.config),
        stop_(*opt.stop),
        realtime_(cfg_.timing == config::TimingMode::kRealtime),
        prepared_((prepare_realtime_process(cfg_), true)),
        d_(cfg_, "controller"),
        meas_r_(measurement_reader(d_.part, cfg_)),
        act_w_(d_.part.writer<msg::ActuationPubSubType>(dds::kActuationTopic, TopicKind::kServo)),
        rec_w_(d_.part.writer<msg::TrialRecordPubSubType>(dds::kTrialRecordTopic, TopicKind::kTrialData)),
        upd_r_(d_.part.reader<msg::LearningUpdatePubSubType>(dds::kLearningUpdateTopic, TopicKind::kLatched)),
        rc_r_(d_.part.reader<msg::RunControlPubSubType>(dds::kRunControlTopic, TopicKind::kLatched)),
        meas_census_(dds::kMeasurementTopic, "plant", cfg_.dds.foreign_writers),
        upd_census_(dds::kLearningUpdateTopic, "supervisor", cfg_.dds.foreign_writers),
        foreign_(d_.part, "controller"),
        events_(d_.part, "controller"),
        heartbeat_(heartbeat(d_.status, cfg_)) {}
  Outcome run();
  std::uint64_t dropped() const { return dropped_; }
  void leave_failure_status(const std::string& why) {
    foreign_.flush();  // what it saw reaches iterum run and the supervisor before it goes
    d_.status.publish_failure(run_, why);
  }

 private:
  Outcome join_and_match();
  Outcome find_first_trial();
  Outcome replay_journal(roles::ControllerRole& ctl);
  Outcome first_update();
  Outcome reach_plant();
  // The two timing modes' loops over the trials (see their comments).
  Outcome run_lockstep_trials(roles::ControllerRole& ctl, ControllerServo& servo);
  Outcome run_realtime_trials(roles::ControllerRole& ctl, ControllerServo& servo);
  // What the record says besides the controller's samples.
  struct TrialFacts {
    uint32_t held;
    roles::LimitCounts limits;
    double wall_time_s;
  };
  Outcome publish_record(int trial, roles::TrialData& d, const roles::LearningUpdate& applied, const TrialFacts& facts);
  Outcome finish(ControllerServo& servo);
  void arm(int trial, roles::ControllerRole& ctl, ControllerServo& servo);
  Outcome serve(int trial, ControllerServo& servo, TrialFacts& facts);  // until its last step
  Outcome await_update(int trial);                                      // lockstep's barrier
  bool update_ok(const msg::LearningUpdate& s, uint32_t min_trial) const {
    return checks::valid_update(s, run_, min_trial, static_cast<std::size_t>(cfg_.samples_per_trial()), cfg_.axes());
  }
  // The update just taken came from the supervisor (a restarted one too, by its status).
  bool from_supervisor(int trial) { return admit_by_status(upd_census_, upd_r_.last_sender(), trial, *peers_, stop_); }
  // Foreign writers on the topics it reads, told as they appear; under
  // dds.foreign_writers: fail, why the controller must stop ("" : go on). The node's thread.
  std::string foreign_writers(int trial) {
    census_matched(meas_census_, meas_r_, trial, *peers_);
    census_matched(upd_census_, upd_r_, trial, *peers_);
    std::string why = foreign_.report(run_, meas_census_);
    const std::string upd_why = foreign_.report(run_, upd_census_);
    return why.empty() ? upd_why : why;
  }

  const NodeOptions& opt_;
  const config::ExperimentConfig& cfg_;
  const std::atomic<bool>& stop_;
  const bool realtime_;
  Clock::time_point trial_start_{};  // of the trial armed last
  Clock::time_point common_start_{};  // real time, several plant nodes: when their clocks start
  bool prepared_;
  NodeDomain d_;
  dds::Reader<msg::Measurement> meas_r_;
  dds::Writer<msg::Actuation> act_w_;
  dds::Writer<msg::TrialRecord> rec_w_;
  dds::Reader<msg::LearningUpdate> upd_r_;
  dds::Reader<msg::RunControl> rc_r_;
  WriterCensus meas_census_, upd_census_;
  ForeignReports foreign_;
  EventPublisher events_;
  std::uint64_t run_ = 0, dropped_ = 0, other_status_ = 0;
  int first_trial_ = 1;
  int trial_now_ = 0;  // as the plant's: alive while blocked
  std::optional<supervisor::ControllerJournal> journal_;
  std::optional<PeerStatuses> peers_;  // the supervisor's heartbeats, for a barrier that times out
  msg::LearningUpdate um_;
  roles::LearningUpdate update_;  // to apply in the next trial armed
  msg::TrialRecord rec_;
  std::unique_ptr<Every> heartbeat_;  // last: its thread stops before the members above go
};

Outcome ControllerNode::join_and_match() {
  d_.status.waiting("supervisor");  // its run start, its status, the first update
  d_.status.publish(opt_.run_id, msg::NODE_STARTING, 0, "");
  msg::RunControl rc;
  if (auto o = join_run(rc_r_, opt_, dropped_, rc); !o.ok()) return o;
  run_ = rc.run_id();
  peers_.emplace(d_.part, run_);
  return require_matched([&] { return act_w_.matched() > 0 && meas_r_.matched() > 0 && rec_w_.matched() > 0; }, cfg_,
                         stop_, "the plant and the supervisor");
}

// Where the run stands: the supervisor's status carries the last trial it recorded. A
// fresh run starts at trial 1; a controller started again after one died resumes after
// the last trial the supervisor holds (dds.controller_resume_s), replaying its journal.
Outcome ControllerNode::find_first_trial() {
  auto sup_r = d_.part.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, TopicKind::kLatched);
  msg::NodeStatus sup;
  if (auto o = wait_for(sup_r, sup, [&](const msg::NodeStatus& s) { return is_running(s, "supervisor", run_); },
                        cfg_.dds.trial_timeout_s, stop_, "the supervisor's status", other_status_);
      !o.ok()) {
    return o;
  }
  upd_census_.expect(sup_r.last_sender());
  int last_recorded = static_cast<int>(sup.trial());
  // The newest: the durable history holds a few, arriving one after the other. Bounded:
  // the reader also hears every other node's status, so it may never fall quiet.
  const auto settled = Clock::now() + std::chrono::milliseconds(200);
  do {
    while (sup_r.take(sup)) {
      if (is_running(sup, "supervisor", run_)) last_recorded = std::max(last_recorded, static_cast<int>(sup.trial()));
    }
  } while (Clock::now() < settled && sup_r.wait(0.05));
  first_trial_ = last_recorded + 1;
  if (!opt_.out_dir.empty()) journal_.emplace(opt_.out_dir + "/state/controller", run_);
  if (first_trial_ > cfg_.trials) return Outcome::failed("the run is complete: nothing to resume");
  return {};
}

Outcome ControllerNode::replay_journal(roles::ControllerRole& ctl) {
  if (first_trial_ == 1) return {};
  if (!journal_) {
    return Outcome::failed("cannot resume the run at trial " + std::to_string(first_trial_) +
                           ": no controller journal (give the results directory, --out)");
  }
  const int n = ctl.samples_per_trial();
  const int axes = ctl.axes();
  roles::LearningUpdate applied;
  Eigen::VectorXd y;  // the axes one after another, as the record's
  std::vector<double> yk(static_cast<std::size_t>(axes)), unknown(static_cast<std::size_t>(axes), 0.0), u(yk.size());
  for (int i = 1; i < first_trial_; ++i) {
    try {
      journal_->load(i, applied, y);
    } catch (const supervisor::JournalError& e) {
      return Outcome::failed(std::string("cannot resume the run: ") + e.what());
    }
    if (y.size() != static_cast<Eigen::Index>(n) * axes || !roles::update_fits(applied, n, axes)) {
      return Outcome::failed("cannot resume the run: " + journal_->dir() + " holds trials of another length");
    }
    ctl.begin_trial(i, applied);
    // Only the online learners' state matters here: the replayed records are not published.
    for (int k = 0; k < n; ++k) {
      for (int a = 0; a < axes; ++a) yk[static_cast<std::size_t>(a)] = y[static_cast<Eigen::Index>(a) * n + k];
      ctl.step(k, yk.data(), unknown.data(), u.data());
    }
  }
  log::info("resuming run {} at trial {} (replayed trials 1-{} from {})", run_, first_trial_, first_trial_ - 1,
            journal_->dir());
  return {};
}

// The first trial waits for its update in both timings (lockstep: exactly its own; real
// time: the newest there is).
Outcome ControllerNode::first_update() {
  const auto first = static_cast<uint32_t>(first_trial_);
  if (auto o = wait_for(
          upd_r_, um_,
          [&](const msg::LearningUpdate& s) {
            return from_supervisor(first_trial_) && update_ok(s, 1) &&
                   (realtime_ ? s.apply_to_trial() <= first : s.apply_to_trial() == first);
          },
          cfg_.dds.trial_timeout_s, stop_, "learning update for trial " + std::to_string(first_trial_) + " from the supervisor",
          dropped_);
      !o.ok()) {
    return o;
  }
  update_ = to_update(um_);
  while (realtime_ && upd_r_.take(um_)) {
    if (!from_supervisor(first_trial_)) {
      ++dropped_;
    } else if (update_ok(um_, 1) && um_.apply_to_trial() <= first &&
               static_cast<int>(um_.apply_to_trial()) > update_.apply_to_trial) {
      update_ = to_update(um_);
    }
  }
  return {};
}

// Actuations must reach the plant before it is told to start: act_w.matched() may count
// another participant's reader (a monitor, a probe), so wait for the plant's own, named
// by the participant its status comes from (with a node per axis: each of them). Then
// running (the plant's first measurement waits for this; the servo callback is attached):
// the status' trial tells the plant where to start; in real time, with several plant
// nodes, its clock_start_ns when (docs/PLANT-PROTOCOL.md, "A node per axis").
Outcome ControllerNode::reach_plant() {
  d_.status.waiting("plant");  // its status, then its measurements
  std::map<std::string, dds::PeerId> plant_nodes;  // by role: "plant", or "plant-y1", "plant-y2", ...
  if (cfg_.dds.plant_nodes == config::PlantNodes::kPerAxis) {
    for (int a = 0; a < cfg_.axes(); ++a) plant_nodes[components::plant_axis_role(cfg_.axis(a).axis_name)] = {};
  } else {
    plant_nodes["plant"] = {};
  }
  std::size_t heard = 0;
  // A reader of its own: the status topic's durable history gives it each plant node's latest.
  auto plant_r = d_.part.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, TopicKind::kLatched);
  msg::NodeStatus plant_status;
  if (auto o = wait_for(
          plant_r, plant_status,
          [&](const msg::NodeStatus& s) {
            const auto it = plant_nodes.find(s.role());
            if (it == plant_nodes.end() || (s.run_id() != run_ && s.run_id() != opt_.run_id)) return Sample::kDrop;
            if (it->second == dds::PeerId{}) ++heard;
            it->second = plant_r.last_sender();
            return heard == plant_nodes.size() ? Sample::kUse : Sample::kSkip;
          },
          cfg_.dds.trial_timeout_s, stop_,
          [&] {
            std::string missing;
            for (const auto& [role, id] : plant_nodes) {
              if (id == dds::PeerId{}) missing += (missing.empty() ? "" : ", ") + role;
            }
            return plant_nodes.size() == 1 ? std::string("the plant's status") : "the status of " + missing;
          },
          other_status_,
          [&] {
            d_.status.tick(0, 0, dropped_);
            return std::string();
          });
      !o.ok()) {
    return o;
  }
  for (const auto& [role, node] : plant_nodes) {
    const std::string what = plant_nodes.size() == 1 ? "the plant's actuation reader" : "the actuation reader of " + role;
    if (auto o = require_matched([&, id = node] { return act_w_.matched_with(id); }, cfg_, stop_, what); !o.ok()) return o;
    meas_census_.expect(node);  // before it is told to start: its first measurement counts
  }
  if (realtime_ && plant_nodes.size() > 1) {
    // Far enough ahead for this status to reach every plant node first.
    timespec now{};
    ::clock_gettime(CLOCK_REALTIME, &now);
    const auto start_ns = static_cast<unsigned long long>(now.tv_sec) * 1'000'000'000ULL +
                          static_cast<unsigned long long>(now.tv_nsec) + kCommonStartLeadNs;
    d_.status.update([&](msg::NodeStatus& st) { st.clock_start_ns(start_ns); });
    common_start_ = Clock::now() + std::chrono::nanoseconds(kCommonStartLeadNs);
  }
  d_.status.publish(run_, msg::NODE_RUNNING, first_trial_, first_trial_ > 1 ? "resumed" : "");
  return {};
}

Outcome ControllerNode::run() {
  if (auto o = join_and_match(); !o.ok()) return o;
  roles::ControllerRole ctl(cfg_);
  if (auto o = find_first_trial(); !o.ok()) return o;
  if (auto o = replay_journal(ctl); !o.ok()) return o;
  if (auto o = first_update(); !o.ok()) return o;
  ControllerServo servo(d_.part, cfg_, run_, ctl, meas_r_, act_w_, first_trial_ - 1, meas_census_);
  std::optional<realtime::CpuWakeGuard> awake;  // see the plant's
  if (realtime_ && cfg_.realtime.keep_cpus_awake) {
    awake.emplace();
    log::info("{}", awake->description());
  }
  if (auto o = reach_plant(); !o.ok()) return o;
  if (realtime_) {
    log::info("records and journal off the servo path: {}", realtime::leave_servo_path(cfg_.realtime.fifo_priority));
  }
  const auto o = realtime_ ? run_realtime_trials(ctl, servo) : run_lockstep_trials(ctl, servo);
  if (!o.ok()) return o;
  return finish(servo);
}

void ControllerNode::arm(int trial, roles::ControllerRole& ctl, ControllerServo& servo) {
  ctl.begin_trial(trial, update_);
  trial_now_ = trial;
  trial_start_ = std::max(Clock::now(), common_start_);  // a trial's wall time runs from its first sample
  servo.arm(trial);
}

Outcome ControllerNode::serve(int trial, ControllerServo& servo, TrialFacts& facts) {
  // A controller replacing a dead one (any may be, with controller_resume_s) gets its
  // first measurement once the plant has seen the dead one's reader go.
  const auto allowed_s = [&](int k) {
    return cfg_.dds.stall_timeout_s + (trial == first_trial_ && k == 0 ? cfg_.dds.controller_resume_s : 0.0);
  };
  const auto beat = [&](int k, std::uint64_t servo_dropped) {
    d_.status.tick(trial, k, dropped_ + servo_dropped);
    if (const std::string why = foreign_writers(trial); !why.empty()) servo.fail(why);
  };
  if (auto o = servo.watch(trial, beat, allowed_s, stop_); !o.ok()) return o;
  facts = TrialFacts{servo.held(), servo.limits(), seconds_since(trial_start_)};
  return {};
}

// The barrier: the status says the controller waits for the supervisor, so the plant, late
// to get its next actuation, holds on as long as the controller does (trial_timeout_s):
// the supervisor may be being restarted.
Outcome ControllerNode::await_update(int trial) {
  const auto next = static_cast<uint32_t>(trial + 1);
  const std::function<std::string()> alive = [&] {
    d_.status.tick(trial_now_, 0, dropped_);
    return foreign_writers(trial);
  };
  d_.status.waiting("supervisor");
  if (auto o = wait_for(upd_r_, um_,
                        [&](const msg::LearningUpdate& s) {
                          return from_supervisor(trial) && update_ok(s, next) && s.apply_to_trial() == next;
                        },
                        cfg_.dds.trial_timeout_s, stop_, "learning update for trial " + std::to_string(next), dropped_,
                        alive);
      !o.ok()) {
    if (o.kind() != Outcome::Kind::kFailed) return o;
    return Outcome::failed(o.why() + " (" + peers_->poll().describe("supervisor", Clock::now()) + ")");
  }
  d_.status.waiting("plant");
  update_ = to_update(um_);
  return {};
}

// Lockstep: trial i+1 starts, at a barrier, with the update learned from trial i.
Outcome ControllerNode::run_lockstep_trials(roles::ControllerRole& ctl, ControllerServo& servo) {
  for (int trial = first_trial_; trial <= cfg_.trials; ++trial) {
    arm(trial, ctl, servo);
    TrialFacts facts{};
    if (auto o = serve(trial, servo, facts); !o.ok()) return o;
    // The barrier begins here, not at the wait for the update: journaling and publishing the
    // record took 2.3 s under load (fault_matrix, load 12) while the status still said "waits
    // for the plant", and the plant, already in the next trial, presumed this controller dead.
    d_.status.waiting("supervisor");
    if (auto o = publish_record(trial, ctl.record(), update_, facts); !o.ok()) return o;
    if (trial == cfg_.trials) break;
    if (auto o = await_update(trial); !o.ok()) return o;
  }
  return {};
}

// Real time: the next trial is armed as soon as one ends, with the newest update that has
// arrived (never waiting), and this thread journals and publishes the finished one
// (`finished`, handed out by take_record: no copy) while the callback answers the next,
// below the callback's priority: the boundary costs the servo no step.
Outcome ControllerNode::run_realtime_trials(roles::ControllerRole& ctl, ControllerServo& servo) {
  roles::TrialData finished = ctl.record();  // sized once, here
  roles::LearningUpdate applied;             // the update the finished trial ran with, once replaced
  arm(first_trial_, ctl, servo);
  for (int trial = first_trial_; trial <= cfg_.trials; ++trial) {
    TrialFacts facts{};
    if (auto o = serve(trial, servo, facts); !o.ok()) return o;
    if (trial == cfg_.trials) return publish_record(trial, ctl.record(), update_, facts);
    ctl.take_record(finished);
    // Newest by the trial it is for: the guard's fallback (an older update re-issued for a
    // later trial) replaces the update it condemned.
    bool newer = false;  // an update newer than the finished trial's arrived
    while (upd_r_.take(um_)) {
      if (!from_supervisor(trial)) {
        ++dropped_;
      } else if (update_ok(um_, 1) && static_cast<int>(um_.apply_to_trial()) > update_.apply_to_trial) {
        if (!newer) std::swap(applied, update_);  // `applied`: the finished trial's
        newer = true;
        update_ = to_update(um_);
      } else if (!update_ok(um_, 1)) {
        ++dropped_;
      }
    }
    arm(trial + 1, ctl, servo);
    if (auto o = publish_record(trial, finished, newer ? applied : update_, facts); !o.ok()) return o;
  }
  return {};
}

// Journaled before the record goes out: whatever the supervisor holds, a restarted
// controller can replay.
Outcome ControllerNode::publish_record(int trial, roles::TrialData& d, const roles::LearningUpdate& applied,
                                       const TrialFacts& facts) {
  if (journal_) {
    try {
      journal_->completed(trial, applied, d.position_m);
    } catch (const std::exception& e) {
      return Outcome::failed(std::string("cannot journal trial ") + std::to_string(trial) + ": " + e.what());
    }
  }
  d.wall_time_s = facts.wall_time_s;
  d.held_actuations = static_cast<int>(facts.held);
  d.limits = facts.limits;
  to_message(d, run_, rec_);
  if (!rec_w_.write_within(rec_, cfg_.dds.trial_timeout_s)) return Outcome::failed("cannot publish the trial record");
  return {};
}

Outcome ControllerNode::finish(ControllerServo& servo) {
  rec_w_.wait_acked(cfg_.dds.trial_timeout_s);
  act_w_.wait_acked(2.0);
  dropped_ += servo.dropped();
  if (const std::string why = foreign_writers(cfg_.trials); !why.empty()) return Outcome::failed(why);
  foreign_.final_counts(run_, meas_census_);
  foreign_.final_counts(run_, upd_census_);
  foreign_.flush();
  if (servo.plant_nodes() > 1) {
    const std::string line = axis_skew_text(servo.skew(), servo.plant_nodes());
    log::info("{}", line);
    events_.publish(run_, cfg_.trials, msg::EVENT_LOOP_SUMMARY, "iterum controller: " + line);
    events_.flush();
  }
  d_.status.update([&](msg::NodeStatus& st) { st.dropped(dropped_); });
  d_.status.waiting("");
  d_.status.publish(run_, msg::NODE_DONE, cfg_.trials, "");
  d_.status.flush();
  return {};
}

}  // namespace

int run_controller_node(const NodeOptions& opt) { return run_node<ControllerNode>(opt); }

}  // namespace iterum::nodes
