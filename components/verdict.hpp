// The launcher's verdict on a failed run: which node to blame, by evidence (the OS' word on
// the processes it owns, then the nodes' status heartbeats), never by which node gave up
// first. Pure: the launcher gathers the evidence, this names the node.
#pragma once

#include <string>
#include <vector>

namespace iterum::launcher {

// What is known of one node when the run failed.
struct NodeEvidence {
  std::string role;
  // The OS, for a process the launcher owns.
  bool running = true;      // not reaped yet
  bool stopped = false;     // running, but stopped by a signal (SIGSTOP, SIGTSTP)
  int stop_signal = 0;
  double stopped_s = 0.0;   // for how long
  int wait_status = 0;      // waitpid's status once reaped
  // Its heartbeats (NodeStatus), as the launcher heard them.
  bool heard = false;
  double silent_s = 0.0;    // since its last status
  bool said_done = false;   // its last status: NODE_DONE
  bool said_failed = false; // its last status: NODE_FAILED, with `message`
  std::string waiting_for;  // whom its last status waited for ("" : no one)
  std::string message;
};

struct Verdict {
  std::string role;  // the node blamed ("" : none failed)
  std::string text;  // summary.json's status: "failed: plant died (signal 9)"
  // From the OS or the heartbeats: it replaces what the supervisor concluded. Otherwise (a
  // node that exited with a failure of its own) the supervisor's own reason is kept.
  bool by_evidence = false;
};

// silence_s: a node heard from, neither done nor failed, silent for longer is "silent".
// In order: a node killed by a signal ("died"), one stopped ("frozen"), one whose
// heartbeat stopped while the OS says it runs ("silent"), then one that exited with a
// failure, followed along whom it waited for to the end of that chain.
Verdict judge(const std::vector<NodeEvidence>& nodes, double silence_s);

// A node that exited with status 0 or still runs (not stopped) has not failed by the OS' word.
bool exited_failing(const NodeEvidence& n);

}  // namespace iterum::launcher
