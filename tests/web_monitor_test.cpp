// components/web_monitor.hpp: e(t) of a record and its decimation (peaks kept), the page's
// JSON, and the server: the page and uPlot served from the binary, events pushed to a
// stream, at most kMaxStreams streams, and a stop() that ends open streams promptly.
// components/messages.hpp trial_error: e = x_d - x.
#include "components/web_monitor.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "components/messages.hpp"
#include "components/web_assets.hpp"

namespace iterum {
namespace {
using nlohmann::json;

TEST(TrialError, IsReferenceMinusPositionAndEmptyWhenLengthsDiffer) {
  msg::TrialRecord r;
  r.reference_m({1.0, 2.0, 3.0});
  r.position_m({0.5, 2.5, 3.0});
  EXPECT_EQ(nodes::trial_error(r), (std::vector<double>{0.5, -0.5, 0.0}));
  r.position_m({0.5, 2.5});
  EXPECT_TRUE(nodes::trial_error(r).empty());
}

TEST(DecimateMinMax, KeepsEachRunsSmallestAndLargestInTimeOrder) {
  const std::vector<double> y{0, 5, -3, 1, 2, 9, 4, -1};
  // 4 points: two runs of four samples, [0, 5, -3, 1] and [2, 9, 4, -1].
  const auto c = monitor::decimate_min_max(y, 0.5, 4);
  EXPECT_EQ(c.t, (std::vector<double>{0.5, 1.0, 2.5, 3.5}));
  EXPECT_EQ(c.y, (std::vector<double>{5, -3, 9, -1}));
  // Short enough: every sample, t = k h.
  const auto all = monitor::decimate_min_max(y, 0.5, 8);
  EXPECT_EQ(all.y, y);
  EXPECT_DOUBLE_EQ(all.t.back(), 3.5);
}

TEST(DecimateMinMax, AnErrorsPeakSurvives) {
  std::mt19937 gen(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> y(12001);
  for (auto& v : y) v = noise(gen);
  y[7777] = -25.0;  // e_MAX, one sample wide
  const auto c = monitor::decimate_min_max(y, 0.0005, 4000);
  EXPECT_LE(c.y.size(), 4000u);
  EXPECT_GE(c.y.size(), 3000u);
  const auto peak = std::min_element(c.y.begin(), c.y.end());
  EXPECT_EQ(*peak, -25.0);
  EXPECT_DOUBLE_EQ(c.t[static_cast<std::size_t>(peak - c.y.begin())], 7777 * 0.0005);
  EXPECT_TRUE(std::is_sorted(c.t.begin(), c.t.end()));
}

TEST(WebMonitorJson, CurveInTheOutputUnitAgainstTimeOrSamples) {
  const auto j = json::parse(monitor::curve_json(42, 3, {1e-6, -2e-6, 0.0}, 0.001, "um", 4000));
  EXPECT_EQ(j["run"], "42");
  EXPECT_EQ(j["trial"], 3);
  EXPECT_EQ(j["x"], "t (s)");
  EXPECT_EQ(j["samples"], 3);
  EXPECT_NEAR(j["e"][0].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["e"][1].get<double>(), -2.0, 1e-12);
  EXPECT_DOUBLE_EQ(j["t"][2].get<double>(), 0.002);
  const auto k = json::parse(monitor::curve_json(42, 3, {1e-3}, 0.0, "mm", 4000));  // no h: samples
  EXPECT_EQ(k["x"], "sample");
  EXPECT_NEAR(k["e"][0].get<double>(), 1.0, 1e-12);
}

monitor::NodeView view(const std::string& role, std::uint64_t run, std::chrono::steady_clock::time_point seen) {
  monitor::NodeView v;
  v.role = role;
  v.host = "vm";
  v.state = "running";
  v.unit = "um";
  v.run_id = run;
  v.trial = 3;
  v.trials = 4;
  v.step = role == "supervisor" ? 0 : 250;
  v.samples_per_trial = role == "supervisor" ? 0 : 1000;
  v.e_max = role == "supervisor" ? 17.5 : NAN;
  v.e_rms = role == "supervisor" ? 10.8 : NAN;
  v.seen = seen;
  return v;
}

TEST(WebMonitorJson, StatusHasNodesAndTheRunsProgress) {
  const auto now = std::chrono::steady_clock::now();
  const std::uint64_t run = 12345678901234567ULL;  // more than a double holds exactly
  std::map<std::string, monitor::NodeView> nodes{{"controller@vm", view("controller", run, now)},
                                                 {"plant@vm", view("plant", run, now - std::chrono::seconds(5))},
                                                 {"supervisor@vm", view("supervisor", run, now)}};
  const auto j = json::parse(monitor::status_json(nodes, run, 145, now));
  EXPECT_EQ(j["domain"], 145);
  EXPECT_EQ(j["run"], "12345678901234567");
  EXPECT_EQ(j["unit"], "um");
  EXPECT_EQ(j["progress"]["trial"], 3);
  EXPECT_EQ(j["progress"]["role"], "controller");
  EXPECT_DOUBLE_EQ(j["progress"]["fraction"].get<double>(), 0.25);
  ASSERT_EQ(j["nodes"].size(), 3u);
  EXPECT_EQ(j["nodes"][0]["role"], "controller");
  EXPECT_TRUE(j["nodes"][0]["e_max"].is_null());    // NaN: the controller has no figures
  EXPECT_EQ(j["nodes"][1]["state"], "silent");      // 5 s without a status
  EXPECT_EQ(j["nodes"][2]["e_max"], 17.5);
  // Another run's nodes give no progress of this one.
  EXPECT_TRUE(json::parse(monitor::status_json(nodes, 7, 145, now))["progress"].is_null());
}

TEST(WebMonitorJson, TrialColumnsAllOrOneInEveryKAndTheLast) {
  const std::vector<nodes::TrialFigures> two{{1, 17.5, 10.8, "um", 0}, {2, 2.25, NAN, "um", 0}};
  const auto j = json::parse(monitor::trials_json(two, 5000));
  EXPECT_EQ(j["trial"], (json{1, 2}));
  EXPECT_EQ(j["e_max"], (json{17.5, 2.25}));
  EXPECT_EQ(j["e_rms"], (json{10.8, nullptr}));
  EXPECT_EQ(j["every"], 1);
  std::vector<nodes::TrialFigures> many;
  for (int k = 1; k <= 10; ++k) many.push_back({k, 1.0 * k, 0.5 * k, "um", 0});
  // At most 4 of 10: every 4th (1, 5, 9) and the last (10).
  const auto d = json::parse(monitor::trials_json(many, 4));
  EXPECT_EQ(d["trial"], (json{1, 5, 9, 10}));
  EXPECT_EQ(d["e_max"], (json{1.0, 5.0, 9.0, 10.0}));
  EXPECT_EQ(d["every"], 4);
  EXPECT_EQ(d["count"], 10);
}

TEST(WebServer, ServesThePageAndUplotFromTheBinary) {
  monitor::WebServer server("127.0.0.1", 0);
  ASSERT_GT(server.port(), 0);
  httplib::Client cli("127.0.0.1", server.port());
  cli.set_read_timeout(5);
  auto page = cli.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<script src=\"/uPlot.iife.min.js\">"), std::string::npos);
  EXPECT_NE(page->body.find("id=\"trials-chart\""), std::string::npos);
  auto lib = cli.Get("/uPlot.iife.min.js");
  ASSERT_TRUE(lib);
  EXPECT_EQ(lib->status, 200);
  EXPECT_EQ(lib->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_GT(lib->body.size(), 20000u);
  EXPECT_NE(lib->body.find("uPlot"), std::string::npos);
  auto licence = cli.Get("/uPlot.LICENSE.txt");
  ASSERT_TRUE(licence);
  EXPECT_NE(licence->body.find("MIT"), std::string::npos);
  auto missing = cli.Get("/nothing");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

// Reads /events until `want` appears in the stream, then returns what it read.
std::string read_events_until(int port, const std::string& want) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(5);
  std::string got;
  cli.Get("/events", [&](const char* data, std::size_t n) {
    got.append(data, n);
    return got.find(want) == std::string::npos;
  });
  return got;
}

TEST(WebServer, PushesTheNewestStatusAndCurveAsEvents) {
  monitor::WebServer server("127.0.0.1", 0);
  server.publish("status", R"({"n":1})");
  server.publish("status", R"({"n":2})");  // replaces the first
  server.publish("curve", R"({"c":1})");
  const std::string first = read_events_until(server.port(), "\"n\":2");
  EXPECT_NE(first.find("event: curve\ndata: {\"c\":1}\n\n"), std::string::npos) << first;
  EXPECT_NE(first.find("event: status\ndata: {\"n\":2}\n\n"), std::string::npos) << first;
  EXPECT_EQ(first.find("\"n\":1"), std::string::npos) << first;
  // A status published while a page listens reaches it.
  std::thread later([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    server.publish("status", R"({"n":3})");
  });
  const std::string second = read_events_until(server.port(), "\"n\":3");
  later.join();
  EXPECT_NE(second.find("event: status\ndata: {\"n\":3}\n\n"), std::string::npos) << second;
  EXPECT_EQ(second.rfind("event: curve"), second.find("event: curve")) << second;  // sent once, not again
}

TEST(WebServer, BoundedStreamsAndAStopThatEndsThem) {
  monitor::WebServer server("127.0.0.1", 0);
  server.publish("status", "{}");
  std::atomic<int> open{0};
  std::vector<std::thread> pages;
  for (int i = 0; i < monitor::WebServer::kMaxStreams; ++i) {
    pages.emplace_back([&] {
      httplib::Client cli("127.0.0.1", server.port());
      cli.set_read_timeout(10);
      bool counted = false;
      cli.Get("/events", [&](const char*, std::size_t) {
        if (!counted) ++open;
        counted = true;
        return true;  // listen until the server ends the stream
      });
    });
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (open < monitor::WebServer::kMaxStreams && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(open, monitor::WebServer::kMaxStreams);
  httplib::Client extra("127.0.0.1", server.port());
  auto refused = extra.Get("/events");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  auto page = extra.Get("/");  // the page is still served
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  const auto t0 = std::chrono::steady_clock::now();
  server.stop();
  for (auto& t : pages) t.join();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 4.0);
}

TEST(WebServer, ABusyPortIsAnError) {
  monitor::WebServer first("127.0.0.1", 0);
  EXPECT_THROW(monitor::WebServer("127.0.0.1", first.port()), std::runtime_error);
  EXPECT_THROW(monitor::WebServer("192.0.2.1", 0), std::runtime_error);  // not this machine's address
}

}  // namespace
}  // namespace iterum
