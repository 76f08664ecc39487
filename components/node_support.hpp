// What the three nodes share: how a step of a node ends (Outcome), the status heartbeat,
// the run events, waits for samples, the trial watch of the servo nodes, the supervisor's
// view of its peers, joining a run, and running a node to its exit status.
#pragma once

#include <time.h>
#include <unistd.h>

#include <atomic>
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>

#include "components/dds.hpp"
#include "components/foreign_writers.hpp"
#include "components/loop_stats.hpp"
#include "components/nodes.hpp"
#include "components/teardown_watchdog.hpp"
#include "core/log.hpp"
#include "iterumPubSubTypes.h"

namespace iterum::nodes {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// How a node, or a step of it, ended: go on (ok), or stop the node, failed (with the
// reason, for its log and its last status) or interrupted.
class Outcome {
 public:
  enum class Kind { kOk, kFailed, kInterrupted };
  Outcome() = default;
  static Outcome failed(std::string why) { return Outcome(Kind::kFailed, std::move(why)); }
  static Outcome interrupted() { return Outcome(Kind::kInterrupted, ""); }
  bool ok() const { return kind_ == Kind::kOk; }
  Kind kind() const { return kind_; }
  const std::string& why() const { return why_; }
  int exit_code() const {
    return kind_ == Kind::kOk ? kExitOk : kind_ == Kind::kFailed ? kExitFailure : kExitInterrupted;
  }

 private:
  Outcome(Kind k, std::string why) : kind_(k), why_(std::move(why)) {}
  Kind kind_ = Kind::kOk;
  std::string why_;
};

// Status topic: what this node is doing, for the launcher's progress line, iterum monitor
// and the other nodes. publish() sends at once (a change of state); tick() at most every
// kStatusPeriod, cheap enough for the servo loop (one clock read when not due).
class StatusPublisher {
 public:
  static constexpr double kStatusPeriod = 0.5;
  StatusPublisher(dds::Participant& p, std::string role, const config::ExperimentConfig& cfg);
  // Sets fields of the next status (e.g. [](msg::NodeStatus& s) { s.dropped(n); }).
  template <class F>
  void update(F&& f) {
    std::lock_guard<std::mutex> lock(m_);
    f(s_);
  }
  int trial();
  void publish(std::uint64_t run, msg::NodeState state, int trial, const std::string& text);
  void tick(int trial, int step, std::uint64_t dropped);
  // The status as it stands, again, when due (a heartbeat from a thread of its own).
  void beat();
  // Whom this node waits for from now on ("plant", "controller", "supervisor"; "" : no one):
  // its peers tell a node waiting for a third one from a silent one (waiting_for, waiting_s).
  void waiting(const char* role);
  void watch_loop(components::LoopStats* l) {
    std::lock_guard<std::mutex> lock(m_);  // the heartbeat's send() reads it
    loop_ = l;
  }
  void flush() { w_.wait_acked(1.0); }
  // A servo node's last word when its run failed: NODE_FAILED with why, at its trial,
  // delivered before it leaves (run 0: not joined, no run to fail).
  void publish_failure(std::uint64_t run, const std::string& why) {
    if (run == 0) return;
    publish(run, msg::NODE_FAILED, trial(), why);
    flush();
  }

 private:
  void send();
  std::mutex m_;  // a real-time plant beats from a thread of its own
  dds::Writer<msg::NodeStatus> w_;
  msg::NodeStatus s_;
  components::LoopStats* loop_ = nullptr;
  Clock::time_point next_{};
  Clock::time_point fill_next_{};  // tick()'s next fill while a heartbeat sends
  Clock::time_point waiting_since_{};
  std::atomic<bool> beating_{false};  // a heartbeat thread sends; tick() only fills in
};

// Run events (msg::RunEvent): what a person running the nodes is shown besides the status.
class EventPublisher {
 public:
  EventPublisher(dds::Participant& p, std::string role);
  // Also printed on stderr (the node's log), as `line`.
  void publish(std::uint64_t run, int trial, msg::RunEventKind kind, const std::string& text);
  void flush() { w_.wait_acked(2.0); }

