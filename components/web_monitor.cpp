#include "components/web_monitor.hpp"

#include "core/log.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <condition_variable>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "components/messages.hpp"
#include "components/web_assets.hpp"
#include "iterum.h"

namespace iterum::monitor {
using Clock = std::chrono::steady_clock;
using nlohmann::json;

Curve decimate_min_max(const std::vector<double>& y, double dt, std::size_t max_points) {
  Curve c;
  const std::size_t n = y.size();
  auto keep = [&](std::size_t k) {
    c.t.push_back(static_cast<double>(k) * dt);
    c.y.push_back(y[k]);
  };
  if (n <= max_points) {
    for (std::size_t k = 0; k < n; ++k) keep(k);
    return c;
  }
  const std::size_t runs = std::max<std::size_t>(max_points / 2, 1);
  for (std::size_t r = 0; r < runs; ++r) {
    const std::size_t lo = r * n / runs, hi = (r + 1) * n / runs;
    std::size_t kmin = lo, kmax = lo;
    for (std::size_t k = lo; k < hi; ++k) {
      if (y[k] < y[kmin]) kmin = k;
      if (y[k] > y[kmax]) kmax = k;
    }
    keep(std::min(kmin, kmax));
    if (kmin != kmax) keep(std::max(kmin, kmax));
  }
  return c;
}

namespace {
// The output unit of a run, as its nodes' statuses name it (each node reads it from the config).
std::string unit_of(const std::map<std::string, NodeView>& nodes, std::uint64_t run) {
  for (const auto& [key, v] : nodes) {
    if (v.run_id == run && !v.unit.empty()) return v.unit;
  }
  return "m";  // not known yet: the record's own unit
}

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
}  // namespace

std::string status_json(const std::map<std::string, NodeView>& nodes, std::uint64_t run, int domain,
                        Clock::time_point now) {
  json j;
  j["domain"] = domain;
  j["run"] = std::to_string(run);  // 64 bits: more than a JavaScript number holds exactly
  j["unit"] = unit_of(nodes, run);
  j["progress"] = nullptr;
  for (const auto& p : run_progress(nodes)) {
    if (p.run_id != run && run != 0) continue;
    j["progress"] = {{"trial", p.trial}, {"trials", p.trials}, {"fraction", p.fraction_of_trial}, {"role", p.role}};
  }
  j["nodes"] = json::array();
  for (const auto& [key, v] : nodes) {
    j["nodes"].push_back({{"role", v.role},
                          {"host", v.host},
                          {"pid", v.pid},
                          {"run", std::to_string(v.run_id)},
                          {"state", shown_state(v, now)},
                          {"trial", v.trial},
                          {"trials", v.trials},
                          {"step", v.step},
                          {"samples_per_trial", v.samples_per_trial},
                          {"e_max", number_or_null(v.e_max)},
                          {"e_rms", number_or_null(v.e_rms)},
                          {"unit", v.unit},
                          {"held", v.held_actuations},
                          {"dropped", v.dropped},
                          {"message", v.message},
                          {"seen_s", std::chrono::duration<double>(now - v.seen).count()}});
  }
  return j.dump();
}

std::string trials_json(const std::vector<nodes::TrialFigures>& trials, std::size_t max_trials) {
  // Columns, as uPlot takes its data.
  json trial = json::array(), e_max = json::array(), e_rms = json::array();
  const std::size_t n = trials.size();
  const std::size_t every = n > max_trials ? (n + max_trials - 2) / (max_trials - 1) : 1;
  for (std::size_t k = 0; k < n; ++k) {
    if (k % every != 0 && k + 1 != n) continue;
    trial.push_back(trials[k].trial);
    e_max.push_back(number_or_null(trials[k].e_max));
    e_rms.push_back(number_or_null(trials[k].e_rms));
  }
  return json{{"trial", trial}, {"e_max", e_max}, {"e_rms", e_rms}, {"every", every}, {"count", n}}.dump();
}

std::string curve_json(std::uint64_t run, unsigned trial, const std::vector<double>& error_m, double sample_time_s,
                       const std::string& unit, std::size_t max_points) {
  const double scale = config::output_scale(unit);
  std::vector<double> e(error_m.size());
  std::transform(error_m.begin(), error_m.end(), e.begin(), [scale](double x) { return x * scale; });
  const Curve c = decimate_min_max(e, sample_time_s > 0 ? sample_time_s : 1.0, max_points);
  return json{{"run", std::to_string(run)},
              {"trial", trial},
              {"unit", unit},
              {"x", sample_time_s > 0 ? "t (s)" : "sample"},
              {"samples", error_m.size()},
              {"t", c.t},
              {"e", c.y}}
      .dump();
}

struct WebServer::Impl {
  httplib::Server svr;
  std::thread listener;
  int port = 0;
  std::mutex m;  // guards what follows; the DDS side publishes, the server's threads read
  std::condition_variable changed;
  struct Event {
    std::string data;
    std::uint64_t version = 0;  // of the data; 0: none yet
  };
  std::map<std::string, Event> newest;  // by event name: a few names, each one string
  std::uint64_t version = 0;            // of the newest publication
  int streams = 0;
  bool stopping = false, stopped = false;

