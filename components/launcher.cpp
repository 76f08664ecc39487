#include "components/launcher.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <thread>

#include "components/dds.hpp"
#include "core/child_process.hpp"
#include "components/messages.hpp"
#include "iterumPubSubTypes.h"
#include "supervisor/archive.hpp"
#include "supervisor/progress.hpp"
#include "supervisor/results.hpp"

#include <nlohmann/json.hpp>

namespace iterum::launcher {
namespace {

struct Child {
  std::string role;
  child_process::Child proc;
  bool running = false;
  int status = 0;
};

}  // namespace

child_process::Child spawn(const std::vector<std::string>& args, const std::string& log) {
  child_process::ChildOptions o;
  o.die_with_parent = true;  // no node outlives the launcher, even after a SIGKILL
  if (!log.empty()) {
    o.stdout_to = o.stderr_to = child_process::Output::kAppendToFile;
    o.output_file = log;
  }
  child_process::Child c = child_process::spawn(args, o);
  if (!c.started()) {
    std::fprintf(stderr, "iterum: %s\n", c.error().c_str());
    if (std::FILE* f = log.empty() ? nullptr : std::fopen(log.c_str(), "a")) {
      std::fprintf(f, "iterum: %s\n", c.error().c_str());
      std::fclose(f);
    }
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

// SIGTERM, a grace period, then SIGKILL: every child is gone when this returns.
void stop_all(std::vector<Child>& children) {
  for (auto& c : children) {
    if (c.running) c.proc.signal(SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (any_running(children) && std::chrono::steady_clock::now() < deadline) {
    reap(children, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& c : children) {
    if (c.running) {
      std::fprintf(stderr, "iterum: node %s did not stop, killing it\n", c.role.c_str());
      c.proc.signal(SIGKILL);
    }
  }
  reap(children, true);
}

// The run's verdict on the node to blame, in summary.json's words: the OS' evidence (it
// exited, or a signal killed it), not what the survivors concluded from its silence.
bool frozen(const Child& c) { return c.running && c.proc.stopped(); }

std::string verdict_of(const Child& c) {
  if (frozen(c)) {
    char b[160];
    std::snprintf(b, sizeof b, "failed: %s frozen (stopped by signal %d for %.1f s)", c.role.c_str(), c.proc.stop_signal(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - c.proc.stopped_since()).count());
    return b;
  }
  if (WIFSIGNALED(c.status)) return "failed: " + c.role + " died (signal " + std::to_string(WTERMSIG(c.status)) + ")";
  return "failed: " + c.role + " exited with status " + std::to_string(WEXITSTATUS(c.status));
}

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
    std::fprintf(stderr, "iterum: %s\n", e.what());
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
      std::fprintf(stderr, "iterum: cannot record the verdict in %s: %s\n", path.c_str(), e.what());
    }
  }
  for (const auto& log : logs) {
    if (std::FILE* f = log.empty() ? nullptr : std::fopen(log.c_str(), "a")) {
      std::fprintf(f, "iterum: --- the launcher's verdict: %s ---\n", verdict.c_str());
      std::fclose(f);
    }
  }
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
        part_(dds, "monitor"),
        status_r_(part_.reader<msg::NodeStatusPubSubType>(dds::kNodeStatusTopic, dds::TopicKind::kFollowed)),
        events_r_(part_.reader<msg::RunEventPubSubType>(dds::kRunEventTopic, dds::TopicKind::kEvents)),
        run_(run) {}
  void poll(supervisor::ProgressLine& progress) {
    msg::NodeStatus s;
    while (status_r_.take(s)) {
      if (const auto f = nodes::finished_trial(s, run_, shown_)) {
        shown_ = f->trial;
        progress.trial_done(f->trial, f->e_max, f->e_rms, f->unit, realtime_ ? f->held_actuations : -1);
      } else if (s.role() == "controller" && s.run_id() == run_ && s.samples_per_trial() > 0 &&
                 s.state() == msg::NODE_RUNNING) {
        progress.running(static_cast<int>(s.trial()), static_cast<double>(s.step()) / s.samples_per_trial());
      }
    }
    msg::RunEvent e;
    while (events_r_.take(e)) {
      if (e.run_id() != run_) continue;
      if (e.kind() == msg::EVENT_LEARNING_GUARD || e.kind() == msg::EVENT_LAW_RESULT) {
        progress.note(e.text());  // safety events and results reach the terminal, not only the log
      } else {
        summary_.push_back(e.text());
      }
    }
  }
  // The plant's loop summary (the network's cost, as the plant measured it).
  const std::vector<std::string>& summary() const { return summary_; }

 private:
  bool realtime_;  // the held actuations are shown (none are held in lockstep)
  dds::Participant part_;
  dds::Reader<msg::NodeStatus> status_r_;
  dds::Reader<msg::RunEvent> events_r_;
  std::uint64_t run_;
  int shown_ = 0;  // the last trial whose figures were shown
  std::vector<std::string> summary_;
};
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
      std::fprintf(stderr, "iterum: cannot create %s: %s\n", log_dir.c_str(), ec.message().c_str());
      return 1;
    }
  }
  auto args_of = [&](const std::string& role) {
    std::vector<std::string> args{opt.executable, "node", role, "--config", opt.config_path, "--run-id",
                                  std::to_string(opt.run_id)};
    args.insert(args.end(), opt.node_args.begin(), opt.node_args.end());
    if (role == "supervisor" || role == "controller") {  // the controller's journal lives there too
      args.push_back("--out");
      args.push_back(opt.out_dir);
    }
    return args;
  };
  // The supervisor first: it owns the run and its results directory.
  for (const char* role : {"supervisor", "controller", "plant"}) {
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
  // statuses' and events' durable history.
  std::optional<RunFollower> follower;
  if (!opt.verbose && opt.config) {
    progress.emplace(stdout, opt.config->name, opt.config->trials);
    try {
      follower.emplace(opt.config->dds, opt.run_id, opt.config->timing == config::TimingMode::kRealtime);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "iterum: cannot follow the run on DDS (%s): no progress shown\n", e.what());
    }
  }

