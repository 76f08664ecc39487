// supervisor/run_reader.hpp: a results directory read once (summary.json, trials.csv,
// timing.csv, the last trial's per-sample file), for the report and the thesis figures.
#include "supervisor/run_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "supervisor/plots.hpp"
#include "supervisor/render.hpp"
#include "test_util.hpp"

namespace iterum::supervisor {
namespace {
namespace fs = std::filesystem;

using Scratch = test::ScratchDir;

TEST(RunReader, ReadsSummaryTrialsTimingAndTheLastTrialsShape) {
  const Scratch s("run-reader");
  test::write_text(s.dir + "/trials.csv",
                   "trial,e_max_um,e_rms_um,lag_trials,held_actuations,saturated,end_stop\n"
                   "1,8,4,0,0,0,0\n2,0.5,0.25,1,3,0,0\nbad,1,1,0,0,0,0\n");
  test::write_text(s.dir + "/timing.csv", "trial,wall_time_s\n1,0.100000\n2,0.200000\n");
  test::write_text(s.dir + "/summary.json",
                   R"({"experiment": "x", "mode": "inprocess", "trials_planned": 5, "sample_time_s": 0.001,
                       "wall_time_s": 1.5, "status": "complete"})");
  test::write_text(s.dir + "/trial_002.csv", "time_s,error_mm,x_rbf_mm\n0,1,0\n0.001,2,0\n0.002,0,0\n");
  const RunData run = read_run(s.dir);
  EXPECT_TRUE(run.summary_error.empty());
  EXPECT_EQ(run.experiment, "x");
  EXPECT_EQ(run.mode, "inprocess");
  EXPECT_EQ(run.status, "complete");
  EXPECT_EQ(run.config_file, "");
  EXPECT_EQ(run.trials_planned, 5);
  EXPECT_DOUBLE_EQ(run.wall_time_s, 1.5);
  EXPECT_DOUBLE_EQ(run.sample_time_s, 0.001);
  ASSERT_TRUE(run.has_trials_csv);
  ASSERT_EQ(run.trials.size(), 2u);  // the unreadable row skipped
  EXPECT_EQ(run.trials[1].trial, 2);
  EXPECT_DOUBLE_EQ(run.trials[1].e_max, 0.5);
  EXPECT_DOUBLE_EQ(run.trials[1].e_rms, 0.25);
  EXPECT_EQ(run.trials[1].lag, 1);
  EXPECT_EQ(run.trials[1].held, 3);
  EXPECT_DOUBLE_EQ(run.trials[0].wall_s, 0.1);
  EXPECT_DOUBLE_EQ(run.trials[1].wall_s, 0.2);
  EXPECT_EQ(run.unit, "mm");               // no unit in summary.json: the last trial's header
  EXPECT_EQ(run.samples_per_trial, 3);     // nor a sample count: its rows
  EXPECT_EQ(run.last_trial.index("error_"), 2);
  EXPECT_EQ(run.last_trial.index("nothing"), 0);
  EXPECT_EQ(run.last_trial.nonzero, (std::vector<bool>{true, true, false}));
  EXPECT_DOUBLE_EQ(run.last_trial.last, 0.002);
  ASSERT_NE(run.find_trial(1), nullptr);
  EXPECT_EQ(run.find_trial(7), nullptr);
  EXPECT_TRUE(run.has_file("trial_002.csv"));
  EXPECT_FALSE(run.has_file("trial_001.csv"));
  EXPECT_EQ(trial_file("estimates", 3), "estimates_003.csv");
}

TEST(RunReader, AnEmptyOrBrokenDirectoryIsNotAnError) {
  const Scratch s("run-reader-empty");
  RunData run = read_run(s.dir);
  EXPECT_FALSE(run.has_trials_csv);
  EXPECT_TRUE(run.trials.empty());
  EXPECT_EQ(run.trials_planned, -1);
  EXPECT_TRUE(run.summary.is_object());
  test::write_text(s.dir + "/summary.json", "{not json");
  run = read_run(s.dir);
  EXPECT_FALSE(run.summary_error.empty());
  EXPECT_TRUE(run.summary.is_object());
}

TEST(Plots, PlanFollowsTheData) {
  const Scratch s("plots-plan");
  test::write_text(s.dir + "/trials.csv", "trial,e_max,e_rms,lag_trials,held_actuations\n1,8,4,0,0\n2,0.5,0.25,0,0\n");
  RunData run = read_run(s.dir);
  FigurePlan plan = plan_figures(run);
  ASSERT_EQ(plan.figures.size(), 1u);  // no per-sample files: only the convergence
  EXPECT_EQ(plan.figures[0].name, "convergence");
  EXPECT_EQ(plan.figures[0].note, "");  // log scale: a decade and more
  const std::string script = gnuplot_script(plan.figures);
  EXPECT_NE(script.find("if (fig eq 'all' || fig eq 'convergence') {"), std::string::npos);
  EXPECT_NE(script.find("set logscale y"), std::string::npos);
  EXPECT_EQ(estimate_name_unit("b_m_per_V_s2"), (std::pair<std::string, std::string>{"b", "m/(V s\xC2\xB2)"}));
  EXPECT_EQ(estimate_name_unit("a_per_s"), (std::pair<std::string, std::string>{"a", "1/s"}));
}

TEST(Render, SvgInlineWithPrefixedIds) {
  const std::string svg =
      "<?xml version=\"1.0\" encoding=\"utf-8\"  standalone=\"no\"?>\n<svg \n viewBox=\"0 0 900 500\">\n"
      "<title>Gnuplot</title>\n<g id=\"gnuplot_canvas\"><defs><path id='gpPt0' d='M0,0'/></defs>"
      "<use xlink:href='#gpPt0' filter='url(#textbox)'/></g>\n</svg>\n";
  const std::string s = inline_svg(svg, "fig-", "A & B");
  EXPECT_EQ(s.rfind("<svg role=\"img\" aria-label=\"A &amp; B\"", 0), 0u) << s;
  EXPECT_EQ(s.find("<?xml"), std::string::npos);
  EXPECT_NE(s.find("<title>A &amp; B</title>"), std::string::npos);
  EXPECT_NE(s.find("id=\"fig-gnuplot_canvas\""), std::string::npos);
  EXPECT_NE(s.find("id='fig-gpPt0'"), std::string::npos);
  EXPECT_NE(s.find("href='#fig-gpPt0'"), std::string::npos);
  EXPECT_NE(s.find("url(#fig-textbox)"), std::string::npos);
  EXPECT_EQ(inline_svg("no svg here", "x-", "t"), "");

  ReportView v;
  v.title = "t <1>";
  v.plots.push_back({"convergence", "Convergence", "", 900, svg});
  const std::string html = render_html(v);
  EXPECT_NE(html.find("<title>Run report: t &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"plot\" style=\"max-width:900px\">\n<svg"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"convergence.svg\">SVG</a>"), std::string::npos);
  const std::string md = render_markdown(v);
  EXPECT_NE(md.find("![Convergence](convergence.png)"), std::string::npos);
  EXPECT_NE(md.find("No trial finished."), std::string::npos);
}

}  // namespace
}  // namespace iterum::supervisor
