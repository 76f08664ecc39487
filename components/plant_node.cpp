// The plant node: in lockstep, steps when the actuation of the previous step arrives; in
// real time, steps on the wall clock and holds the last input when an actuation is late.
// Phases: join the run and match the controller; run the trials (a controller that stops
// answering: safe state, and, with dds.controller_resume_s, wait for one to resume); finish.
#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>

#include "components/actuation_latch.hpp"
#include "components/foreign_reports.hpp"
#include "components/messages.hpp"
#include "components/node_support.hpp"
#include "components/plant_parts.hpp"
#include "components/realtime.hpp"
#include "components/sample_checks.hpp"
#include "core/roles.hpp"

namespace iterum::nodes {
namespace {
using dds::TopicKind;

// How a trial of the plant ended.
struct TrialEnd {
  Outcome outcome;              // not ok: the node stops
  std::string controller_lost;  // (outcome ok) the controller stopped answering: why
  static TrialEnd lost(std::string why) {
    TrialEnd e;
    e.controller_lost = std::move(why);
    return e;
  }
};

// What both loops of the plant use.
struct PlantIo {
  const config::ExperimentConfig& cfg;
  const std::atomic<bool>& stop;
  std::uint64_t run;
  roles::PlantRole& plant;
  dds::Writer<msg::Measurement>& meas_w;
  dds::Reader<msg::Actuation>& act_r;
  StatusPublisher& status;
  components::LoopStats& loop;  // measurement written -> its actuation taken
  std::uint64_t& dropped;
  PeerStatuses& peers;  // the controller's heartbeats: silent, or waiting for the supervisor?
  WriterCensus& act_census;  // the actuations' writers: the controller's only
  // From a thread off the servo path, now and then: foreign writers told; under
  // dds.foreign_writers: fail, why the plant must stop ("" : go on).
  std::function<std::string()> foreign_writers;
  msg::Measurement m{};
  // What the plant applied over the last period, per axis (Measurement.applied_input).
  std::vector<double> applied;
  // Every axis' output (a node of one axis publishes its own of them).
  std::vector<double> output;
  // The axes this node publishes: first .. first + len - 1 (a node per axis: its own; the
  // whole drive is simulated all the same, its axes being coupled).
  std::size_t first = 0, len = 0;
  // Sized once: the servo path then assigns in place. axis: this node's (-1: every axis).
  void size_buffers(int axis) {
    const auto axes = static_cast<std::size_t>(plant.axes());
    first = axis < 0 ? 0 : static_cast<std::size_t>(axis);
    len = axis < 0 ? axes : 1;
    m.first_axis(static_cast<uint32_t>(first));
    m.output().assign(len, 0.0);
    m.applied_input().assign(len, 0.0);
    applied.assign(axes, 0.0);
    output.assign(axes, 0.0);
  }
  // Step k's measurement into m (the sensor's reading: one noise draw), in both timings.
  void measure(int trial, int k, int held) {
    m.run_id(run);
    m.trial(static_cast<uint32_t>(trial));
    m.step(static_cast<uint32_t>(k));
    plant.measure(output.data());  // every axis: one draw of every sensor, as in one node
    const auto from = static_cast<std::ptrdiff_t>(first), to = static_cast<std::ptrdiff_t>(first + len);
    std::copy(output.begin() + from, output.begin() + to, m.output().begin());
    if (k == 0) std::fill(applied.begin(), applied.end(), 0.0);  // nothing applied yet in this trial
    std::copy(applied.begin() + from, applied.begin() + to, m.applied_input().begin());
    m.held_actuations(static_cast<uint32_t>(held));
    m.saturated(static_cast<uint32_t>(plant.limit_counts().saturated));
    m.end_stop(static_cast<uint32_t>(plant.limit_counts().end_stop));
  }
  std::string unacknowledged() const {
    return "cannot publish a measurement: the controller acknowledged nothing for " +
           std::to_string(cfg.dds.stall_timeout_s) + " s";
  }
};

// Lockstep: the plant steps in its actuation reader's callback, on Fast DDS' receive
// thread: step k's actuation is applied and step k+1's measurement written there, so no
// sample waits for another thread on either side (BENCHMARKS.md section 6,
// listener_both). The node's thread starts each trial and watches it. Everything here,
// and the plant while a trial runs, is guarded by m_; only the callback takes from the
// reader while a trial runs.
class LockstepPlantLoop {
 public:
  LockstepPlantLoop(dds::Participant& part, PlantIo& io, int& step_now)
      : io_(io), step_now_(step_now), n_(io.cfg.samples_per_trial()) {
    listening_ = part.listen(io.act_r, [this] { on_actuation(); });
  }
  TrialEnd run_trial(int trial) {
    {
      std::lock_guard<std::mutex> lock(m_);
      trial_ = trial;
      active_ = true;
      watch_.arm();
      send_step(0);
    }
    // A controller that answers nothing for stall_timeout_s is presumed dead: the axis
    // does not move on without it. Unless its heartbeats say it waits for the supervisor
    // (lockstep's barrier): then it is late for the supervisor's sake, which may be
    // restarting; the plant waits as the controller does (trial_timeout_s), holding still.
    const double stall_s = io_.cfg.dds.stall_timeout_s;
    const auto controller_busy_at = [&] { return io_.peers.poll().waiting_elsewhere_at("controller", "plant"); };
    const Outcome watched = watch_trial(
        watch_,
        [&](int k) {
          step_now_ = k;
          io_.status.tick(trial, k, io_.dropped + dropped_);
          if (const std::string why = io_.foreign_writers(); !why.empty()) {
            std::lock_guard<std::mutex> lock(m_);
            if (failure_.empty()) failure_ = why;
            active_ = false;
            watch_.finish();
          }
        },
        [&](int) { return stall_s; },
        [&] {
          std::lock_guard<std::mutex> lock(m_);
          active_ = false;
        },
        [&](int k) {
          return Outcome::failed("no actuation from the controller (trial " + std::to_string(trial) + ", step " +
                                 std::to_string(k) + ") within " + std::to_string(stall_s) + " s (" +
                                 io_.peers.poll().describe("controller", Clock::now()) + ")");
        },
        io_.stop, controller_busy_at, io_.cfg.dds.trial_timeout_s + stall_s);
    if (watched.kind() == Outcome::Kind::kFailed) return TrialEnd::lost(watched.why());
    if (!watched.ok()) return {watched, ""};
    std::lock_guard<std::mutex> lock(m_);
    if (!failure_.empty()) return {Outcome::failed(failure_), ""};
    return {};
  }
  void safe_state() {}  // the next trial starts from the state it is given
  void restart() {}
  std::uint64_t take_dropped() {
    std::lock_guard<std::mutex> lock(m_);
    const std::uint64_t d = dropped_;
    dropped_ = 0;
    return d;
  }

