// Servo-loop transport floor (issue "Performance", part 1): a ping-pong between two
// processes with exactly the servo topics' types and QoS. The ping side plays the plant
// (iterum::msg::Measurement out, iterum::msg::Actuation back), the pong side the
// controller. Method and figures: BENCHMARKS.md.
//
//   transport_pingpong --domain 200 [--round-trips 20000] [--rounds 4] [--warmup 1000]
//                      [--out FILE.csv|.json] [--transports shm_udp,udp] [--variants waitset,...]
//
// The program forks and execs itself with --pong for every (transport, variant), one
// after the other on the same domain id (200-209 only), in --rounds interleaved rounds:
// each round runs every (transport, variant) with round-trips/rounds round trips, and the
// rounds are pooled, so a burst of load on the shared machine does not hit one variant
// only; the medians of the rounds are reported too (their spread is the noise). Variants
// (the ping side always does what the plant does, write_within() then take()/wait(),
// except in listener_both):
//   waitset          iterum::dds::Participant, Writer/Reader of components/dds.hpp, the
//                    reply side as the controller does it today: wait_for_unread_message
//                    (Reader::wait, at most 0.1 s), then take. The project as it is.
//   waitset_raw      the same, with the endpoints built by this file the way dds.cpp builds
//                    them (participant_qos, writer_qos/reader_qos(kServo)): the control for
//                    the variants below, which need endpoints Participant does not expose.
//   listener         the reply written inside on_data_available (DataReaderListener).
//   listener_both    both sides event driven: the ping side's listener also takes the
//                    reply, records the round trip and writes the next ping.
//   waitset_ds_auto, listener_ds_auto
//                    as waitset_raw / listener with DataWriterQos/DataReaderQos
//                    data_sharing().automatic() on all four endpoints: Fast DDS' default,
//                    with which the servo topics (bounded, plain, keyless,
//                    PREALLOCATED_WITH_REALLOC) use data-sharing delivery between processes
//                    of one host, with either transport. writer_qos/reader_qos turn it off
//                    (measured slower here; BENCHMARKS.md).
//   waitset_ds_off, listener_ds_off (only when named in --variants)
//                    the same with data_sharing().off(): equal to the project's variants
//                    as long as writer_qos/reader_qos turn data sharing off.
// Whether data-sharing delivery was in use is checked, not assumed: a reader matched with
// data sharing maps the remote writer's /dev/shm/fast_datasharing_<guid prefix>_* segment;
// each side looks for a mapped segment of a participant other than its own in
// /proc/self/maps after the run ("ds" columns: ping's reader / pong's reader).
//
// Paced (--paced HZ, issue "Performance", part 3): the plant's real-time loop with nothing of
// the plant in it. The ping side's thread wakes on absolute clock_nanosleep deadlines 1/HZ
// apart (realtime::PeriodicClock, the plant's) and writes step k's Measurement; the pong
// answers inside its callback (the listener variant: the controller's way); the ping's
// actuation reader latches the answer in its callback, as the plant's does, and a last look
// at the deadline takes what arrived. An answer not received (DDS' reception timestamp) by
// the next tick is a miss. Both processes run as the servo nodes do in real time:
// realtime::prepare_process(--fifo, default 40) before the participant is made, and
// CpuWakeGuard. --seconds (default 30) of paced steps after --warmup paced steps that are
// not counted. So the misses of this and of `iterum run` at the same rate, in one run, tell
// how many of the loop's misses are the transport's and the machine's, and how many ours.
//
// Round-trip time: steady_clock from just before the ping's write() to the return of the
// take() that yields the matching reply (same step). A warm-up (default 1000 round trips,
// re-sending after 0.2 s of silence, since the first pings may go out before the peer's
// writer has matched) precedes each round's measured round trips; in the measured part a
// reply missing for 10 s fails the variant. Output: one "RESULT ..." line per variant
// (key=value), a Markdown table, and with --out a CSV (or JSON if FILE ends in .json).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/child_process.hpp"
#include "components/actuation_latch.hpp"
#include "core/config.hpp"
#include "components/dds.hpp"
#include "components/loop_stats.hpp"
#include "components/qos.hpp"
#include "components/realtime.hpp"
#include "iterumPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace msg = iterum::msg;
using iterum::dds::TopicKind;
using Clock = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;

constexpr std::uint32_t kStopTrial = 0xFFFFFFFFu;  // Measurement.trial of the "stop" ping
constexpr double kWarmupResendS = 0.2;
constexpr double kMeasuredTimeoutS = 10.0;
constexpr double kWriteTimeoutS = 10.0;
constexpr double kMatchTimeoutS = 20.0;

enum class DataSharing { kProject, kOff, kAuto };  // as writer_qos/reader_qos say, or forced

struct Variant {
  const char* name;
  bool project_participant;  // iterum::dds::Participant and its wrappers
  bool pong_listener;        // reply inside on_data_available
  bool ping_listener;        // ping side event driven too
  DataSharing data_sharing;
  bool by_default;           // run without --variants
};

const Variant kVariants[] = {
    {"waitset", true, false, false, DataSharing::kProject, true},
    {"waitset_raw", false, false, false, DataSharing::kProject, true},
    {"listener", false, true, false, DataSharing::kProject, true},
    {"listener_both", false, true, true, DataSharing::kProject, true},
    {"waitset_ds_auto", false, false, false, DataSharing::kAuto, true},
    {"listener_ds_auto", false, true, false, DataSharing::kAuto, true},
    {"waitset_ds_off", false, false, false, DataSharing::kOff, false},
    {"listener_ds_off", false, true, false, DataSharing::kOff, false},
};

