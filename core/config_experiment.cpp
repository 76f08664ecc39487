// experiment: and supervisor: the experiment's frame (task, trials, timing, sample time).
#include "core/config_sections.hpp"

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
          choice("output_unit", {"um", "mm", "m", "1"}, "um",
                 "unit of the reported errors and plots; 1: an LTI plant's own unit, unscaled"),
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
  c.output.unit = s.choice("output_unit");
  c.output.scale = output_scale(c.output.unit);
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
