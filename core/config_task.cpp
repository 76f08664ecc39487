// The tasks' own sections: tuning: (chapter 4's PID auto-tuning) and identification:
// (section 2.3's ripple identification).
#include "core/config_sections.hpp"

namespace iterum::config::sections {
using namespace schema;

const SectionSpec& tuning_spec() {
  static const SectionSpec spec{
      "chapter 4's procedure: ILC trials, the fit, then three validation trials (required with task: tune_pid)",
      {
          whole("ilc_trials", std::nullopt, "", "phase 1's ILC trials",
                documented(">= 1; experiment.trials = ilc_trials + 3")),
          numbers("steps_m", "(at least one)", "m", "set-points of the validation's step sequence",
                  documented("within the plant's travel")),
          number("step_hold_s", std::nullopt, "s", "how long each set-point is held", positive()),
          numbers("fit_window_s", "[from, to]", "s", "a fit window (not the thesis')",
                  documented("0 <= from < to <= the trial's period"))
              .if_absent("the whole cycle"),
          choice("equivalent", {"linear", "both"}, "linear",
                 "what phase 2 fits: the PID of (4.4) (linear), or also the nonlinear equivalent PID + f_c sign(v_d) + "
                 "ripple harmonics at the plant's ripple pitch (both, not the thesis'), validated alone in a fourth "
                 "trial (experiment.trials = ilc_trials + 4)"),
          whole("ripple_harmonics", 1, "", "the nonlinear equivalent's spatial ripple harmonics J", between(0, 8))
              .only_when("tuning.equivalent: both"),
      }};
  return spec;
}

void read_tuning(Section& top, ExperimentConfig& c) {
  if (!top.has_child("tuning") && c.task != Task::kTunePid) return;
  Section s = top.child("tuning");
  auto& t = c.tuning;
  t.ilc_trials = s.whole("ilc_trials");
  t.nonlinear_equivalent = s.choice("equivalent") == "both";
  if (t.nonlinear_equivalent) {
    t.ripple_harmonics = s.whole("ripple_harmonics");
    if (c.plant.type == PlantType::kLpm) {
      t.ripple_period_m = c.plant.lpm.ripple_period_m;
    } else if (c.plant.type == PlantType::kPmlm && c.plant.pmlm.ripple_harmonics > 0) {
      t.ripple_period_m = c.plant.pmlm.ripple[0].period_m;
    } else if (t.ripple_harmonics > 0) {
      s.fail("ripple_harmonics", "the nonlinear equivalent's ripple terms need a plant with a ripple pitch (lpm, or a "
                                 "pmlm with plant.ripple); 0 fits the Coulomb term alone");
    }
  }
  if (t.ilc_trials < 1 || t.ilc_trials != c.trials - t.validation_trials()) {  // no overflow
    s.fail("ilc_trials", t.nonlinear_equivalent
                             ? "experiment.trials must be ilc_trials + 4 (the tuned PID alone, PID1 and the tuned PID "
                               "on the step sequence, then the nonlinear equivalent alone)"
                             : "experiment.trials must be ilc_trials + 3 (the tuned PID alone, then PID1 and the tuned "
                               "PID on the step sequence)");
  }
  const YAML::Node steps = s.node_of("steps_m");
  t.steps_m = s.numbers("steps_m", steps.IsSequence() ? steps.size() : 0);
  if (t.steps_m.empty()) s.fail("steps_m", "expected a list of set-points");
  for (double v : t.steps_m) {
    if (v < 0 || v > c.plant.travel_m) s.fail("steps_m", "a set-point leaves the plant's travel");
  }
  t.step_hold_s = s.number("step_hold_s");
  if (s.has("fit_window_s")) {
    const auto w = s.numbers("fit_window_s", 2);
    if (!(w[0] >= 0 && w[1] > w[0] && w[1] <= c.period_s())) s.fail("fit_window_s", "expected [from, to] within the trial");
    t.fit_from_s = w[0];
    t.fit_to_s = w[1];
  }
  s.done();
}

const SectionSpec& identification_spec() {
  static const IdentificationConfig d{};
  static const SectionSpec spec{
      "section 2.3: the spectrum of the control signal against position (task: identify_ripple, which needs a "
      "constant_velocity trajectory)",
      {
          number("spacing_m", d.spacing_m, "m", "uniform position grid the control signal is put on",
                 rule("> 0", [](double v) { return v > 0.0; }, "must be positive")),
          number("settle_s", d.settle_s, "s", "start-up transient left out of the analysis",
                 also(non_negative(), "below the trial's period")),
          whole("peaks", d.peaks, "", "dominant frequency and the next ones reported", between(1, 20)),
          whole("zero_pad_factor", d.zero_pad_factor, "", "zero padding of the FFT", between(1, 64)),
      }};
  return spec;
}

void read_identification(Section& top, ExperimentConfig& c) {
  if (!top.has_child("identification") && c.task != Task::kIdentifyRipple) return;
  Section s = top.child("identification");
  auto& id = c.identification;
  id.spacing_m = s.number("spacing_m");
  id.settle_s = s.number("settle_s");
  if (id.settle_s >= c.period_s()) s.fail("settle_s", "leaves nothing of the trial to analyse");
  id.peaks = s.whole("peaks");
  id.zero_pad_factor = s.whole("zero_pad_factor");
  if (c.task == Task::kIdentifyRipple && c.trajectory.type != TrajectoryType::kConstantVelocity) {
    s.fail_missing("spacing_m", "identify_ripple needs a constant_velocity trajectory (section 2.3)");
  }
  s.done();
}

}  // namespace iterum::config::sections
