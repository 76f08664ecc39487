#include "components/launcher.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "components/dds.hpp"
#include "components/node_support.hpp"
#include "components/plant_parts.hpp"
#include "components/verdict.hpp"
#include "core/child_process.hpp"
#include "core/log.hpp"
#include "components/messages.hpp"
#include "iterumPubSubTypes.h"
#include "supervisor/archive.hpp"
#include "supervisor/progress.hpp"
#include "supervisor/results.hpp"

#include <nlohmann/json.hpp>

namespace iterum::launcher {
namespace {

// A line of the launcher's own at the end of a node's log, in the log's format.
void append_line(const std::string& log, log::Level level, const std::string& text) {
  if (std::FILE* f = log.empty() ? nullptr : std::fopen(log.c_str(), "a")) {
    std::fprintf(f, "%s\n", log::format_line(level, text).c_str());
    std::fclose(f);
  }
}

struct Child {
  std::string role;
  child_process::Child proc;
  bool running = false;
  int status = 0;
  std::string killed_frozen;  // the launcher killed it, frozen: how long, by which signal
};

}  // namespace

child_process::Child spawn(const std::vector<std::string>& args, const std::string& log) {
  child_process::ChildOptions o;
  o.die_with_parent = true;  // no node outlives the launcher, even after a SIGKILL
  if (!log.empty()) {
    o.stdout_to = o.stderr_to = child_process::Output::kAppendToFile;
    o.output_file = log;
  }
  if (log::enabled(log::Level::kDebug)) {
    std::string line;
    for (const auto& a : args) line += (line.empty() ? "" : " ") + a;
    log::debug("starting {}{}", line, log.empty() ? "" : " (output to " + log + ")");
  }
  child_process::Child c = child_process::spawn(args, o);
  if (!c.started()) {
    log::error("{}", c.error());
    append_line(log, log::Level::kError, c.error());
  }
  return c;
}

namespace {

std::string describe(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + ::strsignal(WTERMSIG(status));
  return "unknown status";
}

void reap(std::vector<Child>& children, bool block) {
  for (auto& c : children) {
    if (!c.running) continue;
    const std::optional<int> st = block ? std::optional<int>(c.proc.wait()) : c.proc.try_wait();
    if (st) {
      c.running = false;
      c.status = *st;
    }
  }
}

bool any_running(const std::vector<Child>& children) {
  for (const auto& c : children) {
    if (c.running) return true;
  }
  return false;
}

// SIGTERM, a grace period, then SIGKILL: every child is gone when this returns. A frozen
// child cannot act on SIGTERM: SIGKILL at once.
void stop_all(std::vector<Child>& children) {
  for (auto& c : children) {
    if (c.running) c.proc.signal(c.proc.stopped() ? SIGKILL : SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (any_running(children) && std::chrono::steady_clock::now() < deadline) {
    reap(children, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& c : children) {
    if (c.running) {
      log::warn("node {} did not stop, killing it", c.role);
      c.proc.signal(SIGKILL);
    }
  }
  reap(children, true);
}

bool frozen(const Child& c) { return c.running && c.proc.stopped(); }
double stopped_s(const Child& c) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - c.proc.stopped_since()).count();
}
bool failed_by_os(const Child& c) { return !c.running && !(WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0); }

// run.mat after the nodes stopped, when the supervisor's is missing or older than
// summary.json: a supervisor killed (or stopped past its grace period) before it wrote
// its archive, or a verdict written into the summary since.
void archive_if_stale(const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec, ec_summary;
  if (!fs::exists(out_dir + "/config.yaml", ec)) return;  // the run never started its results
  const auto archived = fs::last_write_time(out_dir + "/" + supervisor::kArchiveFile, ec);
  const auto summarised = fs::last_write_time(out_dir + "/summary.json", ec_summary);
  if (!ec && (ec_summary || archived > summarised)) return;  // a tie (a coarse clock): written again
  try {
    supervisor::write_archive(out_dir);
  } catch (const std::exception& e) {
    log::error("{}", e.what());
  }
}

// The verdict where a person looks: summary.json's status (the supervisor, stopped by the
// launcher, wrote "interrupted", the word for the user's Ctrl-C; or it named a peer's
// silence, where the OS knows that peer died) and a closing line in every node's log.
// The supervisor's own reason, when it had one, is kept beside it.
void record_verdict(const std::string& out_dir, const std::string& verdict, bool by_os,
                    const std::vector<std::string>& logs) {
  const std::string path = out_dir + "/summary.json";
  std::ifstream in(path);
  if (in) {
    try {
      auto j = nlohmann::ordered_json::parse(in);
      const std::string said = j.value("status", "");
      const bool by_evidence = by_os || said == "interrupted" || said.rfind("failed", 0) != 0;
      if (by_evidence && said != verdict) {
        if (said.rfind("failed: ", 0) == 0) j["supervisor_status"] = said;
        j["status"] = verdict;
        supervisor::write_file_atomically(path, j.dump(2) + "\n");
      }
    } catch (const std::exception& e) {
      log::error("cannot record the verdict in {}: {}", path, e.what());
    }
  }
  for (const auto& l : logs) append_line(l, log::Level::kInfo, "--- the launcher's verdict: " + verdict + " ---");
}

}  // namespace

namespace {
// The last `n` lines of a file, for a failure report.
std::string tail(const std::string& path, std::size_t n) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  std::string l;
  while (std::getline(in, l)) {
    lines.push_back(l);
    if (lines.size() > n) lines.pop_front();
  }
  std::string out;
  for (const auto& x : lines) out += "  | " + x + "\n";
  return out;
}

// What iterum run shows of the run, from the nodes' DDS samples (no node's log is read):
// the supervisor's status (each finished trial's figures), the controller's (the trial in
// progress), and the run events (a learning-guard event at once; the plant's loop summary
// at the end). A participant of the run's domain and transport, as the "monitor" identity.
class RunFollower {
 public:
  RunFollower(const config::DdsConfig& dds, std::uint64_t run, bool realtime)
      : realtime_(realtime),
        dropped_warn_(dds.dropped_samples_warn),
        part_(dds, "monitor"),
        status_r_(part_.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, dds::TopicKind::kFollowed)),
        events_r_(part_.reader<msg::RunEventPubSubType>(dds::kRunEventTopic, dds::TopicKind::kEvents)),
        foreign_r_(part_.reader<msg::ForeignWriterPubSubType>(dds::kForeignWriterTopic, dds::TopicKind::kLatched)),
        run_(run),
        peers_(run) {}
  // progress: nullptr when the nodes write to the terminal themselves (--verbose); the
  // heartbeats are followed all the same, for the verdict.
  void poll(supervisor::ProgressLine* progress) {
    msg::NodeStatus s;
    while (status_r_.take(s)) {
      peers_.saw(s, nodes::Clock::now());  // taken every 20 ms: now is when it arrived
      if (s.run_id() == run_ && s.dropped() > static_cast<std::uint64_t>(dropped_warn_) && warned_dropped_.insert(s.role()).second) {
        warn(progress, "warning: the " + s.role() + " dropped " + std::to_string(s.dropped()) +
                           " samples so far (invalid, stale, foreign or late; above dds.dropped_samples_warn = " +
                           std::to_string(dropped_warn_) + ")");
      }
      if (!progress) continue;
      if (const auto f = nodes::finished_trial(s, run_, shown_)) {
        shown_ = f->trial;
        progress->trial_done(f->trial, f->e_max, f->e_rms, f->unit, realtime_ ? f->held_actuations : -1);
      } else if (s.role() == "controller" && s.run_id() == run_ && s.samples_per_trial() > 0 &&
                 s.state() == msg::NODE_RUNNING) {
        progress->running(static_cast<int>(s.trial()), static_cast<double>(s.step()) / s.samples_per_trial());
      }
    }
    msg::ForeignWriter f;
    while (foreign_r_.take(f)) {  // each once, when first reported
      if (f.run_id() != run_ || !warned_foreign_.insert(f.role() + " " + f.topic() + " " + f.writer()).second) continue;
      warn(progress, "warning: the " + f.role() + " saw a foreign writer on " + f.topic() + ": participant " + f.writer() +
                         ", not the " + f.expected() + "'s (" +
                         (f.policy() == "fail" ? "dds.foreign_writers: fail" : "its samples are dropped") +
                         "); an open domain trusts every participant (SECURITY.md)");
    }
    msg::RunEvent e;
    while (events_r_.take(e)) {
      if (e.run_id() != run_) continue;
      if (progress && (e.kind() == msg::EVENT_LEARNING_GUARD || e.kind() == msg::EVENT_LAW_RESULT)) {
        progress->note(e.text());  // safety events and results reach the terminal, not only the log
      } else if (e.kind() == msg::EVENT_LOOP_SUMMARY) {
        summary_.push_back(e.text());
      }
    }
  }
  // A warning as it happens: on the progress line's terminal, or on stderr with --verbose.
  static void warn(supervisor::ProgressLine* progress, const std::string& text) {
    if (progress) {
      progress->note(text);
    } else {
      std::fprintf(stderr, "iterum: %s\n", text.c_str());
    }
  }
  // Every node's latest status and when it came: the heartbeats' side of the verdict.
  const nodes::PeerView& peers() const { return peers_; }
  // The plant's loop summary (the network's cost, as the plant measured it).
  const std::vector<std::string>& summary() const { return summary_; }

