// core/child_process.hpp: exit codes, a missing executable, timeout, output redirection.
#include "core/child_process.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cp = iterum::child_process;
namespace fs = std::filesystem;

namespace {

std::string sh() {
  const std::string p = cp::find_executable("sh");
  EXPECT_FALSE(p.empty());
  return p;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path temp_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / (std::string("iterum_child_process_test_") + name + "_" +
                                                  std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(ChildProcess, ExitCodes) {
  for (int code : {0, 1, 3, 42}) {
    cp::Child c = cp::spawn({sh(), "-c", "exit " + std::to_string(code)});
    ASSERT_TRUE(c.started()) << c.error();
    const int st = c.wait();
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), code);
    EXPECT_EQ(cp::exit_code(st), code);
    EXPECT_FALSE(c.running());
    EXPECT_EQ(c.try_wait(), st);  // stays reaped
  }
}

TEST(ChildProcess, KilledBySignal) {
  cp::Child c = cp::spawn({sh(), "-c", "kill -TERM $$; sleep 5"});
  ASSERT_TRUE(c.started()) << c.error();
  const auto st = c.wait_for(5.0);
  ASSERT_TRUE(st.has_value());
  ASSERT_TRUE(WIFSIGNALED(*st));
  EXPECT_EQ(WTERMSIG(*st), SIGTERM);
  EXPECT_EQ(cp::exit_code(*st), 128 + SIGTERM);
}

TEST(ChildProcess, MissingExecutableIsReportedBySpawn) {
  cp::Child c = cp::spawn({"/no/such/executable", "x"});
  EXPECT_FALSE(c.started());
  EXPECT_FALSE(c.running());
  EXPECT_NE(c.error().find("cannot execute /no/such/executable"), std::string::npos) << c.error();
  EXPECT_NE(c.error().find("No such file"), std::string::npos) << c.error();
  EXPECT_EQ(c.wait(), -1);  // nothing to wait for
  EXPECT_FALSE(cp::spawn({}).started());
  EXPECT_EQ(cp::find_executable("no-such-program-iterum"), "");
  EXPECT_EQ(cp::find_executable("/no/such/executable"), "");
  EXPECT_EQ(cp::find_executable("/etc/hostname").empty(), ::access("/etc/hostname", X_OK) != 0);  // not executable
}

TEST(ChildProcess, TimeoutLeavesItRunningThenKill) {
  const auto t0 = std::chrono::steady_clock::now();
  cp::Child c = cp::spawn({sh(), "-c", "sleep 30"});
  ASSERT_TRUE(c.started()) << c.error();
  EXPECT_FALSE(c.try_wait().has_value());  // non-blocking
  EXPECT_FALSE(c.wait_for(0.2).has_value());
  EXPECT_TRUE(c.running());
  const int st = c.kill_and_wait();
  ASSERT_TRUE(WIFSIGNALED(st));
  EXPECT_EQ(WTERMSIG(st), SIGKILL);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  EXPECT_FALSE(c.signal(SIGTERM));  // not running any more
}

TEST(ChildProcess, SignalStopsIt) {
  // exec: no shell left waiting on sleep (a shell waiting for its foreground job defers
  // SIGINT until the job ends, and the signal to the shell alone never reaches sleep: the
  // test then failed at random, 1 run in 5 under load).
  cp::Child c = cp::spawn({sh(), "-c", "exec sleep 30"});
  ASSERT_TRUE(c.started()) << c.error();
  EXPECT_TRUE(c.signal(SIGINT));
  const auto st = c.wait_for(10.0);
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(WIFSIGNALED(*st));
}

TEST(ChildProcess, DestructorKillsARunningChild) {
  pid_t pid = -1;
  {
    cp::Child c = cp::spawn({sh(), "-c", "sleep 30"});
    ASSERT_TRUE(c.started()) << c.error();
    pid = c.pid();
    cp::Child moved = std::move(c);  // the moved-to one owns it
    EXPECT_FALSE(c.running());
    EXPECT_TRUE(moved.running());
  }
  EXPECT_NE(::kill(pid, 0), 0);  // gone, and reaped (no zombie to signal)
}

TEST(ChildProcess, OutputAppendedToFile) {
  const fs::path d = temp_dir("log");
  const std::string log = (d / "run.log").string();
  cp::ChildOptions o;
  o.stdout_to = cp::Output::kAppendToFile;
  o.stderr_to = cp::Output::kAppendToFile;
  o.output_file = log;
  for (const char* word : {"one", "two"}) {
    cp::Child c = cp::spawn({sh(), "-c", std::string("echo ") + word + "; echo " + word + "-err >&2"}, o);
    ASSERT_TRUE(c.started()) << c.error();
    EXPECT_EQ(c.wait(), 0);
  }
  EXPECT_EQ(read(log), "one\none-err\ntwo\ntwo-err\n");
  fs::remove_all(d);
}

TEST(ChildProcess, UnwritableOutputFileIsReported) {
  cp::ChildOptions o;
  o.stdout_to = cp::Output::kAppendToFile;
  o.output_file = "/no/such/dir/run.log";
  cp::Child c = cp::spawn({sh(), "-c", "true"}, o);
  EXPECT_FALSE(c.started());
  EXPECT_NE(c.error().find("cannot write /no/such/dir/run.log"), std::string::npos) << c.error();
}

TEST(ChildProcess, CaptureNullAndStdin) {
  cp::ChildOptions o;
  o.stdin_null = true;
  o.stdout_to = cp::Output::kNull;
  o.stderr_to = cp::Output::kCapture;
  // cat gets end of file at once from /dev/null; stdout is dropped, stderr captured.
  cp::Child c = cp::spawn({sh(), "-c", "cat; echo dropped; echo line1 >&2; echo line2 >&2; exit 2"}, o);
  ASSERT_TRUE(c.started()) << c.error();
  const auto st = c.wait_for(10.0);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(cp::exit_code(*st), 2);
  EXPECT_EQ(c.captured(), "line1\nline2\n");
}

TEST(ChildProcess, CaptureIsBounded) {
  cp::ChildOptions o;
  o.stdout_to = cp::Output::kCapture;
  o.capture_limit_bytes = 10;
  cp::Child c = cp::spawn({sh(), "-c", "i=0; while [ $i -lt 2000 ]; do echo 0123456789; i=$((i+1)); done"}, o);
  ASSERT_TRUE(c.started()) << c.error();
  EXPECT_EQ(c.wait(), 0);  // the pipe is read past the limit: the child never blocks
  EXPECT_EQ(c.captured(), "0123456789");
}

TEST(ChildProcess, WorkingDirectory) {
  const fs::path d = temp_dir("cwd");
  cp::ChildOptions o;
  o.working_dir = d.string();
  o.stdout_to = cp::Output::kCapture;
  cp::Child c = cp::spawn({sh(), "-c", "pwd -P"}, o);
  ASSERT_TRUE(c.started()) << c.error();
  EXPECT_EQ(c.wait(), 0);
  EXPECT_EQ(c.captured(), fs::canonical(d).string() + "\n");
  o.working_dir = (d / "missing").string();
  cp::Child bad = cp::spawn({sh(), "-c", "true"}, o);
  EXPECT_FALSE(bad.started());
  EXPECT_NE(bad.error().find("cannot change into"), std::string::npos) << bad.error();
  fs::remove_all(d);
}

TEST(ChildProcess, DieWithParentStillRuns) {
  cp::ChildOptions o;
  o.die_with_parent = true;
  cp::Child c = cp::spawn({sh(), "-c", "exit 5"}, o);
  ASSERT_TRUE(c.started()) << c.error();
  EXPECT_EQ(cp::exit_code(c.wait()), 5);
}

// A frozen child is seen as frozen (the launcher blames it, not the peer that gave up
// waiting): stopped() after SIGSTOP, with the signal and since when; cleared by SIGCONT.
TEST(ChildProcess, AStoppedChildIsSeenStoppedAndContinued) {
  cp::Child c = cp::spawn({sh(), "-c", "exec sleep 30"});
  ASSERT_TRUE(c.started()) << c.error();
  ASSERT_TRUE(c.signal(SIGSTOP));
  for (int i = 0; i < 200 && !c.stopped(); ++i) {
    EXPECT_FALSE(c.try_wait().has_value());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(c.stopped());
  EXPECT_EQ(c.stop_signal(), SIGSTOP);
  EXPECT_LE(c.stopped_since(), std::chrono::steady_clock::now());
  EXPECT_TRUE(c.running());
  ASSERT_TRUE(c.signal(SIGCONT));
  for (int i = 0; i < 200 && c.stopped(); ++i) {
    EXPECT_FALSE(c.try_wait().has_value());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(c.stopped());
  const int st = c.kill_and_wait();
  EXPECT_TRUE(WIFSIGNALED(st));
}

// The launcher replaces a frozen node it killed by assigning a new Child over it: the new
// one is not frozen (it was reported frozen, and the run failed, before this was fixed).
TEST(ChildProcess, AChildAssignedOverAStoppedOneIsNotStopped) {
  cp::Child c = cp::spawn({sh(), "-c", "exec sleep 30"});
  ASSERT_TRUE(c.started()) << c.error();
  ASSERT_TRUE(c.signal(SIGSTOP));
  for (int i = 0; i < 200 && !c.stopped(); ++i) {
    c.try_wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(c.stopped());
  ASSERT_TRUE(c.signal(SIGKILL));
  EXPECT_TRUE(WIFSIGNALED(c.wait()));
  c = cp::spawn({sh(), "-c", "exec sleep 30"});
  ASSERT_TRUE(c.started()) << c.error();
  EXPECT_FALSE(c.stopped());
  EXPECT_EQ(c.stop_signal(), 0);
  c.kill_and_wait();
}
