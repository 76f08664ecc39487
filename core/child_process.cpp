#include "core/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "core/text.hpp"

namespace iterum::child_process {
namespace {

// What the child failed at before exec, sent to the parent with errno.
enum Stage : int { kOpenNull = 1, kOpenFile, kChangeDir, kRedirect, kExec };

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

Child::Child(Child&& o) noexcept { *this = std::move(o); }

Child& Child::operator=(Child&& o) noexcept {
  if (this != &o) {
    if (running()) kill_and_wait();
    close_capture();
    pid_ = o.pid_;
    exited_ = o.exited_;
    status_ = o.status_;
    capture_fd_ = o.capture_fd_;
    capture_limit_ = o.capture_limit_;
    captured_ = std::move(o.captured_);
    error_ = std::move(o.error_);
    stopped_ = o.stopped_;  // a replacement child is not frozen because the one it replaces was
    stop_signal_ = o.stop_signal_;
    stopped_since_ = o.stopped_since_;
    o.pid_ = -1;
    o.exited_ = false;
    o.capture_fd_ = -1;
    o.stopped_ = false;
  }
  return *this;
}

Child::~Child() {
  if (running()) kill_and_wait();
  close_capture();
}

void Child::close_capture() { close_fd(capture_fd_); }

// Reads what is there within timeout_ms (0: only what is there now); closes at end of file.
void Child::drain_capture(int timeout_ms) {
  while (capture_fd_ >= 0) {
    pollfd p{capture_fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return;
    char buf[4096];
    const ssize_t n = ::read(capture_fd_, buf, sizeof buf);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      close_capture();
      return;
    }
    const std::size_t room = capture_limit_ > captured_.size() ? capture_limit_ - captured_.size() : 0;
    captured_.append(buf, std::min(room, static_cast<std::size_t>(n)));
    timeout_ms = 0;  // then only what is already there
  }
}

void Child::reaped(int status) {
  exited_ = true;
  stopped_ = false;
  status_ = status;
  drain_capture(0);  // the rest the child wrote; a grandchild holding the pipe is not waited for
  close_capture();
}

std::optional<int> Child::try_wait() {
  if (exited_) return status_;
  if (pid_ <= 0) return std::nullopt;
  drain_capture(0);
  int st = 0;
  pid_t r;
  // WUNTRACED | WCONTINUED: a frozen child is seen as frozen (the launcher blames it, not
  // the peer that gave up waiting for it).
  while ((r = ::waitpid(pid_, &st, WNOHANG | WUNTRACED | WCONTINUED)) < 0 && errno == EINTR) {
  }
  if (r == pid_ && WIFSTOPPED(st)) {
    if (!stopped_) stopped_since_ = std::chrono::steady_clock::now();
    stopped_ = true;
    stop_signal_ = WSTOPSIG(st);
    return std::nullopt;
  }
  if (r == pid_ && WIFCONTINUED(st)) {
    stopped_ = false;
    return std::nullopt;
  }
  if (r == pid_) {
    reaped(st);
    return st;
  }
  if (r < 0) {  // ECHILD: reaped elsewhere (e.g. a SIGCHLD handler)
    reaped(-1);
    return -1;
  }
  return std::nullopt;
}

std::optional<int> Child::wait_for(double timeout_s) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  for (;;) {
    if (auto s = try_wait()) return s;
    if (pid_ <= 0) return std::nullopt;  // never started
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return std::nullopt;
    const int step_ms = static_cast<int>(std::min<long long>(left, 10));
    if (capture_fd_ >= 0) {
      drain_capture(step_ms);  // wakes on output, at the latest after one step
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(step_ms));
    }
  }
}

int Child::wait() {
  for (;;) {
    if (auto s = try_wait()) return *s;
    if (pid_ <= 0) return -1;  // never started
    if (capture_fd_ >= 0) {
      drain_capture(50);
      continue;
    }
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, 0);
    if (r == pid_) {
      reaped(st);
      return st;
    }
    if (r < 0 && errno != EINTR) {
      reaped(-1);
      return -1;
    }
  }
}

bool Child::signal(int sig) { return running() && ::kill(pid_, sig) == 0; }

int Child::kill_and_wait() {
  signal(SIGKILL);
  return wait();
}