 private:
  void send_step(int k) {  // with m_ held
    io_.measure(trial_, k, 0);
    k_ = k;
    watch_.step.store(k, std::memory_order_relaxed);
    sent_ = Clock::now();
    if (!io_.meas_w.write_within(io_.m, io_.cfg.dds.stall_timeout_s)) {
      failure_ = io_.unacknowledged();
      active_ = false;
      watch_.finish();
    }
  }
  void on_actuation() {
    std::lock_guard<std::mutex> lock(m_);
    while (io_.act_r.take(a_)) {
      const auto& s = a_;
      if (!io_.act_census.admit(io_.act_r.last_sender(), trial_)) {
        ++dropped_;  // another participant's: never applied
        continue;
      }
      if (!active_ || s.run_id() != io_.run || s.trial() != static_cast<uint32_t>(trial_) ||
          s.step() != static_cast<uint32_t>(k_) || s.input().size() != io_.applied.size() ||
          !checks::all_finite(s.input())) {
        ++dropped_;
        continue;
      }
      io_.loop.record(1e6 * seconds_since(sent_));
      if (k_ + 1 < n_) {
        io_.plant.apply(s.input().data(), io_.applied.data());
        send_step(k_ + 1);
      } else {
        active_ = false;
        watch_.finish();
      }
    }
  }

