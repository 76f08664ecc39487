// learning: the trial-to-trial law (section 3.4's ILC, RBF and RBF-ILC; chapter 5's RC;
// chapter 6's predictive ILC) and the supervisor's guard on its updates. The law-specific
// subsections are read here too.
#include <cmath>

#include "core/config_sections.hpp"

namespace iterum::config::sections {
using namespace schema;

namespace {

const std::string kIlc = "learning.law: p_type_ilc, rbf_ilc";

const SectionSpec& guard_spec() {
  static const SectionSpec spec{
      "an update is never applied when non-finite, learned from a trial whose error grew beyond this, or beyond the "
      "end stops (input_max); the last good update stays",
      {
          number("max_error_growth", LearningGuard{}.max_error_growth, "", "e_RMS of the trial / e_RMS of trial 1",
                 rule("> 1", [](double v) { return v > 1.0; }, "must be above 1")),
      }};
  return spec;
}

const SectionSpec& nominal_model_spec() {
  static const SectionSpec spec{"the model the law is designed on (an LTI model as plant.type: lti takes it)",
                                lti_keys("")};
  return spec;
}

const SectionSpec& predictive_spec() {
  static const PredictiveConfig d{};
  static const SectionSpec spec{
      "chapter 6's predictive ILC (6.20), designed on a nominal model of the plant",
      {
          whole("horizon", std::nullopt, "samples", "h", at_least(1)),
          number("gamma", std::nullopt, "", "input weight", positive()),
          choice("solver", {"dense", "riccati"}, d.riccati ? "riccati" : "dense",
                 "dense: the lifted inverse; riccati: the structured O(N) solve"),
          number("observer_gain", d.observer_gain, "", "> 0: the observer variant (6.21)-(6.23)", non_negative()),
          section("nominal_model", nominal_model_spec(), "the design model").if_absent("the plant's own (exact)"),
      }};
  return spec;
}

const SectionSpec& repetitive_spec() {
  static const SectionSpec spec{
      "chapter 5's RC law (5.3) with the time shift N-bar = T - N of the assumed delay",
      {
          number("gain", std::nullopt, "", "gamma"),
          flag("usual", false, "N-bar = 0: the usual RC of Figure 5.1"),
          number("assumed_delay_s", 0.0, "s", "L-bar of Figure 5.2",
                 also(non_negative(), "shorter than the period"))
              .only_when("learning.repetitive.usual: false"),
          choice("initial_input", {"zero", "reference"}, std::nullopt, "cycle 1's input: zero or the reference itself"),
      }};
  return spec;
}

const SectionSpec& rbf_spec() {
  static const SectionSpec spec{
      "section 3.4's radial basis function network (3.6)",
      {
          whole("centres", std::nullopt, "", "L, spread evenly over [0, T_p]", between(2, 100000)),
          number("spread_s", std::nullopt, "s", "sigma", positive()),
          number("gain", std::nullopt, "", "gamma of (3.6)",
                 rule("in (0, 1)", [](double v) { return v > 0.0 && v < 1.0; },
                      "must lie in (0, 1), as (3.6) requires")),
      }};
  return spec;
}

const SectionSpec& q_filter_spec() {
  static const SectionSpec spec{
      "Q: a Butterworth low-pass run forward and backward over the trial (zero phase, |H|^2)",
      {
          whole("order", std::nullopt, "", "Butterworth order", between(1, 8)),
          number("cutoff_hz", std::nullopt, "Hz", "cutoff (-3 dB of one pass; |H|^2 = 0.5 there)", positive()),
      }};
  return spec;
}

// A section's q_filter: {order, cutoff_hz} below Nyquist (absent: order 0, no Q).
void read_q_filter(Section& r, double sample_time_s, int& order, double& cutoff_hz) {
  if (!r.has_child("q_filter")) {
    r.mark_used("q_filter");
    return;
  }
  Section q = r.child("q_filter");
  order = q.whole("order");
  cutoff_hz = q.number("cutoff_hz");
  if (!(cutoff_hz < 0.5 / sample_time_s)) q.fail("cutoff_hz", "must be below the Nyquist frequency 1/(2 h)");
  q.done();
}

const SectionSpec& filtered_spec() {
  static const SectionSpec spec{
      "the filtered ILC u_{i+1} = Q (u_i + L e_i): L = gamma_p e(t + lead) + gamma_d (e(t + lead) - e(t + lead - 1)), "
      "or gamma_p times a model inverse",
      {
          choice("l_filter", {"gain", "pd", "model_inverse"}, std::nullopt,
                 "gain (P-type) or pd: the gains below; model_inverse: the inverse of the plant's own LTI model, "
                 "Tomizuka's ZPETC for zeros outside the unit circle (target feedforward)")
              .if_absent("gain, or pd when gamma_d is given"),
          number("gamma_p", std::nullopt, "", "L's proportional gain (model_inverse: the inverse's gain, default 1)"),
          number("gamma_d", 0.0, "", "L's derivative gain (PD-type, MATLAB's ILC block); 0: P-type; not with model_inverse"),
          whole("lead", 1, "samples", "L's phase lead; not with model_inverse (its shift is the relative degree)",
                at_least(0)),
          section("q_filter", q_filter_spec(), "the robustness filter Q").if_absent("none (Q = 1)"),
      }};
  return spec;
}

void read_filtered(Section& s, ExperimentConfig& c) {
  auto& l = c.learning;
  l.target = s.choice("target") == "reference" ? LearningTarget::kReference : LearningTarget::kFeedforward;
  Section r = s.child("filtered");
  auto& f = l.filtered;
  const std::string kind = r.has("l_filter") ? r.choice("l_filter") : "gain";
  r.mark_used("l_filter");
  f.model_inverse = kind == "model_inverse";
  if (f.model_inverse) {
    if (c.plant.type != PlantType::kLti || l.target != LearningTarget::kFeedforward || c.controller.feedback) {
      r.fail("l_filter", "the model inverse needs an LTI plant learning its input (target: feedforward, no feedback)");
    }
    if (r.has("gamma_d") || r.has("lead")) r.fail(r.has("lead") ? "lead" : "gamma_d", "not with l_filter: model_inverse");
    r.mark_used("gamma_d");
    r.mark_used("lead");
    f.gamma_p = r.number_as("gamma_p", 1.0, {});
    f.lead = 0;
    f.nominal = c.plant.lti;  // the exact model (a nominal_model key: not yet, see the README)
  } else {
    f.gamma_p = r.number("gamma_p");
    f.gamma_d = r.number("gamma_d");
    f.lead = r.whole("lead");
    if (kind == "gain" && r.has("l_filter") && f.gamma_d != 0.0) r.fail("gamma_d", "l_filter: gain has no derivative term");
    if (kind == "pd" && f.gamma_d == 0.0) r.fail("gamma_d", "l_filter: pd needs gamma_d");
  }
  if (f.gamma_d != 0.0 && f.lead < 1) r.fail("lead", "the derivative term reads e(t + lead - 1): lead must be >= 1");
  read_q_filter(r, c.sample_time_s, f.q_order, f.q_cutoff_hz);
  r.done();
}

const SectionSpec& cross_coupling_spec() {
  static const SectionSpec spec{
      "cross-coupled ILC on two axes: c = Q_c (gamma_p e_skew(t + lead)), e_skew = e1 - e2, added to the first axis' "
      "learned signal and subtracted from the second's, besides each axis' own law",
      {
          number("gamma_p", std::nullopt, "", "L_c's gain on the synchronisation error"),
          whole("lead", 1, "samples", "L_c's phase lead", at_least(0)),
          section("q_filter", q_filter_spec(), "the coupling's robustness filter Q_c").if_absent("none (Q_c = 1)"),
      }};
  return spec;
}

void read_cross_coupling(Section& s, ExperimentConfig& c) {
  if (!s.has_child("cross_coupling")) return;
  Section r = s.child("cross_coupling");
  auto& x = c.learning.cross_coupling;
  x.enabled = true;
  x.gamma_p = r.number("gamma_p");
  x.lead = r.whole("lead");
  read_q_filter(r, c.sample_time_s, x.q_order, x.q_cutoff_hz);
  const auto law = c.learning.law;
  if (law != LearningLaw::kPTypeIlc && law != LearningLaw::kFilteredIlc && law != LearningLaw::kGradientIlc &&
      law != LearningLaw::kNormOptimalIlc) {
    s.fail("cross_coupling", "couples the axes' learned signals: each axis learns with p_type_ilc, filtered_ilc, "
           "gradient_ilc or norm_optimal_ilc");
  }
  r.done();
}

const SectionSpec& gradient_spec() {
  static const SectionSpec spec{
      "gradient ILC u_{i+1} = u_i + beta G^T e_i (G^T by the adjoint model run backwards, O(N))",
      {
          number("beta", std::nullopt, "", "step size; monotonic below 2 / sigma_max(G)^2 (iterum check)", positive()),
          section("nominal_model", nominal_model_spec(), "the model G is taken of (LTI plants only)")
              .if_absent("the plant's own (exact); on a feedback loop's reference, the loop's linear part"),
      }};
  return spec;
}

void read_gradient(Section& s, ExperimentConfig& c) {
  auto& l = c.learning;
  // On an LTI plant's input, or on the reference of a feedback loop (G: the loop's linear part).
  const bool loop = c.plant.type != PlantType::kLti;
  l.target = loop ? LearningTarget::kReference : LearningTarget::kFeedforward;
  if (loop && !c.controller.feedback) {
    s.fail("law", "gradient ILC needs an LTI plant (plant.type: lti) or a feedback loop to learn the reference of");
  }
  Section r = s.child("gradient");
  l.gradient.beta = r.number("beta");
  if (loop && r.has_child("nominal_model")) {
    r.fail("nominal_model", "on a feedback loop G is the loop's own linear part: no nominal model");
  } else if (r.has_child("nominal_model")) {
    Section m = r.child("nominal_model");
    read_lti(m, l.gradient.nominal, c.sample_time_s);
    m.done();
  } else {
    l.gradient.nominal = c.plant.lti;  // the exact model
  }
  r.done();
}

const SectionSpec& norm_optimal_spec() {
  static const NormOptimalIlcConfig d{};
  static const SectionSpec spec{
      "norm-optimal ILC (Amann, Owens, Rogers 1996): u_{i+1} minimises q |e_{i+1}|^2 + r |u_{i+1} - u_i|^2 + "
      "s |u_{i+1}|^2 on the model (a Riccati feedback and a costate pass, O(N))",
      {
          number("q_weight", d.q_weight, "", "q: the weight of the predicted error", positive()),
          number("r_weight", std::nullopt, "", "r: the weight of the input change; monotonic for any r > 0 "
                 "on the exact model (s = 0), smaller learns faster", positive()),
          number("s_weight", d.s_weight, "", "s: the weight of the input; > 0 leaves a biased error", non_negative()),
          section("nominal_model", nominal_model_spec(), "the design model").if_absent("the plant's own (exact)"),
      }};
  return spec;
}

void read_norm_optimal(Section& s, ExperimentConfig& c) {
  auto& l = c.learning;
  // On an LTI plant's input, or on the reference of a feedback loop (the model: a realisation
  // of the loop's linear part, learning/lifted_model.hpp realise_markov).
  const bool loop = c.plant.type != PlantType::kLti;
  l.target = loop ? LearningTarget::kReference : LearningTarget::kFeedforward;
  if (loop && !c.controller.feedback) {
    s.fail("law", "norm-optimal ILC needs an LTI plant (plant.type: lti) or a feedback loop to learn the reference of");
  }
  Section r = s.child("norm_optimal");
  auto& no = l.norm_optimal;
  no.q_weight = r.number("q_weight");
  no.r_weight = r.number("r_weight");
  no.s_weight = r.number("s_weight");
  if (loop && r.has_child("nominal_model")) {
    r.fail("nominal_model", "on a feedback loop the model is the loop's own linear part: no nominal model");
  } else if (r.has_child("nominal_model")) {
    Section m = r.child("nominal_model");
    read_lti(m, no.nominal, c.sample_time_s);
    m.done();
  } else {
    no.nominal = c.plant.lti;  // the exact model
  }
  r.done();
}

const SectionSpec& model_free_spec() {
  static const SectionSpec spec{
      "model-free gradient ILC (Huo et al., IFAC 2019): per iteration a learning trial with a_k, a probe with its mean "
      "a_hat, a probe with a_hat + alpha T e_k (T: time reversal); a_{k+1} = a_k + (beta / alpha) T (y_2 - y_1)",
      {
          number("alpha", std::nullopt, "", "the perturbed probe's scale (signal units per error unit)", positive()),
          number("beta", std::nullopt, "", "step size, as the gradient ILC's beta: monotonic below 2 / sup|G|^2",
                 positive()),
      }};
  return spec;
}

// The probes are trials of the run: experiment.trials counts them, 1 + 3 k for k iterations
// (the last trial a learning one), and each update needs the trial just finished.
void read_model_free(Section& s, ExperimentConfig& c) {
  auto& l = c.learning;
  l.target = s.choice("target") == "reference" ? LearningTarget::kReference : LearningTarget::kFeedforward;
  Section r = s.child("model_free");
  l.model_free.alpha = r.number("alpha");
  l.model_free.beta = r.number("beta");
  if (!std::isfinite(l.model_free.beta / l.model_free.alpha)) r.fail("beta", "beta / alpha must be finite");
  r.done();
  if (c.trials < 4 || (c.trials - 1) % 3 != 0) {
    s.fail("law", "model-free ILC runs three trials per iteration (a learning trial and two probes): "
                  "experiment.trials must be 1 + 3 k with k >= 1 (4, 7, 10, ...), not " + std::to_string(c.trials));
  }
  if (c.timing != TimingMode::kLockstep) {
    s.fail("law", "model-free ILC learns each update from the trial just finished (its probes): it needs "
                  "experiment.timing: lockstep");
  }
}

void read_ilc(Section& s, LearningConfig& l) {
  l.gain = s.number("gain");
  l.shift_steps = s.whole("shift_steps");
  l.target = s.choice("target") == "reference" ? LearningTarget::kReference : LearningTarget::kFeedforward;
}

void read_predictive(Section& s, ExperimentConfig& c) {
  auto& l = c.learning;
  l.target = LearningTarget::kFeedforward;
  if (c.plant.type != PlantType::kLti) s.fail("law", "predictive ILC needs an LTI plant (plant.type: lti)");
  Section r = s.child("predictive");
  auto& pr = l.predictive;
  pr.horizon = r.whole("horizon");
  pr.gamma = r.number("gamma");
  pr.riccati = r.choice("solver") == "riccati";
  pr.observer_gain = r.number("observer_gain");
  if (r.has_child("nominal_model")) {
    Section m = r.child("nominal_model");
    read_lti(m, pr.nominal, c.sample_time_s);
    m.done();
  } else {
    pr.nominal = c.plant.lti;  // the exact model
  }
  r.done();
}

void read_repetitive(Section& s, ExperimentConfig& c) {
  auto& l = c.learning;
  l.target = LearningTarget::kFeedforward;
  Section r = s.child("repetitive");
  l.rc.gain = r.number("gain");
  l.rc.usual = r.boolean("usual");
  if (!l.rc.usual) l.rc.assumed_delay_s = r.number("assumed_delay_s");
  if (!l.rc.usual && l.rc.assumed_delay_s >= c.period_s()) {
    r.fail("assumed_delay_s", "must be shorter than the period (N-bar = T - N >= 0)");
  }
  l.rc.initial_input_is_reference = r.choice("initial_input") == "reference";
  r.done();
  if (c.plant.reset_between_trials) {
    s.fail("law", "repetitive control runs without reset between periods: set plant.reset_between_trials: false");
  }
  if (c.timing != TimingMode::kLockstep) {
    s.fail("law", "(5.3) reads the two previous periods at each boundary: repetitive control needs timing: lockstep");
  }
}

void read_rbf(Section& s, LearningConfig& l) {
  Section r = s.child("rbf");
  l.rbf.centres = r.whole("centres");
  l.rbf.spread_s = r.number("spread_s");
  l.rbf.gain = r.number("gain");
  r.done();
}

// The laws a config can name, each with the reader of its own keys (none: the law has
// no keys of its own, or they are read with the ILC's shared ones). Adding a law: a row here
// (and its LearningLaw in supervisor/laws/ with its registry line).
struct LawSection {
  const char* name;
  LearningLaw law;
  void (*read)(Section& learning, ExperimentConfig& c);
};
const LawSection kLawSections[] = {
    {"none", LearningLaw::kNone, nullptr},
    {"p_type_ilc", LearningLaw::kPTypeIlc, [](Section& s, ExperimentConfig& c) { read_ilc(s, c.learning); }},
    {"rbf", LearningLaw::kRbf, [](Section& s, ExperimentConfig& c) { read_rbf(s, c.learning); }},
    {"rbf_ilc", LearningLaw::kRbfIlc,
     [](Section& s, ExperimentConfig& c) {
       read_ilc(s, c.learning);
       read_rbf(s, c.learning);
     }},
    {"repetitive_control", LearningLaw::kRepetitiveControl, read_repetitive},
    {"predictive_ilc", LearningLaw::kPredictiveIlc, read_predictive},
    {"filtered_ilc", LearningLaw::kFilteredIlc, read_filtered},
    {"gradient_ilc", LearningLaw::kGradientIlc, read_gradient},
    {"norm_optimal_ilc", LearningLaw::kNormOptimalIlc, read_norm_optimal},
    {"model_free_ilc", LearningLaw::kModelFreeIlc, read_model_free},
};

std::vector<std::string> law_names() {
  std::vector<std::string> names;
  for (const auto& l : kLawSections) names.emplace_back(l.name);
  return names;
}

}  // namespace

const SectionSpec& learning_spec() {
  static const SectionSpec spec{
      "the trial-to-trial learning law",
      {
          section("guard", guard_spec(), "the supervisor's guard on learning"),
          choice("law", law_names(), std::nullopt,
                 "section 3.4's ILC-only (3.8), RBF-only, RBF-ILC (3.9); chapter 5's RC; chapter 6's predictive ILC; "
                 "the filtered ILC Q (u + L e); the gradient ILC u + beta G^T e; the norm-optimal ILC; the model-free gradient ILC (probe trials); task tune_pid learns with p_type_ilc or repetitive_control"),
          choice("accept", {"monotonic", "asymptotic"}, "monotonic",
                 "which convergence a run needs (iterum check's verdict): asymptotic also runs a law whose error "
                 "may grow first, when the predicted growth over the run stays within guard.max_error_growth"),
          number("gain", std::nullopt, "", "ILC gain K of (3.8)").only_when(kIlc),
          whole("shift_steps", 1, "samples", "the ILC's time shift", at_least(0)).only_when(kIlc),
          choice("target", {"reference", "feedforward"}, "reference",
                 "what the ILC adjusts: the reference (chapters 3, 4) or the input (5, 6)")
              .only_when(kIlc + ", filtered_ilc, model_free_ilc"),
          section("predictive", predictive_spec(), "the predictive ILC")
              .if_absent("required with law: predictive_ilc")
              .only_when("learning.law: predictive_ilc"),
          section("repetitive", repetitive_spec(), "the repetitive controller")
              .if_absent("required with law: repetitive_control")
              .only_when("learning.law: repetitive_control"),
          section("rbf", rbf_spec(), "the RBF network")
              .if_absent("required with law: rbf, rbf_ilc")
              .only_when("learning.law: rbf, rbf_ilc"),
          section("filtered", filtered_spec(), "the filtered ILC")
              .if_absent("required with law: filtered_ilc")
              .only_when("learning.law: filtered_ilc"),
          section("gradient", gradient_spec(), "the gradient ILC")
              .if_absent("required with law: gradient_ilc")
              .only_when("learning.law: gradient_ilc"),
          section("norm_optimal", norm_optimal_spec(), "the norm-optimal ILC")
              .if_absent("required with law: norm_optimal_ilc")
              .only_when("learning.law: norm_optimal_ilc"),
          section("model_free", model_free_spec(), "the model-free gradient ILC")
              .if_absent("required with law: model_free_ilc")
              .only_when("learning.law: model_free_ilc"),
          section("cross_coupling", cross_coupling_spec(), "two axes' synchronisation learned (cross-coupled ILC)")
              .if_absent("none: each axis learns on its own"),
      }};
  return spec;
}

void read_learning(Section& top, ExperimentConfig& c) {
  Section s = top.child("learning");
  if (s.has_child("guard")) {
    Section g = s.child("guard");
    c.learning.guard.max_error_growth = g.number("max_error_growth");
    g.done();
  } else {
    s.mark_used("guard");
  }
  const std::string law = s.choice("law");
  auto& l = c.learning;
  l.accept_asymptotic = s.choice("accept") == "asymptotic";
  for (const auto& entry : kLawSections) {
    if (law != entry.name) continue;
    l.law = entry.law;
    if (entry.read) entry.read(s, c);
  }
  read_cross_coupling(s, c);
  // Phase 1's learner: chapter 4's P-type ILC (on the reference or the input), or chapter 5's
  // RC (tuning a PID on the delay plant); the fit reads whatever part of the control it learned.
  if (c.task == Task::kTunePid && l.law != LearningLaw::kPTypeIlc && l.law != LearningLaw::kRepetitiveControl) {
    s.fail("law", "task tune_pid needs p_type_ilc (chapter 4's phase 1) or repetitive_control as its learner");
  }
  s.done();
}

}  // namespace iterum::config::sections
