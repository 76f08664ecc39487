#include "components/nodes.hpp"

#include <time.h>
#include <unistd.h>

#include <cstdint>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <condition_variable>
#include <deque>
#include <atomic>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <type_traits>

#include "components/actuation_latch.hpp"
#include "components/dds.hpp"
#include "components/loop_stats.hpp"
#include "components/realtime.hpp"
#include "core/roles.hpp"
#include "components/sample_checks.hpp"
#include "components/teardown_watchdog.hpp"
#include "iterumPubSubTypes.h"
#include "supervisor/experiment.hpp"
#include "supervisor/journal.hpp"

namespace iterum::nodes {
namespace msg = iterum::msg;
using dds::TopicKind;
using Clock = std::chrono::steady_clock;

namespace {

// The reason of the failure being thrown, for the status a dying node leaves behind.
std::string& last_failure() {
  static std::string why;
  return why;
}

class NodeFailure : public std::runtime_error {
 public:
  explicit NodeFailure(const std::string& what) : std::runtime_error(what) { last_failure() = what; }
};
struct Interrupted {};
// The plant's controller stopped answering (why); the plant decides what follows.
struct ControllerLost {
  std::string why;
};

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Status topic: what this node is doing, for the launcher's progress line, iterum monitor
// and the other nodes. publish() sends at once (a change of state); tick() at most every
// kStatusPeriod, cheap enough for the servo loop (one clock read when not due).
class StatusPublisher {
 public:
  static constexpr double kStatusPeriod = 0.5;
  StatusPublisher(dds::Participant& p, std::string role, const config::ExperimentConfig& cfg)
      : w_(p.writer<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, TopicKind::kLatched)) {
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    s_.role(std::move(role));
    s_.host(host);
    s_.pid(static_cast<uint32_t>(::getpid()));
    s_.trials(static_cast<uint32_t>(cfg.trials));
    s_.samples_per_trial(static_cast<uint32_t>(cfg.samples_per_trial()));
    s_.unit(cfg.output.unit);
    s_.e_max(std::nan(""));
    s_.e_rms(std::nan(""));
  }
  // Sets fields of the next status (e.g. [](msg::NodeStatus& s) { s.dropped(n); }).
  template <class F>
  void update(F&& f) {
    std::lock_guard<std::mutex> lock(m_);
    f(s_);
  }
  int trial() {
    std::lock_guard<std::mutex> lock(m_);
    return static_cast<int>(s_.trial());
  }
  void publish(std::uint64_t run, msg::NodeState state, int trial, const std::string& text) {
    std::lock_guard<std::mutex> lock(m_);
    s_.run_id(run);
    s_.state(state);
    s_.trial(static_cast<uint32_t>(trial));
    s_.message(text);
    send();
  }
  void tick(int trial, int step, std::uint64_t dropped) {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(m_);
    if (now < next_) return;
    s_.trial(static_cast<uint32_t>(trial));
    s_.step(static_cast<uint32_t>(step));
    s_.dropped(dropped);
    if (loop_) {
      const auto l = loop_->take_period();
      s_.loop_p50_us(l.p50_us);
      s_.loop_p99_us(l.p99_us);
      s_.loop_max_us(l.max_us);
    }
    send();
  }
  void watch_loop(components::LoopStats* l) { loop_ = l; }
  void flush() { w_.wait_acked(1.0); }

 private:
  void send() {
    w_.write(s_);
    next_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kStatusPeriod));
  }
  std::mutex m_;  // a real-time plant beats from a thread of its own (run_plant_node)
  dds::Writer<msg::NodeStatus> w_;
  msg::NodeStatus s_;
  components::LoopStats* loop_ = nullptr;
  Clock::time_point next_{};
};

// Leaves a NODE_FAILED status (with the reason) when a node's body unwinds on a failure,
// so its peers learn why at once instead of waiting for its silence.
class FailureStatus {
 public:
  FailureStatus(StatusPublisher& s, const std::uint64_t& run) : s_(s), run_(run), exceptions_(std::uncaught_exceptions()) {}
  ~FailureStatus() {
    if (std::uncaught_exceptions() <= exceptions_ || last_failure().empty()) return;
    try {
      s_.publish(run_, msg::NODE_FAILED, s_.trial(), last_failure());
      s_.flush();
    } catch (...) {
    }
  }

 private:
  StatusPublisher& s_;
  const std::uint64_t& run_;
  int exceptions_;
};

// Calls f every period_s on a thread of its own, until destroyed (which waits for a call
// in progress).
class Every {
 public:
  Every(double period_s, std::function<void()> f) : thread_([this, period_s, f = std::move(f)] {
      std::unique_lock<std::mutex> lock(m_);
      const auto period = std::chrono::duration<double>(period_s);
      while (!cv_.wait_for(lock, period, [this] { return stop_; })) {
        lock.unlock();
        f();
        lock.lock();
      }
    }) {}
  ~Every() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_one();
    thread_.join();
  }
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

// Blocks until `take` yields a sample `accept` uses; counts the dropped ones. `accept`
// returns a Sample, or bool (false: drop).
// `watchdog` (optional), asked every 0.1 s while waiting, names a reason to give up ("" : none).
// `what` names the awaited sample for a failure: a string, or a callable making one (the
// servo loop's, so no string is built per step).
template <class What>
std::string describe(const What& what) {
  if constexpr (std::is_invocable_v<What>) {
    return what();
  } else {
    return std::string(what);
  }
}

template <class Msg, class Accept, class What>
void wait_for(dds::Reader<Msg>& reader, Msg& m, Accept accept, double timeout_s, const std::atomic<bool>& stop,
              const What& what, std::uint64_t& dropped, const std::function<std::string()>& watchdog = {}) {
  const auto t0 = Clock::now();
  for (;;) {
    if (watchdog) {
      if (const std::string why = watchdog(); !why.empty()) throw NodeFailure(why + "; no " + describe(what));
    }
    while (reader.take(m)) {
      const auto verdict = accept(m);
      if constexpr (std::is_same_v<decltype(verdict), const bool>) {
        if (verdict) return;
        ++dropped;
      } else {
        if (verdict == Sample::kUse) return;
        if (verdict == Sample::kDrop) ++dropped;
      }
    }
    if (stop.load()) throw Interrupted{};
    const double left = timeout_s - seconds_since(t0);
    if (left <= 0) throw NodeFailure("no " + describe(what) + " within " + std::to_string(timeout_s) + " s");
    reader.wait(std::min(left, 0.1));
  }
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

// The thread that armed a trial (both servo nodes): waits until the watch is done. Every
// 0.1 s it beats (`beat(step)`). When the step has not moved for allowed_s(step) it calls
// disarm() and stalled(step), which throws; on stop, disarm() and Interrupted.
template <class Beat, class Allowed, class Disarm, class Stalled>
void watch_trial(TrialWatch& w, Beat beat, Allowed allowed_s, Disarm disarm, Stalled stalled,
                 const std::atomic<bool>& stop) {
  int last_step = -1;
  auto last_progress = Clock::now();
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(w.m);
      if (w.cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return w.done.load(); })) return;
    }
    const int k = w.step.load();
    if (k != last_step) {
      last_step = k;
      last_progress = Clock::now();
    }
    beat(k);
    if (stop.load()) {
      disarm();
      throw Interrupted{};
    }
    if (seconds_since(last_progress) > allowed_s(k) && !w.done.load()) {
      disarm();
      stalled(k);
    }
  }
}

