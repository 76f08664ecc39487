// The report's figures (plots.hpp, plots_style.hpp): which a run's data and config plan, what
// their axes say, and, with gnuplot on PATH, that each is drawn.
#include "supervisor/plots.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/config.hpp"
#include "supervisor/plots_style.hpp"
#include "test_util.hpp"

namespace iterum::supervisor {
namespace {
namespace fs = std::filesystem;
using test::read_text;
using test::write_text;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct Scratch {
  std::string dir;
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

struct Run {
  int trials = 3;
  long samples = 200;
  std::string unit = "um";
  bool learned_offset = true;       // x_ilc not zero
  bool learned_feedforward = false;  // feedforward changes from trial to trial
};

// A results directory as ResultsWriter leaves it (trials.csv, trial_NNN.csv, summary.json).
std::string make_run(const std::string& dir, const Run& r) {
  fs::create_directories(dir);
  const std::string u = r.unit == "1" ? "" : "_" + r.unit;
  std::string trials = "trial,e_max" + u + ",e_rms" + u + ",lag_trials,held_actuations,saturated,end_stop\n";
  for (int i = 1; i <= r.trials; ++i) {
    const double a = 8.0 / (1 << i);
    trials += std::to_string(i) + "," + std::to_string(a) + "," + std::to_string(a / 2) + ",0,0," +
              (i == r.trials ? "7" : "0") + ",0\n";
    std::string csv = "time_s,reference_" + r.unit + ",adjusted_reference_" + r.unit + ",position_" + r.unit +
                      ",error_" + r.unit + ",control_V,x_ilc_" + r.unit + ",x_rbf_" + r.unit +
                      ",feedback_V,feedforward_V\n";
    for (long k = 0; k < r.samples; ++k) {
      const double t = k * 1e-3, ref = 100 * std::sin(6.283 * t), e = a * std::sin(31.4 * t);
      const double x = r.learned_offset ? (8 - a) * std::sin(31.4 * t) : 0.0;
      const double ff = r.learned_feedforward ? i * 0.1 * ref : 0.0;
      csv += std::to_string(t) + "," + std::to_string(ref) + "," + std::to_string(ref + x) + "," +
             std::to_string(ref - e) + "," + std::to_string(e) + "," + std::to_string(0.1 * ref + ff) + "," +
             std::to_string(x) + ",0," + std::to_string(0.1 * ref) + "," + std::to_string(ff) + "\n";
    }
    write_text(dir + "/" + trial_file("trial", i), csv);
  }
  write_text(dir + "/trials.csv", trials);
  write_text(dir + "/summary.json", R"({"experiment": "synthetic", "sample_time_s": 0.001, "unit": ")" + r.unit + "\"}");
  return dir;
}

const Figure* find(const FigurePlan& p, const std::string& name) {
  for (const auto& f : p.figures) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::vector<std::string> names(const FigurePlan& p) {
  std::vector<std::string> n;
  for (const auto& f : p.figures) n.push_back(f.name);
  return n;
}

TEST(Plots, LearningRunHasOverlayTrackingInputAndLearnedMap) {
  const Scratch s{make_run(test::scratch_dir("plots-ilc"), {})};
  const FigurePlan p = plan_figures(read_run(s.dir));
  EXPECT_EQ(names(p), (std::vector<std::string>{"convergence", "tracking_error", "error_overlay", "tracking", "input",
                                                "learned_signals", "learned_map"}));
  const Figure* o = find(p, "error_overlay");
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->caption, "Tracking error of trials 1, 2 and 3 on one scale");
  EXPECT_FALSE(contains(o->body, "multiplot"));  // one axis for all
  EXPECT_TRUE(contains(o->body, "set ylabel 'error e (\xC2\xB5m)'"));
  const Figure* t = find(p, "tracking");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->caption, "Reference and position of trials 1 and 3");
  EXPECT_TRUE(contains(t->body, "set ylabel 'position (\xC2\xB5m)'"));
  EXPECT_TRUE(contains(t->body, "adjusted reference"));
  const Figure* in = find(p, "input");
  ASSERT_NE(in, nullptr);
  EXPECT_TRUE(contains(in->note, "Limits unknown: the run's config could not be read."));
  EXPECT_TRUE(contains(in->note, "saturated the input in 7 samples"));
  const Figure* m = find(p, "learned_map");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->caption, "Learned signal over trials: x_ILC (reference offset), trial x time");
  ASSERT_EQ(m->data_files.size(), 1u);
  EXPECT_EQ(m->data_files[0].first, "learned_map_x_ilc_um.csv");
  EXPECT_EQ(m->data_files[0].second.substr(0, 4), "200,");  // the times' row, then a row per trial
  EXPECT_TRUE(contains(m->data_files[0].second, "\n3,"));
  EXPECT_TRUE(contains(m->body, "nonuniform matrix using 1:2:3 with image"));
  EXPECT_EQ(find(p, "spectrum"), nullptr);
  // The existing figures keep their file names.
  EXPECT_NE(find(p, "convergence"), nullptr);
  EXPECT_NE(find(p, "tracking_error"), nullptr);
  EXPECT_NE(find(p, "learned_signals"), nullptr);
}

