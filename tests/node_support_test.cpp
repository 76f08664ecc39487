// The nodes' shared machinery without a DDS reader: Outcome, wait_for_sample, TrialWatch
// and watch_trial, PeerTable, and the conversions to and from the IDL messages and the
// texts the nodes publish (components/node_support.hpp, components/messages.hpp).
#include "components/node_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <thread>

#include "components/messages.hpp"

namespace nodes = iterum::nodes;
namespace msg = iterum::msg;
using nodes::Outcome;

TEST(Outcome, CarriesItsExitStatusAndReason) {
  EXPECT_TRUE(Outcome().ok());
  EXPECT_EQ(Outcome().exit_code(), nodes::kExitOk);
  const auto f = Outcome::failed("no actuation for 1 s");
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(f.exit_code(), nodes::kExitFailure);
  EXPECT_EQ(f.why(), "no actuation for 1 s");
  EXPECT_EQ(Outcome::interrupted().exit_code(), nodes::kExitInterrupted);
}

namespace {
// A reader's queue, for wait_for_sample.
struct Queue {
  std::deque<int> q;
  int waits = 0;
  bool take(int& m) {
    if (q.empty()) return false;
    m = q.front();
    q.pop_front();
    return true;
  }
  bool wait(double) {
    ++waits;
    return false;
  }
};
Outcome wait_in(Queue& q, int& m, std::function<nodes::Sample(int)> accept, double timeout_s, std::atomic<bool>& stop,
                std::uint64_t& dropped, const std::function<std::string()>& watchdog = {}) {
  return nodes::wait_for_sample([&](int& x) { return q.take(x); }, [&](double s) { return q.wait(s); }, m, accept,
                                timeout_s, stop, "sample", dropped, watchdog);
}
}  // namespace

TEST(WaitFor, UsesTheFirstAcceptedSampleAndCountsTheDroppedOnes) {
  Queue q{{1, 2, 3, 4}};
  std::atomic<bool> stop{false};
  std::uint64_t dropped = 0;
  int m = 0;
  const auto o = wait_in(q, m, [](int x) { return x == 1 ? nodes::Sample::kSkip : x < 3 ? nodes::Sample::kDrop : nodes::Sample::kUse; },
                         1.0, stop, dropped);
  EXPECT_TRUE(o.ok());
  EXPECT_EQ(m, 3);
  EXPECT_EQ(dropped, 1u);  // 2 dropped; 1 skipped (expected, not counted)
  EXPECT_EQ(q.q.size(), 1u);
}

TEST(WaitFor, BoolAcceptDropsWhatItRefuses) {
  Queue q{{5, 6}};
  std::atomic<bool> stop{false};
  std::uint64_t dropped = 0;
  int m = 0;
  const auto o = nodes::wait_for_sample([&](int& x) { return q.take(x); }, [&](double s) { return q.wait(s); }, m,
                                        [](int x) { return x == 6; }, 1.0, stop, "six", dropped);
  EXPECT_TRUE(o.ok());
  EXPECT_EQ(dropped, 1u);
}

TEST(WaitFor, TimesOutNamingWhatItAwaited) {
  Queue q;
  std::atomic<bool> stop{false};
  std::uint64_t dropped = 0;
  int m = 0;
  const auto o = wait_in(q, m, [](int) { return nodes::Sample::kUse; }, 0.0, stop, dropped);
  EXPECT_EQ(o.kind(), Outcome::Kind::kFailed);
  EXPECT_EQ(o.why().rfind("no sample within 0.0", 0), 0u) << o.why();
}

TEST(WaitFor, StopsWhenInterruptedOrWhenTheWatchdogGivesUp) {
  Queue q;
  std::atomic<bool> stop{true};
  std::uint64_t dropped = 0;
  int m = 0;
  EXPECT_EQ(wait_in(q, m, [](int) { return nodes::Sample::kUse; }, 10.0, stop, dropped).kind(),
            Outcome::Kind::kInterrupted);
  stop = false;
  const auto o = wait_in(q, m, [](int) { return nodes::Sample::kUse; }, 10.0, stop, dropped,
                         [] { return std::string("the plant stopped: x"); });
  EXPECT_EQ(o.why(), "the plant stopped: x; no sample");
}