// The supervisor's view of the servo nodes: each publishes its status every
// StatusPublisher::kStatusPeriod while it runs; one silent for longer than silence_s
// (and not done) is presumed dead.
class PeerWatch {
 public:
  // A controller may be replaced within controller_resume_s: servo peers may be silent that much longer.
  PeerWatch(dds::Participant& p, std::uint64_t run, double silence_s, double controller_resume_s)
      : r_(p.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, TopicKind::kLatched)),
        run_(run),
        silence_s_(silence_s),
        controller_resume_s_(controller_resume_s) {}
  std::string check() {
    msg::NodeStatus s;
    while (r_.take(s)) {
      if (s.run_id() != run_ || (s.role() != "plant" && s.role() != "controller")) continue;
      auto& p = peers_[s.role()];
      p.seen = Clock::now();
      p.state = s.state();
      p.trial = s.trial();
      p.step = s.step();
      p.message = s.message();
    }
    // A peer that failed says why (e.g. the controller: no measurement from the plant).
    for (const auto& [role, p] : peers_) {
      if (p.state == msg::NODE_FAILED) return "the " + role + " stopped: " + p.message;
    }
    // The one silent the longest is the one to blame (the other may have given up on it).
    const std::string* worst = nullptr;
    double longest = 0.0;
    // During a takeover the plant's status can be late too: its writes to the dead
    // controller's shared-memory ports stall until that lease runs out (seen: > 2 s). A
    // dead plant is still named at once: the controller's NODE_FAILED says so.
    const double allowed = silence_s_ + controller_resume_s_;
    for (const auto& [role, p] : peers_) {
      const double quiet = seconds_since(p.seen);
      if (p.state != msg::NODE_DONE && quiet > allowed && quiet > longest) {
        longest = quiet;
        worst = &role;
      }
    }
    if (!worst) return "";
    // A peer's death can hold up the survivor's status as well: Fast DDS' shared-memory
    // transport checks a dead reader's ports when it sends to them, and a surviving
    // controller's status write was seen blocked for 3.8 s. So when the other servo peer
    // fell quiet within kSameTimeS of this one, silence does not say which of them died:
    // wait up to kTieBreakS longer for the survivor's next status or its NODE_FAILED.
    for (const auto& [role, other] : peers_) {
      if (role == *worst || other.state == msg::NODE_DONE) continue;
      if (seconds_since(other.seen) > longest - kSameTimeS && longest <= allowed + kTieBreakS) return "";
    }
    const Peer& p = peers_.at(*worst);
    char b[200];
    std::snprintf(b, sizeof b, "the %s has sent no status for %.1f s (last seen in trial %u, step %u): presumed dead",
                  worst->c_str(), longest, p.trial, p.step);
    return b;
  }

 private:
  // Two peers quiet since within this of each other fell quiet "at the same time": two
  // status periods (each beats every kStatusPeriod while it runs).
  static constexpr double kSameTimeS = 2 * StatusPublisher::kStatusPeriod;
  // How much longer the supervisor then waits to learn which one is alive.
  static constexpr double kTieBreakS = 6.0;
  struct Peer {
    Clock::time_point seen;
    msg::NodeState state = msg::NODE_STARTING;
    uint32_t trial = 0, step = 0;
    std::string message;
  };
  dds::Reader<msg::NodeStatus> r_;
  std::uint64_t run_;
  double silence_s_;
  double controller_resume_s_;
  std::map<std::string, Peer> peers_;
};

// A status saying that `role` runs in `run`.
bool is_running(const msg::NodeStatus& s, const char* role, std::uint64_t run) {
  return s.role() == role && s.run_id() == run && s.state() == msg::NODE_RUNNING;
}

// Join the supervisor's run: the RunControl must carry our config's digest.
msg::RunControl join_run(const char* role, dds::Reader<msg::RunControl>& rc, const NodeOptions& opt, std::uint64_t& dropped) {
  msg::RunControl m;
  const auto& cfg = *opt.config;
  const std::string digest = std::to_string(cfg.digest);
  wait_for(
      rc, m,
      [&](const msg::RunControl& s) {
        if (s.command() != msg::RUN_START) return false;
        if (opt.run_id != 0 && s.run_id() != opt.run_id) return false;
        if (s.config_digest() != digest) {
          std::fprintf(stderr, "iterum: ignoring run %llu: configured differently (digest %s, ours %s)\n",
                       static_cast<unsigned long long>(s.run_id()), s.config_digest().c_str(), digest.c_str());
          return false;
        }
        return true;
      },
      cfg.dds.trial_timeout_s, *opt.stop, "run start from the supervisor", dropped);
  std::fprintf(stderr, "iterum %s: joined run %llu on DDS domain %d\n", role, static_cast<unsigned long long>(m.run_id()),
               cfg.dds.domain_id);
  return m;
}

void require_matched(bool ok, const std::string& what) {
  if (!ok) throw NodeFailure("DDS discovery did not match " + what);
}

roles::LearningUpdate to_update(const msg::LearningUpdate& m) {
  roles::LearningUpdate u;
  u.apply_to_trial = static_cast<int>(m.apply_to_trial());
  u.based_on_trial = static_cast<int>(m.based_on_trial());
  u.reference_offset_m = Eigen::Map<const Eigen::VectorXd>(m.reference_offset_m().data(),
                                                           static_cast<Eigen::Index>(m.reference_offset_m().size()));
  u.feedforward_V =
      Eigen::Map<const Eigen::VectorXd>(m.feedforward_V().data(), static_cast<Eigen::Index>(m.feedforward_V().size()));
  u.pid_gains = Eigen::Map<const Eigen::VectorXd>(m.pid_gains().data(), static_cast<Eigen::Index>(m.pid_gains().size()));
  u.reference_m = Eigen::Map<const Eigen::VectorXd>(m.reference_m().data(), static_cast<Eigen::Index>(m.reference_m().size()));
  return u;
}

void to_message(const roles::LearningUpdate& u, std::uint64_t run, msg::LearningUpdate& m) {
  m.run_id(run);
  m.apply_to_trial(static_cast<uint32_t>(u.apply_to_trial));
  m.based_on_trial(static_cast<uint32_t>(u.based_on_trial));
  m.reference_offset_m().assign(u.reference_offset_m.data(), u.reference_offset_m.data() + u.reference_offset_m.size());
  m.feedforward_V().assign(u.feedforward_V.data(), u.feedforward_V.data() + u.feedforward_V.size());
  m.pid_gains().assign(u.pid_gains.data(), u.pid_gains.data() + u.pid_gains.size());
  m.reference_m().assign(u.reference_m.data(), u.reference_m.data() + u.reference_m.size());
}

void assign(std::vector<double>& v, const Eigen::VectorXd& x) { v.assign(x.data(), x.data() + x.size()); }

