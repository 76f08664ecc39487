#include "components/monitor.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "components/dds.hpp"
#include "iterumPubSubTypes.h"

namespace iterum::monitor {
using Clock = std::chrono::steady_clock;

struct StatusWatcher::Impl {
  explicit Impl(const config::DdsConfig& dds)
      : part(dds, "monitor"), reader(part.reader<msg::NodeStatusPubSubType>(iterum::dds::kNodeStatusTopic,
                                                                           iterum::dds::TopicKind::kLatched)) {}
  iterum::dds::Participant part;
  iterum::dds::Reader<msg::NodeStatus> reader;
};

StatusWatcher::StatusWatcher(const config::DdsConfig& dds) : impl_(std::make_unique<Impl>(dds)) {}
StatusWatcher::~StatusWatcher() = default;

bool StatusWatcher::wait(double timeout_s) { return impl_->reader.wait(timeout_s); }

namespace {
const char* state_name(msg::NodeState s) {
  switch (s) {
    case msg::NODE_STARTING: return "starting";
    case msg::NODE_READY: return "ready";
    case msg::NODE_RUNNING: return "running";
    case msg::NODE_DONE: return "done";
    case msg::NODE_FAILED: return "failed";
  }
  return "?";
}
}  // namespace

const std::map<std::string, NodeView>& StatusWatcher::poll() {
  msg::NodeStatus s;
  while (impl_->reader.take(s)) {
    NodeView& v = nodes_[s.role() + "@" + s.host()];
    v.role = s.role();
    v.host = s.host();
    v.pid = s.pid();
    v.run_id = s.run_id();
    v.state = state_name(s.state());
    v.trial = s.trial();
    v.trials = s.trials();
    v.step = s.step();
    v.samples_per_trial = s.samples_per_trial();
    v.e_max = s.e_max();
    v.e_rms = s.e_rms();
    v.unit = s.unit();
    v.dropped = s.dropped();
    v.held_actuations = s.held_actuations();
    v.loop_p50_us = s.loop_p50_us();
    v.loop_p99_us = s.loop_p99_us();
    v.loop_max_us = s.loop_max_us();
    v.message = s.message();
    v.seen = Clock::now();
  }
  return nodes_;
}

std::string format_table(const std::map<std::string, NodeView>& nodes, Clock::time_point now) {
  std::string out;
  char b[512];
  std::snprintf(b, sizeof b, "%-11s %-16s %7s %-17s %-8s %-11s %-21s %-22s %8s %6s  %s\n", "ROLE", "HOST", "PID", "RUN",
                "STATE", "TRIAL", "e_max / e_rms", "loop p50/p99/max (us)", "DROPPED", "SEEN", "MESSAGE");
  out += b;
  for (const auto& [key, v] : nodes) {
    char run[32], trial[32], err[64] = "-", loop[64] = "-";
    std::snprintf(run, sizeof run, "%016llx", static_cast<unsigned long long>(v.run_id));
    if (v.samples_per_trial && (v.role == "plant" || v.role == "controller") && v.state == "running") {
      std::snprintf(trial, sizeof trial, "%u/%u %2.0f%%", v.trial, v.trials, 100.0 * v.step / v.samples_per_trial);
    } else {
      std::snprintf(trial, sizeof trial, "%u/%u", v.trial, v.trials);
    }
    if (std::isfinite(v.e_max)) {
      std::snprintf(err, sizeof err, "%.4g / %.4g %s", v.e_max, v.e_rms, v.unit.c_str());
    }
    if (v.role == "plant" && (v.loop_max_us > 0)) {
      std::snprintf(loop, sizeof loop, "%.0f / %.0f / %.0f", v.loop_p50_us, v.loop_p99_us, v.loop_max_us);
    }
    const double age = std::chrono::duration<double>(now - v.seen).count();
    char seen[16];
    std::snprintf(seen, sizeof seen, "%.0fs", age);
    std::string dropped = std::to_string(v.dropped);
    if (v.role == "plant") dropped += " h" + std::to_string(v.held_actuations);
    std::snprintf(b, sizeof b, "%-11s %-16s %7u %-17s %-8s %-11s %-21s %-22s %8s %6s  %s\n", v.role.c_str(),
                  v.host.c_str(), v.pid, run, (age > 3.0 && v.state == "running" ? "silent" : v.state.c_str()), trial,
                  err, loop, dropped.c_str(), seen, v.message.c_str());
    out += b;
  }
  if (nodes.empty()) out += "(no node seen on this domain yet)\n";
  return out;
}

int run_monitor(const config::DdsConfig& dds, const MonitorOptions& opt, const std::atomic<bool>& stop) {
  StatusWatcher w(dds);
  const bool tty = ::isatty(::fileno(opt.out));
  const double duration = opt.duration_s > 0 ? opt.duration_s : opt.once ? 3.0 : 0.0;
  const auto t0 = Clock::now();
  auto next = t0 + std::chrono::seconds(1);
  for (;;) {
    w.wait(0.1);
    const auto& nodes = w.poll();
    const auto now = Clock::now();
    const bool over = (duration > 0 && now - t0 >= std::chrono::duration<double>(duration)) || stop.load();
    if ((!opt.once && now >= next) || over) {
      next += std::chrono::seconds(1);
      std::string t = format_table(nodes, now);
      if (tty && !opt.once) std::fputs("\033[H\033[2J", opt.out);  // redraw in place
      std::fprintf(opt.out, "iterum monitor: domain %d, %zu node(s)\n%s", dds.domain_id, nodes.size(), t.c_str());
      if (!tty) std::fputc('\n', opt.out);
      std::fflush(opt.out);
    }
    if (over) return nodes.empty() ? 1 : 0;
  }
}

}  // namespace iterum::monitor