const Variant* find_variant(const std::string& name) {
  for (const Variant& v : kVariants) {
    if (name == v.name) return &v;
  }
  return nullptr;
}

iterum::config::DdsConfig dds_config(int domain, const std::string& transport) {
  iterum::config::DdsConfig cfg;  // the project's defaults: 127.0.0.1 only, multicast discovery
  cfg.domain_id = domain;
  if (transport == "shm_udp") {
    cfg.transport = iterum::config::Transport::kSharedMemoryAndUdp;
  } else if (transport == "udp") {
    cfg.transport = iterum::config::Transport::kUdp;
  } else {
    throw std::runtime_error("unknown transport " + transport + " (shm_udp or udp)");
  }
  return cfg;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ---- endpoints ---------------------------------------------------------------------------

// Endpoints built as components/dds.cpp builds them (same participant_qos, default
// publisher/subscriber/topic QoS, writer_qos/reader_qos(kServo)), optionally with data
// sharing off and a listener on the reader.
class RawEndpoints {
 public:
  RawEndpoints(const iterum::config::DdsConfig& cfg, const std::string& role, bool ping, DataSharing data_sharing,
               fdds::DataReaderListener* listener) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(cfg.domain_id),
                                               iterum::dds::participant_qos(cfg, "iterum " + role, role));
    if (!participant_) throw std::runtime_error("cannot create a participant");
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::TypeSupport mt(new msg::MeasurementPubSubType()), at(new msg::ActuationPubSubType());
    mt.register_type(participant_);
    at.register_type(participant_);
    auto* meas = participant_->create_topic(iterum::dds::kMeasurementTopic, mt.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* act = participant_->create_topic(iterum::dds::kActuationTopic, at.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos wq = iterum::dds::writer_qos(TopicKind::kServo);
    fdds::DataReaderQos rq = iterum::dds::reader_qos(TopicKind::kServo);
    if (data_sharing == DataSharing::kOff) {
      wq.data_sharing().off();
      rq.data_sharing().off();
    } else if (data_sharing == DataSharing::kAuto) {
      wq.data_sharing().automatic();
      rq.data_sharing().automatic();
    }
    const fdds::StatusMask mask = listener ? fdds::StatusMask::data_available() : fdds::StatusMask::none();
    // The order of the nodes: the plant creates its writer first, the controller its reader.
    if (ping) {
      writer_ = publisher_->create_datawriter(meas, wq);
      reader_ = subscriber_->create_datareader(act, rq, listener, mask);
    } else {
      reader_ = subscriber_->create_datareader(meas, rq, listener, mask);
      writer_ = publisher_->create_datawriter(act, wq);
    }
    if (!writer_ || !reader_) throw std::runtime_error("cannot create the servo endpoints");
  }
  ~RawEndpoints() {
    if (participant_) {
      if (reader_) reader_->set_listener(nullptr);
      participant_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }
  RawEndpoints(const RawEndpoints&) = delete;
  RawEndpoints& operator=(const RawEndpoints&) = delete;
  fdds::DataWriter* writer() const { return writer_; }
  fdds::DataReader* reader() const { return reader_; }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

// Did our reader map a remote writer's data-sharing segment? (see the header)
bool maps_remote_datasharing_segment(int domain) {
  auto* p = fdds::DomainParticipantFactory::get_instance()->lookup_participant(static_cast<fdds::DomainId_t>(domain));
  if (!p) return false;
  std::ostringstream own;
  own << p->guid().guidPrefix;
  const std::string mine = "fast_datasharing_" + own.str();
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto at = line.find("fast_datasharing_");
    if (at == std::string::npos) continue;
    if (line.compare(at, mine.size(), mine) != 0) return true;
  }
  return false;
}

// The nodes' wait_for (components/nodes.cpp): take until accepted, else wait at most 0.1 s.
template <class Msg, class Accept>
bool wait_for(iterum::dds::Reader<Msg>& reader, Msg& m, Accept accept, double timeout_s) {
  const auto t0 = Clock::now();
  for (;;) {
    while (reader.take(m)) {
      if (accept(m)) return true;
    }
    const double left = timeout_s - seconds_since(t0);
    if (left <= 0) return false;
    reader.wait(std::min(left, 0.1));
  }
}

// ---- pong: the controller's side ---------------------------------------------------------

struct PongState {
  std::uint64_t run = 0;
  std::mutex mutex;
  std::condition_variable cv;
  bool stop = false;
  std::uint64_t replies = 0;
};

void fill_reply(const msg::Measurement& m, msg::Actuation& a) {
  a.run_id(m.run_id());
  a.trial(m.trial());
  a.step(m.step());
  a.input().assign(1, -0.5 * (m.output().empty() ? 0.0 : m.output()[0]));  // one axis; capacity reused
}

class PongListener : public fdds::DataReaderListener {
 public:
  explicit PongListener(PongState& s) : s_(s) {}
  void set_writer(fdds::DataWriter* w) { w_ = w; }
  void on_data_available(fdds::DataReader* r) override {
    msg::Measurement m;
    fdds::SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || m.run_id() != s_.run || !w_) continue;
      if (m.trial() == kStopTrial) {
        std::lock_guard<std::mutex> lock(s_.mutex);
        s_.stop = true;
        s_.cv.notify_all();
        continue;
      }
      msg::Actuation a;
      fill_reply(m, a);
      iterum::dds::Writer<msg::Actuation>(w_).write_within(a, kWriteTimeoutS);
      ++s_.replies;
    }
  }

 private:
  PongState& s_;
  fdds::DataWriter* w_ = nullptr;
};

