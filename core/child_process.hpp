// One way to start a program as a child process: an executable and its argv, never a
// shell; optionally in another working directory, with stdin from /dev/null, stdout and
// stderr to /dev/null, appended to a file, or captured; waited for with a timeout, reaped
// without blocking, signalled. Used by the report (gnuplot), `iterum reproduce` (one
// `iterum run` per experiment) and fit for the launcher's nodes (log file, death with the
// parent, non-blocking reap, SIGTERM then SIGKILL).
//
// The callers have threads, so everything the child needs (argv, paths) is prepared before
// fork and the child calls only async-signal-safe functions until exec. An exec that fails
// (missing executable, unwritable log, bad working directory) is reported by spawn itself,
// through a close-on-exec pipe, not as a mysterious exit status 127 later.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace iterum::child_process {

enum class Output {
  kInherit,       // this process's own stream
  kNull,          // /dev/null
  kAppendToFile,  // ChildOptions::output_file, created (0644) or appended to
  kCapture,       // read by the parent while it waits: Child::captured()
};

struct ChildOptions {
  std::string working_dir;      // the child changes into it before exec; "" : stays
  bool stdin_null = false;      // stdin from /dev/null (false: inherited)
  Output stdout_to = Output::kInherit;
  Output stderr_to = Output::kInherit;
  std::string output_file;      // for Output::kAppendToFile (stdout and stderr share it)
  // The child gets SIGTERM when this process dies (PR_SET_PDEATHSIG), even by SIGKILL:
  // no node outlives its launcher.
  bool die_with_parent = false;
  std::size_t capture_limit_bytes = 65536;  // captured output past this is read and dropped
};

// A started child. Movable, not copyable; a Child still running when destroyed is killed
// (SIGKILL) and reaped, so none is left behind as an orphan or a zombie.
class Child {
 public:
  Child() = default;
  Child(Child&& other) noexcept;
  Child& operator=(Child&& other) noexcept;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child();

  // False when the child could not be started: error() says why (nothing to wait for).
  bool started() const { return pid_ > 0 || exited_; }
  const std::string& error() const { return error_; }
  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0 && !exited_; }

  // Non-blocking reap: the wait status (waitpid's) once the child has exited, else nothing.
  // -1: the child was reaped by someone else (waitpid: ECHILD), its status is unknown.
  std::optional<int> try_wait();
  // Waits up to timeout_s (reading captured output meanwhile): the wait status, or nothing
  // when the child is still running at the deadline (it is left running).
  std::optional<int> wait_for(double timeout_s);
  // Waits as long as it takes.
  int wait();
  // Sends `sig` to a running child; false when it is not running.
  bool signal(int sig);
  // SIGKILL and reap: the wait status.
  int kill_and_wait();
  // The wait status once exited (-1 before, or when unknown).
  int status() const { return status_; }
  // Whether try_wait last saw the child stopped (SIGSTOP, SIGTSTP: frozen, not dead), since
  // when (steady clock) and by which signal; a SIGCONT clears it.
  bool stopped() const { return stopped_; }
  std::chrono::steady_clock::time_point stopped_since() const { return stopped_since_; }
  int stop_signal() const { return stop_signal_; }

  // Output::kCapture's bytes read so far (up to capture_limit_bytes).
  const std::string& captured() const { return captured_; }

 private:
  friend Child spawn(const std::vector<std::string>& argv, const ChildOptions& options);
  void drain_capture(int timeout_ms);
  void close_capture();
  void reaped(int status);

  pid_t pid_ = -1;
  bool exited_ = false;
  bool stopped_ = false;
  int stop_signal_ = 0;
  std::chrono::steady_clock::time_point stopped_since_{};
  int status_ = -1;
  int capture_fd_ = -1;
  std::size_t capture_limit_ = 0;
  std::string captured_;
  std::string error_;
};

// Starts argv[0] (a path: no PATH lookup, see find_executable) with argv. Never throws;
// on failure the returned Child is not started() and error() says why, e.g.
// "cannot execute /no/such: No such file or directory".
Child spawn(const std::vector<std::string>& argv, const ChildOptions& options = {});

// `name` looked up on PATH (or checked, when it has a '/'), as an absolute path of a
// regular executable file; "" when there is none.
std::string find_executable(const std::string& name);

// A wait status as a shell reports it: the exit code, or 128 + the signal.
int exit_code(int wait_status);

}  // namespace iterum::child_process