 private:
  bool realtime_;  // the held actuations are shown (none are held in lockstep)
  int dropped_warn_;
  dds::Participant part_;
  dds::Reader<msg::NodeStatus> status_r_;
  dds::Reader<msg::RunEvent> events_r_;
  dds::Reader<msg::ForeignWriter> foreign_r_;
  std::set<std::string> warned_foreign_;  // role topic writer
  std::set<std::string> warned_dropped_;  // role
  std::uint64_t run_;
  int shown_ = 0;  // the last trial whose figures were shown
  std::vector<std::string> summary_;
  nodes::PeerView peers_;
};

// What the OS and the heartbeats say of each node, for judge().
std::vector<NodeEvidence> evidence(const std::vector<Child>& children, const RunFollower* follower) {
  std::vector<NodeEvidence> out;
  const auto now = nodes::Clock::now();
  for (const auto& c : children) {
    NodeEvidence e;
    e.role = c.role;
    e.running = c.running;
    e.stopped = frozen(c);
    if (e.stopped) {
      e.stop_signal = c.proc.stop_signal();
      e.stopped_s = stopped_s(c);
    }
    e.wait_status = c.status;
    if (const msg::NodeStatus* s = follower ? follower->peers().latest(c.role) : nullptr) {
      e.heard = true;
      e.silent_s = follower->peers().silent_s(c.role, now);
      e.said_done = s->state() == msg::NODE_DONE;
      e.said_failed = s->state() == msg::NODE_FAILED;
      e.waiting_for = s->waiting_for();
      if (e.said_failed) e.message = s->message();
    }
    out.push_back(std::move(e));
  }
  return out;
}
}  // namespace