Child spawn(const std::vector<std::string>& argv, const ChildOptions& opt) {
  Child c;
  c.capture_limit_ = opt.capture_limit_bytes;
  if (argv.empty() || argv[0].empty()) {
    c.error_ = "nothing to execute";
    return c;
  }
  const bool to_file = opt.stdout_to == Output::kAppendToFile || opt.stderr_to == Output::kAppendToFile;
  const bool to_null = opt.stdin_null || opt.stdout_to == Output::kNull || opt.stderr_to == Output::kNull;
  const bool capture = opt.stdout_to == Output::kCapture || opt.stderr_to == Output::kCapture;
  if (to_file && opt.output_file.empty()) {
    c.error_ = "no output file given";
    return c;
  }
  // Everything the child needs, prepared before fork: between fork and exec the child of a
  // threaded process may call async-signal-safe functions only (no malloc, no stdio).
  std::vector<std::string> args = argv;
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const char* file = opt.output_file.c_str();
  const char* dir = opt.working_dir.empty() ? nullptr : opt.working_dir.c_str();

  int report[2] = {-1, -1}, cap[2] = {-1, -1};
  if (::pipe2(report, O_CLOEXEC) != 0 || (capture && ::pipe2(cap, O_CLOEXEC) != 0)) {
    c.error_ = std::string("pipe: ") + std::strerror(errno);
    for (int* fd : {&report[0], &report[1], &cap[0], &cap[1]}) close_fd(*fd);
    return c;
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    c.error_ = std::string("fork: ") + std::strerror(errno);
    for (int* fd : {&report[0], &report[1], &cap[0], &cap[1]}) close_fd(*fd);
    return c;
  }
  if (pid == 0) {
    auto fail = [&](int stage) {
      const int msg[2] = {stage, errno};
      (void)!::write(report[1], msg, sizeof msg);
      ::_exit(127);
    };
    if (opt.die_with_parent) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(1);  // the parent died before prctl
    }
    const int null_fd = to_null ? ::open("/dev/null", O_RDWR | O_CLOEXEC) : -1;
    if (to_null && null_fd < 0) fail(kOpenNull);
    // A program starts with default signal handling, whatever this process ignores or
    // blocks (an ignored SIGINT would be inherited through exec; a blocked mask too):
    // sigaction and sigprocmask are async-signal-safe.
    {
      struct sigaction dfl {};
      dfl.sa_handler = SIG_DFL;
      for (int sig : {SIGINT, SIGTERM, SIGQUIT, SIGHUP, SIGPIPE, SIGCHLD, SIGUSR1, SIGUSR2, SIGALRM}) {
        ::sigaction(sig, &dfl, nullptr);
      }
      sigset_t none;
      ::sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
    }
    // Opened before chdir: a relative log path is the caller's.
    const int file_fd = to_file ? ::open(file, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644) : -1;
    if (to_file && file_fd < 0) fail(kOpenFile);
    if (dir && ::chdir(dir) != 0) fail(kChangeDir);
    auto route = [&](int fd, int target) {
      if (fd < 0) return;
      if (fd == target) {  // already there (the parent had it closed): keep it across exec
        if (::fcntl(fd, F_SETFD, 0) != 0) fail(kRedirect);
      } else if (::dup2(fd, target) < 0) {
        fail(kRedirect);
      }
    };
    auto fd_of = [&](Output o) {
      return o == Output::kNull ? null_fd : o == Output::kAppendToFile ? file_fd : o == Output::kCapture ? cap[1] : -1;
    };
    if (opt.stdin_null) route(null_fd, 0);
    route(fd_of(opt.stdout_to), 1);
    route(fd_of(opt.stderr_to), 2);
    ::execv(cargv[0], cargv.data());
    fail(kExec);
  }
  close_fd(report[1]);
  close_fd(cap[1]);
  int msg[2] = {0, 0};
  ssize_t n;
  while ((n = ::read(report[0], msg, sizeof msg)) < 0 && errno == EINTR) {
  }
  close_fd(report[0]);
  if (n != static_cast<ssize_t>(sizeof msg)) {  // end of file: exec succeeded
    c.pid_ = pid;
    c.capture_fd_ = cap[0];
    return c;
  }
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  close_fd(cap[0]);
  const std::string why = std::strerror(msg[1]);
  switch (msg[0]) {
    case kOpenNull: c.error_ = "cannot open /dev/null: " + why; break;
    case kOpenFile: c.error_ = "cannot write " + opt.output_file + ": " + why; break;
    case kChangeDir: c.error_ = "cannot change into " + opt.working_dir + ": " + why; break;
    case kRedirect: c.error_ = "cannot redirect the output of " + argv[0] + ": " + why; break;
    default: c.error_ = "cannot execute " + argv[0] + ": " + why;
  }
  return c;
}

std::string find_executable(const std::string& name) {
  if (name.empty()) return {};
  // Absolute: a child may change its directory before exec.
  auto usable = [](const std::string& p) {
    struct stat st;
    std::error_code ec;
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0
               ? std::filesystem::absolute(p, ec).string()
               : std::string();
  };
  if (name.find('/') != std::string::npos) return usable(name);
  const char* path = std::getenv("PATH");
  for (const auto& d : text::split(path ? path : "", ':')) {
    if (std::string p = usable((d.empty() ? std::string(".") : d) + "/" + name); !p.empty()) return p;
  }
  return {};
}

int exit_code(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return -1;
}

}  // namespace iterum::child_process
