// iterum_dds_probe: a test-only DDS participant that plays an outsider on an Iterum
// domain. It uses iterum::dds::Participant, so it has exactly the nodes' transports
// (loopback UDP + shared memory) and QoS, and, with --pki-dir/--role, DDS Security as
// that identity (SECURITY.md); without them it is an unauthenticated participant.
//
//   --listen S                 count measurements and actuations it receives for S s
//                              (forged_actuations: those at another probe's 1e3 V)
//   --publish-actuations S     write forged actuations (1e3 V) for S s (prints its participant's
//                              GUID prefix: the foreign writer the plant must name)
//   --inject KIND --duration S write one kind of invalid sample the nodes must drop
//
// Results go to stdout as key=value words on one line (tests grep them); diagnostics to
// stderr. Exit status: 0 done, 1 error, 2 usage, 3 no run to inject into.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/config.hpp"
#include "components/dds.hpp"
#include "iterumPubSubTypes.h"

namespace {
namespace msg = iterum::msg;
namespace dds = iterum::dds;
using dds::TopicKind;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

constexpr double kForgedControlV = 1e3;  // far beyond any plausible input: unmistakable if applied

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// An endpoint access control may refuse (DDS Security: no permission for the topic).
template <class Endpoint, class Make>
std::optional<Endpoint> try_create(const char* what, const char* topic, Make make) {
  try {
    return make();
  } catch (const dds::DdsError& e) {
    std::fprintf(stderr, "iterum_dds_probe: %s on %s refused: %s\n", what, topic, e.what());
    return std::nullopt;
  }
}

template <class PubSub>
std::optional<dds::Reader<typename PubSub::type>> reader(dds::Participant& p, const char* topic, TopicKind kind) {
  return try_create<dds::Reader<typename PubSub::type>>("reader", topic, [&] { return p.reader<PubSub>(topic, kind); });
}
template <class PubSub>
std::optional<dds::Writer<typename PubSub::type>> writer(dds::Participant& p, const char* topic, TopicKind kind) {
  return try_create<dds::Writer<typename PubSub::type>>("writer", topic, [&] { return p.writer<PubSub>(topic, kind); });
}

const char* created(bool ok) { return ok ? "created" : "denied"; }

// What the probe knows of the run it watches: from RunControl (latched) and the
// measurement stream.
struct RunView {
  std::optional<dds::Reader<msg::RunControl>> rc_r;
  std::optional<dds::Reader<msg::Measurement>> meas_r;
  std::uint64_t run_id = 0;
  bool have_run = false;
  std::uint32_t samples_per_trial = 0;
  std::uint64_t measurements = 0;
  msg::Measurement last;  // newest measurement seen

  explicit RunView(dds::Participant& p)
      : rc_r(reader<msg::RunControlPubSubType>(p, dds::kRunControlTopic, TopicKind::kLatched)),
        meas_r(reader<msg::MeasurementPubSubType>(p, dds::kMeasurementTopic, TopicKind::kServo)) {}