TEST(TrialWatch, ReturnsWhenTheTrialIsDone) {
  nodes::TrialWatch w;
  w.arm();
  std::atomic<bool> stop{false};
  std::thread t([&] {
    w.step.store(10);
    w.finish();
  });
  const auto o = nodes::watch_trial(
      w, [](int) {}, [](int) { return 10.0; }, [] {}, [](int) { return Outcome::failed("stalled"); }, stop);
  t.join();
  EXPECT_TRUE(o.ok());
}

TEST(TrialWatch, AStalledTrialIsDisarmedAndReported) {
  nodes::TrialWatch w;
  w.arm();
  std::atomic<bool> stop{false};
  bool disarmed = false;
  int beats = 0;
  const auto o = nodes::watch_trial(
      w, [&](int) { ++beats; }, [](int) { return 0.15; }, [&] { disarmed = true; },
      [](int k) { return Outcome::failed("stalled at " + std::to_string(k)); }, stop);
  EXPECT_TRUE(disarmed);
  EXPECT_GE(beats, 1);
  EXPECT_EQ(o.why(), "stalled at 0");
  stop = true;
  disarmed = false;
  EXPECT_EQ(nodes::watch_trial(w, [](int) {}, [](int) { return 10.0; }, [&] { disarmed = true; },
                               [](int) { return Outcome(); }, stop)
                .kind(),
            Outcome::Kind::kInterrupted);
  EXPECT_TRUE(disarmed);
}

namespace {
msg::NodeStatus status(const char* role, std::uint64_t run, msg::NodeState state, unsigned trial = 0) {
  msg::NodeStatus s;
  s.role(role);
  s.run_id(run);
  s.state(state);
  s.trial(trial);
  s.step(7);
  s.e_max(std::nan(""));
  s.e_rms(std::nan(""));
  return s;
}
}  // namespace

TEST(PeerTable, NamesAFailedPeerAndASilentOne) {
  using namespace std::chrono;
  const auto t0 = nodes::Clock::now();
  nodes::PeerTable t(9, 1.0, 0.0);
  t.saw(status("plant", 9, msg::NODE_RUNNING, 3), t0);
  t.saw(status("controller", 9, msg::NODE_RUNNING, 3), t0);
  t.saw(status("plant", 8, msg::NODE_FAILED), t0);  // another run's: ignored
  EXPECT_EQ(t.check(t0 + milliseconds(500)), "");
  // The controller beats on, the plant fell silent.
  t.saw(status("controller", 9, msg::NODE_RUNNING, 3), t0 + seconds(2));
  EXPECT_EQ(t.check(t0 + milliseconds(2100)),
            "the plant has sent no status for 2.1 s (last seen in trial 3, step 7): presumed dead");
  EXPECT_EQ(t.blame(t0 + milliseconds(2100)).role, "plant");
  EXPECT_EQ(t.blame(t0 + milliseconds(500)).role, "");
  auto failed = status("controller", 9, msg::NODE_FAILED);
  failed.message("no measurement from the plant");
  t.saw(failed, t0 + seconds(2));
  EXPECT_EQ(t.check(t0 + seconds(2)), "the controller stopped: no measurement from the plant");
  // Whom the supervisor then says it waited for: the launcher's verdict follows it there.
  EXPECT_EQ(t.blame(t0 + seconds(2)).role, "controller");
}

TEST(PeerTable, TwoPeersSilentAtOnceAreGivenTimeToTellWhichDied) {
  using namespace std::chrono;
  const auto t0 = nodes::Clock::now();
  nodes::PeerTable t(9, 1.0, 0.0);
  t.saw(status("plant", 9, msg::NODE_RUNNING), t0);
  t.saw(status("controller", 9, msg::NODE_RUNNING), t0 + milliseconds(100));
  EXPECT_EQ(t.check(t0 + seconds(3)), "");  // both quiet: wait for the survivor
  EXPECT_NE(t.check(t0 + seconds(8)).find("the plant has sent no status"), std::string::npos);
}