 private:
  dds::Writer<msg::RunEvent> w_;
  std::string role_;
};

// What every node has on the domain: its participant and its status.
struct NodeDomain {
  NodeDomain(const config::ExperimentConfig& cfg, const std::string& role)
      : part(cfg.dds, role), status(part, role, cfg) {
    log::debug("on DDS domain {} as the {}: {} (config digest {}), {} trials of {} samples", cfg.dds.domain_id, role,
               cfg.name, cfg.digest, cfg.trials, cfg.samples_per_trial());
  }
  dds::Participant part;
  StatusPublisher status;
};

// Calls f every period_s on a thread of its own, until destroyed (which waits for a call
// in progress).
class Every {
 public:
  Every(double period_s, std::function<void()> f);
  ~Every();
  Every(const Every&) = delete;
  Every& operator=(const Every&) = delete;

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;  // last: starts once the members above exist
};

// What a node makes of a sample: use it, skip it (expected, e.g. durable history it has
// already), or drop it (invalid, stale, foreign: counted and reported).
enum class Sample { kUse, kSkip, kDrop };

// `what` names the awaited sample for a failure: a string, or a callable making one (so
// no string is built per step).
template <class What>
std::string describe(const What& what) {
  if constexpr (std::is_invocable_v<What>) {
    return what();
  } else {
    return std::string(what);
  }
}

// Until `take` yields a sample `accept` uses (into m): ok. Counts the dropped ones.
// `accept` returns a Sample, or bool (false: drop). `watchdog` (optional), asked every
// 0.1 s while waiting, names a reason to give up ("" : none).
template <class Take, class Wait, class Msg, class Accept, class What>
Outcome wait_for_sample(Take take, Wait wait, Msg& m, Accept accept, double timeout_s, const std::atomic<bool>& stop,
                        const What& what, std::uint64_t& dropped, const std::function<std::string()>& watchdog = {}) {
  const auto t0 = Clock::now();
  for (;;) {
    if (watchdog) {
      if (const std::string why = watchdog(); !why.empty()) return Outcome::failed(why + "; no " + describe(what));
    }
    while (take(m)) {
      const auto verdict = accept(m);
      if constexpr (std::is_same_v<decltype(verdict), const bool>) {
        if (verdict) return {};
        ++dropped;
      } else {
        if (verdict == Sample::kUse) return {};
        if (verdict == Sample::kDrop) ++dropped;
      }
    }
    if (stop.load()) return Outcome::interrupted();
    const double left = timeout_s - seconds_since(t0);
    if (left <= 0) return Outcome::failed("no " + describe(what) + " within " + std::to_string(timeout_s) + " s");
    wait(std::min(left, 0.1));
  }
}

template <class Msg, class Accept, class What>
Outcome wait_for(dds::Reader<Msg>& reader, Msg& m, Accept accept, double timeout_s, const std::atomic<bool>& stop,
                 const What& what, std::uint64_t& dropped, const std::function<std::string()>& watchdog = {}) {
  return wait_for_sample([&](Msg& s) { return reader.take(s); }, [&](double s) { return reader.wait(s); }, m, accept,
                         timeout_s, stop, what, dropped, watchdog);
}

// How a servo node's reader callback tells the thread that armed a trial how far it has got.
// The callback only stores the step (an atomic) and, once, at the trial's end takes the
// watch's own lock to say so: the watching thread never needs the lock the callback holds
// at every sample (a std::mutex taken at thousands of samples per second can starve a
// thread that waits for it for seconds, and with it the node's status).
struct TrialWatch {
  std::mutex m;
  std::condition_variable cv;
  std::atomic<int> step{0};
  std::atomic<bool> done{false};
  void arm() {
    step.store(0);
    done.store(false);
  }
  void finish() {
    {
      std::lock_guard<std::mutex> lock(m);
      done.store(true);
    }
    cv.notify_one();
  }
};

// The thread that armed a trial (both servo nodes): waits until the watch is done (ok).
// Every 0.1 s it beats (`beat(step)`). When the step has not moved for allowed_s(step) it
// calls disarm() and returns stalled(step) (an Outcome); on stop, disarm() and interrupted.
//
// excused_at(), when given, is the last moment the awaited peer was heard waiting for a third
// node (Clock::time_point{}: never): the stall clock runs from the later of that and the last
// progress (the peer is late for the third node's sake, not its own), but never past
// excused_max_s from the last progress.
struct NoExcuse {
  Clock::time_point operator()() const { return {}; }
};
template <class Beat, class Allowed, class Disarm, class Stalled, class ExcusedAt = NoExcuse>
Outcome watch_trial(TrialWatch& w, Beat beat, Allowed allowed_s, Disarm disarm, Stalled stalled,
                    const std::atomic<bool>& stop, ExcusedAt excused_at = {}, double excused_max_s = 0.0) {
  int last_step = -1;
  auto last_progress = Clock::now();
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(w.m);
      if (w.cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return w.done.load(); })) return {};
    }
    const int k = w.step.load();
    if (k != last_step) {
      last_step = k;
      last_progress = Clock::now();
    }
    beat(k);
    if (stop.load()) {
      disarm();
      return Outcome::interrupted();
    }
    const double allowed = allowed_s(k);
    const double stalled_s = seconds_since(std::max(last_progress, excused_at()));
    if ((stalled_s > allowed || seconds_since(last_progress) > std::max(allowed, excused_max_s)) && !w.done.load()) {
      disarm();
      return stalled(k);
    }
  }
}