TEST(Plots, NothingLearnedNoLearnedMap) {
  const Scratch s{make_run(test::scratch_dir("plots-pid"), {3, 200, "um", false, false})};
  PlotConfig c;
  c.known = true;
  c.learns = false;  // as ch2_pid_pmlm
  EXPECT_EQ(find(plan_figures(read_run(s.dir), c), "learned_map"), nullptr);
  // Without the config: the data shows nothing learned either (no offset, the same feedforward).
  EXPECT_EQ(find(plan_figures(read_run(s.dir)), "learned_map"), nullptr);
}

TEST(Plots, OneTrialNoOverlayNoMap) {
  const Scratch s{make_run(test::scratch_dir("plots-one"), {1, 200, "um", false, false})};
  const FigurePlan p = plan_figures(read_run(s.dir));
  EXPECT_EQ(find(p, "error_overlay"), nullptr);
  EXPECT_EQ(find(p, "learned_map"), nullptr);
  ASSERT_NE(find(p, "tracking"), nullptr);
  EXPECT_EQ(find(p, "tracking")->caption, "Reference and position of trial 1");
}

TEST(Plots, LearnedFeedforwardIsMapped) {
  const Scratch s{make_run(test::scratch_dir("plots-ff"), {4, 200, "1", false, true})};
  PlotConfig c;
  c.known = true;
  c.lti = true;  // as ch5_rc_delay: output unit "1"
  const FigurePlan p = plan_figures(read_run(s.dir), c);
  const Figure* m = find(p, "learned_map");
  ASSERT_NE(m, nullptr);
  EXPECT_TRUE(contains(m->caption, "learned feedforward"));
  EXPECT_TRUE(contains(m->body, "set cblabel 'learned feedforward (plant input units)'"));
  EXPECT_TRUE(contains(find(p, "tracking")->body, "set ylabel 'output (plant output units)'"));
  EXPECT_TRUE(contains(find(p, "error_overlay")->body, "set ylabel 'error e (plant output units)'"));
  const Figure* in = find(p, "input");
  EXPECT_TRUE(contains(in->body, "set ylabel 'input u (plant input units)'"));
  EXPECT_TRUE(contains(in->body, "no input limit configured"));
  EXPECT_TRUE(contains(in->note, "No input limit configured"));
}

TEST(Plots, InputLimitDrawnWhereConfigured) {
  const Scratch s{make_run(test::scratch_dir("plots-limit"), {})};
  PlotConfig c;
  c.known = true;
  c.input_max = 320;  // far above the synthetic input (10 V): a second panel on its own scale
  c.force_max_N = 1300;
  const FigurePlan p = plan_figures(read_run(s.dir), c);
  const Figure* in = find(p, "input");
  ASSERT_NE(in, nullptr);
  EXPECT_TRUE(contains(in->caption, "against the plant's input limit"));
  EXPECT_TRUE(contains(in->body, "320 with lines ls 2 dt 2 title 'input limit'"));
  EXPECT_TRUE(contains(in->body, "multiplot layout 2,1"));
  EXPECT_TRUE(contains(in->body, "on its own scale"));
  EXPECT_TRUE(contains(in->note, "% of the limit"));
  EXPECT_TRUE(contains(in->note, "Force limit 1300 N"));
  c.input_max = 12;  // near the input: one panel
  EXPECT_TRUE(contains(find(plan_figures(read_run(s.dir), c), "input")->body, "multiplot layout 1,1"));
}