TEST(Messages, LearningUpdateRoundTrips) {
  iterum::roles::LearningUpdate u;
  u.apply_to_trial = 4;
  u.based_on_trial = 3;
  u.reference_offset_m = Eigen::VectorXd::LinSpaced(5, 0.0, 1.0);
  u.feedforward_V = Eigen::VectorXd::Constant(5, 0.5);
  u.pid_gains = Eigen::Vector3d(1, 2, 3);
  msg::LearningUpdate m;
  nodes::to_message(u, 77, m);
  EXPECT_EQ(m.run_id(), 77u);
  EXPECT_EQ(m.apply_to_trial(), 4u);
  const auto back = nodes::to_update(m);
  EXPECT_EQ(back.apply_to_trial, 4);
  EXPECT_EQ(back.based_on_trial, 3);
  EXPECT_EQ(back.reference_offset_m, u.reference_offset_m);
  EXPECT_EQ(back.feedforward_V, u.feedforward_V);
  EXPECT_EQ(back.pid_gains, u.pid_gains);
  EXPECT_EQ(back.reference_m.size(), 0);
}

TEST(Messages, TrialRecordCarriesEstimatesRowByRow) {
  iterum::roles::TrialData d;
  d.trial = 2;
  d.applied_update_trial = 1;
  d.held_actuations = 3;
  d.limits = {4, 5};
  d.wall_time_s = 0.5;
  d.position_m = Eigen::Vector2d(1e-3, 2e-3);
  d.estimates.resize(2, 3);
  d.estimates << 1, 2, 3, 4, 5, 6;
  msg::TrialRecord m;
  nodes::to_message(d, 5, m);
  EXPECT_EQ(m.trial(), 2u);
  EXPECT_EQ(m.held_actuations(), 3u);
  EXPECT_EQ(m.saturated_samples(), 4u);
  EXPECT_EQ(m.end_stop_samples(), 5u);
  EXPECT_EQ(m.position_m(), (std::vector<double>{1e-3, 2e-3}));
  EXPECT_EQ(m.parameter_count(), 3u);
  EXPECT_EQ(m.parameter_estimates(), (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

TEST(Messages, StatusHelpers) {
  auto s = status("controller", 3, msg::NODE_RUNNING);
  s.host("h");
  s.pid(12);
  EXPECT_TRUE(nodes::is_running(s, "controller", 3));
  EXPECT_FALSE(nodes::is_running(s, "plant", 3));
  EXPECT_FALSE(nodes::is_running(s, "controller", 4));
  EXPECT_EQ(nodes::identity(s), "h:12");
}

TEST(Messages, RunEventCarriesItsRunRoleTrialAndKind) {
  const auto e = nodes::run_event(9, "supervisor", 7, msg::EVENT_LEARNING_GUARD, "x");
  EXPECT_EQ(e.run_id(), 9u);
  EXPECT_EQ(e.role(), "supervisor");
  EXPECT_EQ(e.trial(), 7u);
  EXPECT_EQ(e.kind(), msg::EVENT_LEARNING_GUARD);
}

TEST(Messages, PlantSummaryLines) {
  iterum::components::LatencySummary l;
  l.p50_us = 120.4;
  l.p99_us = 300;
  l.p999_us = 900;
  l.max_us = 2500;
  l.count = 60020;
  EXPECT_EQ(nodes::loop_summary_text(l),
            "loop (measurement -> actuation): p50 120 us, p99 300 us, p99.9 900 us, max 2.5 ms over 60020 steps");
  EXPECT_EQ(nodes::held_summary_text(12, 8016, 2, 0.0004),
            "12 held actuations of 8016 steps (2 of them in steps this thread began more than half a period late), "
            "worst wake-up 0.400 ms late");
  EXPECT_EQ(nodes::axis_skew_text(l, 2),
            "axis skew (one step's measurements from 2 plant nodes, last received minus first): p50 120 us, p99 300 us, "
            "max 2.5 ms over 60020 steps");
}

TEST(Messages, FinishedTrialAsTheTrialLinePrintsIt) {
  auto s = status("supervisor", 5, msg::NODE_RUNNING, 4);
  s.unit("um");
  EXPECT_FALSE(nodes::finished_trial(s, 5, 0));  // no figures yet (a supervisor just started)
  s.e_max(3.531249);
  s.e_rms(0.28104);
  const auto f = nodes::finished_trial(s, 5, 3);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->trial, 4);
  EXPECT_DOUBLE_EQ(f->e_max, 3.5312);  // "%9.4f", as the supervisor's trial line
  EXPECT_DOUBLE_EQ(f->e_rms, 0.281);
  EXPECT_EQ(f->unit, "um");
  EXPECT_FALSE(nodes::finished_trial(s, 5, 4));  // shown already
  EXPECT_FALSE(nodes::finished_trial(s, 6, 0));  // another run
  s.unit("1");
  EXPECT_EQ(nodes::finished_trial(s, 5, 0)->unit, "");  // the plant's own unit
  auto c = status("controller", 5, msg::NODE_RUNNING, 4);
  c.e_max(1);
  c.e_rms(1);
  EXPECT_FALSE(nodes::finished_trial(c, 5, 0));
}

TEST(PeerView, TellsASilentPeerFromOneWaitingForAThird) {
  using namespace std::chrono;
  const auto t0 = nodes::Clock::now();
  nodes::PeerView v(9);
  EXPECT_EQ(v.describe("controller", t0), "nothing heard from the controller");
  EXPECT_EQ(v.waiting_elsewhere_at("controller", "plant"), nodes::Clock::time_point{});
  auto c = status("controller", 9, msg::NODE_RUNNING, 3);
  c.waiting_for("supervisor");
  c.waiting_s(12.0);
  v.saw(c, t0);
  v.saw(status("plant", 8, msg::NODE_RUNNING), t0);  // another run's: ignored
  EXPECT_EQ(v.latest("plant"), nullptr);
  // At the barrier: busy elsewhere for the plant, not for the supervisor it waits for.
  EXPECT_EQ(v.waiting_elsewhere_at("controller", "plant"), t0);
  EXPECT_EQ(v.waiting_elsewhere_at("controller", "supervisor"), nodes::Clock::time_point{});
  EXPECT_EQ(v.describe("controller", t0 + milliseconds(300)),
            "the controller waits for the supervisor (for 12.0 s, heard 0.3 s ago)");
  EXPECT_DOUBLE_EQ(v.silent_s("controller", t0 + milliseconds(2500)), 2.5);
  EXPECT_EQ(v.describe("controller", t0 + milliseconds(2500)), "the controller is silent for 2.5 s");
  // It goes on with the trial: waiting for the plant again, no longer excused.
  c.waiting_for("plant");
  v.saw(c, t0 + seconds(3));
  EXPECT_EQ(v.waiting_elsewhere_at("controller", "plant"), nodes::Clock::time_point{});
  c.state(msg::NODE_FAILED);
  c.message("no measurement");
  v.saw(c, t0 + seconds(4));
  EXPECT_EQ(v.describe("controller", t0 + seconds(9)), "the controller stopped: no measurement");
}

TEST(TrialWatch, APeerWaitingForAThirdIsNotStalledUntilItsOwnBound) {
  nodes::TrialWatch w;
  w.arm();
  std::atomic<bool> stop{false};
  const auto t0 = nodes::Clock::now();
  // Excused (heard waiting for a third node) until 0.5 s: the 0.2 s stall runs from then,
  // the whole wait bounded by 5 s.
  auto excused_until = t0 + std::chrono::milliseconds(500);
  const auto o = nodes::watch_trial(
      w, [](int) {}, [](int) { return 0.2; }, [] {}, [](int) { return Outcome::failed("stalled"); }, stop,
      [&] { return std::min(nodes::Clock::now(), excused_until); }, 5.0);
  const double took = nodes::seconds_since(t0);
  EXPECT_EQ(o.why(), "stalled");
  EXPECT_GT(took, 0.69);
  EXPECT_LT(took, 2.0);
  // Excused for ever: the bound ends it.
  w.arm();
  const auto t1 = nodes::Clock::now();
  const auto p = nodes::watch_trial(
      w, [](int) {}, [](int) { return 0.1; }, [] {}, [](int) { return Outcome::failed("bound"); }, stop,
      [] { return nodes::Clock::now(); }, 0.6);
  EXPECT_EQ(p.why(), "bound");
  EXPECT_GT(nodes::seconds_since(t1), 0.59);
  EXPECT_LT(nodes::seconds_since(t1), 2.0);
}