// The node's heartbeat: its status again every StatusPublisher::kStatusPeriod from a thread
// of its own (below the servo path in real time), whatever the node's thread is doing
// (learning, waiting at a barrier, replaying a journal). Silence then means the process is
// gone, frozen or cut off, never busy.
std::unique_ptr<Every> heartbeat(StatusPublisher& status, const config::ExperimentConfig& cfg);

// What a node knows of the other nodes from their status heartbeats: each role's latest
// status of the run and when it arrived. Tells a silent peer (no status for a while) from
// one alive and waiting for a third node (its waiting_for). No DDS: the node feeds it.
class PeerView {
 public:
  explicit PeerView(std::uint64_t run = 0) : run_(run) {}
  void join(std::uint64_t run) { run_ = run; }
  void saw(const msg::NodeStatus& s, Clock::time_point at);
  // The latest status of `role` in the run (nullptr: none heard).
  const msg::NodeStatus* latest(const std::string& role) const;
  // Seconds since `role`'s latest status (infinity: never heard).
  double silent_s(const std::string& role, Clock::time_point now) const;
  // When `role` was last heard waiting for someone other than `me` (and not done or
  // failed): it is busy elsewhere. Clock::time_point{}: never.
  Clock::time_point waiting_elsewhere_at(const std::string& role, const std::string& me) const;
  // `role` as its heartbeats show it, for a failure's reason: "the controller is silent
  // for 3.2 s", "the controller waits for the supervisor (for 12.0 s, heard 0.3 s ago)",
  // "the controller stopped: ...", or "nothing heard from the controller".
  std::string describe(const std::string& role, Clock::time_point now) const;

 private:
  struct Seen {
    msg::NodeStatus status;
    Clock::time_point at;
    Clock::time_point elsewhere_at{};  // last status that waited for a third node
  };
  std::uint64_t run_;
  std::map<std::string, Seen> seen_;
};

// Which participants published a status as which role in a run: the peers a node's
// WriterCensus may accept as the expected writer (a restarted supervisor, a resumed
// controller). No DDS: the node feeds it each status and its sender.
class StatusSenders {
 public:
  explicit StatusSenders(std::uint64_t run) : run_(run) {}
  void saw(const msg::NodeStatus& s, const dds::PeerId& from) {
    if (s.run_id() == run_) by_role_[s.role()].insert(from);
  }
  bool speaks_as(const std::string& role, const dds::PeerId& p) const {
    const auto it = by_role_.find(role);
    return it != by_role_.end() && it->second.count(p) > 0;
  }

 private:
  std::uint64_t run_;
  std::map<std::string, std::set<dds::PeerId>> by_role_;
};