// Replies as the controller does until the stop ping; true when stopped normally.
bool pong_waitset(iterum::dds::Reader<msg::Measurement>& r, iterum::dds::Writer<msg::Actuation>& w, PongState& s,
                  double idle_timeout_s) {
  msg::Measurement m;
  msg::Actuation a;
  for (;;) {
    if (!wait_for(r, m, [&](const msg::Measurement& x) { return x.run_id() == s.run; }, idle_timeout_s)) return false;
    if (m.trial() == kStopTrial) return true;
    fill_reply(m, a);
    if (!w.write_within(a, kWriteTimeoutS)) return false;
    ++s.replies;
  }
}

int run_pong(const Variant& v, const std::string& transport, int domain, std::uint64_t run, const std::string& report,
             double idle_timeout_s, int fifo) {
  // Paced: as the controller runs in real time (memory locked, SCHED_FIFO, CPUs awake).
  std::optional<iterum::realtime::CpuWakeGuard> awake;
  if (fifo > 0) {
    std::fprintf(stderr, "pong: %s\n", iterum::realtime::prepare_process(fifo).c_str());
    awake.emplace();
  }
  const auto cfg = dds_config(domain, transport);
  PongState s;
  s.run = run;
  bool ok = false, ds = false;
  if (v.project_participant) {
    iterum::dds::Participant part(cfg, "controller");
    auto r = part.reader<msg::MeasurementPubSubType>(iterum::dds::kMeasurementTopic, TopicKind::kServo);
    auto w = part.writer<msg::ActuationPubSubType>(iterum::dds::kActuationTopic, TopicKind::kServo);
    ok = pong_waitset(r, w, s, idle_timeout_s);
    ds = maps_remote_datasharing_segment(domain);
    w.wait_acked(2.0);
  } else {
    PongListener listener(s);
    RawEndpoints ep(cfg, "controller", false, v.data_sharing, v.pong_listener ? &listener : nullptr);
    if (v.pong_listener) {
      listener.set_writer(ep.writer());
      std::unique_lock<std::mutex> lock(s.mutex);
      ok = s.cv.wait_for(lock, std::chrono::duration<double>(idle_timeout_s), [&] { return s.stop; });
    } else {
      iterum::dds::Reader<msg::Measurement> r(ep.reader());
      iterum::dds::Writer<msg::Actuation> w(ep.writer());
      ok = pong_waitset(r, w, s, idle_timeout_s);
    }
    ds = maps_remote_datasharing_segment(domain);
    iterum::dds::Writer<msg::Actuation>(ep.writer()).wait_acked(2.0);
    ep.reader()->set_listener(nullptr);
  }
  if (!report.empty()) {
    std::ofstream f(report);
    f << (ds ? "yes" : "no") << " " << s.replies << "\n";
  }
  return ok ? 0 : 3;
}

// ---- ping: the plant's side ----------------------------------------------------------------

struct Stats {
  std::size_t n = 0;
  double median_us = NAN, p99_us = NAN, p999_us = NAN, max_us = NAN, mean_us = NAN, min_us = NAN;
};

double percentile(const std::vector<double>& sorted, double q) {
  // nearest rank
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

Stats stats_of(std::vector<double> us) {
  Stats s;
  s.n = us.size();
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  s.median_us = us.size() % 2 ? us[us.size() / 2] : 0.5 * (us[us.size() / 2 - 1] + us[us.size() / 2]);
  s.p99_us = percentile(us, 0.99);
  s.p999_us = percentile(us, 0.999);
  s.max_us = us.back();
  s.min_us = us.front();
  double sum = 0.0;
  for (double x : us) sum += x;
  s.mean_us = sum / static_cast<double>(us.size());
  return s;
}

struct Outcome {
  bool ok = false;
  std::string error;
  Stats stats;
  std::size_t warmup_resends = 0;
  bool ds_ping = false;
  std::string ds_pong = "?";
  double wall_s = 0.0;
  std::vector<double> rtt_us;  // every measured round trip, in order
};

// The plant's loop, timed: write_within, then the nodes' wait_for on the matching step.
bool ping_waitset(iterum::dds::Writer<msg::Measurement>& w, iterum::dds::Reader<msg::Actuation>& r, std::uint64_t run,
                  int warmup, int n, std::vector<double>& rtt_us, Outcome& out) {
  msg::Measurement m;
  msg::Actuation a;
  m.run_id(run);
  m.trial(1);
  std::uint32_t seq = 0;
  for (int i = 0; i < warmup + n; ++i) {
    const bool measured = i >= warmup;
    for (;;) {
      ++seq;
      m.step(seq);
      m.output().assign(1, 1e-6 * seq);
      const auto t0 = Clock::now();
      if (!w.write_within(m, kWriteTimeoutS)) {
        out.error = "write blocked for 10 s";
        return false;
      }
      const bool got = wait_for(r, a, [&](const msg::Actuation& x) { return x.run_id() == run && x.step() == seq; },
                                measured ? kMeasuredTimeoutS : kWarmupResendS);
      const auto t1 = Clock::now();
      if (got) {
        if (measured) rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        break;
      }
      if (measured) {
        out.error = "no reply within 10 s at round trip " + std::to_string(i - warmup);
        return false;
      }
      ++out.warmup_resends;
      if (out.warmup_resends > 200) {
        out.error = "no reply in warm-up (40 s of resends)";
        return false;
      }
    }
  }
  return true;
}

// listener_both: the reply is taken, timed and answered inside on_data_available.
class PingListener : public fdds::DataReaderListener {
 public:
  PingListener(std::uint64_t run, int warmup, int n) : run_(run), warmup_(warmup), total_(warmup + n) {
    rtt_us.reserve(static_cast<std::size_t>(n));
    m_.run_id(run);
    m_.trial(1);
  }
  void set_writer(fdds::DataWriter* w) { w_ = w; }
  // Sends the next ping (a fresh step): the start, and a warm-up re-send.
  void send_next_locked() {
    ++seq_;
    m_.step(seq_);
    m_.output().assign(1, 1e-6 * seq_);
    t0_ = Clock::now();
    iterum::dds::Writer<msg::Measurement>(w_).write_within(m_, kWriteTimeoutS);
  }
  void on_data_available(fdds::DataReader* r) override {
    msg::Actuation a;
    fdds::SampleInfo info;
    while (r->take_next_sample(&a, &info) == ReturnCode_t::RETCODE_OK) {
      const auto t1 = Clock::now();
      if (!info.valid_data || a.run_id() != run_) continue;
      std::lock_guard<std::mutex> lock(mutex);
      if (done || a.step() != seq_) continue;
      if (index_ >= warmup_) rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0_).count());
      ++index_;
      ++progress;
      if (index_ >= total_) {
        done = true;
        cv.notify_all();
      } else {
        send_next_locked();
      }
    }
  }
  bool measuring_locked() const { return index_ >= warmup_; }

  std::mutex mutex;
  std::condition_variable cv;
  bool done = false;
  std::uint64_t progress = 0;
  std::vector<double> rtt_us;

 private:
  std::uint64_t run_;
  int warmup_, total_;
  int index_ = 0;
  std::uint32_t seq_ = 0;
  msg::Measurement m_;
  Clock::time_point t0_;
  fdds::DataWriter* w_ = nullptr;
};