void to_message(const roles::TrialData& d, std::uint64_t run, msg::TrialRecord& m) {
  m.run_id(run);
  m.trial(static_cast<uint32_t>(d.trial));
  m.applied_update_trial(static_cast<uint32_t>(d.applied_update_trial));
  m.held_actuations(static_cast<uint32_t>(d.held_actuations));
  m.saturated_samples(static_cast<uint32_t>(d.limits.saturated));
  m.end_stop_samples(static_cast<uint32_t>(d.limits.end_stop));
  m.wall_time_s(d.wall_time_s);
  assign(m.reference_m(), d.reference_m);
  assign(m.reference_offset_m(), d.reference_offset_m);
  assign(m.rbf_offset_m(), d.rbf_offset_m);
  assign(m.position_m(), d.position_m);
  assign(m.feedback_V(), d.feedback_V);
  assign(m.feedforward_V(), d.feedforward_V);
  assign(m.control_V(), d.control_V);
  m.parameter_count(static_cast<uint32_t>(d.estimates.cols()));
  // Row by row (sample by sample), independent of Eigen's storage order.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = d.estimates;
  m.parameter_estimates().assign(rows.data(), rows.data() + rows.size());
}

template <class Body>
int run_node(const char* role, Body body) {
  std::uint64_t dropped = 0;
  try {
    body(dropped);
    if (dropped) std::fprintf(stderr, "iterum %s: dropped %llu invalid or stale samples\n", role,
                              static_cast<unsigned long long>(dropped));
    return kExitOk;
  } catch (const Interrupted&) {
    std::fprintf(stderr, "iterum %s: interrupted, stopping\n", role);
    return kExitInterrupted;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "iterum %s: %s\n", role, e.what());
    return kExitFailure;
  }
}

}  // namespace

// A node's servo reader. With realtime.servo_receive_port (real time only) it has a receive
// port, hence a receive thread, of its own, one priority above the node's other DDS threads:
// no status sample or learning update is processed ahead of a servo sample (BENCHMARKS.md
// section 7).
template <class PubSub>
dds::Reader<typename PubSub::type> servo_reader(dds::Participant& part, const config::ExperimentConfig& cfg,
                                                const char* role, const char* topic, int port_offset) {
  if (cfg.timing != config::TimingMode::kRealtime || cfg.realtime.servo_receive_port < 0) {
    return part.reader<PubSub>(topic, TopicKind::kServo);
  }
  const realtime::ScopedFifoPriority above(cfg.realtime.fifo_priority + 1);  // the new thread inherits it
  const std::string& address = cfg.dds.interfaces.front();
  const int port = cfg.realtime.servo_receive_port + port_offset;
  auto r = part.servo_reader<PubSub>(topic, address, port);
  std::fprintf(stderr, "iterum %s: servo samples on a receive thread of their own (UDP %s:%d, %s)\n", role,
               address.c_str(), port,
               above.raised() ? ("SCHED_FIFO " + std::to_string(cfg.realtime.fifo_priority + 1)).c_str()
                              : "priority unchanged: not permitted");
  return r;
}

