#include "components/launcher.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

namespace iterum::launcher {
namespace {

struct Child {
  std::string role;
  pid_t pid = -1;
  bool running = false;
  int status = 0;
};

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  // Child: die with the launcher, so no node outlives it even after a SIGKILL.
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(1);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  std::fprintf(stderr, "iterum: cannot start %s: %s\n", argv[0], std::strerror(errno));
  ::_exit(127);
}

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

int launch_local(const LaunchOptions& opt) {
  std::vector<Child> children;
  // The supervisor first: it owns the run and its results directory.
  for (const char* role : {"supervisor", "controller", "plant"}) {
    std::vector<std::string> args{opt.executable, "node", role, "--config", opt.config_path, "--run-id",
                                  std::to_string(opt.run_id)};
    args.insert(args.end(), opt.node_args.begin(), opt.node_args.end());
    if (std::strcmp(role, "supervisor") == 0) {
      args.push_back("--out");
      args.push_back(opt.out_dir);
    }
    Child c;
    c.role = role;
    c.pid = spawn(args);
    if (c.pid < 0) {
      std::fprintf(stderr, "iterum: cannot fork: %s\n", std::strerror(errno));
      stop_all(children);
      return 1;
    }
    c.running = true;
    children.push_back(c);
  }

  for (;;) {
    reap(children, false);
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
        std::fprintf(stderr, "iterum: node %s failed (%s); stopping the others\n", failed->role.c_str(),
                     describe(failed->status).c_str());
      }
      stop_all(children);
      return interrupted ? 130 : 1;
    }
    if (!any_running(children)) return 0;
    if (opt.stop->load()) {
      std::fprintf(stderr, "iterum: interrupted; stopping every node\n");
      stop_all(children);
      return 130;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace iterum::launcher
