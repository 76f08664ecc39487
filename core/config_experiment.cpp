// experiment: and supervisor: the experiment's frame (task, trials, timing, sample time).
#include "core/config_sections.hpp"

#include <cctype>

namespace iterum::config::sections {
using namespace schema;

const SectionSpec& experiment_spec() {
  static const SectionSpec spec{
      "what is run: the task, how many trials, in which timing mode, at which sample time",
      {
          text("name", std::nullopt, "the experiment's name (results directories, reports)"),
          choice("task", {"track", "identify_ripple", "tune_pid"}, "track",
                 "track a trajectory (chapters 2, 3, 5, 6), identify the ripple (section 2.3) or tune the PID "
                 "(chapter 4)"),
          whole("trials", std::nullopt, "", "trials (or, for repetitive control, periods) to run",
                between(1, 100000)),
          choice("timing", {"lockstep", "realtime"}, std::nullopt,
                 "lockstep: the data sets the pace (bit-identical to inprocess); realtime: the wall clock"),
          number("sample_time_s", std::nullopt, "s", "sample period h of the servo loop", positive()),
          text("output_unit", std::string("um"),
               "unit of the output, the reported errors and plots: um, mm or m for a motion axis; an LTI "
               "plant's own unit (any name of letters and digits, e.g. bar; 1: unnamed), unscaled"),
      }};
  return spec;
}

void read_experiment(Section& top, ExperimentConfig& c) {
  Section s = top.child("experiment");
  c.name = s.text("name");
  const std::string task = s.choice("task");
  c.task = task == "track" ? Task::kTrack : task == "identify_ripple" ? Task::kIdentifyRipple : Task::kTunePid;
  c.trials = s.whole("trials");
  c.timing = s.choice("timing") == "lockstep" ? TimingMode::kLockstep : TimingMode::kRealtime;
  c.sample_time_s = s.number("sample_time_s");
  c.output.unit = s.text("output_unit");
  c.output.scale = output_scale(c.output.unit);
  if (!valid_signal_name(c.output.unit)) {
    s.fail("output_unit", "'" + schema::shown(c.output.unit) + "' is not a unit name (letters, digits, '_'; e.g. um, bar, 1)");
  }
  s.done();
}

bool valid_signal_name(const std::string& n) {
  if (n.empty() || n.size() > 32) return false;
  for (char ch : n) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_') return false;
  }
  return true;
}

const SectionSpec& signals_spec() {
  static const SectionSpec spec{
      "what the output and the input are called in files, plots, reports and the monitor",
      {
          text("output", std::nullopt, "name of the measured output (CSV columns NAME_UNIT)")
              .if_absent("position for a motion axis, output for an LTI plant"),
          text("input", std::nullopt, "name of the plant's input, the controller's command")
              .if_absent("control for a motion axis (its voltage), input for an LTI plant"),
          text("input_unit", std::nullopt, "the input's unit (a label: the plant's input is in its own unit)")
              .if_absent("V for a motion axis, 1 for an LTI plant"),
      }};
  return spec;
}

// After the plant: the defaults depend on what the plant is, and a motion axis' output is
// a position in um, mm or m (it is scaled from metres).
void read_signals(Section& top, ExperimentConfig& c) {
  const bool lti = c.plant.type == PlantType::kLti;
  if (lti) c.output.scale = 1.0;  // an LTI plant's output is in the unit named, unscaled
  if (!lti && c.output.unit != "um" && c.output.unit != "mm" && c.output.unit != "m") {
    Section e = top.child("experiment");
    e.fail("output_unit", "a motion axis' output is a position: um, mm or m, got '" + c.output.unit + "'");
  }
  c.signals.output = lti ? "output" : "position";
  c.signals.input = lti ? "input" : "control";
  c.signals.input_unit = lti ? "1" : "V";
  if (!top.has_child("signals")) return;
  Section s = top.child("signals");
  for (auto [key, field] : {std::pair<const char*, std::string*>{"output", &c.signals.output},
                            {"input", &c.signals.input},
                            {"input_unit", &c.signals.input_unit}}) {
    if (!s.has(key)) continue;
    *field = s.text(key);
    if (!valid_signal_name(*field)) s.fail(key, "'" + schema::shown(*field) + "' is not a name (letters, digits, '_')");
  }
  if (c.signals.output == c.signals.input) s.fail("input", "the input and the output need different names");
  s.done();
}

const SectionSpec& supervisor_spec() {
  static const SectionSpec spec{
      "the learning supervisor",
      {
          number("artificial_delay_s", 0.0, "s", "fault injection: the learner waits this long per update (tests, demos)",
                 non_negative()),
      }};
  return spec;
}

void read_supervisor(Section& top, ExperimentConfig& c) {
  if (!top.has_child("supervisor")) return;
  Section s = top.child("supervisor");
  c.supervisor.artificial_delay_s = s.number("artificial_delay_s");
  s.done();
}

}  // namespace iterum::config::sections
