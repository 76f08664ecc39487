#include "components/node_support.hpp"

#include <cmath>
#include <limits>

#include "components/messages.hpp"
#include "components/plant_parts.hpp"
#include "components/realtime.hpp"

namespace iterum::nodes {
using dds::TopicKind;

StatusPublisher::StatusPublisher(dds::Participant& p, std::string role, const config::ExperimentConfig& cfg)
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

int StatusPublisher::trial() {
  std::lock_guard<std::mutex> lock(m_);
  return static_cast<int>(s_.trial());
}

void StatusPublisher::publish(std::uint64_t run, msg::NodeState state, int trial, const std::string& text) {
  std::lock_guard<std::mutex> lock(m_);
  s_.run_id(run);
  s_.state(state);
  s_.trial(static_cast<uint32_t>(trial));
  s_.message(text);
  send();
}

// tick() and beat() skip a beat rather than wait while another thread sends: a status
// write can block for seconds in Fast DDS' shared-memory transport towards a dead peer's
// ports (seen: 3.8 s), and the node's thread must not wait for it (a controller at the
// barrier would take the restarted supervisor's update that much later).
void StatusPublisher::tick(int trial, int step, std::uint64_t dropped) {
  const auto now = Clock::now();
  // With a heartbeat the fields are filled in at the beat's own pace, whoever sends: tied
  // to next_, the beat (phase-locked to it) won nearly every time and a lockstep plant's
  // status said trial 0 all run long (monitor_shows_nodes).
  const bool beating = beating_.load(std::memory_order_relaxed);
  std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
  if (!lock.owns_lock() || now < (beating ? fill_next_ : next_)) return;
  s_.trial(static_cast<uint32_t>(trial));
  s_.step(static_cast<uint32_t>(step));
  s_.dropped(dropped);
  fill_next_ = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kStatusPeriod / 10));
  // Once a heartbeat thread beats, it sends (within a fifth of the period): the ticking
  // thread must not block in the write either. Seen in realtime_supervisor_death (load 11):
  // a real-time controller took 1.5 s over a trial while the killed supervisor's reader was
  // still matched, armed the next one 1 s late and never got its first measurement; the
  // main thread's own status write is the one thing there that waits on that reader.
  if (!beating) send();
}

void StatusPublisher::beat() {
  beating_.store(true, std::memory_order_relaxed);
  const auto now = Clock::now();
  std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
  if (lock.owns_lock() && now >= next_) send();
}

void StatusPublisher::waiting(const char* role) {
  std::lock_guard<std::mutex> lock(m_);
  if (s_.waiting_for() == role) return;
  s_.waiting_for(role);
  waiting_since_ = Clock::now();
}

void StatusPublisher::send() {
  s_.waiting_s(s_.waiting_for().empty() ? 0.0 : seconds_since(waiting_since_));
  // The loop's period since the last status (take_period: one thread at a time, m_ held);
  // a status sent again within moments (a change of state) keeps the figures it has.
  if (const auto l = loop_ ? loop_->take_period() : components::LatencySummary{}; l.count > 0) {
    s_.loop_p50_us(l.p50_us);
    s_.loop_p99_us(l.p99_us);
    s_.loop_max_us(l.max_us);
  }
  w_.write(s_);
  next_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kStatusPeriod));
}

EventPublisher::EventPublisher(dds::Participant& p, std::string role)
    : w_(p.writer<msg::RunEventPubSubType>(dds::kRunEventTopic, TopicKind::kEvents)), role_(std::move(role)) {}

void EventPublisher::publish(std::uint64_t run, int trial, msg::RunEventKind kind, const std::string& text) {
  msg::RunEvent e = run_event(run, role_, trial, kind, text);
  // An event no one acknowledges (no launcher) is not worth failing the run for.
  if (!w_.write(e)) log::warn("cannot publish the run event \"{}\"", text);
}

Every::Every(double period_s, std::function<void()> f)
    : thread_([this, period_s, f = std::move(f)] {
        std::unique_lock<std::mutex> lock(m_);
        const auto period = std::chrono::duration<double>(period_s);
        while (!cv_.wait_for(lock, period, [this] { return stop_; })) {
          lock.unlock();
          f();
          lock.lock();
        }
      }) {}

Every::~Every() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  cv_.notify_one();
  thread_.join();
}