bool ping_listener(PingListener& l, Outcome& out) {
  std::unique_lock<std::mutex> lock(l.mutex);
  l.send_next_locked();
  std::uint64_t seen = l.progress;
  auto last = Clock::now();
  while (!l.done) {
    l.cv.wait_for(lock, std::chrono::duration<double>(kWarmupResendS));
    if (l.done) break;
    if (l.progress != seen) {
      seen = l.progress;
      last = Clock::now();
      continue;
    }
    if (l.measuring_locked()) {
      if (seconds_since(last) > kMeasuredTimeoutS) {
        out.error = "no reply within 10 s (listener_both)";
        return false;
      }
    } else {
      if (++out.warmup_resends > 200) {
        out.error = "no reply in warm-up (40 s of resends)";
        return false;
      }
      l.send_next_locked();
      last = Clock::now();
    }
  }
  return true;
}

template <class W, class R>
bool wait_matched(const W& w, const R& r) {
  std::atomic<bool> never{false};
  return iterum::dds::wait_until([&] { return w.matched() > 0 && r.matched() > 0; }, kMatchTimeoutS, never);
}

void send_stop(iterum::dds::Writer<msg::Measurement>& w, std::uint64_t run) {
  msg::Measurement m;
  m.run_id(run);
  m.trial(kStopTrial);
  w.write_within(m, kWriteTimeoutS);
  w.wait_acked(2.0);
}

// after_stop: called once the stop ping is acknowledged, with our endpoints still alive
// (the pong checks its mapped segments on the stop ping; it must still see ours).
Outcome run_ping(const Variant& v, const std::string& transport, int domain, std::uint64_t run, int warmup, int n,
                 const std::function<void(Outcome&)>& after_stop) {
  Outcome out;
  const auto cfg = dds_config(domain, transport);
  std::vector<double> rtt;
  rtt.reserve(static_cast<std::size_t>(n));
  const auto t0 = Clock::now();
  if (v.project_participant) {
    iterum::dds::Participant part(cfg, "plant");
    auto w = part.writer<msg::MeasurementPubSubType>(iterum::dds::kMeasurementTopic, TopicKind::kServo);
    auto r = part.reader<msg::ActuationPubSubType>(iterum::dds::kActuationTopic, TopicKind::kServo);
    if (!wait_matched(w, r)) {
      out.error = "no match within 20 s";
      return out;
    }
    out.ok = ping_waitset(w, r, run, warmup, n, rtt, out);
    out.ds_ping = maps_remote_datasharing_segment(domain);
    send_stop(w, run);
    after_stop(out);
  } else if (v.ping_listener) {
    PingListener l(run, warmup, n);
    RawEndpoints ep(cfg, "plant", true, v.data_sharing, &l);
    l.set_writer(ep.writer());
    iterum::dds::Writer<msg::Measurement> w(ep.writer());
    iterum::dds::Reader<msg::Actuation> r(ep.reader());
    if (!wait_matched(w, r)) {
      out.error = "no match within 20 s";
      return out;
    }
    out.ok = ping_listener(l, out);
    ep.reader()->set_listener(nullptr);
    {
      std::lock_guard<std::mutex> lock(l.mutex);
      rtt = l.rtt_us;
    }
    out.ds_ping = maps_remote_datasharing_segment(domain);
    send_stop(w, run);
    after_stop(out);
  } else {
    RawEndpoints ep(cfg, "plant", true, v.data_sharing, nullptr);
    iterum::dds::Writer<msg::Measurement> w(ep.writer());
    iterum::dds::Reader<msg::Actuation> r(ep.reader());
    if (!wait_matched(w, r)) {
      out.error = "no match within 20 s";
      return out;
    }
    out.ok = ping_waitset(w, r, run, warmup, n, rtt, out);
    out.ds_ping = maps_remote_datasharing_segment(domain);
    send_stop(w, run);
    after_stop(out);
  }
  out.wall_s = seconds_since(t0);
  out.stats = stats_of(rtt);
  out.rtt_us = std::move(rtt);
  if (out.ok && out.stats.n != static_cast<std::size_t>(n)) {
    out.ok = false;
    out.error = "measured " + std::to_string(out.stats.n) + " round trips, not " + std::to_string(n);
  }
  return out;
}