TEST(Plots, TuneRunSeparatesLearningAndValidationTrials) {
  const Scratch s{make_run(test::scratch_dir("plots-tune"), {5, 200, "um", true, false})};
  write_text(s.dir + "/pid_tuning.json", "{}");
  PlotConfig c;
  c.known = true;
  c.tune_pid = true;
  c.learning_trials = 2;
  for (const PlotConfig& given : {c, PlotConfig{}}) {  // from the config, and from pid_tuning.json alone
    const FigurePlan p = plan_figures(read_run(s.dir), given);
    const Figure* conv = find(p, "convergence");
    ASSERT_NE(conv, nullptr);
    const int learning = 2;  // tuning.ilc_trials; without the config: 5 trials - 3 validation trials
    EXPECT_TRUE(contains(conv->body, "multiplot layout 2,1"));
    EXPECT_TRUE(contains(conv->body, "'learning trials 1-" + std::to_string(learning) + "'"));
    EXPECT_TRUE(contains(conv->body, "validation trials " + std::to_string(learning + 1) + "-5"));
    EXPECT_TRUE(contains(conv->body, "($1 >= 3 && $1 <= 5 ? $2 : NaN)"));
    EXPECT_EQ(find(p, "error_overlay")->caption, "Tracking error of trials 1 and 2 on one scale");
    EXPECT_EQ(find(p, "tracking")->caption, "Reference and position of trials 1 and 2");
    EXPECT_TRUE(contains(find(p, "learned_map")->data_files[0].second, "\n2,"));
    EXPECT_FALSE(contains(find(p, "learned_map")->data_files[0].second, "\n3,"));
  }
  // Not a tune run: one panel, as before.
  fs::remove(s.dir + "/pid_tuning.json");
  EXPECT_FALSE(contains(find(plan_figures(read_run(s.dir)), "convergence")->body, "multiplot"));
}

TEST(Plots, SpectrumOnlyForIdentifyRuns) {
  const Scratch s{make_run(test::scratch_dir("plots-spectrum"), {1, 200, "um", false, false})};
  EXPECT_EQ(find(plan_figures(read_run(s.dir)), "spectrum"), nullptr);
  std::string csv = "frequency_per_mm,amplitude_V\n";
  for (int k = 0; k < 100; ++k) {
    const double f = k * 0.001;
    csv += std::to_string(f) + "," + std::to_string(1.0 / (1 + std::pow((f - 0.014) / 0.002, 2))) + "\n";
  }
  write_text(s.dir + "/ripple_spectrum.csv", csv);
  write_text(s.dir + "/identification.json",
             R"({"dominant_frequency_per_mm": 0.014, "peaks": [{"frequency_per_mm": 0.014, "period_mm": 71.43,
             "amplitude_V": 1.0}, {"frequency_per_mm": 0.028, "period_mm": 35.71, "amplitude_V": 0.05}]})");
  const FigurePlan p = plan_figures(read_run(s.dir));
  const Figure* sp = find(p, "spectrum");
  ASSERT_NE(sp, nullptr);
  EXPECT_TRUE(contains(sp->body, "set xlabel 'spatial frequency (1/mm)'"));
  EXPECT_TRUE(contains(sp->body, "set ylabel 'amplitude of u (V)'"));
  EXPECT_TRUE(contains(sp->body, "set label 1 'period 71.43 mm (1 V)' at 0.014,1 point"));
  EXPECT_TRUE(contains(sp->body, "set label 2 'period 35.71 mm"));
  EXPECT_TRUE(contains(sp->note, "71.43 mm"));
}

TEST(Plots, LongTrialsAreThinned) {
  EXPECT_EQ(plots_detail::thinning_step(14999), 1);
  EXPECT_EQ(plots_detail::thinning_step(40001), 9);
  EXPECT_EQ(plots_detail::thinning_words(1), "");
  EXPECT_EQ(plots_detail::thinning_words(9), " (every 9th sample drawn)");
  EXPECT_EQ(plots_detail::thinning_words(2), " (every 2nd sample drawn)");
  EXPECT_EQ(plots_detail::thinning_words(12), " (every 12th sample drawn)");
  const Scratch s{make_run(test::scratch_dir("plots-long"), {2, 16000, "um", true, false})};
  const FigurePlan p = plan_figures(read_run(s.dir));
  for (const char* name : {"error_overlay", "tracking", "input"}) {
    const Figure* f = find(p, name);
    ASSERT_NE(f, nullptr) << name;
    EXPECT_TRUE(contains(f->caption, "(every 4th sample drawn)")) << name;
    EXPECT_TRUE(contains(f->body, " every 4 using")) << name;
  }
  // The map: at most 300 time columns.
  EXPECT_EQ(find(p, "learned_map")->data_files[0].second.substr(0, 4), "297,");
}