  auto show_progress = [&] {
    if (progress && follower) follower->poll(*progress);
  };
  auto report_failure = [&](const Child& c) {
    if (progress) progress->finish("");
    std::fprintf(stderr, "iterum: node %s failed (%s); stopping the others\n", c.role.c_str(),
                 frozen(c) ? ("frozen: stopped by signal " + std::to_string(c.proc.stop_signal())).c_str()
                           : describe(c.status).c_str());
    if (!opt.verbose) {
      std::fprintf(stderr, "iterum: the end of %s:\n%s", log_of(c.role).c_str(), tail(log_of(c.role), 8).c_str());
    }
  };

  std::map<std::string, int> restarts;
  const bool controller_resumes = opt.config && opt.config->dds.controller_resume_s > 0;
  for (;;) {
    reap(children, false);
    show_progress();
    // A supervisor that died is restarted (it resumes from its journal), a few times; so is
    // a controller when the plant waits for one to resume.
    for (auto& c : children) {
      // Killed (a crash, SIGKILL): restart. An exit with a status said why; a peer is to blame.
      const bool died = !c.running && WIFSIGNALED(c.status);
      const bool restartable = c.role == "supervisor" || (c.role == "controller" && controller_resumes);
      if (!restartable || !died || opt.stop->load() || restarts[c.role] >= opt.supervisor_restarts) continue;
      const int r = ++restarts[c.role];
      std::fprintf(stderr, "\niterum: %s died (%s); restarting it (%d of %d), it resumes from its journal\n",
                   c.role.c_str(), describe(c.status).c_str(), r, opt.supervisor_restarts);
      if (!opt.verbose) {
        std::FILE* f = std::fopen(log_of(c.role).c_str(), "a");
        if (f) {
          std::fprintf(f, "iterum: --- %s restarted by the launcher (%d of %d) ---\n", c.role.c_str(), r,
                       opt.supervisor_restarts);
          std::fclose(f);
        }
      }
      // Not the dead node's participant id (its ports): see dds.participant_id.
      auto args = args_of(c.role);
      args.push_back("--set");
      args.push_back("dds.participant_id=" + std::to_string((c.role == "supervisor" ? 20 : 30) + r));
      c.proc = spawn(args, log_of(c.role));
      c.running = c.proc.started();
      c.status = 0;
    }
    // The node to blame: one that died of a signal before one that gave up waiting for it
    // (both can be seen in the same pass when the launcher was slow to look).
    const Child* failed = nullptr;
    for (const auto& c : children) {
      if (c.running || (WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)) continue;
      if (!failed || (WIFSIGNALED(c.status) && !WIFSIGNALED(failed->status))) failed = &c;
    }
    if (failed) {
      const bool interrupted = opt.stop->load();
      if (!interrupted) {
        // The others usually fail within moments of the first (each names what it lost):
        // collect them for a second, then report every failed node, the killed one first.
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
        while (any_running(children) && std::chrono::steady_clock::now() < until) {
          reap(children, false);
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        for (const auto& c : children) {
          if (c.running || (WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)) continue;
          if (!failed || (WIFSIGNALED(c.status) && !WIFSIGNALED(failed->status))) failed = &c;
        }
        // A frozen node (stopped by a signal) before the peers that gave up waiting for it:
        // the OS says who did not move, whoever exited first.
        for (const auto& c : children) {
          if (frozen(c)) failed = &c;
        }
        report_failure(*failed);
        for (const auto& c : children) {
          if (&c == failed || c.running || (WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)) continue;
          std::fprintf(stderr, "iterum: node %s failed too (%s):\n%s", c.role.c_str(), describe(c.status).c_str(),
                       opt.verbose ? "" : tail(log_of(c.role), 2).c_str());
        }
      } else if (progress) {
        progress->finish("");
      }
      const std::string verdict = verdict_of(*failed);  // before stop_all kills a frozen node
      const bool by_os = frozen(*failed) || WIFSIGNALED(failed->status);
      stop_all(children);
      if (!interrupted) {
        record_verdict(opt.out_dir, verdict, by_os, {log_of("supervisor"), log_of("controller"), log_of("plant")});
        std::fprintf(stderr, "iterum: %s\n", verdict.c_str());
      }
      archive_if_stale(opt.out_dir);
      return interrupted ? 130 : 1;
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
      std::fprintf(stderr, "iterum: interrupted; stopping every node\n");
      stop_all(children);
      archive_if_stale(opt.out_dir);
      return 130;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace iterum::launcher
