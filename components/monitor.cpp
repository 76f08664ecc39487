#include "components/monitor.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "components/dds.hpp"
#include "components/messages.hpp"
#include "components/plant_parts.hpp"
#include "iterumPubSubTypes.h"

namespace iterum::monitor {
using Clock = std::chrono::steady_clock;

struct StatusWatcher::Impl {
  Impl(const config::DdsConfig& dds, bool trial_records)
      : part(dds, "monitor"),
        // Every status, not only the newest per role: each of the supervisor's carries a trial's figures.
        reader(part.reader<msg::NodeStatusPubSubType>(iterum::dds::kNodeStatusTopic, iterum::dds::TopicKind::kFollowed)) {
    if (trial_records) {
      records = part.reader<msg::TrialRecordPubSubType>(iterum::dds::kTrialRecordTopic,
                                                        iterum::dds::TopicKind::kWatchedTrialData);
    }
  }
  iterum::dds::Participant part;
  iterum::dds::Reader<msg::NodeStatus> reader;
  iterum::dds::Reader<msg::TrialRecord> records;  // native() null unless asked for
  std::uint64_t run = 0;
  std::vector<nodes::TrialFigures> trials;
};

StatusWatcher::StatusWatcher(const config::DdsConfig& dds, bool trial_records)
    : impl_(std::make_unique<Impl>(dds, trial_records)) {}
StatusWatcher::~StatusWatcher() = default;

bool StatusWatcher::wait(double timeout_s) { return impl_->reader.wait(timeout_s); }
std::uint64_t StatusWatcher::run() const { return impl_->run; }
const std::vector<nodes::TrialFigures>& StatusWatcher::trials() const { return impl_->trials; }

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
    if (s.role() != "supervisor") continue;
    const bool live = s.state() != msg::NODE_DONE && s.state() != msg::NODE_FAILED;
    auto& run = impl_->run;
    auto& trials = impl_->trials;
    if (s.run_id() != run && s.run_id() != 0 && (live || run == 0)) {  // a newer run (or the first seen)
      run = s.run_id();
      trials.clear();
    }
    if (auto f = nodes::finished_trial(s, run, trials.empty() ? 0 : trials.back().trial)) trials.push_back(*f);
  }
  return nodes_;
}

bool StatusWatcher::take_record(msg::TrialRecord& out) {
  if (!impl_->records.native()) return false;
  bool got = false;
  msg::TrialRecord r;
  while (impl_->records.take(r)) {
    if (r.run_id() != impl_->run) continue;
    std::swap(out, r);
    got = true;
  }
  return got;
}

namespace {
// A cell of at most `width` characters: longer text ends in "~", so no row ever wraps.
std::string cell(const std::string& text, std::size_t width) {
  if (text.size() <= width) return text;
  return text.substr(0, width - 1) + "~";
}
}  // namespace

std::vector<RunProgress> run_progress(const std::map<std::string, NodeView>& nodes) {
  std::map<std::uint64_t, const NodeView*> driver;
  for (const auto& [key, v] : nodes) {
    const NodeView*& d = driver[v.run_id];
    const bool drives = v.samples_per_trial && (v.role == "controller" || components::is_plant_role(v.role));
    if (drives && (!d || d->role != "controller")) d = &v;
  }
  std::vector<RunProgress> out;
  for (const auto& [run, v] : driver) {
    if (!v || v->state != "running") continue;
    out.push_back({run, v->trial, v->trials, static_cast<double>(v->step) / v->samples_per_trial, v->role});
  }
  return out;
}

std::string shown_state(const NodeView& v, Clock::time_point now) {
  const double age = std::chrono::duration<double>(now - v.seen).count();
  return age > 3.0 && v.state == "running" ? "silent" : v.state;
}

std::string format_table(const std::map<std::string, NodeView>& nodes, Clock::time_point now, std::size_t width) {
  std::string out;
  char b[512];
  for (const auto& p : run_progress(nodes)) {
    std::snprintf(b, sizeof b, "run %llu: trial %u/%u, %.0f %% of it (%s)\n", static_cast<unsigned long long>(p.run_id),
                  p.trial, p.trials, 100.0 * p.fraction_of_trial, p.role.c_str());
    out += b;
  }
  const char* row = "%-10s %-16s %7s %-20s %-8s %-9s %-24s %-22s %8s %8s %5s  %s\n";
  std::snprintf(b, sizeof b, row, "ROLE", "HOST", "PID", "RUN", "STATE", "TRIAL", "e_max / e_rms",
                "loop p50/p99/max (us)", "DROPPED", "HELD", "SEEN", "MESSAGE");
  // Every row cut to the width (the message takes what is left): a row that wraps breaks the
  // table for every row below it.
  auto fit = [width](const char* line) {
    std::string l(line);
    if (!l.empty() && l.back() == '\n') l.pop_back();
    return cell(l, std::max<std::size_t>(width, 2)) + "\n";
  };
  out += fit(b);
  for (const auto& [key, v] : nodes) {
    char run[32], trial[32], err[64] = "-", loop[64] = "-";
    std::snprintf(run, sizeof run, "%llu", static_cast<unsigned long long>(v.run_id));  // as the logs print it
    std::snprintf(trial, sizeof trial, "%u/%u", v.trial, v.trials);
    if (std::isfinite(v.e_max)) std::snprintf(err, sizeof err, "%.4g / %.4g %s", v.e_max, v.e_rms, v.unit.c_str());
    if (components::is_plant_role(v.role) && (v.loop_max_us > 0)) {
      std::snprintf(loop, sizeof loop, "%.0f / %.0f / %.0f", v.loop_p50_us, v.loop_p99_us, v.loop_max_us);
    }
    const double age = std::chrono::duration<double>(now - v.seen).count();
    char seen[16];
    std::snprintf(seen, sizeof seen, "%.0fs", age);
    const std::string held = components::is_plant_role(v.role) ? std::to_string(v.held_actuations) : "-";
    std::snprintf(b, sizeof b, row, cell(v.role, 10).c_str(), cell(v.host, 16).c_str(), std::to_string(v.pid).c_str(),
                  run, shown_state(v, now).c_str(), cell(trial, 9).c_str(),
                  cell(err, 24).c_str(), cell(loop, 22).c_str(), std::to_string(v.dropped).c_str(), held.c_str(), seen,
                  v.message.c_str());
    out += fit(b);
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
      std::size_t width = 160;  // a terminal's own width, else wide enough for every column
      if (winsize ws{}; tty && ::ioctl(::fileno(opt.out), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) width = ws.ws_col;
      std::string t = format_table(nodes, now, width);
      if (tty && !opt.once) std::fputs("\033[H\033[2J", opt.out);  // redraw in place
      std::fprintf(opt.out, "iterum monitor: domain %d, %zu node(s)\n%s", dds.domain_id, nodes.size(), t.c_str());
      if (!tty) std::fputc('\n', opt.out);
      std::fflush(opt.out);
    }
    if (over) return nodes.empty() ? 1 : 0;
  }
}

}  // namespace iterum::monitor