// Plant: in lockstep, steps when the actuation of the previous step arrives; in real
// time, steps on the wall clock and holds the last input when an actuation is late.
int run_plant_node(const NodeOptions& opt) {
  return run_node("plant", [&](std::uint64_t& dropped) {
    const auto& cfg = *opt.config;
    const auto& stop = *opt.stop;
    if (cfg.timing == config::TimingMode::kRealtime) {
      std::fprintf(stderr, "iterum plant: %s\n", realtime::prepare_process(cfg.realtime.fifo_priority, cfg.realtime.servo_cpu).c_str());
    }
    dds::Participant part(cfg.dds, "plant");
    const TeardownWatchdog teardown("plant", stop, [] { return last_failure(); });
    StatusPublisher status(part, "plant", cfg);
    auto meas_w = part.writer<msg::MeasurementPubSubType>(dds::kMeasurementTopic, TopicKind::kServo);
    auto act_r = servo_reader<msg::ActuationPubSubType>(part, cfg, "plant", dds::kActuationTopic, 0);
    auto rc_r = part.reader<msg::RunControlPubSubType>(dds::kRunControlTopic, TopicKind::kLatched);
    status.publish(opt.run_id, msg::NODE_STARTING, 0, "");

    auto status_r = part.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, TopicKind::kLatched);
    const auto run = join_run("plant", rc_r, opt, dropped).run_id();
    FailureStatus on_failure(status, run);
    require_matched(dds::wait_until([&] { return meas_w.matched() > 0 && act_r.matched() > 0; },
                                    cfg.dds.trial_timeout_s, stop),
                    "the controller");
    // The first measurement waits until the controller holds its first update, so a
    // real-time run does not start by holding actuations.
    msg::NodeStatus peer;
    std::uint64_t other_status = 0;
    wait_for(status_r, peer, [&](const msg::NodeStatus& s) { return is_running(s, "controller", run); },
             cfg.dds.trial_timeout_s, stop, "ready controller", other_status);
    if (peer.trial() > 1) {
      throw NodeFailure("the controller resumes the run at trial " + std::to_string(peer.trial()) +
                        ": a new plant cannot join a run in progress (its state is lost)");
    }
    // The first measurement goes out once it reaches that controller: meas_w.matched() may
    // count another participant's reader (a monitor, a probe), and a sample written before
    // the controller's reader matched would never reach it (the servo topics are volatile).
    const auto reaches = [&](const dds::PeerId& node, const char* who) {
      require_matched(dds::wait_until([&] { return meas_w.matched_with(node); }, cfg.dds.trial_timeout_s, stop), who);
    };
    reaches(status_r.last_sender(), "the controller's measurement reader");
    auto identity = [](const msg::NodeStatus& s) { return s.host() + ":" + std::to_string(s.pid()); };
    std::string controller_id = identity(peer);
    status.publish(run, msg::NODE_RUNNING, 0, "");

    roles::PlantRole plant(cfg);
    const int n = cfg.samples_per_trial();
    const bool realtime = cfg.timing == config::TimingMode::kRealtime;
    // Real time: after this many consecutive late actuations the controller is presumed
    // dead; the plant goes to its safe state (zero input) and the run fails.
    const long max_consecutive_late = std::max(1L, std::lround(cfg.dds.stall_timeout_s / cfg.sample_time_s));
    msg::Measurement m;
    msg::Actuation a;
    m.run_id(run);
    realtime::PeriodicClock tick(cfg.sample_time_s);  // real time: started once everything is set up, below
    double u = 0.0;
    long total_held = 0, consecutive_late = 0;
    // Misses after the plant's own thread started the step more than half a period late:
    // the simulator's scheduling, not the loop's round trip (BENCHMARKS.md section 7).
    long held_after_late_start = 0;
    double step_budget_s = 0.0;  // real time: this step's measurement left this long before its deadline
    double worst_wake_late_s = 0.0;
    components::LoopStats loop;  // measurement written -> its actuation taken
    status.watch_loop(&loop);
    // Blocked at a lockstep barrier the plant is still alive: its status says so (made
    // once: no allocation per step).
    int trial_now = 0, step_now = 0;
    const std::function<std::string()> alive = [&] {
      status.tick(trial_now, step_now, dropped);
      return std::string();
    };
    // Real time: the heartbeat goes out from a thread of its own, below the servo path (a
    // status write from the servo thread made one step in 1250 late: BENCHMARKS.md section
    // 7); the servo thread only stores where it stands.
    struct Standing {
      std::atomic<int> trial{0}, step{0};
      std::atomic<std::uint64_t> dropped{0};
      std::atomic<long> held{0};
    } standing;
    std::optional<Every> heartbeat;
    if (realtime) {
      heartbeat.emplace(StatusPublisher::kStatusPeriod / 5, [&, first = true]() mutable {
        if (first) realtime::leave_servo_path(cfg.realtime.fifo_priority);
        first = false;
        const long held = standing.held.load(std::memory_order_relaxed);
        status.update([&](msg::NodeStatus& st) { st.held_actuations(static_cast<unsigned long long>(held)); });
        status.tick(standing.trial.load(std::memory_order_relaxed), standing.step.load(std::memory_order_relaxed),
                    standing.dropped.load(std::memory_order_relaxed));
      });
    }

    // Real time: the actuation is latched on arrival, in the reader's callback on Fast DDS'
    // receive thread; the loop thread only wakes on its clock (BENCHMARKS.md section 7).
    // Both threads may take from the reader and offer what they took.
    components::ActuationLatch latch;
    auto consider = [&](const msg::Actuation& s, std::int64_t received_ns) {
      latch.consider(s.run_id(), s.trial(), s.step(), s.control_V(), received_ns);
    };
    msg::Actuation latched_a;  // the callback's sample (the loop thread takes into `a`)
    // Step k's measurement into m (the sensor's reading: one noise draw), in both timings.
    auto measure = [&](int trial, int k, int held) {
      m.trial(static_cast<uint32_t>(trial));
      m.step(static_cast<uint32_t>(k));
      m.position_m(plant.measure_m());
      m.held_actuations(static_cast<uint32_t>(held));
      m.saturated(static_cast<uint32_t>(plant.limit_counts().saturated));
      m.end_stop(static_cast<uint32_t>(plant.limit_counts().end_stop));
    };

    // Lockstep: the plant steps in its actuation reader's callback, on Fast DDS' receive
    // thread: step k's actuation is applied and step k+1's measurement written there, so no
    // sample waits for another thread on either side (BENCHMARKS.md section 6,
    // listener_both). This thread starts each trial and watches it. Everything in `stepper`,
    // and the plant while a trial runs, is guarded by stepper.m; only the callback takes
    // from the reader while a trial runs.
    struct Stepper {
      std::mutex m;
      TrialWatch watch;
      bool active = false;
      int trial = 0, k = 0;
      std::string failure;
      std::atomic<std::uint64_t> dropped{0};  // also read by the beat, outside the lock
      Clock::time_point sent{};
      msg::Actuation a;
    } stepper;
    auto send_step = [&](int k) {  // with stepper.m held
      measure(stepper.trial, k, 0);
      stepper.k = k;
      stepper.watch.step.store(k, std::memory_order_relaxed);
      stepper.sent = Clock::now();
      if (!meas_w.write_within(m, cfg.dds.stall_timeout_s)) {
        stepper.failure = "cannot publish a measurement: the controller acknowledged nothing for " +
                          std::to_string(cfg.dds.stall_timeout_s) + " s";
        stepper.active = false;
        stepper.watch.finish();
      }
    };
    dds::Listening listening;
    std::optional<realtime::CpuWakeGuard> awake;
    if (realtime && cfg.realtime.keep_cpus_awake) {
      awake.emplace();
      std::fprintf(stderr, "iterum plant: %s\n", awake->description().c_str());
    }
    if (realtime) {
      listening = part.listen(act_r, [&] {
        std::int64_t received_ns = 0;
        while (act_r.take(latched_a, &received_ns)) consider(latched_a, received_ns);
      });
    } else {
      listening = part.listen(act_r, [&] {
        std::lock_guard<std::mutex> lock(stepper.m);
        while (act_r.take(stepper.a)) {
          const auto& s = stepper.a;
          if (!stepper.active || s.run_id() != run || s.trial() != static_cast<uint32_t>(stepper.trial) ||
              s.step() != static_cast<uint32_t>(stepper.k) || !std::isfinite(s.control_V())) {
            ++stepper.dropped;
            continue;
          }
          loop.record(1e6 * seconds_since(stepper.sent));
          if (stepper.k + 1 < n) {
            plant.apply(s.control_V());
            send_step(stepper.k + 1);
          } else {
            stepper.active = false;
            stepper.watch.finish();
          }
        }
      });
    }

    // The plant as it was before each of the last two trials began: a controller that
    // resumes redoes a trial from there (the supervisor may not have its last record yet).
    std::deque<std::pair<int, roles::PlantRole>> before_trial;
    // With its own servo receive thread, the clock thread runs at that thread's priority too.
    std::optional<realtime::ScopedFifoPriority> clock_priority;
    if (realtime && cfg.realtime.servo_receive_port >= 0) clock_priority.emplace(cfg.realtime.fifo_priority + 1);
    tick.start();
    for (int trial = 1; trial <= cfg.trials; ++trial) {
      while (!before_trial.empty() && before_trial.back().first >= trial) before_trial.pop_back();
      before_trial.emplace_back(trial, plant);
      if (before_trial.size() > 2) before_trial.pop_front();
      plant.begin_trial(trial);
      trial_now = trial;
      int held = 0;
      try {
      if (!realtime) {
        {
          std::lock_guard<std::mutex> lock(stepper.m);
          stepper.trial = trial;
          stepper.active = true;
          stepper.watch.arm();
          send_step(0);
        }
        // A controller that answers nothing for stall_timeout_s is presumed dead: the axis
        // does not move on without it.
        watch_trial(
            stepper.watch,
            [&](int k) {
              step_now = k;
              status.tick(trial, k, dropped + stepper.dropped);
            },
            [&](int) { return cfg.dds.stall_timeout_s; },
            [&] {
              std::lock_guard<std::mutex> lock(stepper.m);
              stepper.active = false;
            },
            [&](int k) {
              throw ControllerLost{"no actuation from the controller (trial " + std::to_string(trial) + ", step " +
                                   std::to_string(k) + ") within " + std::to_string(cfg.dds.stall_timeout_s) + " s"};
            },
            stop);
        std::lock_guard<std::mutex> lock(stepper.m);
        if (!stepper.failure.empty()) throw NodeFailure(stepper.failure);
      } else {
        // Real time: this thread steps on its clock; the callback latches the actuation.
        for (int k = 0; k < n; ++k) {
          measure(trial, k, held);
          standing.trial.store(trial, std::memory_order_relaxed);
          standing.step.store(k, std::memory_order_relaxed);
          standing.dropped.store(dropped, std::memory_order_relaxed);
          tick.advance();  // deadline of this step = next tick
          {
            // The deadline on the system clock too: DDS stamps receptions with it, so an
            // actuation that arrived in time counts as in time even when its callback or
            // this thread ran late.
            const std::int64_t deadline_real_ns = tick.deadline_realtime_ns(&step_budget_s);
            latch.open(run, static_cast<uint32_t>(trial), static_cast<uint32_t>(k), deadline_real_ns);
          }
          const auto t_sent = Clock::now();
          if (!meas_w.write_within(m, cfg.dds.stall_timeout_s)) {
            throw NodeFailure("cannot publish a measurement: the controller acknowledged nothing for " +
                              std::to_string(cfg.dds.stall_timeout_s) + " s");
          }
          worst_wake_late_s = std::max(worst_wake_late_s, tick.sleep_until_deadline());
          // A last look: what was received by the deadline counts even if its callback has
          // not run yet.
          std::int64_t received_ns = 0;
          while (act_r.take(a, &received_ns)) consider(a, received_ns);
          const auto closed = latch.close();
          const bool got = closed.got;
          if (got) {
            u = closed.u;
            loop.record(1e6 * std::chrono::duration<double>(closed.at - t_sent).count());
          }
          dropped += closed.late;
          if (stop.load()) throw Interrupted{};
          if (got) {
            consecutive_late = 0;
          } else {
            ++held;  // hold the last input, as a drive's DAC would
            ++total_held;
            if (step_budget_s < 0.5 * cfg.sample_time_s) ++held_after_late_start;
            standing.held.store(total_held, std::memory_order_relaxed);
            if (++consecutive_late > max_consecutive_late) {
              throw ControllerLost{"no actuation for " + std::to_string(cfg.dds.stall_timeout_s) + " s"};
            }
          }
          if (k + 1 < n) plant.apply(u);
        }
      }
      } catch (const ControllerLost& lost) {
        u = 0.0;  // the safe state: zero input
        const std::string what = lost.why + ": controller presumed dead, input set to zero (safe state)";
        if (cfg.dds.controller_resume_s <= 0) throw NodeFailure(what);
        std::fprintf(stderr, "iterum plant: %s; waiting up to %.0f s for a controller to resume the run\n", what.c_str(),
                     cfg.dds.controller_resume_s);
        status.publish(run, msg::NODE_RUNNING, trial, "controller lost in trial " + std::to_string(trial) +
                                                          ": safe state, waiting for a controller to resume");
        try {
          wait_for(status_r, peer,
                   [&](const msg::NodeStatus& s) { return is_running(s, "controller", run) && identity(s) != controller_id; },
                   cfg.dds.controller_resume_s, stop, "controller to resume the run", other_status, alive);
        } catch (const NodeFailure&) {
          throw NodeFailure(what + "; none resumed the run within " + std::to_string(cfg.dds.controller_resume_s) + " s");
        }
        const int resume = static_cast<int>(peer.trial());
        auto from = std::find_if(before_trial.begin(), before_trial.end(), [&](const auto& b) { return b.first == resume; });
        if (from == before_trial.end()) {
          throw NodeFailure("the controller resumes at trial " + std::to_string(resume) + ", the plant can redo only trial " +
                            std::to_string(before_trial.front().first) + " or " + std::to_string(before_trial.back().first));
        }
        // The dead controller's reader stays matched until its lease runs out, and the
        // measurement writer keeps every sample until all matched readers acknowledge it:
        // go on once it is gone, or the writer's history would fill up.
        const auto lost_at = Clock::now();
        while (meas_w.matched() > 1) {
          if (stop.load()) throw Interrupted{};
          if (seconds_since(lost_at) > cfg.dds.controller_resume_s) {
            throw NodeFailure(what + "; the dead controller's reader did not go within " +
                              std::to_string(cfg.dds.controller_resume_s) + " s");
          }
          alive();
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        reaches(status_r.last_sender(), "the new controller's measurement reader");
        controller_id = identity(peer);
        plant = from->second;
        msg::Actuation stale;
        while (act_r.take(stale)) ++dropped;  // the dead controller's, still queued
        std::fprintf(stderr, "iterum plant: a controller resumed the run at trial %d\n", resume);
        status.publish(run, msg::NODE_RUNNING, resume, "controller resumed at trial " + std::to_string(resume));
        tick.start();  // real time: a new start
        consecutive_late = 0;
        trial = resume - 1;
      }
    }
    if (realtime) {
      std::fprintf(stderr,
                   "iterum plant: %ld held actuations of %ld steps (%ld of them in steps this thread began more than "
                   "half a period late), worst wake-up %.3f ms late\n",
                   total_held, static_cast<long>(n) * cfg.trials, held_after_late_start, worst_wake_late_s * 1e3);
    }
    const auto l = loop.run();
    char line[200];
    std::snprintf(line, sizeof line, "loop (measurement -> actuation): p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.1f ms over %llu steps",
                  l.p50_us, l.p99_us, l.p999_us, l.max_us / 1e3, static_cast<unsigned long long>(l.count));
    std::fprintf(stderr, "iterum plant: %s\n", line);
    heartbeat.reset();
    {
      std::lock_guard<std::mutex> lock(stepper.m);
      dropped += stepper.dropped;  // lockstep: what the callback dropped
      stepper.dropped = 0;
    }
    status.update([&](msg::NodeStatus& st) {
      st.dropped(dropped);
      st.held_actuations(static_cast<unsigned long long>(total_held));
    });
    status.publish(run, msg::NODE_DONE, cfg.trials, line);
    meas_w.wait_acked(2.0);
    status.flush();
  });
}