// ---- paced: the plant's real-time loop, without the plant ---------------------------------

struct PacedOutcome {
  bool ok = false;
  std::string error;
  long steps = 0, missed = 0, woke_late_200us = 0;
  long missed_after_late_wake = 0;  // misses in steps whose thread woke more than half a period late
  double worst_wake_ms = 0.0;
  iterum::components::LatencySummary latency;  // measurement written -> answer latched, answers in time
};

// The plant's latch (components/actuation_latch.hpp), fed by the actuation reader's callback.
class PacedLatch : public fdds::DataReaderListener {
 public:
  iterum::components::ActuationLatch latch;
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) offer(sample_, info.reception_timestamp.to_ns());
    }
  }
  void offer(const msg::Actuation& a, std::int64_t received_ns) {
    latch.consider(a.run_id(), a.trial(), a.step(), a.input().data(), a.input().size(), received_ns);
  }

 private:
  msg::Actuation sample_;  // the callback's
};

PacedOutcome run_paced_ping(const std::string& transport, int domain, std::uint64_t run, double hz, double seconds,
                            int warmup, int fifo, int clock_fifo, const std::function<void(PacedOutcome&)>& after_stop) {
  PacedOutcome out;
  std::printf("paced ping: %s\n", iterum::realtime::prepare_process(fifo).c_str());
  const iterum::realtime::CpuWakeGuard awake;
  const auto cfg = dds_config(domain, transport);
  PacedLatch paced;
  auto& latch = paced.latch;
  RawEndpoints ep(cfg, "plant", true, DataSharing::kProject, &paced);
  iterum::dds::Writer<msg::Measurement> w(ep.writer());
  iterum::dds::Reader<msg::Actuation> r(ep.reader());
  if (!wait_matched(w, r)) {
    out.error = "no match within 20 s";
    return out;
  }
  // The pong's reader may match after ours: unpaced pings until one is answered.
  msg::Measurement m;
  m.run_id(run);
  m.trial(1);
  std::uint32_t seq = 0;
  for (int tries = 0;; ++tries) {
    m.step(++seq);
    latch.open(run, 1, seq, std::numeric_limits<std::int64_t>::max());
    w.write_within(m, kWriteTimeoutS);
    std::this_thread::sleep_for(std::chrono::duration<double>(kWarmupResendS));
    if (latch.close().got) break;
    if (tries > 100) {
      out.error = "no answer in 20 s of warm-up";
      return out;
    }
  }
  const long measured = std::lround(seconds * hz);
  // The clock thread alone may run above the DDS threads (made at `fifo` above).
  std::optional<iterum::realtime::ScopedFifoPriority> clock_priority;
  if (clock_fifo != fifo) clock_priority.emplace(clock_fifo);
  iterum::components::LoopStats latency;
  iterum::realtime::PeriodicClock tick(1.0 / hz);
  msg::Actuation a;
  for (long k = 0; k < warmup + measured; ++k) {
    m.step(++seq);
    m.output().assign(1, 1e-6 * static_cast<double>(k));
    tick.advance();
    latch.open(run, 1, seq, tick.deadline_realtime_ns());
    const auto t_sent = Clock::now();
    if (!w.write_within(m, kWriteTimeoutS)) {
      out.error = "write blocked for 10 s";
      return out;
    }
    const double late_s = tick.sleep_until_deadline();
    std::int64_t received_ns = 0;
    while (r.take(a, &received_ns)) paced.offer(a, received_ns);  // the plant's last look
    const auto closed = latch.close();
    if (k < warmup) continue;
    ++out.steps;
    if (late_s > 200e-6) ++out.woke_late_200us;
    out.worst_wake_ms = std::max(out.worst_wake_ms, 1e3 * late_s);
    if (closed.got) {
      latency.record(std::chrono::duration<double, std::micro>(closed.at - t_sent).count());
    } else {
      ++out.missed;
      if (late_s > 0.5 / hz) ++out.missed_after_late_wake;
    }
  }
  ep.reader()->set_listener(nullptr);
  out.latency = latency.run();
  out.ok = true;
  send_stop(w, run);
  after_stop(out);
  return out;
}

// ---- driver ----------------------------------------------------------------------------------

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string fmt(double x) {
  char b[32];
  if (std::isnan(x)) return "nan";
  std::snprintf(b, sizeof b, "%.1f", x);
  return b;
}

// One (transport, variant), pooled over the rounds.
struct Row {
  std::string transport, variant;
  Outcome o;                          // pooled: stats over every round's round trips
  std::vector<double> round_medians;  // per round
};

std::string round_medians_text(const Row& r, const char* sep, bool json = false) {
  std::string t;
  for (double m : r.round_medians) {
    t += (t.empty() ? "" : sep) + (json && std::isnan(m) ? std::string("null") : fmt(m));
  }
  return t;
}