// A node's own reader of the status topic feeding its PeerView (its durable history gives
// it each peer's latest status at once).
class PeerStatuses {
 public:
  PeerStatuses(dds::Participant& p, std::uint64_t run)
      : r_(p.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, dds::TopicKind::kLatched)), view_(run), senders_(run) {}
  // Takes what arrived, each stamped with when it arrived (DDS' reception time), so a
  // view polled seldom still tells how long a peer has been silent.
  const PeerView& poll() {
    msg::NodeStatus s;
    std::int64_t received_ns = 0;
    while (r_.take(s, &received_ns)) {
      timespec now{};
      ::clock_gettime(CLOCK_REALTIME, &now);
      const std::int64_t age_ns = std::max<std::int64_t>(0, now.tv_sec * 1'000'000'000LL + now.tv_nsec - received_ns);
      view_.saw(s, Clock::now() - std::chrono::nanoseconds(age_ns));
      senders_.saw(s, r_.last_sender());
    }
    return view_;
  }
  // Whether p's status says it is the run's `role` (polls first).
  bool speaks_as(const std::string& role, const dds::PeerId& p) {
    poll();
    return senders_.speaks_as(role, p);
  }

 private:
  dds::Reader<msg::NodeStatus> r_;
  PeerView view_;
  StatusSenders senders_;
};