std::unique_ptr<Every> heartbeat(StatusPublisher& status, const config::ExperimentConfig& cfg) {
  const bool realtime = cfg.timing == config::TimingMode::kRealtime;
  const int priority = cfg.realtime.fifo_priority;
  return std::make_unique<Every>(StatusPublisher::kStatusPeriod / 5, [&status, realtime, priority, first = true]() mutable {
    if (first && realtime) realtime::leave_servo_path(priority);
    first = false;
    status.beat();
  });
}

void PeerView::saw(const msg::NodeStatus& s, Clock::time_point at) {
  if (run_ == 0 || s.run_id() != run_) return;
  Seen& v = seen_[s.role()];
  v.status = s;
  v.at = at;
  const bool active = s.state() != msg::NODE_DONE && s.state() != msg::NODE_FAILED;
  if (active && !s.waiting_for().empty()) v.elsewhere_at = at;
}

const msg::NodeStatus* PeerView::latest(const std::string& role) const {
  const auto it = seen_.find(role);
  return it == seen_.end() ? nullptr : &it->second.status;
}

double PeerView::silent_s(const std::string& role, Clock::time_point now) const {
  const auto it = seen_.find(role);
  return it == seen_.end() ? std::numeric_limits<double>::infinity()
                           : std::chrono::duration<double>(now - it->second.at).count();
}

Clock::time_point PeerView::waiting_elsewhere_at(const std::string& role, const std::string& me) const {
  const auto it = seen_.find(role);
  if (it == seen_.end()) return {};
  const msg::NodeStatus& s = it->second.status;
  // The latest status decides: a peer now waiting for `me` is no longer excused.
  if (s.waiting_for().empty() || s.waiting_for() == me || s.state() == msg::NODE_DONE ||
      s.state() == msg::NODE_FAILED) {
    return {};
  }
  return it->second.elsewhere_at;
}

std::string PeerView::describe(const std::string& role, Clock::time_point now) const {
  const msg::NodeStatus* s = latest(role);
  if (!s) return "nothing heard from the " + role;
  const double quiet = silent_s(role, now);
  char b[320];
  if (s->state() == msg::NODE_FAILED) {
    std::snprintf(b, sizeof b, "the %s stopped: %s", role.c_str(), s->message().c_str());
  } else if (s->state() == msg::NODE_DONE) {
    std::snprintf(b, sizeof b, "the %s is done", role.c_str());
  } else if (quiet > 2 * StatusPublisher::kStatusPeriod + 1.0) {
    std::snprintf(b, sizeof b, "the %s is silent for %.1f s", role.c_str(), quiet);
  } else if (!s->waiting_for().empty()) {
    std::snprintf(b, sizeof b, "the %s waits for the %s (for %.1f s, heard %.1f s ago)", role.c_str(),
                  s->waiting_for().c_str(), s->waiting_s(), quiet);
  } else {
    std::snprintf(b, sizeof b, "the %s is alive (heard %.1f s ago)", role.c_str(), quiet);
  }
  return b;
}

void PeerTable::saw(const msg::NodeStatus& s, Clock::time_point at) {
  if (s.run_id() != run_ || (!components::is_plant_role(s.role()) && s.role() != "controller")) return;
  auto& p = peers_[s.role()];
  p.seen = at;
  p.state = s.state();
  p.trial = s.trial();
  p.step = s.step();
  p.message = s.message();
}