// A number for JSON: null when there is none.
std::string jnum(double x) { return std::isnan(x) ? "null" : fmt(x); }

void write_out(const std::string& path, const std::vector<Row>& rows, int domain) {
  std::ofstream f(path);
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  if (json) {
    f << "{\"benchmark\": \"transport_pingpong\", \"domain\": " << domain << ", \"results\": [\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      const auto& s = r.o.stats;
      f << "  {\"transport\": \"" << r.transport << "\", \"variant\": \"" << r.variant << "\", \"ok\": "
        << (r.o.ok ? "true" : "false") << ", \"round_trips\": " << s.n << ", \"median_us\": " << jnum(s.median_us)
        << ", \"p99_us\": " << jnum(s.p99_us) << ", \"p999_us\": " << jnum(s.p999_us) << ", \"max_us\": " << jnum(s.max_us)
        << ", \"mean_us\": " << jnum(s.mean_us) << ", \"min_us\": " << jnum(s.min_us)
        << ", \"datasharing_ping_rx\": \"" << (r.o.ds_ping ? "yes" : "no") << "\", \"datasharing_pong_rx\": \""
        << r.o.ds_pong << "\", \"warmup_resends\": " << r.o.warmup_resends << ", \"round_medians_us\": ["
        << round_medians_text(r, ", ", true) << "], \"error\": \"" << r.o.error << "\"}"
        << (i + 1 < rows.size() ? ",\n" : "\n");
    }
    f << "]}\n";
  } else {
    f << "transport,variant,ok,round_trips,median_us,p99_us,p999_us,max_us,mean_us,min_us,datasharing_ping_rx,"
         "datasharing_pong_rx,warmup_resends,round_medians_us,error\n";
    for (const auto& r : rows) {
      const auto& s = r.o.stats;
      f << r.transport << "," << r.variant << "," << (r.o.ok ? 1 : 0) << "," << s.n << "," << fmt(s.median_us) << ","
        << fmt(s.p99_us) << "," << fmt(s.p999_us) << "," << fmt(s.max_us) << "," << fmt(s.mean_us) << ","
        << fmt(s.min_us) << "," << (r.o.ds_ping ? "yes" : "no") << "," << r.o.ds_pong << "," << r.o.warmup_resends
        << "," << round_medians_text(r, ";") << "," << r.o.error << "\n";
    }
  }
}

// The pong side: this program again (--pong), in a process of its own.
class Pong {
 public:
  Pong(const Variant& v, const std::string& transport, int domain, std::uint64_t run, int fifo) {
    const int fd = mkstemp(report_path_);
    if (fd >= 0) close(fd);
    std::vector<std::string> args = {"transport_pingpong", "--pong",  "--variant", v.name, "--transport",
                                     transport,            "--domain", std::to_string(domain), "--run-id",
                                     std::to_string(run),  "--report", report_path_};
    if (fifo > 0) {
      args.push_back("--fifo");
      args.push_back(std::to_string(fifo));
    }
    child_ = iterum::bench::spawn_self(std::move(args));
  }
  ~Pong() {
    bool ok = true;
    std::string error;
    reap(ok, error);
    std::remove(report_path_);
  }
  Pong(const Pong&) = delete;
  Pong& operator=(const Pong&) = delete;
  // The pong stops on our stop ping; if it does not within 30 s, it is killed.
  void reap(bool& ok, std::string& error) {
    if (reaped_ || child_ <= 0) return;
    reaped_ = true;
    const auto status = iterum::bench::reap_within(child_, 30.0);
    if (!status) {
      if (error.empty()) error = "pong did not stop";
      ok = false;
    } else if (!WIFEXITED(*status) || WEXITSTATUS(*status) != 0) {
      if (error.empty()) error = "pong failed (status " + std::to_string(*status) + ")";
      ok = false;
    }
  }
  // Whether the pong's reader mapped our data-sharing segment ("?" before it reported).
  std::string datasharing() const {
    std::ifstream rf(report_path_);
    std::string ds;
    return rf >> ds ? ds : "?";
  }

 private:
  char report_path_[32] = "/tmp/pingpong-report-XXXXXX";
  pid_t child_ = -1;
  bool reaped_ = false;
};