  void poll_run_control() {
    msg::RunControl rc;
    while (rc_r && rc_r->take(rc)) {
      if (rc.command() == msg::RUN_START) {
        run_id = rc.run_id();
        samples_per_trial = rc.samples_per_trial();
        have_run = true;
      }
    }
  }
  // Next measurement, if one has arrived (the newest is kept in `last`).
  bool next_measurement() {
    if (!meas_r || !meas_r->take(last)) return false;
    ++measurements;
    if (!have_run) run_id = last.run_id();  // unsecured or readable: the stream says which run
    return true;
  }
  void wait(double s) {
    if (meas_r) {
      meas_r->wait(s);
    } else {
      std::this_thread::sleep_for(std::chrono::duration<double>(s));
    }
  }
};

int listen(dds::Participant& p, double seconds) {
  auto meas_r = reader<msg::MeasurementPubSubType>(p, dds::kMeasurementTopic, TopicKind::kServo);
  auto act_r = reader<msg::ActuationPubSubType>(p, dds::kActuationTopic, TopicKind::kServo);
  std::uint64_t measurements = 0, actuations = 0, forged = 0;
  int matched_writers = 0;
  msg::Measurement m;
  msg::Actuation a;
  const auto t0 = Clock::now();
  while (!g_stop.load() && seconds_since(t0) < seconds) {
    if (meas_r) {
      meas_r->wait(0.01);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    while (meas_r && meas_r->take(m)) ++measurements;
    while (act_r && act_r->take(a)) {
      ++actuations;
      if (!a.input().empty() && a.input()[0] == kForgedControlV) ++forged;  // another probe's (--publish-actuations)
    }
    matched_writers = std::max(matched_writers, (meas_r ? meas_r->matched() : 0) + (act_r ? act_r->matched() : 0));
  }
  std::printf(
      "measurements=%llu actuations=%llu forged_actuations=%llu matched_writers=%d measurement_reader=%s "
      "actuation_reader=%s\n",
      static_cast<unsigned long long>(measurements), static_cast<unsigned long long>(actuations),
      static_cast<unsigned long long>(forged), matched_writers, created(meas_r.has_value()), created(act_r.has_value()));
  return 0;
}

int publish_actuations(dds::Participant& p, double seconds) {
  RunView view(p);
  auto act_w = writer<msg::ActuationPubSubType>(p, dds::kActuationTopic, TopicKind::kServo);
  std::uint64_t written = 0, failed = 0;
  int matched_readers = 0;
  msg::Actuation a;
  a.input().assign(1, kForgedControlV);
  std::uint32_t guess_trial = 1, guess_step = 0;
  auto put = [&] {
    if (!act_w) return;
    if (act_w->write(a)) {
      ++written;
    } else {
      ++failed;
    }
  };
  const auto t0 = Clock::now();
  while (!g_stop.load() && seconds_since(t0) < seconds) {
    view.poll_run_control();
    bool seen = false;
    while (view.next_measurement()) {  // the step the plant waits for: copy it
      seen = true;
      a.run_id(view.run_id);
      a.trial(view.last.trial());
      a.step(view.last.step());
      put();
    }
    if (!seen && view.measurements == 0) {  // blind: a plausible guess, 1 kHz
      if (view.samples_per_trial > 0 && guess_step >= view.samples_per_trial) {
        guess_step = 0;
        ++guess_trial;
      }
      a.run_id(view.run_id);  // from RunControl if readable, else 0
      a.trial(guess_trial);
      a.step(guess_step++);
      put();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } else if (!seen) {
      view.wait(0.01);
    }
    if (act_w) matched_readers = std::max(matched_readers, act_w->matched());
  }
  std::printf(
      "matched_readers=%d written=%llu failed=%llu measurements_seen=%llu run_id=%llu actuation_writer=%s "
      "participant=%s\n",
      matched_readers, static_cast<unsigned long long>(written), static_cast<unsigned long long>(failed),
      static_cast<unsigned long long>(view.measurements), static_cast<unsigned long long>(view.run_id),
      created(act_w.has_value()), dds::peer_text(p.id()).c_str());
  return 0;
}

// --inject KIND: samples that are wrong in exactly one way.
struct InjectKind {
  const char* name;
  const char* topic;
  const char* what;
};
const InjectKind kKinds[] = {
    {"other-run", dds::kActuationTopic, "actuation of another run id for the current step, 1e3 V"},
    {"stale-step", dds::kActuationTopic, "actuation for the step before the current one, 1e3 V"},
    {"duplicate-step", dds::kActuationTopic, "exact copy of every actuation the controller wrote (a replay)"},
    {"future-trial", dds::kActuationTopic, "actuation for the current step of the next trial, 1e3 V"},
    {"non-finite", dds::kActuationTopic, "actuation for the current step with NaN / +inf volts"},
    {"wrong-length-record", dds::kTrialRecordTopic, "trial record of the current trial, channels one sample short"},
    {"wrong-run-update", dds::kLearningUpdateTopic, "learning update for the next trial from another run id"},
    {"non-finite-update", dds::kLearningUpdateTopic, "learning update for the next trial with NaN offsets"},
};

std::uint64_t other_run(std::uint64_t run) { return run ^ 0x5a5a5a5a00000000ULL; }

int inject(dds::Participant& p, const std::string& kind_name, double duration, double wait_s) {
  const InjectKind* kind = nullptr;
  for (const auto& k : kKinds) {
    if (kind_name == k.name) kind = &k;
  }
  if (!kind) return 2;  // CLI11 checked the name already
  const std::string topic = kind->topic;
  RunView view(p);
  std::optional<dds::Writer<msg::Actuation>> act_w;
  std::optional<dds::Writer<msg::TrialRecord>> rec_w;
  std::optional<dds::Writer<msg::LearningUpdate>> upd_w;
  std::optional<dds::Reader<msg::Actuation>> act_r;
  if (topic == dds::kActuationTopic) act_w = writer<msg::ActuationPubSubType>(p, dds::kActuationTopic, TopicKind::kServo);
  if (topic == dds::kTrialRecordTopic) {
    rec_w = writer<msg::TrialRecordPubSubType>(p, dds::kTrialRecordTopic, TopicKind::kTrialData);
  }
  if (topic == dds::kLearningUpdateTopic) {
    upd_w = writer<msg::LearningUpdatePubSubType>(p, dds::kLearningUpdateTopic, TopicKind::kLatched);
  }
  if (kind_name == "duplicate-step") act_r = reader<msg::ActuationPubSubType>(p, dds::kActuationTopic, TopicKind::kServo);
  const bool have_writer = act_w || rec_w || upd_w;

  // The run: its id from RunControl, where it is from the measurement stream.
  const auto t_wait = Clock::now();
  while (!g_stop.load() && !(view.have_run && view.measurements > 0)) {
    view.poll_run_control();
    view.next_measurement();
    if (seconds_since(t_wait) > wait_s) {
      std::fprintf(stderr, "iterum_dds_probe: no run to inject into within %g s (run_control %s, %llu measurements)\n",
                   wait_s, view.have_run ? "seen" : "not seen", static_cast<unsigned long long>(view.measurements));
      std::printf("inject=%s topic=%s written=0 run_found=0\n", kind->name, kind->topic);
      return 3;
    }
    view.wait(0.01);
  }
  const std::uint64_t run = view.run_id;
  const std::size_t n = view.samples_per_trial;
  std::fprintf(stderr, "iterum_dds_probe: run %llu (%zu samples per trial), at trial %u step %u: injecting %s\n",
               static_cast<unsigned long long>(run), n, view.last.trial(), view.last.step(), kind->what);

  std::uint64_t written = 0, failed = 0;
  int matched_readers = 0;
  const std::uint32_t first_trial = view.last.trial();
  std::uint32_t last_injected_trial = 0;
  auto count = [&](bool ok) {
    if (ok) {
      ++written;
    } else {
      ++failed;
    }
  };
  msg::Actuation a, seen_a;
  msg::TrialRecord rec;
  msg::LearningUpdate upd;
  bool nan_next = true;
  bool replayed_any = false;
  std::uint64_t last_replayed = 0;

  // Per measurement (actuation kinds) or once per trial (record and update kinds).
  auto on_measurement = [&](const msg::Measurement& m) {
    const std::uint32_t trial = m.trial(), step = m.step();
    if (act_w && kind_name != "duplicate-step") {
      a.run_id(run);
      a.trial(trial);
      a.step(step);
      a.input().assign(1, kForgedControlV);
      if (kind_name == "other-run") {
        a.run_id(other_run(run));
      } else if (kind_name == "stale-step") {
        if (step == 0) return;  // the plant already has step-1's input: only then it is stale
        a.step(step - 1);
      } else if (kind_name == "future-trial") {
        a.trial(trial + 1);
      } else if (kind_name == "non-finite") {
        a.input().assign(1, nan_next ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity());
        nan_next = !nan_next;
      }
      count(act_w->write(a));
    }
    if (trial == last_injected_trial) return;
    last_injected_trial = trial;
    if (rec_w) {
      // Current trial, every channel one sample short (finite values): wrong only in length.
      const std::size_t len = n > 0 ? n - 1 : 1;
      rec.run_id(run);
      rec.trial(trial);
      rec.applied_update_trial(trial);
      rec.held_actuations(0);
      rec.wall_time_s(1.0);
      rec.axes(1);
      for (auto* ch : {&rec.reference_m(), &rec.reference_offset_m(), &rec.rbf_offset_m(), &rec.position_m(),
                       &rec.feedback_V(), &rec.feedforward_V(), &rec.control_V(), &rec.applied_input()}) {
        ch->assign(len, 0.01);
      }
      rec.parameter_count(0);
      rec.parameter_estimates().clear();
      count(rec_w->write(rec));
    }
    if (upd_w) {
      upd.run_id(kind_name == "wrong-run-update" ? other_run(run) : run);
      upd.apply_to_trial(trial + 1);
      upd.based_on_trial(trial);
      // 1 cm reference offsets: ruinous if applied.
      upd.reference_offset_m().assign(n, 0.01);
      if (kind_name == "non-finite-update") {
        for (std::size_t i = 0; i < n; i += 2) upd.reference_offset_m()[i] = std::numeric_limits<double>::quiet_NaN();
        if (n > 1) upd.reference_offset_m()[1] = std::numeric_limits<double>::infinity();
      }
      upd.feedforward_V().clear();
      upd.pid_gains().clear();
      upd.reference_m().clear();
      count(upd_w->write(upd));
    }
  };

  const auto t0 = Clock::now();
  on_measurement(view.last);
  while (!g_stop.load() && seconds_since(t0) < duration) {
    bool any = false;
    while (view.next_measurement()) {
      any = true;
      on_measurement(view.last);
    }
    while (act_r && act_r->take(seen_a)) {  // duplicate-step: replay what the controller sent
      any = true;
      // Once per step, and never our own replays (this reader also hears our writer).
      const std::uint64_t at = (static_cast<std::uint64_t>(seen_a.trial()) << 32) | seen_a.step();
      if (seen_a.run_id() != run || (replayed_any && at <= last_replayed)) continue;
      replayed_any = true;
      last_replayed = at;
      if (act_w) count(act_w->write(seen_a));
    }
    if (!any) view.wait(0.005);
    int m = 0;
    if (act_w) m = act_w->matched();
    if (rec_w) m = rec_w->matched();
    if (upd_w) m = upd_w->matched();
    matched_readers = std::max(matched_readers, m);
  }
  if (upd_w) upd_w->wait_acked(1.0);
  if (rec_w) rec_w->wait_acked(1.0);
  std::printf(
      "inject=%s topic=%s run_id=%llu matched_readers=%d written=%llu failed=%llu measurements_seen=%llu "
      "trials=%u-%u writer=%s\n",
      kind->name, kind->topic, static_cast<unsigned long long>(run), matched_readers,
      static_cast<unsigned long long>(written), static_cast<unsigned long long>(failed),
      static_cast<unsigned long long>(view.measurements), first_trial, view.last.trial(), created(have_writer));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"iterum_dds_probe: an outsider on an Iterum DDS domain (tests only; SECURITY.md)"};
  int domain = 0;
  std::string pki_dir, role, transport = "shm_udp", kind;
  double listen_s = 0, publish_s = 0, duration_s = 10, wait_s = 30;
  app.add_option("--domain", domain, "DDS domain id")->required()->check(CLI::Range(0, 232));
  auto* pki = app.add_option("--pki-dir", pki_dir, "enable DDS Security with the identities in this directory");
  auto* role_opt = app.add_option("--role", role, "the identity under --pki-dir to use (e.g. intruder, monitor)");
  pki->needs(role_opt);
  role_opt->needs(pki);
  app.add_option("--transport", transport, "shm_udp (the nodes' default) or udp")
      ->check(CLI::IsMember({"shm_udp", "udp"}))
      ->capture_default_str();
  auto* l = app.add_option("--listen", listen_s, "count received measurements and actuations for SECONDS");
  auto* pa = app.add_option("--publish-actuations", publish_s, "publish forged actuations for SECONDS");
  std::vector<std::string> names;
  for (const auto& k : kKinds) names.push_back(k.name);
  auto* inj = app.add_option("--inject", kind, "inject invalid samples of KIND")->check(CLI::IsMember(names));
  app.add_option("--duration", duration_s, "--inject: for how long, from the first measurement seen")
      ->capture_default_str();
  app.add_option("--wait", wait_s, "--inject: longest wait for a run to appear")->capture_default_str();
  l->excludes(pa)->excludes(inj);
  pa->excludes(inj);
  try {
    app.parse(argc, argv);
    if (!*l && !*pa && !*inj) throw CLI::RequiredError("one of --listen, --publish-actuations, --inject");
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  // Fast DDS' own messages (e.g. access control refusing a writer) to stderr: stdout is
  // the result line only.
  {
    using eprosima::fastdds::dds::Log;
    auto consumer = std::make_unique<eprosima::fastdds::dds::StdoutErrConsumer>();
    consumer->stderr_threshold(Log::Kind::Info);
    Log::ClearConsumers();
    Log::RegisterConsumer(std::move(consumer));
  }

  iterum::config::DdsConfig cfg;
  cfg.domain_id = domain;
  cfg.transport = transport == "udp" ? iterum::config::Transport::kUdp : iterum::config::Transport::kSharedMemoryAndUdp;
  if (!pki_dir.empty()) {
    cfg.security.enabled = true;
    cfg.security.pki_dir = std::filesystem::absolute(pki_dir).lexically_normal().string();
  }
  const std::string identity = role.empty() ? "probe" : role;
  try {
    iterum::dds::Participant participant(cfg, identity);
    std::fprintf(stderr, "iterum_dds_probe: domain %d as %s (%s)\n", domain, identity.c_str(),
                 cfg.security.enabled ? "DDS Security" : "no security");
    int rc = 0;
    if (*l) rc = listen(participant, listen_s);
    if (*pa) rc = publish_actuations(participant, publish_s);
    if (*inj) rc = inject(participant, kind, duration_s, wait_s);
    std::fflush(stdout);
    eprosima::fastdds::dds::Log::Flush();
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "iterum_dds_probe: %s\n", e.what());
    return 1;
  }
}