namespace {
// A node heard from that has been silent this long (and the OS says it runs) is "silent":
// as long as its peers wait for a servo sample before they give up on it.
double silence_s(const LaunchOptions& opt) {
  return std::max(2.0, opt.config ? opt.config->dds.stall_timeout_s : 10.0);
}

// The launcher's side of a takeover: a dead supervisor is restarted (it resumes from its
// journal), a few times; so is a controller when the plant waits for one to resume
// (dds.controller_resume_s). One frozen past the stall timeout is declared dead: killed
// for certain, and reaped, before its replacement starts (thawed later, it would come
// back beside it).
struct Takeover {
  const LaunchOptions& opt;
  std::vector<Child>& children;
  std::function<std::string(const std::string&)> log_of;
  std::function<void(const std::string&, const std::string&)> append_log;
  std::function<std::vector<std::string>(const std::string&)> args_of;
  bool progress_shown;  // a progress line on the terminal: a line break before a message
  std::map<std::string, int> restarts{};

  bool restartable(const Child& c) const {
    return c.role == "supervisor" || (c.role == "controller" && opt.config && opt.config->dds.controller_resume_s > 0);
  }
  void pass() {
    const double stall_s = opt.config ? opt.config->dds.stall_timeout_s : 10.0;
    for (auto& c : children) {
      if (!restartable(c) || opt.stop->load() || restarts[c.role] >= opt.supervisor_restarts) continue;
      if (frozen(c) && stopped_s(c) > stall_s) {
        char b[160];
        std::snprintf(b, sizeof b, "frozen (stopped by signal %d for %.1f s): killed", c.proc.stop_signal(), stopped_s(c));
        c.killed_frozen = b;
        c.proc.signal(SIGKILL);
        c.status = c.proc.wait();
        c.running = false;
      }
      // Killed (a crash, SIGKILL): restart. An exit with a status said why; a peer is to blame.
      if (c.running || !WIFSIGNALED(c.status)) continue;
      const int r = ++restarts[c.role];
      const std::string how = c.killed_frozen.empty() ? "died (" + describe(c.status) + ")" : c.killed_frozen;
      if (progress_shown) std::fputc('\n', stdout);  // past the progress line
      log::warn("{} {}; restarting it ({} of {}), it resumes from its journal", c.role, how, r, opt.supervisor_restarts);
      append_log(c.role, "--- " + c.role + " " + how + "; restarted by the launcher (" + std::to_string(r) + " of " +
                             std::to_string(opt.supervisor_restarts) + ") ---");
      // Not the dead node's participant id (its ports): see dds.participant_id.
      auto args = args_of(c.role);
      args.push_back("--set");
      args.push_back("dds.participant_id=" + std::to_string((c.role == "supervisor" ? 20 : 30) + r));
      c.proc = spawn(args, log_of(c.role));
      c.running = c.proc.started();
      c.status = c.running ? 0 : 1 << 8;  // not started: a failure (exit status 1)
      c.killed_frozen.clear();
    }
  }
};

// The verdict's node on the terminal, with the end of its log, then the others that failed.
void report(const Verdict& v, const std::vector<Child>& children,
            const std::function<std::string(const std::string&)>& log_of, bool verbose) {
  for (const auto& c : children) {
    if (c.role != v.role) continue;
    const std::string how = frozen(c)   ? "frozen: stopped by signal " + std::to_string(c.proc.stop_signal())
                            : !c.running ? describe(c.status)
                                         : v.text.substr(std::min(v.text.size(), ("failed: " + c.role + " ").size()));
    log::error("node {} failed ({}); stopping the others", c.role, how);
    if (!verbose) log::write(log::Level::kError, "the end of " + log_of(c.role) + ":\n" + tail(log_of(c.role), 8));
  }
  for (const auto& c : children) {
    if (c.role == v.role || !failed_by_os(c)) continue;
    log::write(log::Level::kError, "node " + c.role + " failed too (" + describe(c.status) + ")" +
                                       (verbose ? "" : ":\n" + tail(log_of(c.role), 2)));
  }
}
}  // namespace