int run_paced(const std::string& transport, int domain, double hz, double seconds, int warmup, int fifo,
              int clock_fifo, const std::string& out_path) {
  const std::uint64_t run = (static_cast<std::uint64_t>(getpid()) << 20) ^
                            static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
  std::printf("transport_pingpong --paced: domain %d, %s, %.0f Hz for %.0f s after %d warm-up steps, pong answering "
              "in its callback; both sides SCHED_FIFO %d (the ping's clock thread %d), memory locked, CPUs kept awake\n",
              domain, transport.c_str(), hz, seconds, warmup, fifo, clock_fifo);
  const Variant* v = find_variant("listener");
  PacedOutcome o;
  {
    Pong pong(*v, transport, domain, run, fifo);
    try {
      o = run_paced_ping(transport, domain, run, hz, seconds, warmup, fifo, clock_fifo, [&](PacedOutcome& x) { pong.reap(x.ok, x.error); });
    } catch (const std::exception& e) {
      o.ok = false;
      o.error = e.what();
    }
    pong.reap(o.ok, o.error);
  }
  const auto& l = o.latency;
  const double pct = o.steps ? 100.0 * static_cast<double>(o.missed) / static_cast<double>(o.steps) : NAN;
  std::printf("RESULT paced transport=%s hz=%.0f ok=%d steps=%ld missed=%ld missed_pct=%.3f p50_us=%.0f p99_us=%.0f "
              "p999_us=%.0f max_us=%.0f woke_late_200us=%ld missed_after_late_wake=%ld worst_wake_ms=%.2f%s%s\n",
              transport.c_str(), hz, o.ok ? 1 : 0, o.steps, o.missed, pct, l.p50_us, l.p99_us, l.p999_us, l.max_us,
              o.woke_late_200us, o.missed_after_late_wake, o.worst_wake_ms, o.error.empty() ? "" : " error=", o.error.c_str());
  std::printf("\n| paced ping-pong | steps | missed deadlines | latency p50 | p99 | p99.9 | max | wake-ups > 200 µs late |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  std::printf("| %s, %.0f Hz | %ld | %ld (%.3f %%) | %.0f µs | %.0f µs | %.0f µs | %.1f ms | %ld |%s\n", transport.c_str(), hz,
              o.steps, o.missed, pct, l.p50_us, l.p99_us, l.p999_us, l.max_us / 1e3, o.woke_late_200us,
              o.ok ? "" : (" FAILED: " + o.error).c_str());
  if (!out_path.empty()) {
    std::ofstream f(out_path);
    f << "transport,hz,ok,steps,missed,missed_pct,p50_us,p99_us,p999_us,max_us,woke_late_200us,missed_after_late_wake,"
         "worst_wake_ms,error\n"
      << transport << "," << hz << "," << (o.ok ? 1 : 0) << "," << o.steps << "," << o.missed << "," << pct << ","
      << l.p50_us << "," << l.p99_us << "," << l.p999_us << "," << l.max_us << "," << o.woke_late_200us << ","
      << o.missed_after_late_wake << "," << o.worst_wake_ms << "," << o.error << "\n";
  }
  return o.ok ? 0 : 1;
}