// Controller: computes u_k from y_k; at each trial boundary publishes the trial's record
// and applies the learning update for the next trial (lockstep: waits for it; real time:
// takes the newest that has arrived).
int run_controller_node(const NodeOptions& opt) {
  return run_node("controller", [&](std::uint64_t& dropped) {
    const auto& cfg = *opt.config;
    const auto& stop = *opt.stop;
    if (cfg.timing == config::TimingMode::kRealtime) {
      std::fprintf(stderr, "iterum controller: %s\n", realtime::prepare_process(cfg.realtime.fifo_priority, cfg.realtime.servo_cpu).c_str());
    }
    dds::Participant part(cfg.dds, "controller");
    const TeardownWatchdog teardown("controller", stop, [] { return last_failure(); });
    StatusPublisher status(part, "controller", cfg);
    auto meas_r = servo_reader<msg::MeasurementPubSubType>(part, cfg, "controller", dds::kMeasurementTopic, 1);
    auto act_w = part.writer<msg::ActuationPubSubType>(dds::kActuationTopic, TopicKind::kServo);
    auto rec_w = part.writer<msg::TrialRecordPubSubType>(dds::kTrialRecordTopic, TopicKind::kTrialData);
    auto upd_r = part.reader<msg::LearningUpdatePubSubType>(dds::kLearningUpdateTopic, TopicKind::kLatched);
    auto rc_r = part.reader<msg::RunControlPubSubType>(dds::kRunControlTopic, TopicKind::kLatched);
    status.publish(opt.run_id, msg::NODE_STARTING, 0, "");

    const auto run = join_run("controller", rc_r, opt, dropped).run_id();
    FailureStatus on_failure(status, run);
    require_matched(dds::wait_until([&] { return act_w.matched() > 0 && meas_r.matched() > 0 && rec_w.matched() > 0; },
                                    cfg.dds.trial_timeout_s, stop),
                    "the plant and the supervisor");

    roles::ControllerRole ctl(cfg);
    const int n = ctl.samples_per_trial();
    const bool realtime = cfg.timing == config::TimingMode::kRealtime;
    // Online estimates go out as they evolve, decimated, for any DDS tool to watch.
    auto est_w = part.writer<msg::ParameterEstimatesPubSubType>(dds::kParameterEstimatesTopic, TopicKind::kLatched);
    msg::ParameterEstimates est;
    est.run_id(run);
    for (const auto& name : roles::estimate_names(cfg)) est.names().push_back(name);
    est.values().resize(est.names().size());
    const int publish_every = cfg.controller.publish_estimates_every;
    msg::LearningUpdate um;
    auto update_ok = [&](const msg::LearningUpdate& s, uint32_t min_trial) {
      return checks::valid_update(s, run, min_trial, static_cast<std::size_t>(n));
    };
    // Where the run stands: the supervisor's status carries the last trial it recorded. A
    // fresh run starts at trial 1; a controller started again after one died resumes after
    // the last trial the supervisor holds (dds.controller_resume_s), replaying its journal.
    auto sup_r = part.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, TopicKind::kLatched);
    msg::NodeStatus sup;
    std::uint64_t other_status = 0;
    wait_for(sup_r, sup, [&](const msg::NodeStatus& s) { return is_running(s, "supervisor", run); },
             cfg.dds.trial_timeout_s, stop, "the supervisor's status", other_status);
    int last_recorded = static_cast<int>(sup.trial());
    // The newest: the durable history holds a few, arriving one after the other. Bounded:
    // the reader also hears every other node's status, so it may never fall quiet.
    const auto settled = Clock::now() + std::chrono::milliseconds(200);
    do {
      while (sup_r.take(sup)) {
        if (is_running(sup, "supervisor", run)) last_recorded = std::max(last_recorded, static_cast<int>(sup.trial()));
      }
    } while (Clock::now() < settled && sup_r.wait(0.05));
    const int first_trial = last_recorded + 1;
    std::optional<supervisor::ControllerJournal> journal;
    if (!opt.out_dir.empty()) journal.emplace(opt.out_dir + "/state/controller", run);
    if (first_trial > cfg.trials) throw NodeFailure("the run is complete: nothing to resume");
    if (first_trial > 1) {
      if (!journal) {
        throw NodeFailure("cannot resume the run at trial " + std::to_string(first_trial) +
                          ": no controller journal (give the results directory, --out)");
      }
      roles::LearningUpdate applied;
      Eigen::VectorXd y;
      for (int i = 1; i < first_trial; ++i) {
        try {
          journal->load(i, applied, y);
        } catch (const supervisor::JournalError& e) {
          throw NodeFailure(std::string("cannot resume the run: ") + e.what());
        }
        if (y.size() != n) throw NodeFailure("cannot resume the run: " + journal->dir() + " holds trials of another length");
        ctl.begin_trial(i, applied);
        for (int k = 0; k < n; ++k) ctl.step(k, y[k]);
      }
      std::fprintf(stderr, "iterum controller: resuming run %llu at trial %d (replayed trials 1-%d from %s)\n",
                   static_cast<unsigned long long>(run), first_trial, first_trial - 1, journal->dir().c_str());
    }
    // The first trial waits for its update in both modes (lockstep: exactly its own; real
    // time: the newest there is).
    const auto first = static_cast<uint32_t>(first_trial);
    wait_for(upd_r, um,
             [&](const msg::LearningUpdate& s) {
               return update_ok(s, 1) && (realtime ? s.apply_to_trial() <= first : s.apply_to_trial() == first);
             },
             cfg.dds.trial_timeout_s, stop, "learning update for trial " + std::to_string(first_trial) + " from the supervisor",
             dropped);
    roles::LearningUpdate update = to_update(um);
    while (realtime && upd_r.take(um)) {
      if (update_ok(um, 1) && um.apply_to_trial() <= first && static_cast<int>(um.apply_to_trial()) > update.apply_to_trial) {
        update = to_update(um);
      }
    }

    msg::TrialRecord rec;
    int trial_now = 0;  // as the plant's: alive while blocked
    const std::function<std::string()> alive = [&] {
      status.tick(trial_now, 0, dropped);
      return std::string();
    };

    // The servo answer runs on Fast DDS' receive thread, inside the measurement reader's
    // callback: a thread hand-off less per step (BENCHMARKS.md section 6). This thread arms
    // it for a trial and waits for the trial's last step. Everything in `servo` is guarded
    // by servo.m, so the callback and this thread never touch the controller at once; only
    // the callback takes from the reader (this thread would otherwise wait for Fast DDS'
    // reader lock while holding servo.m, which the callback may be waiting for).
    struct Servo {
      std::mutex m;
      TrialWatch watch;
      int trial = 0;       // trial being answered; 0 between trials
      int answered = 0;    // the last trial whose every step was answered
      int next_step = 0;
      std::string failure;
      uint32_t held = 0;
      roles::LimitCounts limits;
      std::atomic<std::uint64_t> dropped{0};  // also read by the beat, outside the lock
      std::vector<msg::Measurement> early;  // the next trial's first steps, before it is armed
      msg::Measurement sample;
      msg::Actuation a;
    } servo;
    servo.a.run_id(run);
    servo.answered = first_trial - 1;
    servo.early.reserve(4096);  // as deep as the servo reader's history (qos.cpp)
    auto answer = [&](const msg::Measurement& s) {  // with servo.m held; s is the awaited step
      const int k = servo.next_step;
      servo.held = s.held_actuations();
      servo.limits = {static_cast<int>(s.saturated()), static_cast<int>(s.end_stop())};
      servo.a.trial(s.trial());
      servo.a.step(s.step());
      servo.a.control_V(ctl.step(k, s.position_m()));
      if (!act_w.write_within(servo.a, cfg.dds.stall_timeout_s)) {
        servo.failure = "cannot publish an actuation: the plant acknowledged nothing for " +
                        std::to_string(cfg.dds.stall_timeout_s) + " s";
      } else if (ctl.has_estimates() && (k % publish_every == 0 || k + 1 == n)) {
        const auto& row = ctl.record().estimates.row(k);
        for (Eigen::Index j = 0; j < row.size(); ++j) est.values()[static_cast<std::size_t>(j)] = row[j];
        est.trial(s.trial());
        est.step(s.step());
        est_w.write(est);
      }
      servo.next_step = k + 1;
      servo.watch.step.store(servo.next_step, std::memory_order_relaxed);
      if (servo.next_step == n || !servo.failure.empty()) {
        servo.answered = servo.trial;
        servo.trial = 0;
        servo.watch.finish();
      }
    };
    auto in_order = [&](const msg::Measurement& s, int trial, std::size_t step) {
      return s.run_id() == run && s.trial() == static_cast<uint32_t>(trial) && s.step() == step &&
             std::isfinite(s.position_m());
    };
    const dds::Listening listening = part.listen(meas_r, [&] {
      std::lock_guard<std::mutex> lock(servo.m);
      while (meas_r.take(servo.sample)) {
        const auto& s = servo.sample;
        if (servo.trial != 0 && in_order(s, servo.trial, static_cast<std::size_t>(servo.next_step))) {
          answer(s);
        } else if (servo.trial == 0 && servo.failure.empty() && servo.early.size() < servo.early.capacity() &&
                   in_order(s, servo.answered + 1, servo.early.size())) {
          servo.early.push_back(s);  // the plant has begun the next trial (real time)
        } else {
          ++servo.dropped;
        }
      }
    });
    std::optional<realtime::CpuWakeGuard> awake;  // see the plant's
    if (realtime && cfg.realtime.keep_cpus_awake) {
      awake.emplace();
      std::fprintf(stderr, "iterum controller: %s\n", awake->description().c_str());
    }
    // Actuations must reach the plant before it is told to start: act_w.matched() may count
    // another participant's reader (a monitor, a probe), so wait for the plant's own, named
    // by the participant its status comes from.
    // A reader of its own: the status topic's durable history gives it the plant's latest.
    auto plant_r = part.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, TopicKind::kLatched);
    msg::NodeStatus plant_status;
    wait_for(plant_r, plant_status,
             [&](const msg::NodeStatus& s) { return s.role() == "plant" && (s.run_id() == run || s.run_id() == opt.run_id); },
             cfg.dds.trial_timeout_s, stop, "the plant's status", other_status, [&] {
               status.tick(0, 0, dropped);
               return std::string();
             });
    const dds::PeerId plant_node = plant_r.last_sender();
    require_matched(dds::wait_until([&] { return act_w.matched_with(plant_node); }, cfg.dds.trial_timeout_s, stop),
                    "the plant's actuation reader");
    // Running (the plant's first measurement waits for this): the callback is attached.
    // The status' trial tells the plant where to start.
    status.publish(run, msg::NODE_RUNNING, first_trial, first_trial > 1 ? "resumed" : "");

    // Arms the servo for a trial: what arrived before it was armed is answered first.
    Clock::time_point t0{};
    auto arm = [&](int trial) {
      ctl.begin_trial(trial, update);
      trial_now = trial;
      t0 = Clock::now();
      std::lock_guard<std::mutex> lock(servo.m);
      servo.trial = trial;
      servo.next_step = 0;
      servo.watch.arm();
      for (const auto& e : servo.early) {
        if (servo.trial != 0) answer(e);
      }
      servo.early.clear();
    };
    // Real time: the next trial is armed as soon as one ends, and this thread journals and
    // publishes the finished one (`finished`, handed out by take_record: no copy) while the
    // callback answers the next, below the callback's priority: the boundary costs the servo
    // no step.
    roles::TrialData finished = ctl.record();  // sized once, here
    roles::LearningUpdate applied;             // the update the finished trial ran with, once replaced
    if (realtime) {
      std::fprintf(stderr, "iterum controller: records and journal off the servo path: %s\n",
                   realtime::leave_servo_path(cfg.realtime.fifo_priority).c_str());
    }
    bool armed = false;
    for (int trial = first_trial; trial <= cfg.trials; ++trial) {
      if (!armed) arm(trial);
      armed = false;
      {
        const auto allowed_s = [&](int k) {
          return cfg.dds.stall_timeout_s + (trial == first_trial && k == 0 ? cfg.dds.controller_resume_s : 0.0);
        };
        // A plant that sends nothing for stall_timeout_s is presumed dead. A controller
        // replacing a dead one (any may be, with controller_resume_s) gets its first
        // measurement once the plant has seen the dead one's reader go.
        watch_trial(
            servo.watch, [&](int k) { status.tick(trial, k, dropped + servo.dropped); }, allowed_s,
            [&] {
              std::lock_guard<std::mutex> lock(servo.m);
              servo.trial = 0;
            },
            [&](int k) {
              throw NodeFailure("no measurement from the plant (trial " + std::to_string(trial) + ", step " +
                                std::to_string(k) + ") within " + std::to_string(allowed_s(k)) + " s");
            },
            stop);
        std::lock_guard<std::mutex> lock(servo.m);
        if (!servo.failure.empty()) throw NodeFailure(servo.failure);
      }
      const uint32_t held = servo.held;
      const roles::LimitCounts limits = servo.limits;
      const double wall_time_s = seconds_since(t0);
      const auto next = static_cast<uint32_t>(trial + 1);
      const bool ahead = realtime && trial < cfg.trials;
      bool newer = false;  // real time: an update newer than the finished trial's arrived
      if (ahead) {
        ctl.take_record(finished);
        // Never wait; the newest update that has arrived wins. Newest by the trial it is
        // for: the guard's fallback (an older update re-issued for a later trial) replaces
        // the update it condemned.
        while (upd_r.take(um)) {
          if (update_ok(um, 1) && static_cast<int>(um.apply_to_trial()) > update.apply_to_trial) {
            if (!newer) std::swap(applied, update);  // `applied`: the finished trial's
            newer = true;
            update = to_update(um);
          } else if (!update_ok(um, 1)) {
            ++dropped;
          }
        }
        arm(trial + 1);
        armed = true;
      }
      auto& d = ahead ? finished : ctl.record();
      // Journaled before the record goes out: whatever the supervisor holds, a restarted
      // controller can replay.
      if (journal) {
        try {
          journal->completed(trial, newer ? applied : update, d.position_m);
        } catch (const std::exception& e) {
          throw NodeFailure(std::string("cannot journal trial ") + std::to_string(trial) + ": " + e.what());
        }
      }
      d.wall_time_s = wall_time_s;
      d.held_actuations = static_cast<int>(held);
      d.limits = limits;
      to_message(d, run, rec);
      if (!rec_w.write_within(rec, cfg.dds.trial_timeout_s)) throw NodeFailure("cannot publish the trial record");
      if (trial == cfg.trials) break;
      if (!realtime) {
        // Lockstep barrier: trial i+1 starts with the update learned from trial i.
        wait_for(upd_r, um, [&](const msg::LearningUpdate& s) { return update_ok(s, next) && s.apply_to_trial() == next; },
                 cfg.dds.trial_timeout_s, stop, "learning update for trial " + std::to_string(next), dropped, alive);
        update = to_update(um);
      }
    }
    rec_w.wait_acked(cfg.dds.trial_timeout_s);
    act_w.wait_acked(2.0);
    {
      std::lock_guard<std::mutex> lock(servo.m);
      dropped += servo.dropped;
    }
    status.update([&](msg::NodeStatus& st) { st.dropped(dropped); });
    status.publish(run, msg::NODE_DONE, cfg.trials, "");
    status.flush();
  });
}