// A sample of `sender` on a latched or trial topic (LearningUpdate, TrialRecord), from the
// node's thread: true to use it. A sender the census does not expect yet may be a
// replaced peer (a restarted supervisor, a resumed controller), whose status can arrive a
// little after its first sample: it is accepted once its status names it the expected
// role, within kStatusGraceS; otherwise foreign (and then at once for every later sample).
inline constexpr double kStatusGraceS = 2 * StatusPublisher::kStatusPeriod + 1.0;
template <class Statuses>
bool admit_by_status(WriterCensus& c, const dds::PeerId& sender, int trial, Statuses& statuses,
                     const std::atomic<bool>& stop) {
  if (c.policy() == config::ForeignWriterPolicy::kIgnore || c.is_expected(sender)) return true;
  if (!c.dropped_from(sender)) {  // a matched-only sighting whose status comes late is a peer
    const auto t0 = Clock::now();
    for (;;) {
      if (statuses.speaks_as(c.expected_role(), sender)) {
        c.expect(sender);
        return true;
      }
      if (stop.load() || seconds_since(t0) > kStatusGraceS) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  return c.admit(sender, trial);
}

// The census of a reader's matched writers, from the node's thread (a beat): writers of
// participants that are neither expected nor the expected role's by their status.
template <class Msg, class Statuses>
void census_matched(WriterCensus& c, const dds::Reader<Msg>& r, int trial, Statuses& statuses) {
  c.matched(r.writer_participants(), seconds_since(Clock::time_point{}), trial,
            [&](const dds::PeerId& p) { return statuses.speaks_as(c.expected_role(), p); });
}

// The supervisor's judgement of the servo nodes from their statuses: each publishes its
// status every StatusPublisher::kStatusPeriod while it runs; one silent for longer than
// silence_s (and not done) is presumed dead. No DDS: PeerWatch feeds it.
class PeerTable {
 public:
  // A controller may be replaced within controller_resume_s: servo peers may be silent that much longer.
  PeerTable(std::uint64_t run, double silence_s, double controller_resume_s)
      : run_(run), silence_s_(silence_s), controller_resume_s_(controller_resume_s) {}
  void saw(const msg::NodeStatus& s, Clock::time_point at);
  // Why the run cannot go on (why "" : it can), and the peer to blame for it.
  struct Blame {
    std::string role;
    std::string why;
  };
  Blame blame(Clock::time_point now) const;
  std::string check(Clock::time_point now) const { return blame(now).why; }

  // Two peers quiet since within this of each other fell quiet "at the same time": two
  // status periods (each beats every kStatusPeriod while it runs).
  static constexpr double kSameTimeS = 2 * StatusPublisher::kStatusPeriod;
  // How much longer the supervisor then waits to learn which one is alive.
  static constexpr double kTieBreakS = 6.0;

 private:
  struct Peer {
    Clock::time_point seen;
    msg::NodeState state = msg::NODE_STARTING;
    uint32_t trial = 0, step = 0;
    std::string message;
  };
  std::uint64_t run_;
  double silence_s_;
  double controller_resume_s_;
  std::map<std::string, Peer> peers_;
};

class PeerWatch {
 public:
  PeerWatch(dds::Participant& p, std::uint64_t run, double silence_s, double controller_resume_s)
      : r_(p.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, dds::TopicKind::kLatched)),
        table_(run, silence_s, controller_resume_s),
        senders_(run),
        run_(run) {}
  std::string check() {
    poll();
    auto b = table_.blame(Clock::now());
    if (!b.why.empty()) blamed_ = b.role;
    return b.why;
  }
  // The peer the last failing check() blamed ("" : none): whom a node that gives up
  // because of it says it waited for, so the launcher follows the chain to that peer.
  const std::string& blamed() const { return blamed_; }
  // Whether p's status says it is the run's `role` (polls first).
  bool speaks_as(const std::string& role, const dds::PeerId& p) {
    poll();
    return senders_.speaks_as(role, p);
  }
  // Each servo peer's latest count of dropped samples (NodeStatus.dropped).
  const std::map<std::string, std::uint64_t>& dropped() {
    poll();
    return dropped_;
  }

 private:
  void poll() {
    msg::NodeStatus s;
    while (r_.take(s)) {
      table_.saw(s, Clock::now());
      senders_.saw(s, r_.last_sender());
      if (s.run_id() == run_ && s.role() != "supervisor") dropped_[s.role()] = s.dropped();
    }
  }
  dds::Reader<msg::NodeStatus> r_;
  PeerTable table_;
  StatusSenders senders_;
  std::uint64_t run_;
  std::map<std::string, std::uint64_t> dropped_;
  std::string blamed_;
};

// Join the supervisor's run: the RunControl must carry our config's digest.
Outcome join_run(dds::Reader<msg::RunControl>& rc, const NodeOptions& opt, std::uint64_t& dropped,
                 msg::RunControl& joined);

// DDS discovery matched what `ready` asks for within the trial timeout: ok.
template <class Pred>
Outcome require_matched(Pred ready, const config::ExperimentConfig& cfg, const std::atomic<bool>& stop,
                        const std::string& what) {
  if (dds::wait_until(ready, cfg.dds.trial_timeout_s, stop)) return {};
  if (stop.load()) return Outcome::interrupted();
  return Outcome::failed("DDS discovery did not match " + what);
}

// A node's servo reader. With realtime.servo_receive_port (real time only) it has a receive
// port, hence a receive thread, of its own, one priority above the node's other DDS threads:
// no status sample or learning update is processed ahead of a servo sample (BENCHMARKS.md
// section 7).
dds::Reader<msg::Measurement> measurement_reader(dds::Participant& part, const config::ExperimentConfig& cfg);
// plant_axis: a node of one axis (dds.plant_nodes: per_axis); axis a > 0 listens on
// servo_receive_port + 1 + a (the controller's is + 1).
dds::Reader<msg::Actuation> actuation_reader(dds::Participant& part, const config::ExperimentConfig& cfg,
                                             int plant_axis = -1);

// Real time: locks memory, moves to the servo CPU, SCHED_FIFO; says so in the log.
void prepare_realtime_process(const config::ExperimentConfig& cfg);

// Runs node.run() (which returns its Outcome; a std::exception is a failure too), logs
// how it ended, leaves a NODE_FAILED status naming the reason once the node had
// joined a run, and returns the exit status. A DDS teardown that hangs then ends the
// process with that status (TeardownWatchdog).
template <class Node>
int run_node(const NodeOptions& opt) {
  try {
    Node node(opt);
    Outcome o;
    try {
      o = node.run();
    } catch (const std::exception& e) {
      o = Outcome::failed(e.what());
    }
    if (o.kind() == Outcome::Kind::kFailed) node.leave_failure_status(o.why());
    if (o.ok() && node.dropped()) {
      log::warn("dropped {} invalid or stale samples", node.dropped());
    } else if (o.kind() == Outcome::Kind::kInterrupted) {
      log::info("interrupted, stopping");
    } else if (!o.ok()) {
      log::error("{}", o.why());
    }
    const TeardownWatchdog teardown(o.exit_code(), o.ok() ? "" : o.why().empty() ? "interrupted" : o.why());
    return o.exit_code();
  } catch (const std::exception& e) {
    log::error("{}", e.what());
    return kExitFailure;
  }
}

}  // namespace iterum::nodes