int usage() {
  std::fprintf(stderr,
               "usage: transport_pingpong --domain D (200-209) [--round-trips N] [--rounds R] [--warmup N]\n"
               "                          [--out FILE.csv|.json]\n"
               "                          [--transports shm_udp,udp] [--variants waitset,waitset_raw,listener,"
               "listener_both,waitset_ds_auto,listener_ds_auto,waitset_ds_off,listener_ds_off]\n"
               "(default: all but the _ds_off ones)\n"
               "       transport_pingpong --domain D --paced HZ [--seconds S (30)] [--warmup N] [--fifo P (40)]\n"
               "                          [--clock-fifo P (as --fifo): the ping's clock thread]\n"
               "                          [--transports shm_udp|udp] [--out FILE.csv]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int domain = -1, round_trips = 20000, warmup = 1000, rounds = 4;
  bool pong = false;
  std::string out_path, report, variant_list, transport_list = "shm_udp,udp";
  std::uint64_t run = 0;
  for (const Variant& v : kVariants) {
    if (v.by_default) variant_list += std::string(variant_list.empty() ? "" : ",") + v.name;
  }
  std::string pong_variant, pong_transport;
  double paced_hz = 0.0, paced_seconds = 30.0;
  int fifo = 0, clock_fifo = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("missing value after " + a);
      return argv[++i];
    };
    try {
      if (a == "--domain") domain = std::stoi(next());
      else if (a == "--round-trips") round_trips = std::stoi(next());
      else if (a == "--warmup") warmup = std::stoi(next());
      else if (a == "--rounds") rounds = std::stoi(next());
      else if (a == "--out") out_path = next();
      else if (a == "--variants") variant_list = next();
      else if (a == "--transports") transport_list = next();
      else if (a == "--pong") pong = true;
      else if (a == "--variant") pong_variant = next();
      else if (a == "--transport") pong_transport = next();
      else if (a == "--run-id") run = std::stoull(next());
      else if (a == "--report") report = next();
      else if (a == "--paced") paced_hz = std::stod(next());
      else if (a == "--seconds") paced_seconds = std::stod(next());
      else if (a == "--fifo") fifo = std::stoi(next());
      else if (a == "--clock-fifo") clock_fifo = std::stoi(next());
      else if (a == "--help" || a == "-h") return usage();
      else {
        std::fprintf(stderr, "transport_pingpong: unknown argument %s\n", a.c_str());
        return usage();
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "transport_pingpong: %s\n", e.what());
      return usage();
    }
  }
  if (domain < 200 || domain > 209) {
    std::fprintf(stderr, "transport_pingpong: --domain must be in 200-209\n");
    return usage();
  }
  if (round_trips < 1 || warmup < 0 || rounds < 1 || rounds > round_trips) return usage();

  if (pong) {
    const Variant* v = find_variant(pong_variant);
    if (!v) return usage();
    try {
      return run_pong(*v, pong_transport, domain, run, report, 120.0, fifo);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "transport_pingpong --pong: %s\n", e.what());
      return 4;
    }
  }

  if (paced_hz > 0) {
    if (transport_list == "shm_udp,udp") transport_list = "shm_udp";  // the default: the nodes' transport
    if (!(paced_seconds > 0) || paced_hz > 100000 || (transport_list != "shm_udp" && transport_list != "udp")) return usage();
    if (fifo <= 0) fifo = 40;  // the servo nodes' default (realtime.fifo_priority)
    if (clock_fifo <= 0) clock_fifo = fifo;
    try {
      return run_paced(transport_list, domain, paced_hz, paced_seconds, warmup, fifo, clock_fifo, out_path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "transport_pingpong --paced: %s\n", e.what());
      return 4;
    }
  }

  std::vector<const Variant*> variants;
  for (const auto& name : split(variant_list)) {
    const Variant* v = find_variant(name);
    if (!v) {
      std::fprintf(stderr, "transport_pingpong: unknown variant %s\n", name.c_str());
      return usage();
    }
    variants.push_back(v);
  }
  const auto transports = split(transport_list);
  for (const auto& t : transports) {
    if (t != "shm_udp" && t != "udp") return usage();
  }

  std::printf("transport_pingpong: domain %d, %d round trips per variant in %d interleaved rounds, each after %d "
              "warm-up round trips; Measurement -> Actuation, QoS writer_qos/reader_qos(kServo)\n",
              domain, round_trips, rounds, warmup);
  std::fflush(stdout);
  // Rounds, interleaved: every (transport, variant) once per round, its round trips split
  // over the rounds and pooled, so a burst of load on the shared machine hits all alike.
  std::vector<Row> rows;
  for (const auto& transport : transports) {
    for (const Variant* v : variants) rows.push_back(Row{transport, v->name, {}, {}});
  }
  for (auto& row : rows) row.o.ok = true;
  std::vector<std::vector<double>> pooled(rows.size());
  std::uint64_t chunk = 0;
  for (int round = 0; round < rounds; ++round) {
    const int n = round_trips / rounds + (round < round_trips % rounds ? 1 : 0);
    for (std::size_t ri = 0; ri < rows.size(); ++ri) {
      Row& row = rows[ri];
      const Variant* v = find_variant(row.variant);
      const std::string& transport = row.transport;
      run = (static_cast<std::uint64_t>(getpid()) << 20) ^ (++chunk) ^
            static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
      Pong pong(*v, transport, domain, run, 0);
      auto reap = [&](Outcome& o) { pong.reap(o.ok, o.error); };
      Outcome o;
      try {
        o = run_ping(*v, transport, domain, run, warmup, n, reap);
      } catch (const std::exception& e) {
        o.ok = false;
        o.error = e.what();
      }
      reap(o);  // if run_ping failed before the stop
      o.ds_pong = pong.datasharing();
      std::printf("round %d/%d %s %s: %zu round trips, median %s us, max %s us%s%s\n", round + 1, rounds,
                  transport.c_str(), v->name, o.stats.n, fmt(o.stats.median_us).c_str(), fmt(o.stats.max_us).c_str(),
                  o.error.empty() ? "" : ", error: ", o.error.c_str());
      // Pool: data sharing counts as used only if it was in every round.
      row.round_medians.push_back(o.stats.median_us);
      pooled[ri].insert(pooled[ri].end(), o.rtt_us.begin(), o.rtt_us.end());
      if (round == 0) {
        row.o.ds_ping = o.ds_ping;
        row.o.ds_pong = o.ds_pong;
      } else {
        row.o.ds_ping = row.o.ds_ping && o.ds_ping;
        if (o.ds_pong != row.o.ds_pong) row.o.ds_pong = "mixed";
      }
      row.o.warmup_resends += o.warmup_resends;
      row.o.wall_s += o.wall_s;
      if (!o.ok) {
        row.o.ok = false;
        if (row.o.error.empty()) row.o.error = o.error;
      }
    }
  }
  bool all_ok = true;
  for (std::size_t ri = 0; ri < rows.size(); ++ri) {
    Row& row = rows[ri];
    row.o.stats = stats_of(pooled[ri]);
    if (row.o.ok && row.o.stats.n != static_cast<std::size_t>(round_trips)) {
      row.o.ok = false;
      row.o.error = "measured " + std::to_string(row.o.stats.n) + " round trips";
    }
    all_ok = all_ok && row.o.ok;
    const auto& st = row.o.stats;
    std::printf(
        "RESULT transport=%s variant=%s ok=%d round_trips=%zu median_us=%s p99_us=%s p999_us=%s max_us=%s "
        "mean_us=%s min_us=%s datasharing_ping_rx=%s datasharing_pong_rx=%s warmup_resends=%zu wall_s=%.1f "
        "round_medians_us=%s%s%s\n",
        row.transport.c_str(), row.variant.c_str(), row.o.ok ? 1 : 0, st.n, fmt(st.median_us).c_str(),
        fmt(st.p99_us).c_str(), fmt(st.p999_us).c_str(), fmt(st.max_us).c_str(), fmt(st.mean_us).c_str(),
        fmt(st.min_us).c_str(), row.o.ds_ping ? "yes" : "no", row.o.ds_pong.c_str(), row.o.warmup_resends,
        row.o.wall_s, round_medians_text(row, ";").c_str(), row.o.error.empty() ? "" : " error=",
        row.o.error.c_str());
  }

  std::printf("\n| transport | variant | round trips | RTT median | p99 | p99.9 | max | medians of the rounds | data sharing (ping rx / pong rx) |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---|---|\n");
  for (const auto& r : rows) {
    const auto& st = r.o.stats;
    std::printf("| %s | %s | %zu | %s µs | %s µs | %s µs | %s µs | %s | %s / %s |%s\n", r.transport.c_str(),
                r.variant.c_str(), st.n, fmt(st.median_us).c_str(), fmt(st.p99_us).c_str(), fmt(st.p999_us).c_str(),
                fmt(st.max_us).c_str(), round_medians_text(r, ", ").c_str(), r.o.ds_ping ? "yes" : "no",
                r.o.ds_pong.c_str(), r.o.ok ? "" : (" FAILED: " + r.o.error).c_str());
  }
  if (!out_path.empty()) write_out(out_path, rows, domain);
  return all_ok ? 0 : 1;
}