  PlantIo& io_;
  int& step_now_;
  const int n_;
  std::mutex m_;
  TrialWatch watch_;
  bool active_ = false;
  int trial_ = 0, k_ = 0;
  std::string failure_;
  std::atomic<std::uint64_t> dropped_{0};  // also read by the beat, outside the lock
  Clock::time_point sent_{};
  msg::Actuation a_;
  dds::Listening listening_;  // last: stopped before the members above go
};

// Real time: this thread steps on its clock; the actuation is latched on arrival, in the
// reader's callback on Fast DDS' receive thread (BENCHMARKS.md section 7). Both threads
// may take from the reader and offer what they took. The heartbeat goes out from a thread
// of its own, below the servo path (a status write from the servo thread made one step in
// 1250 late); the servo thread only stores where it stands.
class RealtimePlantLoop {
 public:
  RealtimePlantLoop(dds::Participant& part, PlantIo& io)
      : io_(io),
        n_(io.cfg.samples_per_trial()),
        tick_(io.cfg.sample_time_s),
        // After this many consecutive late actuations the controller is presumed dead.
        max_consecutive_late_(std::max(1L, std::lround(io.cfg.dds.stall_timeout_s / io.cfg.sample_time_s))),
        latch_(static_cast<std::size_t>(io.plant.axes())) {
    heartbeat_.emplace(StatusPublisher::kStatusPeriod / 5, [this, first = true]() mutable {
      if (first) realtime::leave_servo_path(io_.cfg.realtime.fifo_priority);
      first = false;
      const long held = standing_.held.load(std::memory_order_relaxed);
      io_.status.update([&](msg::NodeStatus& st) { st.held_actuations(static_cast<unsigned long long>(held)); });
      io_.status.tick(standing_.trial.load(std::memory_order_relaxed), standing_.step.load(std::memory_order_relaxed),
                      standing_.dropped.load(std::memory_order_relaxed) + foreign_dropped_.load(std::memory_order_relaxed));
      if (const std::string why = io_.foreign_writers(); !why.empty() && !foreign_failed_.load()) {
        std::lock_guard<std::mutex> lock(foreign_m_);
        foreign_why_ = why;
        foreign_failed_.store(true);
      }
    });
    listening_ = part.listen(io.act_r, [this] {
      std::int64_t received_ns = 0;
      dds::PeerId sender{};
      while (io_.act_r.take(latched_a_, &received_ns, &sender)) consider(latched_a_, received_ns, sender);
    });
  }
  // at_ns: the controller's common start (NodeStatus.clock_start_ns; 0: none, now).
  void start(std::uint64_t at_ns) {
    if (at_ns == 0) return tick_.start();
    const double late_s = tick_.start_at_realtime_ns(static_cast<std::int64_t>(at_ns));
    log::info("clock started at the controller's common start time{}",
              late_s > io_.cfg.sample_time_s ? " (" + std::to_string(late_s * 1e3) + " ms late)" : std::string());
  }
  TrialEnd run_trial(int trial);
  void safe_state() { u_.fill(0.0); }  // zero input
  void restart() {
    tick_.start();  // a new start
    consecutive_late_ = 0;
  }
  void stop_heartbeat() { heartbeat_.reset(); }
  // Foreign actuations dropped (the loop's own count is io.dropped).
  std::uint64_t foreign_dropped() const { return foreign_dropped_.load(); }
  long total_held() const { return total_held_; }
  std::string held_summary() const {
    return held_summary_text(total_held_, static_cast<long>(n_) * io_.cfg.trials, held_after_late_start_,
                             worst_wake_late_s_);
  }

 private:
  void consider(const msg::Actuation& s, std::int64_t received_ns, const dds::PeerId& sender) {
    if (!io_.act_census.admit(sender, static_cast<int>(s.trial()))) {
      foreign_dropped_.fetch_add(1, std::memory_order_relaxed);  // another participant's: never latched
      return;
    }
    latch_.consider(s.run_id(), s.trial(), s.step(), s.input().data(), s.input().size(), received_ns);
  }
  struct Standing {
    std::atomic<int> trial{0}, step{0};
    std::atomic<std::uint64_t> dropped{0};
    std::atomic<long> held{0};
  };

