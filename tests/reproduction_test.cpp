#include "supervisor/reproduction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test_util.hpp"

using namespace iterum;
using config::ThesisFigure;

namespace {
ThesisFigure figure(double value, ThesisFigure::Check check = ThesisFigure::Check::kValue, double tol = 0.10) {
  ThesisFigure f;
  f.label = "x";
  f.value = value;
  f.check = check;
  f.tolerance = tol;
  return f;
}
}  // namespace

TEST(Reproduction, VerdictBands) {
  double d = 0;
  EXPECT_EQ(supervisor::verdict_of(figure(10.0), 10.9, &d), "reproduced");
  EXPECT_NEAR(d, 0.09, 1e-12);
  EXPECT_EQ(supervisor::verdict_of(figure(10.0), 7.1, &d), "close");  // -29 %
  EXPECT_EQ(supervisor::verdict_of(figure(10.0), 6.9, &d), "not reproduced");
  EXPECT_EQ(supervisor::verdict_of(figure(-2.0), -2.1, &d), "reproduced");
  EXPECT_NEAR(d, -0.05, 1e-12);  // relative to |thesis|
  // A zero thesis value: the tolerance is absolute.
  EXPECT_EQ(supervisor::verdict_of(figure(0.0, ThesisFigure::Check::kValue, 0.01), 0.005, &d), "reproduced");
  EXPECT_EQ(supervisor::verdict_of(figure(0.0, ThesisFigure::Check::kValue, 0.01), 0.05, &d), "not reproduced");
  EXPECT_EQ(supervisor::verdict_of(figure(1.0, ThesisFigure::Check::kBelow), 0.99, &d), "within bound");
  EXPECT_EQ(supervisor::verdict_of(figure(1.0, ThesisFigure::Check::kBelow), 1.0, &d), "outside bound");
  EXPECT_EQ(supervisor::verdict_of(figure(1.0, ThesisFigure::Check::kAbove), 1.5, &d), "within bound");
  EXPECT_EQ(supervisor::verdict_of(figure(12.9, ThesisFigure::Check::kCalibrated), 12.89, &d), "calibrated");
  EXPECT_EQ(supervisor::verdict_of(figure(1.0), std::nan(""), &d), "not reproduced");
}

TEST(Reproduction, ReadsTrialsJsonAndSiblingExperiments) {
  namespace fs = std::filesystem;
  const std::string root = test::scratch_dir("repro");
  fs::create_directories(root + "/a");
  fs::create_directories(root + "/b");
  test::write_text(root + "/a/trials.csv", "trial,e_max_um,e_rms_um,lag_trials,held_actuations\n1,8,4,0,0\n2,2,1,0,0\n");
  test::write_text(root + "/b/trials.csv", "trial,e_max_um,e_rms_um,lag_trials,held_actuations\n1,16,5,0,0\n");
  test::write_text(root + "/a/summary.json", R"({"final_estimates": {"a_per_s": 176.0, "b": 2.0}, "peaks": [1, 4]})");
  config::ThesisConfig t;
  auto add = [&](const std::string& ours, double value) {
    ThesisFigure f = figure(value);
    f.ours = ours;
    t.figures.push_back(f);
  };
  add("e_max@1", 8.0);
  add("e_rms@last", 1.0);
  add("e_max@last / b::e_max@1", 0.125);
  add("summary.json:/final_estimates/a_per_s / summary.json:/final_estimates/b", 88.0);
  add("summary.json:/peaks/1", 4.0);
  add("e_rms@7", 1.0);                  // a trial that did not run
  add("c::e_rms@1", 1.0);               // a sibling that does not exist
  add("summary.json:/missing", 1.0);    // a key that does not exist
  const auto r = supervisor::evaluate_thesis_figures(root + "/a", t);
  ASSERT_EQ(r.size(), 8u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(r[i].available) << i << ": " << r[i].missing;
    EXPECT_DOUBLE_EQ(r[i].ours, t.figures[i].value) << i;
    EXPECT_EQ(r[i].verdict, "reproduced") << i;
  }
  for (int i = 5; i < 8; ++i) {
    EXPECT_FALSE(r[i].available) << i;
    EXPECT_EQ(r[i].verdict, "unavailable");
    EXPECT_FALSE(r[i].missing.empty());
  }
  EXPECT_NE(r[6].missing.find("iterum reproduce"), std::string::npos) << r[6].missing;

  supervisor::ExperimentOutcome o;
  o.name = "a";
  o.results_dir = root + "/a";
  o.thesis = t;
  o.thesis.chapter = 3;
  o.figures = r;
  const std::string md = supervisor::reproduction_markdown({o}, "iterum reproduce", "test machine", 1.0, "NOTES", "res");
  EXPECT_NE(md.find("## Chapter 3"), std::string::npos);
  EXPECT_NE(md.find("Tally: 8 figures, 5 reproduced, 3 unavailable."), std::string::npos) << md;
  EXPECT_NE(md.find("[a](res/a/report.md)"), std::string::npos);
  EXPECT_NE(md.find("NOTES"), std::string::npos);
  fs::remove_all(root);
}

TEST(Reproduction, EveryShippedThesisFigureIsReadable) {
  // Each shipped config's thesis: section parses, and every figure names a known source.
  namespace fs = std::filesystem;
  int configs = 0, figures = 0;
  for (const auto& e : fs::directory_iterator(test::source_dir() + "/configs")) {
    const auto t = config::load_thesis_section(e.path().string());
    if (t.chapter == 0) continue;
    ++configs;
    figures += static_cast<int>(t.figures.size());
    for (const auto& f : t.figures) EXPECT_FALSE(f.label.empty()) << e.path();
  }
  EXPECT_GE(configs, 20);
  EXPECT_GE(figures, 40);
}
