// The per-run report: tables, plots (when gnuplot is on PATH) and the behaviour without gnuplot.
#include "supervisor/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_util.hpp"

namespace iterum::supervisor {
namespace {
namespace fs = std::filesystem;
using test::read_text;
using test::write_text;

bool gnuplot_on_path() {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "";
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find(':', start), p.size());
    const std::string cand = p.substr(start, end - start) + "/gnuplot";
    if (::access(cand.c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A results directory as ResultsWriter leaves it: three trials of 200 samples at 1 kHz,
// x_rbf all zero, online estimates in the last trial.
std::string make_results(const std::string& dir) {
  fs::create_directories(dir);
  write_text(dir + "/trials.csv",
             "trial,e_max,e_rms,lag_trials,held_actuations\n1,8,4,0,0\n2,0.5,0.25,0,3\n3,0.0625,0.03125,1,0\n");
  write_text(dir + "/timing.csv", "trial,wall_time_s\n1,0.100000\n2,0.110000\n3,0.120000\n");
  write_text(dir + "/config.yaml", "experiment:\n  name: synthetic\n");
  write_text(dir + "/summary.json", R"({"experiment": "synthetic", "config_file": "configs/synthetic.yaml",
    "status": "complete", "mode": "inprocess", "timing": "lockstep", "trials_planned": 3, "trials_completed": 3,
    "sample_time_s": 0.001, "samples_per_trial": 200, "unit": "um",
    "final_estimates": {"a_per_s": 176.0, "b_m_per_V_s2": 1.43}, "wall_time_s": 0.4})");
  const double amplitude[] = {8, 0.5, 0.0625};
  for (int trial = 1; trial <= 3; ++trial) {
    std::string csv =
        "time_s,reference_um,adjusted_reference_um,position_um,error_um,control_V,x_ilc_um,x_rbf_um,feedback_V,"
        "feedforward_V\n";
    for (int k = 0; k < 200; ++k) {
      const double t = k * 1e-3, r = 100 * std::sin(6.283 * t), e = amplitude[trial - 1] * std::sin(31.4 * t);
      csv += std::to_string(t) + "," + std::to_string(r) + "," + std::to_string(r + e) + "," + std::to_string(r - e) +
             "," + std::to_string(e) + "," + std::to_string(0.1 * r) + "," + std::to_string(0.5 * e) + ",0," +
             std::to_string(0.01 * e) + "," + std::to_string(0.1 * r) + "\n";
    }
    char name[32];
    std::snprintf(name, sizeof name, "/trial_%03d.csv", trial);
    write_text(dir + name, csv);
  }
  std::string est = "time_s,a_per_s,b_m_per_V_s2\n";
  for (int k = 0; k < 200; ++k) {
    est += std::to_string(k * 1e-3) + "," + std::to_string(176.0 * (1 - std::exp(-k / 20.0))) + "," +
           std::to_string(1 + 0.43 * (1 - std::exp(-k / 30.0))) + "\n";
  }
  write_text(dir + "/estimates_003.csv", est);
  return dir;
}

// Removes a scratch directory however the test ends (skip, failed assertion).
struct Scratch {
  std::string dir;
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

bool is_png(const std::string& path) { return read_text(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

bool leftovers(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind(".", 0) == 0) return true;  // a temporary file
  }
  return false;
}

TEST(Report, WritesTablesAndPlots) {
  const Scratch scratch{make_results(test::scratch_dir("report"))};
  const std::string& dir = scratch.dir;
  ReportInputs in;
  in.log_warnings = false;
  const ReportStatus st = write_report(dir, in);
  ASSERT_TRUE(st.written);
  const std::string md = read_text(dir + "/report.md");
  EXPECT_TRUE(contains(md, "| experiment | synthetic |"));
  EXPECT_TRUE(contains(md, "`configs/synthetic.yaml` (as run: [config.yaml](config.yaml))"));
  EXPECT_TRUE(contains(md, "| mode | inprocess |"));
  EXPECT_TRUE(contains(md, "| timing | lockstep |"));
  EXPECT_TRUE(contains(md, "| trials | 3 of 3 planned |"));
  EXPECT_TRUE(contains(md, "CPUs (nproc)"));
  EXPECT_TRUE(contains(md, "| trial | e_max (\xC2\xB5m) | e_rms (\xC2\xB5m) | lag (trials) | held actuations |"));
  EXPECT_TRUE(contains(md, "| 1 | 8 | 4 | 0 | 0 | 0.100 |"));
  EXPECT_TRUE(contains(md, "| 2 | 0.5 | 0.25 | 0 | 3 | 0.110 |"));
  EXPECT_TRUE(contains(md, "| 3 | 0.0625 | 0.03125 | 1 | 0 | 0.120 |"));
  EXPECT_TRUE(contains(md, "a = 176 1/s"));
  // None given: said so, not left out (the section used to vanish silently).
  EXPECT_TRUE(contains(md, "## Thesis vs ours\n\nThis config's thesis: section gives no figures"));
  EXPECT_FALSE(contains(md, "Difference: (ours"));
  EXPECT_TRUE(fs::exists(dir + "/report.html"));
  EXPECT_TRUE(fs::exists(dir + "/report.gp"));
  if (!gnuplot_on_path()) GTEST_SKIP() << "gnuplot not on PATH: plots not checked";

  EXPECT_TRUE(st.plotted);
  EXPECT_TRUE(st.warnings.empty()) << st.warnings.front();
  for (const char* plot : {"convergence", "tracking_error", "learned_signals", "estimates", "error_overlay", "tracking",
                           "input", "learned_map"}) {
    EXPECT_TRUE(contains(md, "](" + std::string(plot) + ".png)")) << plot;
    EXPECT_TRUE(contains(md, "[SVG](" + std::string(plot) + ".svg)")) << plot;
    EXPECT_TRUE(is_png(dir + "/" + plot + ".png")) << plot;
    EXPECT_TRUE(contains(read_text(dir + "/" + plot + ".svg"), "<svg")) << plot;
  }
  // error_overlay, tracking, input and learned_map too (plots_test.cpp): 8 figures, PNG and SVG each.
  EXPECT_EQ(st.plots.size(), 16u);
  EXPECT_TRUE(contains(md, "Tracking error of trials 1, 2 and 3"));
  EXPECT_TRUE(contains(md, "not drawn: x_rbf_um."));  // all zero
  const std::string html = read_text(dir + "/report.html");
  // Each plot's SVG inline (vector, zoomable), its ids prefixed so the plots share the page.
  for (const char* plot : {"convergence", "tracking_error", "learned_signals", "estimates"}) {
    EXPECT_TRUE(contains(html, "<div class=\"plot\" style=\"max-width:900px\">\n<svg role=\"img\"")) << plot;
    EXPECT_TRUE(contains(html, "id=\"" + std::string(plot) + "-gnuplot_canvas\"")) << plot;
  }
  EXPECT_FALSE(contains(html, "<?xml"));
  EXPECT_FALSE(contains(html, "data:image/png"));
  EXPECT_TRUE(contains(html, "<td>0.03125</td>"));
  EXPECT_FALSE(leftovers(dir));
}

TEST(Report, WithoutGnuplotWarnsOnceAndStillWritesTheReport) {
  const Scratch scratch{make_results(test::scratch_dir("report-nognuplot"))};
  const std::string& dir = scratch.dir;
  ReportInputs in;
  in.gnuplot_executable = "/nonexistent/gnuplot";
  ReportStatus st;
  testing::internal::CaptureStderr();
  ASSERT_NO_THROW(st = write_report(dir, in));
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(st.warnings.size(), 1u);
  EXPECT_EQ(st.warnings.front(), "gnuplot not found: no plots (apt-get install gnuplot-nox)");
  // One log line, a warning.
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("] warn: gnuplot not found: no plots (apt-get install gnuplot-nox)\n"), std::string::npos) << err;
  EXPECT_TRUE(st.written);
  EXPECT_FALSE(st.plotted);
  EXPECT_TRUE(st.plots.empty());
  const std::string md = read_text(dir + "/report.md");
  EXPECT_TRUE(contains(md, "| 2 | 0.5 | 0.25 | 0 | 3 |"));
  EXPECT_TRUE(contains(md, "No plots: gnuplot was not found"));
  EXPECT_FALSE(contains(md, ".png)"));
  EXPECT_FALSE(fs::exists(dir + "/convergence.png"));
  const std::string html = read_text(dir + "/report.html");
  EXPECT_TRUE(contains(html, "<td>0.0625</td>"));
  EXPECT_FALSE(contains(html, "data:image/png"));
  EXPECT_FALSE(contains(html, "<svg"));
  EXPECT_FALSE(leftovers(dir));
}

TEST(Report, FailingGnuplotIsAWarningNotAFailure) {
  const char* false_exe = ::access("/bin/false", X_OK) == 0 ? "/bin/false" : "/usr/bin/false";
  if (::access(false_exe, X_OK) != 0) GTEST_SKIP() << "no false(1)";
  const Scratch scratch{make_results(test::scratch_dir("report-false"))};
  const std::string& dir = scratch.dir;
  ReportInputs in;
  in.gnuplot_executable = false_exe;  // runs, exits 1, writes nothing
  in.log_warnings = false;
  const ReportStatus st = write_report(dir, in);
  EXPECT_TRUE(st.written);
  EXPECT_FALSE(st.plotted);
  ASSERT_EQ(st.warnings.size(), 8u);  // one per plot
  EXPECT_TRUE(contains(st.warnings.front(), "plot convergence not drawn")) << st.warnings.front();
  EXPECT_FALSE(contains(read_text(dir + "/report.md"), ".png)"));
  EXPECT_FALSE(leftovers(dir));
}

TEST(Report, ThesisFiguresSideBySide) {
  const Scratch scratch{make_results(test::scratch_dir("report-thesis"))};
  const std::string& dir = scratch.dir;
  ReportInputs in;
  in.gnuplot_executable = "/nonexistent/gnuplot";
  in.log_warnings = false;
  in.experiment = "given name";  // overrides summary.json
  in.thesis_figures = {{"e_max, trial 3", 0.0625, 0.065, "um"}, {"A2", 0.0, 1e-7, "m/s^2"}};
  ASSERT_TRUE(write_report(dir, in).written);
  const std::string md = read_text(dir + "/report.md");
  EXPECT_TRUE(contains(md, "# Run report: given name"));
  EXPECT_TRUE(contains(md, "| figure | thesis | ours | difference |"));
  EXPECT_TRUE(contains(md, "| e_max, trial 3 | 0.0625 \xC2\xB5m | 0.065 \xC2\xB5m | +4.00 % |"));
  EXPECT_TRUE(contains(md, "| A2 | 0 m/s^2 | 1e-07 m/s^2 | n/a (thesis 0) |"));
  EXPECT_TRUE(contains(read_text(dir + "/report.html"), "<td>+4.00 %</td>"));
}

TEST(Report, DirectoryNameIsNeverInterpreted) {
  if (!gnuplot_on_path()) GTEST_SKIP() << "gnuplot not on PATH";
  const Scratch scratch{test::scratch_dir("it's a $(dir) `x`; \"y\"")};
  const std::string& dir = scratch.dir;
  fs::create_directories(dir);
  write_text(dir + "/trials.csv", "trial,e_max,e_rms,lag_trials,held_actuations\n1,8,4,0,0\n2,0.5,0.25,0,0\n");
  ReportInputs in;
  in.log_warnings = false;
  const ReportStatus st = write_report(dir, in);
  EXPECT_TRUE(st.written);
  EXPECT_TRUE(st.plotted);
  EXPECT_EQ(st.plots, (std::vector<std::string>{"convergence.png", "convergence.svg"}));
  EXPECT_TRUE(is_png(dir + "/convergence.png"));
}

TEST(Report, MissingDirectoryIsReportedNotThrown) {
  ReportInputs in;
  in.log_warnings = false;
  ReportStatus st;
  ASSERT_NO_THROW(st = write_report(test::scratch_dir("report-none"), in));
  EXPECT_FALSE(st.written);
  ASSERT_EQ(st.warnings.size(), 1u);
}

}  // namespace
}  // namespace iterum::supervisor
