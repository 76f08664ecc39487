// The launcher's verdict (components/verdict.hpp): the node blamed by the OS' word and the
// heartbeats, not the first to exit.
#include "components/verdict.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

namespace launcher = iterum::launcher;
using launcher::NodeEvidence;

namespace {
int exited(int code) { return code << 8; }  // waitpid's status for exit(code)
int killed(int sig) { return sig; }          // ... for a death by signal `sig`

NodeEvidence alive(const char* role, const char* waiting_for, double silent_s = 0.2) {
  NodeEvidence e;
  e.role = role;
  e.heard = true;
  e.silent_s = silent_s;
  e.waiting_for = waiting_for;
  return e;
}
NodeEvidence gone(const char* role, int status, const char* message = "", const char* waiting_for = "") {
  NodeEvidence e = alive(role, waiting_for);
  e.running = false;
  e.wait_status = status;
  e.said_failed = *message != 0;
  e.message = message;
  return e;
}
}  // namespace

TEST(Verdict, ADeathBySignalBeforeThePeerThatGaveUp) {
  ASSERT_TRUE(WIFSIGNALED(killed(SIGKILL)) && WIFEXITED(exited(1)));
  // The controller exited first, complaining; the plant was killed.
  const auto v = launcher::judge({alive("supervisor", "controller"), gone("controller", exited(1), "no measurement", "plant"),
                                  gone("plant", killed(SIGKILL))},
                                 2.0);
  EXPECT_EQ(v.role, "plant");
  EXPECT_EQ(v.text, "failed: plant died (signal 9)");
  EXPECT_TRUE(v.by_evidence);
}

TEST(Verdict, AFrozenNodeBeforeThePeerThatGaveUp) {
  auto sup = alive("supervisor", "controller", 12.5);
  sup.stopped = true;
  sup.stop_signal = SIGSTOP;
  sup.stopped_s = 12.34;
  const auto v = launcher::judge({sup, gone("controller", exited(1), "no learning update", "supervisor"), alive("plant", "controller")}, 2.0);
  EXPECT_EQ(v.text, "failed: supervisor frozen (stopped by signal 19 for 12.3 s)");
  EXPECT_TRUE(v.by_evidence);
}

TEST(Verdict, ASilentHeartbeatWhereTheOsSeesNothing) {
  // The plant runs as far as the OS can tell, but has said nothing for 4.26 s (hung, or
  // cut off); the controller gave up waiting for it. The supervisor is quiet 1.5 s only.
  const auto v = launcher::judge({alive("supervisor", "controller", 1.5), gone("controller", exited(1), "no measurement", "plant"),
                                  alive("plant", "controller", 4.26)},
                                 2.0);
  EXPECT_EQ(v.role, "plant");
  EXPECT_EQ(v.text, "failed: plant silent for 4.3 s");
  EXPECT_TRUE(v.by_evidence);
  // Quiet for less than the silence bound: not to blame; the failed one's own word stands.
  const auto w = launcher::judge({alive("supervisor", "controller", 1.5), gone("controller", exited(1), "disk full", ""),
                                  alive("plant", "controller", 1.9)},
                                 2.0);
  EXPECT_EQ(w.text, "failed: controller exited with status 1: disk full");
  EXPECT_FALSE(w.by_evidence);
}

TEST(Verdict, DoneNodesAreNeverSilent) {
  auto plant = alive("plant", "", 30.0);
  plant.said_done = true;
  const auto v = launcher::judge({gone("supervisor", exited(1), "cannot write the summary"), alive("controller", "", 0.1), plant}, 2.0);
  EXPECT_EQ(v.role, "supervisor");
}

TEST(Verdict, AFailureFollowsWhomTheFailedNodeWaitedFor) {
  // The plant exited first, blaming the controller it waited for; the controller had
  // failed waiting for the supervisor, which failed of its own accord.
  const auto v = launcher::judge({gone("supervisor", exited(1), "cannot journal trial 3"),
                                  gone("controller", exited(1), "no learning update for trial 4", "supervisor"),
                                  gone("plant", exited(1), "no actuation from the controller", "controller")},
                                 2.0);
  EXPECT_EQ(v.role, "supervisor");
  EXPECT_EQ(v.text, "failed: supervisor exited with status 1: cannot journal trial 3");
  // A chain that loops (each waits for the other) ends where it began.
  const auto w = launcher::judge({gone("controller", exited(1), "a", "plant"), gone("plant", exited(1), "b", "controller")}, 2.0);
  EXPECT_EQ(w.role, "plant");
}

TEST(Verdict, NothingFailedNoVerdict) {
  EXPECT_EQ(launcher::judge({alive("plant", "controller"), gone("supervisor", exited(0))}, 2.0).role, "");
}

TEST(Verdict, FollowsTheWaitThroughANodeThatStillRunsToTheOneThatStopped) {
  // The plant stopped (a foreign writer under dds.foreign_writers: fail); the supervisor,
  // waiting for the controller's record, gave up on the plant's word, while the
  // controller still waits for its next measurement.
  const auto v = launcher::judge({gone("supervisor", exited(1), "", "controller"), alive("controller", "plant"),
                                  gone("plant", exited(1), "saw a foreign writer on iterum/actuation", "")},
                                 2.0);
  EXPECT_EQ(v.role, "plant");
  EXPECT_EQ(v.text, "failed: plant exited with status 1: saw a foreign writer on iterum/actuation");
  // A chain that ends at a node that runs blames the last one that stopped.
  const auto w = launcher::judge({gone("supervisor", exited(1), "", "controller"), alive("controller", "plant"),
                                  alive("plant", "controller")},
                                 2.0);
  EXPECT_EQ(w.role, "supervisor");
  // As CI saw it: the controller already waits at the barrier for the supervisor, which,
  // giving up on the plant's word, says it waited for the plant (PeerWatch::blamed).
  const auto x = launcher::judge({gone("supervisor", exited(1), "the plant stopped: saw a foreign writer", "plant"),
                                  alive("controller", "supervisor"),
                                  gone("plant", exited(1), "saw a foreign writer on iterum/actuation", "controller")},
                                 2.0);
  EXPECT_EQ(x.role, "plant");
}

TEST(Verdict, AWaitForThePlantReachesTheAxisNodeThatFailed) {
  // A node per axis: the controller waits for "the plant"; plant-y2 failed of its own
  // accord, plant-y1 (waiting for the controller) still runs.
  const auto v = launcher::judge({gone("supervisor", exited(1), "the controller stopped", "controller"),
                                  gone("controller", exited(1), "no measurement from plant-y2", "plant"),
                                  alive("plant-y1", "controller"),
                                  gone("plant-y2", exited(1), "cannot publish a measurement", "controller")},
                                 2.0);
  EXPECT_EQ(v.role, "plant-y2");
  EXPECT_EQ(v.text, "failed: plant-y2 exited with status 1: cannot publish a measurement");
  // A death by signal names the axis node too.
  const auto w = launcher::judge({alive("controller", "plant"), alive("plant-y1", "controller"),
                                  gone("plant-y2", killed(SIGKILL))},
                                 2.0);
  EXPECT_EQ(w.text, "failed: plant-y2 died (signal 9)");
}