PeerTable::Blame PeerTable::blame(Clock::time_point now) const {
  // A peer that failed says why (e.g. the controller: no measurement from the plant).
  for (const auto& [role, p] : peers_) {
    if (p.state == msg::NODE_FAILED) return {role, "the " + role + " stopped: " + p.message};
  }
  const auto quiet_s = [&](const Peer& p) { return std::chrono::duration<double>(now - p.seen).count(); };
  // The one silent the longest is the one to blame (the other may have given up on it).
  const std::string* worst = nullptr;
  double longest = 0.0;
  // During a takeover the plant's status can be late too: its writes to the dead
  // controller's shared-memory ports stall until that lease runs out (seen: > 2 s). A
  // dead plant is still named at once: the controller's NODE_FAILED says so.
  const double allowed = silence_s_ + controller_resume_s_;
  for (const auto& [role, p] : peers_) {
    const double quiet = quiet_s(p);
    if (p.state != msg::NODE_DONE && quiet > allowed && quiet > longest) {
      longest = quiet;
      worst = &role;
    }
  }
  if (!worst) return {};
  // A peer's death can hold up the survivor's status as well: Fast DDS' shared-memory
  // transport checks a dead reader's ports when it sends to them, and a surviving
  // controller's status write was seen blocked for 3.8 s. So when the other servo peer
  // fell quiet within kSameTimeS of this one, silence does not say which of them died:
  // wait up to kTieBreakS longer for the survivor's next status or its NODE_FAILED.
  for (const auto& [role, other] : peers_) {
    if (role == *worst || other.state == msg::NODE_DONE) continue;
    if (quiet_s(other) > longest - kSameTimeS && longest <= allowed + kTieBreakS) return {};
  }
  const Peer& p = peers_.at(*worst);
  return {*worst, presumed_dead_text(*worst, longest, p.trial, p.step)};
}

Outcome join_run(dds::Reader<msg::RunControl>& rc, const NodeOptions& opt, std::uint64_t& dropped,
                 msg::RunControl& joined) {
  const auto& cfg = *opt.config;
  const std::string digest = std::to_string(cfg.digest);
  std::string refused;  // a run this node cannot join: said once, and the node stops
  Outcome o = wait_for(
      rc, joined,
      [&](const msg::RunControl& s) {
        if (s.command() != msg::RUN_START) return false;
        if (opt.run_id != 0 && s.run_id() != opt.run_id) return false;
        if (s.protocol_version() != msg::NODE_PROTOCOL_VERSION) {
          refused = "run " + std::to_string(s.run_id()) + " speaks node protocol version " +
                    std::to_string(s.protocol_version()) + ", this node version " + std::to_string(msg::NODE_PROTOCOL_VERSION) +
                    " (docs/PLANT-PROTOCOL.md): run nodes of one Iterum version";
          return false;
        }
        if (s.config_digest() != digest) {
          log::warn("ignoring run {}: configured differently (digest {}, ours {})", s.run_id(), s.config_digest(), digest);
          return false;
        }
        return true;
      },
      cfg.dds.trial_timeout_s, *opt.stop, "run start from the supervisor", dropped, [&] { return refused; });
  if (!o.ok()) return o;
  log::info("joined run {} on DDS domain {}", joined.run_id(), cfg.dds.domain_id);
  return {};
}

namespace {
template <class PubSub>
dds::Reader<typename PubSub::type> servo_reader(dds::Participant& part, const config::ExperimentConfig& cfg,
                                                const char* topic, int port_offset) {
  if (cfg.timing != config::TimingMode::kRealtime || cfg.realtime.servo_receive_port < 0) {
    return part.reader<PubSub>(topic, TopicKind::kServo);
  }
  const realtime::ScopedFifoPriority above(cfg.realtime.fifo_priority + 1);  // the new thread inherits it
  const std::string& address = cfg.dds.interfaces.front();
  const int port = cfg.realtime.servo_receive_port + port_offset;
  auto r = part.servo_reader<PubSub>(topic, address, port);
  log::info("servo samples on a receive thread of their own (UDP {}:{}, {})", address, port,
            above.raised() ? "SCHED_FIFO " + std::to_string(cfg.realtime.fifo_priority + 1)
                           : std::string("priority unchanged: not permitted"));
  return r;
}
}  // namespace

dds::Reader<msg::Measurement> measurement_reader(dds::Participant& part, const config::ExperimentConfig& cfg) {
  return servo_reader<msg::MeasurementPubSubType>(part, cfg, dds::kMeasurementTopic, 1);
}

dds::Reader<msg::Actuation> actuation_reader(dds::Participant& part, const config::ExperimentConfig& cfg, int plant_axis) {
  return servo_reader<msg::ActuationPubSubType>(part, cfg, dds::kActuationTopic, plant_axis > 0 ? 1 + plant_axis : 0);
}

void prepare_realtime_process(const config::ExperimentConfig& cfg) {
  if (cfg.timing != config::TimingMode::kRealtime) return;
  log::info("{}", realtime::prepare_process(cfg.realtime.fifo_priority, cfg.realtime.servo_cpu));
}

}  // namespace iterum::nodes
