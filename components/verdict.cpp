#include "components/verdict.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <set>

#include "components/plant_parts.hpp"

namespace iterum::launcher {

bool exited_failing(const NodeEvidence& n) {
  return !n.running && (WIFSIGNALED(n.wait_status) || (WIFEXITED(n.wait_status) && WEXITSTATUS(n.wait_status) != 0));
}

namespace {

// The node `pick` holds for that has waited longest in `how_long`'s terms (ties: the first).
template <class Pick, class HowLong>
const NodeEvidence* longest(const std::vector<NodeEvidence>& nodes, Pick pick, HowLong how_long) {
  const NodeEvidence* best = nullptr;
  for (const auto& n : nodes) {
    if (pick(n) && (!best || how_long(n) > how_long(*best))) best = &n;
  }
  return best;
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", s);
  return b;
}

}  // namespace

Verdict judge(const std::vector<NodeEvidence>& nodes, double silence_s) {
  // Died: killed by a signal (the one silent the longest died first).
  if (const auto* n = longest(
          nodes, [](const NodeEvidence& e) { return !e.running && WIFSIGNALED(e.wait_status); },
          [](const NodeEvidence& e) { return e.silent_s; })) {
    return {n->role, "failed: " + n->role + " died (signal " + std::to_string(WTERMSIG(n->wait_status)) + ")", true};
  }
  // Frozen: the OS says it does not move, whoever gave up waiting for it.
  if (const auto* n = longest(
          nodes, [](const NodeEvidence& e) { return e.running && e.stopped; },
          [](const NodeEvidence& e) { return e.stopped_s; })) {
    return {n->role,
            "failed: " + n->role + " frozen (stopped by signal " + std::to_string(n->stop_signal) + " for " +
                seconds(n->stopped_s) + " s)",
            true};
  }
  // Silent: it runs, as far as the OS can tell, but its heartbeat stopped (hung, cut off).
  if (const auto* n = longest(
          nodes,
          [&](const NodeEvidence& e) {
            return e.running && e.heard && !e.said_done && !e.said_failed && e.silent_s > silence_s;
          },
          [](const NodeEvidence& e) { return e.silent_s; })) {
    return {n->role, "failed: " + n->role + " silent for " + seconds(n->silent_s) + " s", true};
  }
  // A node that failed of its own accord: the one the others waited for, along the chain.
  const NodeEvidence* at = nullptr;
  for (const auto& n : nodes) {
    if (exited_failing(n)) {
      at = &n;
      break;
    }
  }
  if (!at) return {};
  // Through a node that still runs, waiting in turn (the controller waits for a plant that
  // stopped: the supervisor, waiting for the controller, gave up because of the plant).
  std::set<std::string> visited{at->role};
  for (const NodeEvidence* cur = at;;) {
    // Waiting for "the plant" with a node per axis: any of them, a failed one first.
    const auto awaited = [&](const NodeEvidence& n) {
      return n.role == cur->waiting_for || (cur->waiting_for == "plant" && components::is_plant_role(n.role));
    };
    const auto gave_up = [](const NodeEvidence& n) { return exited_failing(n) || n.said_failed; };
    const NodeEvidence* next = nullptr;
    for (const auto& n : nodes) {
      if (awaited(n) && !visited.count(n.role) && (!next || (gave_up(n) && !gave_up(*next)))) next = &n;
    }
    if (!next) break;
    visited.insert(next->role);
    cur = next;
    if (exited_failing(*next) || next->said_failed) at = next;
  }
  std::string text = "failed: " + at->role;
  if (exited_failing(*at)) {
    text += " exited with status " + std::to_string(WEXITSTATUS(at->wait_status));
  } else {
    text += " failed";
  }
  if (!at->message.empty()) text += ": " + at->message;
  return {at->role, text, false};
}

}  // namespace iterum::launcher
