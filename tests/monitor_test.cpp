// components/monitor.hpp: the text monitor's table. The run id as the logs print it
// (decimal), one trial progress per run (not per node), held and dropped in columns of
// their own, and no row wider than the terminal.
#include "components/monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace iterum {
namespace {

monitor::NodeView node(const std::string& role, unsigned step, std::chrono::steady_clock::time_point now) {
  monitor::NodeView v;
  v.role = role;
  v.host = "vm";
  v.state = "running";
  v.unit = "um";
  v.run_id = 12345678901234567ULL;
  v.pid = 42;
  v.trial = 3;
  v.trials = 20;
  v.step = step;
  v.samples_per_trial = role == "supervisor" ? 0 : 1000;
  v.e_max = role == "supervisor" ? 17.5 : NAN;
  v.e_rms = 10.8;
  v.seen = now;
  return v;
}

TEST(MonitorTable, OneProgressPerRunDecimalRunIdHeldApartAndNoWrap) {
  const auto now = std::chrono::steady_clock::now();
  std::map<std::string, monitor::NodeView> nodes;
  nodes["controller@vm"] = node("controller", 250, now);
  nodes["plant@vm"] = node("plant", 420, now);
  nodes["plant@vm"].dropped = 712;
  nodes["plant@vm"].held_actuations = 48;
  nodes["supervisor@vm"] = node("supervisor", 0, now);
  nodes["supervisor@vm"].message = std::string(300, 'm');
  const std::size_t width = 150;
  const std::string t = monitor::format_table(nodes, now, width);

  // One progress line for the run, from the controller (25 %), none from the plant (42 %).
  EXPECT_NE(t.find("run 12345678901234567: trial 3/20, 25 % of it (controller)\n"), std::string::npos) << t;
  EXPECT_EQ(t.find("42 %"), std::string::npos) << t;
  EXPECT_EQ(t.find("h48"), std::string::npos) << t;  // held and dropped were "712 h48" in one cell
  std::istringstream rows(t);
  bool plant_row = false;
  for (std::string line; std::getline(rows, line);) {
    EXPECT_LE(line.size(), width) << line;
    if (line.rfind("plant ", 0) == 0) {
      plant_row = true;
      EXPECT_NE(line.find(" 12345678901234567 "), std::string::npos) << line;
      EXPECT_NE(line.find("      712       48 "), std::string::npos) << line;  // DROPPED, HELD
    }
    if (line.rfind("supervisor ", 0) == 0) EXPECT_EQ(line.back(), '~') << line;  // the long message, cut
  }
  EXPECT_TRUE(plant_row);
  EXPECT_NE(monitor::format_table({}, now).find("no node seen"), std::string::npos);
}

}  // namespace
}  // namespace iterum
