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

#include "components/monitor.hpp"
#include "supervisor/progress.hpp"

namespace iterum::launcher {
namespace {

struct Child {
  std::string role;
  pid_t pid = -1;
  bool running = false;
  int status = 0;
};

}  // namespace

pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  // Child: die with the launcher, so no node outlives it even after a SIGKILL.
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(1);
  if (!log.empty()) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) {
      std::fprintf(stderr, "iterum: cannot write %s: %s\n", log.c_str(), std::strerror(errno));
      ::_exit(127);
    }
    ::dup2(fd, 1);
    ::dup2(fd, 2);
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  std::fprintf(stderr, "iterum: cannot start %s: %s\n", argv[0], std::strerror(errno));
  ::_exit(127);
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
    int st = 0;
    const pid_t r = ::waitpid(c.pid, &st, block ? 0 : WNOHANG);
    if (r == c.pid) {
      c.running = false;
      c.status = st;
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
    if (c.running) ::kill(c.pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (any_running(children) && std::chrono::steady_clock::now() < deadline) {
    reap(children, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& c : children) {
    if (c.running) {
      std::fprintf(stderr, "iterum: node %s did not stop, killing it\n", c.role.c_str());
      ::kill(c.pid, SIGKILL);
    }
  }
  reap(children, true);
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

// Reads the complete lines appended to a file since the last call.
class LogFollower {
 public:
  explicit LogFollower(std::string path) : path_(std::move(path)) {}
  template <class F>
  void each_new_line(F f) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) return;
    in.seekg(static_cast<std::streamoff>(offset_));
    std::string chunk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t start = 0;
    for (std::size_t nl; (nl = chunk.find('\n', start)) != std::string::npos; start = nl + 1) {
      f(chunk.substr(start, nl - start));
    }
    offset_ += start;
  }

 private:
  std::string path_;
  std::size_t offset_ = 0;
};
}  // namespace

int launch_local(const LaunchOptions& opt) {
  std::vector<Child> children;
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
    c.pid = spawn(args_of(role), log_of(role));
    if (c.pid < 0) {
      std::fprintf(stderr, "iterum: cannot fork: %s\n", std::strerror(errno));
      stop_all(children);
      return 1;
    }
    c.running = true;
    children.push_back(c);
  }

  // Progress: finished trials from the supervisor's log, the trial in progress from the
  // controller's status on DDS (a watcher that cannot start only costs the percentage).
  std::optional<supervisor::ProgressLine> progress;
  std::optional<monitor::StatusWatcher> watcher;
  LogFollower sup_log(log_dir + "/supervisor.log");
  if (!opt.verbose && opt.config) {
    progress.emplace(stdout, opt.config->name, opt.config->trials);
    if (progress->interactive()) {
      try {
        watcher.emplace(opt.config->dds);
      } catch (const std::exception&) {
      }
    }
  }
  auto show_progress = [&] {
    if (!progress) return;
    sup_log.each_new_line([&](const std::string& line) {
      int trial = 0;
      double e_max = 0, e_rms = 0;
      std::string unit;
      if (supervisor::parse_trial_line(line, trial, e_max, e_rms, unit)) {
        progress->trial_done(trial, e_max, e_rms, unit == "1" ? "" : unit);
      } else if (line.rfind("learning guard:", 0) == 0) {
        progress->note(line);  // safety events reach the terminal, not only the log
      }
    });
    if (watcher) {
      for (const auto& [key, v] : watcher->poll()) {
        if (v.role == "controller" && v.run_id == opt.run_id && v.samples_per_trial > 0 && v.state == "running") {
          progress->running(static_cast<int>(v.trial), static_cast<double>(v.step) / v.samples_per_trial);
        }
      }
    }
  };
  auto report_failure = [&](const Child& c) {
    if (progress) progress->finish("");
    std::fprintf(stderr, "iterum: node %s failed (%s); stopping the others\n", c.role.c_str(),
                 describe(c.status).c_str());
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
      c.pid = spawn(args, log_of(c.role));
      c.running = c.pid > 0;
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
        report_failure(*failed);
        for (const auto& c : children) {
          if (&c == failed || c.running || (WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)) continue;
          std::fprintf(stderr, "iterum: node %s failed too (%s):\n%s", c.role.c_str(), describe(c.status).c_str(),
                       opt.verbose ? "" : tail(log_of(c.role), 2).c_str());
        }
      } else if (progress) {
        progress->finish("");
      }
      stop_all(children);
      return interrupted ? 130 : 1;
    }
    if (!any_running(children)) {
      show_progress();
      if (progress) progress->finish("");
      if (!opt.verbose) {
        // The network's cost, as the plant measured it.
        LogFollower plant_log(log_of("plant"));
        plant_log.each_new_line([](const std::string& line) {
          if (line.find("loop (measurement") != std::string::npos || line.find("held actuations") != std::string::npos) {
            std::printf("%s\n", line.c_str());
          }
        });
      }
      return 0;
    }
    if (opt.stop->load()) {
      if (progress) progress->finish("");
      std::fprintf(stderr, "iterum: interrupted; stopping every node\n");
      stop_all(children);
      return 130;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace iterum::launcher