TEST(Plots, ConfigGivesLimitsAndTuneTrials) {
  const auto ch3 = plot_config(config::load_config(test::source_dir() + "/configs/ch3_ilc_pmlm.yaml"));
  EXPECT_TRUE(ch3.known);
  EXPECT_TRUE(ch3.learns);
  EXPECT_DOUBLE_EQ(ch3.input_max, 320);
  EXPECT_DOUBLE_EQ(ch3.force_max_N, 1300);
  EXPECT_FALSE(ch3.tune_pid);
  const auto ch4 = plot_config(config::load_config(test::source_dir() + "/configs/ch4_pid_tune_lpm.yaml"));
  EXPECT_TRUE(ch4.tune_pid);
  EXPECT_EQ(ch4.learning_trials, 20);
  EXPECT_DOUBLE_EQ(ch4.input_max, 0);  // none configured
  const auto pid = plot_config(config::load_config(test::source_dir() + "/configs/ch2_pid_pmlm.yaml"));
  EXPECT_FALSE(pid.learns);
  EXPECT_TRUE(plot_config(config::load_config(test::source_dir() + "/configs/ch5_rc_delay.yaml")).lti);
}

bool gnuplot_on_path() {
  const char* path = std::getenv("PATH");
  const std::string p = path ? path : "";
  for (std::size_t start = 0; start <= p.size();) {
    const std::size_t end = std::min(p.find(':', start), p.size());
    if (::access((p.substr(start, end - start) + "/gnuplot").c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

TEST(Plots, NewFiguresAreDrawn) {
  if (!gnuplot_on_path()) GTEST_SKIP() << "gnuplot not on PATH: drawing not checked";
  const Scratch s{make_run(test::scratch_dir("plots-draw"), {})};
  std::string csv = "frequency_per_mm,amplitude_V\n";
  for (int k = 0; k < 100; ++k) csv += std::to_string(k * 0.001) + "," + std::to_string(0.01 + (k == 14)) + "\n";
  write_text(s.dir + "/ripple_spectrum.csv", csv);
  write_text(s.dir + "/identification.json",
             R"({"peaks": [{"frequency_per_mm": 0.014, "period_mm": 71.43, "amplitude_V": 1.01}]})");
  PlotConfig c;
  c.known = true;
  c.input_max = 320;
  const FigurePlan p = plan_figures(read_run(s.dir), c);
  std::vector<std::string> warnings;
  const Drawing d = draw_figures(s.dir, p.figures, "gnuplot", [&](const std::string& w) { warnings.push_back(w); });
  EXPECT_TRUE(d.all_drawn);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_TRUE(fs::exists(s.dir + "/learned_map_x_ilc_um.csv"));
  const std::string script = read_text(s.dir + "/report.gp");
  for (const char* name : {"error_overlay", "tracking", "input", "learned_map", "spectrum"}) {
    EXPECT_TRUE(contains(script, std::string("fig eq '") + name + "'")) << name;
    const std::string png = s.dir + "/" + name + ".png";
    ASSERT_TRUE(fs::exists(png)) << name;
    EXPECT_EQ(read_text(png).rfind("\x89PNG\r\n\x1a\n", 0), 0u) << name;
    EXPECT_GT(fs::file_size(png), 10000u) << name;  // drawn, not an empty frame
    EXPECT_TRUE(contains(read_text(s.dir + "/" + name + ".svg"), "<svg")) << name;
  }
}


// Two synchronised axes: trials.csv's sync columns get a plot of their own, beside each
// axis' e_rms (columns found by name, the unit's suffix cut off the axis' name).
TEST(Plots, SynchronisedAxesHaveASynchronisationPlot) {
  const Scratch s{make_run(test::scratch_dir("plots-sync"), {})};
  EXPECT_EQ(find(plan_figures(read_run(s.dir)), "synchronisation"), nullptr);  // one axis: none
  write_text(s.dir + "/trials.csv",
             "trial,e_max_um,e_rms_um,lag_trials,held_actuations,saturated,end_stop,e_max_y1_um,e_rms_y1_um,"
             "e_max_y2_um,e_rms_y2_um,e_max_sync_um,e_rms_sync_um\n"
             "1,8,4,0,0,0,0,8,4,7,3,2,1\n2,4,2,0,0,0,0,4,2,3,1,1,0.5\n3,2,1,0,0,0,0,2,1,1,0.5,0.5,0.1\n");
  const Figure* f = find(plan_figures(read_run(s.dir)), "synchronisation");
  ASSERT_NE(f, nullptr);
  EXPECT_TRUE(contains(f->body, "using 1:12 with linespoints ls 2 title 'sync e_max'")) << f->body;
  EXPECT_TRUE(contains(f->body, "using 1:13 "));
  EXPECT_TRUE(contains(f->body, "using 1:9 ") && contains(f->body, "'e_rms y1'")) << f->body;
  EXPECT_TRUE(contains(f->body, "using 1:11 ") && contains(f->body, "'e_rms y2'"));
  EXPECT_TRUE(contains(f->body, "set logscale y"));
}

}  // namespace
}  // namespace iterum::supervisor