  PlantIo& io_;
  const int n_;
  realtime::PeriodicClock tick_;
  const long max_consecutive_late_;
  components::ActuationLatch latch_;
  components::ActuationLatch::Values u_{};  // the input held, per axis
  long total_held_ = 0, consecutive_late_ = 0;
  // Misses after the plant's own thread started the step more than half a period late:
  // the simulator's scheduling, not the loop's round trip (BENCHMARKS.md section 7).
  long held_after_late_start_ = 0;
  double step_budget_s_ = 0.0;  // this step's measurement left this long before its deadline
  double worst_wake_late_s_ = 0.0;
  Standing standing_;
  std::atomic<std::uint64_t> foreign_dropped_{0};  // both threads may drop one
  std::atomic<bool> foreign_failed_{false};        // the heartbeat says so; the loop stops
  std::mutex foreign_m_;
  std::string foreign_why_;
  msg::Actuation latched_a_;  // the callback's sample (the loop thread takes into a_)
  msg::Actuation a_;
  std::optional<Every> heartbeat_;
  dds::Listening listening_;  // last: stopped before the members above go
};

TrialEnd RealtimePlantLoop::run_trial(int trial) {
  int held = 0;
  for (int k = 0; k < n_; ++k) {
    io_.measure(trial, k, held);
    standing_.trial.store(trial, std::memory_order_relaxed);
    standing_.step.store(k, std::memory_order_relaxed);
    standing_.dropped.store(io_.dropped, std::memory_order_relaxed);
    tick_.advance();  // deadline of this step = next tick
    {
      // The deadline on the system clock too: DDS stamps receptions with it, so an
      // actuation that arrived in time counts as in time even when its callback or
      // this thread ran late.
      const std::int64_t deadline_real_ns = tick_.deadline_realtime_ns(&step_budget_s_);
      latch_.open(io_.run, static_cast<uint32_t>(trial), static_cast<uint32_t>(k), deadline_real_ns);
    }
    const auto t_sent = Clock::now();
    if (!io_.meas_w.write_within(io_.m, io_.cfg.dds.stall_timeout_s)) return {Outcome::failed(io_.unacknowledged()), ""};
    worst_wake_late_s_ = std::max(worst_wake_late_s_, tick_.sleep_until_deadline());
    // A last look: what was received by the deadline counts even if its callback has
    // not run yet.
    std::int64_t received_ns = 0;
    dds::PeerId sender{};
    while (io_.act_r.take(a_, &received_ns, &sender)) consider(a_, received_ns, sender);
    const auto closed = latch_.close();
    if (closed.got) {
      u_ = closed.u;
      io_.loop.record(1e6 * std::chrono::duration<double>(closed.at - t_sent).count());
    }
    io_.dropped += closed.late;
    if (io_.stop.load()) return {Outcome::interrupted(), ""};
    if (foreign_failed_.load(std::memory_order_relaxed)) {
      std::lock_guard<std::mutex> lock(foreign_m_);
      return {Outcome::failed(foreign_why_), ""};
    }
    if (closed.got) {
      consecutive_late_ = 0;
    } else {
      ++held;  // hold the last input, as a drive's DAC would
      ++total_held_;
      if (step_budget_s_ < 0.5 * io_.cfg.sample_time_s) ++held_after_late_start_;
      standing_.held.store(total_held_, std::memory_order_relaxed);
      if (++consecutive_late_ > max_consecutive_late_) {
        return TrialEnd::lost("no actuation for " + std::to_string(io_.cfg.dds.stall_timeout_s) + " s");
      }
    }
    if (k + 1 < n_) io_.plant.apply(u_.data(), io_.applied.data());
  }
  return {};
}

class PlantNode {
 public:
  explicit PlantNode(const NodeOptions& opt)
      : opt_(opt),
        cfg_(*opt.config),
        stop_(*opt.stop),
        prepared_((prepare_realtime_process(cfg_), true)),
        role_(opt.plant_axis < 0 ? std::string("plant")
                                 : components::plant_axis_role(cfg_.axis(opt.plant_axis).axis_name)),
        d_(cfg_, role_),
        meas_w_(d_.part.writer<msg::MeasurementPubSubType>(dds::kMeasurementTopic, TopicKind::kServo)),
        act_r_(actuation_reader(d_.part, cfg_, opt.plant_axis)),
        rc_r_(d_.part.reader<msg::RunControlPubSubType>(dds::kRunControlTopic, TopicKind::kLatched)),
        events_(d_.part, role_),
        act_census_(dds::kActuationTopic, "controller", cfg_.dds.foreign_writers),
        foreign_(d_.part, role_),
        heartbeat_(heartbeat(d_.status, cfg_)) {}
  Outcome run();
  std::uint64_t dropped() const { return dropped_; }
  void leave_failure_status(const std::string& why) {
    foreign_.flush();  // what it saw reaches iterum run and the supervisor before it goes
    d_.status.publish_failure(run_, why);
  }

