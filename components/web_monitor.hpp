// iterum monitor --web: what the text monitor watches (StatusWatcher), as one live page in
// a browser: each node's state, the trial's progress, e_MAX/e_RMS per trial and the latest
// trial's e(t), pushed to the page as server-sent events while the run goes on.
// HTTP: cpp-httplib (Debian); charts: uPlot (npm, vendored at build time, scripts/fetch-uplot).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "components/monitor.hpp"

namespace iterum::monitor {

struct WebOptions {
  std::string bind = "127.0.0.1";  // only this machine, unless asked otherwise
  int port = 8080;                 // 0: any free port (the URL is printed)
  double duration_s = 0.0;         // 0: until interrupted
  double sample_time_s = 0.0;      // h of e(t)'s time axis (0: not known, the axis counts samples)
  std::string unit;                // output unit of e(t) ("": the one the supervisor's status names)
  std::FILE* out = stdout;
};

// Serves the page until stop (or the duration) and returns 0; 1 when it cannot listen.
int run_web_monitor(const config::DdsConfig& dds, const WebOptions& opt, const std::atomic<bool>& stop);

// e(t) as the page draws it, at most max_points points (max_points >= 2): when there are
// more samples, each of max_points / 2 runs of consecutive samples keeps its smallest and
// largest value, in time order, so the peaks (e_MAX) survive the decimation.
struct Curve {
  std::vector<double> t, y;
};
Curve decimate_min_max(const std::vector<double>& y, double dt, std::size_t max_points);

// The page's data as JSON, one per event: the nodes and the followed run's progress
// ("status"), its trials' figures ("trials": at most max_trials of them, every k-th and the
// last when there are more), and e(t) of a trial in `unit` ("curve"; x in s when
// sample_time_s > 0, else in samples).
std::string status_json(const std::map<std::string, NodeView>& nodes, std::uint64_t run, int domain,
                        std::chrono::steady_clock::time_point now);
std::string trials_json(const std::vector<nodes::TrialFigures>& trials, std::size_t max_trials);
std::string curve_json(std::uint64_t run, unsigned trial, const std::vector<double>& error_m, double sample_time_s,
                       const std::string& unit, std::size_t max_points);

// The HTTP side: GET / (the page), its script, uPlot and its licence, and GET /events, a
// stream of server-sent events: the newest data of each event name, as it is published.
// At most kMaxStreams event streams at once (more get 503), on a bounded thread pool.
class WebServer {
 public:
  static constexpr int kMaxStreams = 4;
  // Listens on bind:port (port 0: any free one); throws std::runtime_error when it cannot.
  WebServer(const std::string& bind, int port);
  ~WebServer();  // stop()
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;
  int port() const;
  // The newest data of an event replaces the one before: a slow page skips to it.
  void publish(const std::string& event, std::string json);
  // Ends every event stream and the listener, and joins the server's threads.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iterum::monitor