  struct Seen {
    std::uint64_t version = 0;  // what a stream has sent up to
    bool greeted = false;
  };
  // One event stream's next chunk: the events published since the last one, or after a
  // second without any a comment line (which also finds out a page that went away).
  bool feed(Seen& seen, httplib::DataSink& sink) {
    std::string out;
    {
      std::unique_lock<std::mutex> lock(m);
      changed.wait_for(lock, std::chrono::seconds(1), [&] { return stopping || version != seen.version; });
      if (stopping) return false;
      if (!seen.greeted) out += "retry: 1000\n\n";  // a page reconnects a second after the stream breaks
      seen.greeted = true;
      for (const auto& [name, e] : newest) {
        if (e.version > seen.version) out += "event: " + name + "\ndata: " + e.data + "\n\n";
      }
      seen.version = version;
    }
    if (out.empty()) out = ": alive\n\n";
    return sink.write(out.data(), out.size());
  }

  void events(httplib::Response& res) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (stopping || streams >= kMaxStreams) {
        res.status = 503;
        res.set_content("too many event streams\n", "text/plain");
        return;
      }
      ++streams;
    }
    auto seen = std::make_shared<Seen>();
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        "text/event-stream", [this, seen](std::size_t, httplib::DataSink& sink) { return feed(*seen, sink); },
        [this](bool) {
          std::lock_guard<std::mutex> lock(m);
          --streams;
        });
  }
};

WebServer::WebServer(const std::string& bind, int port) : impl_(std::make_unique<Impl>()) {
  auto& svr = impl_->svr;
  // Event streams hold a thread each: room for kMaxStreams of them and a few requests more.
  svr.new_task_queue = [] { return new httplib::ThreadPool(kMaxStreams + 4); };
  svr.set_keep_alive_timeout(1);  // an idle connection holds a thread (and stop()) at most this long
  svr.set_read_timeout(5);
  svr.set_write_timeout(5);
  // httplib's default also sets SO_REUSEPORT, with which a second monitor would share the port unnoticed.
  svr.set_socket_options([](int sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  for (const auto& a : web_assets()) {
    const std::string type = std::string(a.content_type) + (std::string(a.content_type).rfind("text/", 0) == 0 ? "; charset=utf-8" : "");
    svr.Get(a.path, [a, type](const httplib::Request&, httplib::Response& res) {
      res.set_content(reinterpret_cast<const char*>(a.data), a.size, type.c_str());
    });
  }
  svr.Get("/events", [this](const httplib::Request&, httplib::Response& res) { impl_->events(res); });
  impl_->port = port == 0 ? svr.bind_to_any_port(bind) : (svr.bind_to_port(bind, port) ? port : -1);
  if (impl_->port <= 0) {
    throw std::runtime_error("cannot listen on " + bind + ":" + std::to_string(port) +
                             " (port in use, or not an address of this machine?)");
  }
  impl_->listener = std::thread([this] { impl_->svr.listen_after_bind(); });
  // stop() before the listener runs would be lost (httplib stops only a running server).
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (!impl_->svr.is_running() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

WebServer::~WebServer() { stop(); }

int WebServer::port() const { return impl_->port; }

void WebServer::publish(const std::string& event, std::string json) {
  {
    std::lock_guard<std::mutex> lock(impl_->m);
    auto& e = impl_->newest[event];
    e.data = std::move(json);
    e.version = ++impl_->version;
  }
  impl_->changed.notify_all();
}

void WebServer::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->m);
    if (impl_->stopped) return;
    impl_->stopping = impl_->stopped = true;
  }
  impl_->changed.notify_all();  // every event stream ends within its current chunk
  impl_->svr.stop();
  if (impl_->listener.joinable()) impl_->listener.join();
}

namespace {
constexpr std::size_t kCurvePoints = 4000;  // e(t) on the page: a few thousand points, whatever the trial's length
constexpr std::size_t kTrialsShown = 5000;  // trials on the chart (of up to 100000: every k-th beyond)
constexpr auto kStatusPeriod = std::chrono::milliseconds(250);
}  // namespace

int run_web_monitor(const config::DdsConfig& dds, const WebOptions& opt, const std::atomic<bool>& stop) {
  StatusWatcher w(dds, /*trial_records=*/true);
  std::unique_ptr<WebServer> server;
  try {
    server = std::make_unique<WebServer>(opt.bind, opt.port);
  } catch (const std::exception& e) {
    log::error("monitor --web: {}", e.what());
    return 1;
  }
  const std::string host = opt.bind.find(':') != std::string::npos ? "[" + opt.bind + "]" : opt.bind;
  std::fprintf(opt.out, "iterum monitor: http://%s:%d/ (domain %d; Ctrl-C stops)\n", host.c_str(), server->port(),
               dds.domain_id);
  std::fflush(opt.out);
  msg::TrialRecord rec;
  const auto t0 = Clock::now();
  auto next = t0;
  std::size_t trials_published = 0;
  std::uint64_t run_published = 0;
  for (;;) {
    w.wait(0.1);
    const auto& nodes = w.poll();
    const auto now = Clock::now();
    if (w.take_record(rec)) {
      const std::string unit = opt.unit.empty() ? unit_of(nodes, w.run()) : opt.unit;
      server->publish("curve", curve_json(rec.run_id(), rec.trial(), nodes::trial_error(rec), opt.sample_time_s,
                                          unit, kCurvePoints));
    }
    if (now >= next) {  // a few times a second, whatever the rate of statuses
      server->publish("status", status_json(nodes, w.run(), dds.domain_id, now));
      // Every new trial, but the trials once per period at most: their list only grows.
      if (w.trials().size() != trials_published || w.run() != run_published) {
        server->publish("trials", trials_json(w.trials(), kTrialsShown));
        trials_published = w.trials().size();
        run_published = w.run();
      }
      next = now + kStatusPeriod;
    }
    if (stop.load() || (opt.duration_s > 0 && now - t0 >= std::chrono::duration<double>(opt.duration_s))) break;
  }
  server->stop();
  return 0;
}

}  // namespace iterum::monitor