 private:
  Outcome join_and_match();
  // Foreign writers on the actuation topic, told as they appear (a thread off the servo
  // path); under dds.foreign_writers: fail, why the plant must stop.
  std::string foreign_writers() {
    std::lock_guard<std::mutex> lock(foreign_m_);  // the lockstep watch or the real-time heartbeat
    census_matched(act_census_, act_r_, trial_now_, *peers_);
    return foreign_.report(run_, act_census_);
  }
  template <class Loop>
  Outcome run_trials(PlantIo& io, Loop& loop);
  Outcome resume_after(const std::string& what, int& trial, roles::PlantRole& plant);
  Outcome reaches(const dds::PeerId& node, const char* who) {
    return require_matched([&] { return meas_w_.matched_with(node); }, cfg_, stop_, who);
  }
  void finish(RealtimePlantLoop* rt, std::uint64_t lockstep_dropped);
  // Blocked at a lockstep barrier the plant is still alive: its status says so.
  std::string alive() {
    d_.status.tick(trial_now_, step_now_, dropped_);
    return std::string();
  }

  const NodeOptions& opt_;
  const config::ExperimentConfig& cfg_;
  const std::atomic<bool>& stop_;
  bool prepared_;
  const std::string role_;  // "plant", or "plant-y2": the node of axis y2 (components/plant_parts.hpp)
  NodeDomain d_;
  dds::Writer<msg::Measurement> meas_w_;
  dds::Reader<msg::Actuation> act_r_;
  dds::Reader<msg::RunControl> rc_r_;
  EventPublisher events_;
  WriterCensus act_census_;
  ForeignReports foreign_;
  std::mutex foreign_m_;  // foreign_writers(): peers_ and foreign_ are not thread-safe
  dds::Reader<msg::NodeStatus> status_r_;
  std::optional<PeerStatuses> peers_;  // once the run is joined
  std::uint64_t run_ = 0, dropped_ = 0, other_status_ = 0;
  msg::NodeStatus peer_;
  std::string controller_id_;
  components::LoopStats loop_;
  int trial_now_ = 0, step_now_ = 0;
  // The plant as it was before each of the last two trials began: a controller that
  // resumes redoes a trial from there (the supervisor may not have its last record yet).
  std::deque<std::pair<int, roles::PlantRole>> before_trial_;
  std::unique_ptr<Every> heartbeat_;  // last: its thread stops before the members above go
};

Outcome PlantNode::join_and_match() {
  d_.status.waiting("supervisor");  // its run start
  d_.status.publish(opt_.run_id, msg::NODE_STARTING, 0, "");
  status_r_ = d_.part.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, TopicKind::kLatched);
  msg::RunControl rc;
  if (auto o = join_run(rc_r_, opt_, dropped_, rc); !o.ok()) return o;
  run_ = rc.run_id();
  d_.status.waiting("controller");
  if (auto o = require_matched([&] { return meas_w_.matched() > 0 && act_r_.matched() > 0; }, cfg_, stop_,
                               "the controller");
      !o.ok()) {
    return o;
  }
  // The first measurement waits until the controller holds its first update, so a
  // real-time run does not start by holding actuations.
  if (auto o = wait_for(status_r_, peer_, [&](const msg::NodeStatus& s) { return is_running(s, "controller", run_); },
                        cfg_.dds.trial_timeout_s, stop_, "ready controller", other_status_);
      !o.ok()) {
    return o;
  }
  if (peer_.trial() > 1) {
    return Outcome::failed("the controller resumes the run at trial " + std::to_string(peer_.trial()) +
                           ": a new plant cannot join a run in progress (its state is lost)");
  }
  // The first measurement goes out once it reaches that controller: meas_w.matched() may
  // count another participant's reader (a monitor, a probe), and a sample written before
  // the controller's reader matched would never reach it (the servo topics are volatile).
  if (auto o = reaches(status_r_.last_sender(), "the controller's measurement reader"); !o.ok()) return o;
  act_census_.expect(status_r_.last_sender());  // its actuations, and no one else's, are applied
  controller_id_ = identity(peer_);
  peers_.emplace(d_.part, run_);
  d_.status.publish(run_, msg::NODE_RUNNING, 0, "");
  return {};
}

Outcome PlantNode::run() {
  if (auto o = join_and_match(); !o.ok()) return o;
  roles::PlantRole plant(cfg_);
  PlantIo io{cfg_, stop_, run_, plant, meas_w_, act_r_, d_.status, loop_, dropped_, *peers_, act_census_,
             [this] { return foreign_writers(); }, {}, {}, {}};
  io.size_buffers(opt_.plant_axis);
  d_.status.watch_loop(&loop_);
  const bool realtime = cfg_.timing == config::TimingMode::kRealtime;
  std::optional<realtime::CpuWakeGuard> awake;
  if (realtime && cfg_.realtime.keep_cpus_awake) {
    awake.emplace();
    log::info("{}", awake->description());
  }
  if (!realtime) {
    LockstepPlantLoop loop(d_.part, io, step_now_);
    Outcome o = run_trials(io, loop);
    const std::uint64_t callback_dropped = loop.take_dropped();  // lockstep: what the callback dropped
    if (o.ok()) finish(nullptr, callback_dropped);
    return o;
  }
  RealtimePlantLoop loop(d_.part, io);
  // With its own servo receive thread, the clock thread runs at that thread's priority too.
  std::optional<realtime::ScopedFifoPriority> clock_priority;
  if (cfg_.realtime.servo_receive_port >= 0) clock_priority.emplace(cfg_.realtime.fifo_priority + 1);
  loop.start(peer_.clock_start_ns());  // the controller's status it joined on
  Outcome o = run_trials(io, loop);
  if (o.ok()) finish(&loop, 0);
  return o;
}

template <class Loop>
Outcome PlantNode::run_trials(PlantIo& io, Loop& loop) {
  for (int trial = 1; trial <= cfg_.trials; ++trial) {
    while (!before_trial_.empty() && before_trial_.back().first >= trial) before_trial_.pop_back();
    before_trial_.emplace_back(trial, io.plant);
    if (before_trial_.size() > 2) before_trial_.pop_front();
    io.plant.begin_trial(trial);
    trial_now_ = trial;
    const TrialEnd end = loop.run_trial(trial);
    if (!end.outcome.ok()) return end.outcome;
    if (end.controller_lost.empty()) continue;
    loop.safe_state();
    const std::string what = end.controller_lost + ": controller presumed dead, input set to zero (safe state)";
    if (cfg_.dds.controller_resume_s <= 0) return Outcome::failed(what);
    if (auto o = resume_after(what, trial, io.plant); !o.ok()) return o;
    loop.restart();
  }
  return {};
}

// The controller was lost in `trial`: waits for one to resume the run, and sets the plant
// and `trial` back to where it resumes (the loop then goes on with ++trial).
Outcome PlantNode::resume_after(const std::string& what, int& trial, roles::PlantRole& plant) {
  log::warn("{}; waiting up to {:.0f} s for a controller to resume the run", what, cfg_.dds.controller_resume_s);
  d_.status.publish(run_, msg::NODE_RUNNING, trial,
                    "controller lost in trial " + std::to_string(trial) + ": safe state, waiting for a controller to resume");
  const std::function<std::string()> alive = [this] { return this->alive(); };
  const Outcome waited = wait_for(
      status_r_, peer_,
      [&](const msg::NodeStatus& s) { return is_running(s, "controller", run_) && identity(s) != controller_id_; },
      cfg_.dds.controller_resume_s, stop_, "controller to resume the run", other_status_, alive);
  if (waited.kind() == Outcome::Kind::kFailed) {
    return Outcome::failed(what + "; none resumed the run within " + std::to_string(cfg_.dds.controller_resume_s) + " s");
  }
  if (!waited.ok()) return waited;
  const int resume = static_cast<int>(peer_.trial());
  auto from = std::find_if(before_trial_.begin(), before_trial_.end(), [&](const auto& b) { return b.first == resume; });
  if (from == before_trial_.end()) {
    return Outcome::failed("the controller resumes at trial " + std::to_string(resume) + ", the plant can redo only trial " +
                           std::to_string(before_trial_.front().first) + " or " +
                           std::to_string(before_trial_.back().first));
  }
  // The dead controller's reader stays matched until its lease runs out, and the
  // measurement writer keeps every sample until all matched readers acknowledge it:
  // go on once it is gone, or the writer's history would fill up.
  const auto lost_at = Clock::now();
  while (meas_w_.matched() > 1) {
    if (stop_.load()) return Outcome::interrupted();
    if (seconds_since(lost_at) > cfg_.dds.controller_resume_s) {
      return Outcome::failed(what + "; the dead controller's reader did not go within " +
                             std::to_string(cfg_.dds.controller_resume_s) + " s");
    }
    alive();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (auto o = reaches(status_r_.last_sender(), "the new controller's measurement reader"); !o.ok()) return o;
  act_census_.expect_only(status_r_.last_sender());  // the dead one's queued actuations are foreign now
  controller_id_ = identity(peer_);
  plant = from->second;
  msg::Actuation stale;
  while (act_r_.take(stale)) ++dropped_;  // the dead controller's, still queued
  log::info("a controller resumed the run at trial {}", resume);
  d_.status.publish(run_, msg::NODE_RUNNING, resume, "controller resumed at trial " + std::to_string(resume));
  trial = resume - 1;
  return {};
}

// The run's end: the loop's figures in the log and as run events (iterum run shows them),
// the final status.
void PlantNode::finish(RealtimePlantLoop* rt, std::uint64_t lockstep_dropped) {
  if (rt) {
    const std::string held = rt->held_summary();
    log::info("{}", held);
    events_.publish(run_, cfg_.trials, msg::EVENT_LOOP_SUMMARY, "iterum " + role_ + ": " + held);
  }
  const std::string line = loop_summary_text(loop_.run());
  log::info("{}", line);
  events_.publish(run_, cfg_.trials, msg::EVENT_LOOP_SUMMARY, "iterum " + role_ + ": " + line);
  if (rt) rt->stop_heartbeat();
  d_.status.waiting("");
  dropped_ += lockstep_dropped + (rt ? rt->foreign_dropped() : 0);
  {
    std::lock_guard<std::mutex> lock(foreign_m_);
    foreign_.report(run_, act_census_);  // a last sighting, told; the run is done either way
    foreign_.final_counts(run_, act_census_);
  }
  foreign_.flush();
  const long total_held = rt ? rt->total_held() : 0;
  d_.status.update([&](msg::NodeStatus& st) {
    st.dropped(dropped_);
    st.held_actuations(static_cast<unsigned long long>(total_held));
  });
  d_.status.publish(run_, msg::NODE_DONE, cfg_.trials, line);
  meas_w_.wait_acked(2.0);
  events_.flush();
  d_.status.flush();
}

}  // namespace

int run_plant_node(const NodeOptions& opt) { return run_node<PlantNode>(opt); }

}  // namespace iterum::nodes