// Supervisor: owns the run (RunControl), learns between trials, writes the results. It
// journals every record it learns from; restarted on the same results directory it
// replays the journal and resumes where it died (the others wait at the barrier).
int run_supervisor_node(const NodeOptions& opt) {
  return run_node("supervisor", [&](std::uint64_t& dropped) {
    const auto& cfg = *opt.config;
    const auto& stop = *opt.stop;
    const auto t_start = Clock::now();
    const std::uint64_t fresh_run =
        std::random_device{}() | (static_cast<std::uint64_t>(std::random_device{}()) << 32) | 1;

    supervisor::Experiment exp(cfg, opt.out_dir, stdout);
    supervisor::SupervisorJournal journal(opt.out_dir, cfg.digest, opt.run_id, fresh_run);
    const std::uint64_t run = journal.run_id();

    // Replay: the same records through the same Experiment, in the same order.
    roles::LearningUpdate latest = exp.initial_update();
    std::map<int, roles::TrialData> replayed;
    int last_recorded = 0;
    bool learn_pending = false;
    for (const auto& e : journal.events()) {
      if (e.kind == supervisor::JournalEvent::Kind::kRecord) {
        roles::TrialData d = journal.load(e.trial);
        exp.record(d);
        last_recorded = e.trial;
        replayed[e.trial] = std::move(d);
        learn_pending = true;
      } else {
        std::string why;
        auto u = exp.learn(replayed.at(e.trial), e.trial + 1, &why);
        latest = u ? std::move(*u) : exp.last_good_update(e.trial + 1);
        learn_pending = false;
      }
    }
    if (journal.resumed()) {
      std::fprintf(stderr, "iterum supervisor: resuming run %llu after trial %d from %s/state\n",
                   static_cast<unsigned long long>(run), last_recorded, opt.out_dir.c_str());
    }

    dds::Participant part(cfg.dds, "supervisor");
    const TeardownWatchdog teardown("supervisor", stop, [] { return last_failure(); });
    StatusPublisher status(part, "supervisor", cfg);
    auto rc_w = part.writer<msg::RunControlPubSubType>(dds::kRunControlTopic, TopicKind::kLatched);
    auto upd_w = part.writer<msg::LearningUpdatePubSubType>(dds::kLearningUpdateTopic, TopicKind::kLatched);
    auto rec_r = part.reader<msg::TrialRecordPubSubType>(dds::kTrialRecordTopic, TopicKind::kTrialData);
    PeerWatch peers(part, run, cfg.dds.stall_timeout_s, cfg.dds.controller_resume_s);
    const std::function<std::string()> watchdog = [&] { return peers.check(); };

    msg::RunControl rc;
    rc.run_id(run);
    rc.command(msg::RUN_START);
    rc.trials(static_cast<uint32_t>(cfg.trials));
    rc.samples_per_trial(static_cast<uint32_t>(cfg.samples_per_trial()));
    rc.config_digest(std::to_string(cfg.digest));
    rc_w.write(rc);
    msg::LearningUpdate um;
    to_message(latest, run, um);  // the initial update, or the last one learned before a restart
    upd_w.write(um);
    status.publish(run, msg::NODE_RUNNING, last_recorded, journal.resumed() ? "resumed" : "");

    const bool realtime = cfg.timing == config::TimingMode::kRealtime;
    const auto n = static_cast<std::size_t>(cfg.samples_per_trial());
    msg::TrialRecord rec;
    roles::TrialData d, newest;
    std::string last_why;  // a reason is reported once, not every trial
    auto learn_and_publish = [&](const roles::TrialData& from) {
      if (cfg.supervisor.artificial_delay_s > 0) {
        std::this_thread::sleep_for(std::chrono::duration<double>(cfg.supervisor.artificial_delay_s));
      }
      std::string why;
      auto u = exp.learn(from, from.trial + 1, &why);
      if (!u) {
        // Never leave the loop without an update for the next trial: the last good one again.
        if (why != last_why) {
          std::fprintf(stderr, "iterum supervisor: trial %d not learned from (%s); the last good update stays\n",
                       from.trial, why.c_str());
        }
        last_why = why;
        u = exp.last_good_update(from.trial + 1);
      }
      to_message(*u, run, um);
      if (!upd_w.write_within(um, cfg.dds.trial_timeout_s)) throw NodeFailure("cannot publish the learning update");
      journal.learned(from.trial);
    };
    // A learning step the previous supervisor died in the middle of.
    if (learn_pending && last_recorded < cfg.trials) learn_and_publish(replayed.at(last_recorded));
    replayed.clear();

    // A record is the next one (lockstep), or any newer one (real time); older ones are
    // the durable history a restarted supervisor receives again: already journaled.
    auto record_ok = [&](const msg::TrialRecord& s) {
      return s.run_id() == run &&
             (static_cast<int>(s.trial()) == last_recorded + 1 || (realtime && static_cast<int>(s.trial()) > last_recorded));
    };
    auto already_have = [&](const msg::TrialRecord& s) {
      return s.run_id() == run && static_cast<int>(s.trial()) <= last_recorded;
    };
    // What a failing run leaves: every finished trial's files, and a summary saying why.
    struct Finish {
      supervisor::Experiment& exp;
      Clock::time_point t0;
      std::string status = "failed";
      ~Finish() {
        try {
          exp.finish("distributed", seconds_since(t0), status);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "iterum supervisor: cannot write the summary: %s\n", e.what());
        }
      }
    } finish{exp, t_start};
    try {
    while (last_recorded < cfg.trials) {
      wait_for(rec_r, rec,
               [&](const msg::TrialRecord& s) {
                 if (already_have(s)) return Sample::kSkip;
                 // Malformed (wrong length, non-finite): dropped and counted, never learned from.
                 return record_ok(s) && checks::to_trial(s, n, d) ? Sample::kUse : Sample::kDrop;
               },
               cfg.dds.trial_timeout_s, stop, "trial record " + std::to_string(last_recorded + 1) + " from the controller",
               dropped, watchdog);
      bool have_newest = false;
      do {  // real time: drain every record that has queued up, learn from the newest
        if (already_have(rec)) continue;
        if (!record_ok(rec) || !checks::to_trial(rec, n, d)) {
          ++dropped;
          continue;
        }
        journal.record(d);
        const auto fig = exp.record(d);
        last_recorded = d.trial;
        newest = d;
        have_newest = true;
        status.update([&](msg::NodeStatus& st) {
          st.e_max(fig.metrics.e_max);
          st.e_rms(fig.metrics.e_rms);
          st.dropped(dropped);
        });
        status.publish(run, msg::NODE_RUNNING, last_recorded, "");
      } while (realtime && rec_r.take(rec));
      if (have_newest && last_recorded < cfg.trials) learn_and_publish(newest);
    }
    } catch (const NodeFailure& e) {
      finish.status = std::string("failed: ") + e.what();
      throw;
    } catch (const Interrupted&) {
      finish.status = "interrupted";
      throw;
    }
    finish.status = "complete";
    rc.command(msg::RUN_STOP);
    rc_w.write(rc);
    upd_w.wait_acked(2.0);
    rc_w.wait_acked(2.0);
    status.publish(run, msg::NODE_DONE, cfg.trials, "");
    status.flush();
  });
}

}  // namespace iterum::nodes