int launch_local(const LaunchOptions& opt) {
  std::vector<Child> children;
  std::optional<supervisor::ProgressLine> progress;  // from the nodes' statuses and run events on DDS
  const std::string log_dir = opt.out_dir + "/logs";
  auto log_of = [&](const std::string& role) { return opt.verbose ? std::string() : log_dir + "/" + role + ".log"; };
  if (!opt.verbose) {
    std::error_code ec;
    std::filesystem::create_directories(log_dir, ec);
    if (ec) {
      log::error("cannot create {}: {}", log_dir, ec.message());
      return 1;
    }
  }
  // The nodes to start: with dds.plant_nodes: per_axis a plant node per axis ("plant-y1",
  // `iterum node plant --axis y1`, ...). An external plant is a drive node of its own
  // (docs/PLANT-PROTOCOL.md): none is started for it.
  const bool external = opt.config && opt.config->plant.external;
  std::vector<std::string> roles{"supervisor", "controller"};
  std::map<std::string, std::string> axis_of;  // a plant node's role -> its axis' name
  if (opt.config && opt.config->dds.plant_nodes == config::PlantNodes::kPerAxis) {
    for (int a = 0; a < opt.config->axes(); ++a) {
      const std::string& name = opt.config->axis(a).axis_name;
      roles.push_back(components::plant_axis_role(name));
      axis_of[roles.back()] = name;
    }
  } else if (!external) {
    roles.emplace_back("plant");
  }
  auto args_of = [&](const std::string& role) {
    const auto axis = axis_of.find(role);
    std::vector<std::string> args{opt.executable, "node", axis == axis_of.end() ? role : "plant", "--config",
                                  opt.config_path, "--run-id", std::to_string(opt.run_id)};
    if (axis != axis_of.end()) {
      args.push_back("--axis");
      args.push_back(axis->second);
    }
    args.insert(args.end(), opt.node_args.begin(), opt.node_args.end());
    if (role == "supervisor" || role == "controller") {  // the controller's journal lives there too
      args.push_back("--out");
      args.push_back(opt.out_dir);
    }
    return args;
  };
  // The supervisor first: it owns the run and its results directory.
  for (const std::string& role : roles) {
    Child c;
    c.role = role;
    c.proc = spawn(args_of(role), log_of(role));
    if (!c.proc.started()) {
      stop_all(children);
      return 1;
    }
    c.running = true;
    children.push_back(std::move(c));
  }
  // After the first fork: the nodes need not inherit its sockets. Late joiners get the
  // statuses' and events' durable history. Followed with --verbose too (no progress line):
  // the heartbeats are half the evidence of a failure.
  std::optional<RunFollower> follower;
  if (opt.config) {
    if (!opt.verbose) progress.emplace(stdout, opt.config->name, opt.config->trials);
    try {
      follower.emplace(opt.config->dds, opt.run_id, opt.config->timing == config::TimingMode::kRealtime);
    } catch (const std::exception& e) {
      log::warn("cannot follow the run on DDS ({}): no progress shown", e.what());
    }
  }
  auto show_progress = [&] {
    if (follower) follower->poll(progress ? &*progress : nullptr);
  };
  auto append_log = [&](const std::string& role, const std::string& line) {
    append_line(log_of(role), log::Level::kInfo, line);  // verbose: no log file
  };
  Takeover takeover{opt, children, log_of, append_log, args_of, progress && progress->interactive()};
  const auto started = std::chrono::steady_clock::now();
  if (external) {
    log::info("plant.type external: waiting up to {:.0f} s for a drive node (docs/PLANT-PROTOCOL.md) on DDS domain {}",
              opt.config->plant.join_timeout_s, opt.config->dds.domain_id);
  }
  for (;;) {
    reap(children, false);
    show_progress();
    takeover.pass();
    // Failed: by its exit, or frozen past the stall timeout and not to be replaced (the
    // peers would give up on it soon, or wait at a barrier for trial_timeout_s).
    const double stall_s = opt.config ? opt.config->dds.stall_timeout_s : 10.0;
    const bool any_failed = std::any_of(children.begin(), children.end(), [&](const Child& c) {
      return failed_by_os(c) || (frozen(c) && stopped_s(c) > stall_s);
    });
    if (any_failed) {
      if (opt.stop->load()) {
        if (progress) progress->finish("");
        stop_all(children);
        archive_if_stale(opt.out_dir);
        return 130;
      }
      // The others usually fail within moments of the first (each names what it lost):
      // collect them for a second, then judge by evidence, not by who exited first.
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
      while (any_running(children) && std::chrono::steady_clock::now() < until) {
        reap(children, false);
        show_progress();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      const Verdict v = judge(evidence(children, follower ? &*follower : nullptr), silence_s(opt));
      if (progress) progress->finish("");
      report(v, children, log_of, opt.verbose);
      stop_all(children);
      std::vector<std::string> logs;
      for (const auto& role : roles) logs.push_back(log_of(role));
      record_verdict(opt.out_dir, v.text, v.by_evidence, logs);
      std::fprintf(stderr, "iterum: %s\n", v.text.c_str());  // the run's verdict: its answer (as "done"), not a log line
      archive_if_stale(opt.out_dir);
      return 1;
    }
    if (external && follower && !follower->peers().latest("plant") &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() >
            opt.config->plant.join_timeout_s) {
      if (progress) progress->finish("");
      char why[200];
      std::snprintf(why, sizeof why, "failed: no drive node joined within %.0f s (plant.type external, DDS domain %d)",
                    opt.config->plant.join_timeout_s, opt.config->dds.domain_id);
      stop_all(children);
      record_verdict(opt.out_dir, why, false, {log_of("supervisor"), log_of("controller")});
      std::fprintf(stderr, "iterum: %s\n", why);
      archive_if_stale(opt.out_dir);
      return 1;
    }
    if (!any_running(children)) {
      show_progress();
      if (progress) progress->finish("");
      if (follower) {
        for (const auto& line : follower->summary()) std::printf("%s\n", line.c_str());
      }
      return 0;
    }
    if (opt.stop->load()) {
      if (progress) progress->finish("");
      log::info("interrupted; stopping every node");
      stop_all(children);
      archive_if_stale(opt.out_dir);
      return 130;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace iterum::launcher
