// controller: the feedback law (PID, PD when ki = 0) and its feedforward: the fixed inverse
// model of section 3.4 or chapter 2's adaptive ripple feedforward (2.18).
#include "core/config_sections.hpp"

namespace iterum::config::sections {
using namespace schema;

namespace {

const std::string kAdaptive = "controller.feedforward.type: adaptive_ripple";
const std::string kInverse = "controller.feedforward.type: inverse_model";

const SectionSpec& filter_spec() {
  static const SectionSpec spec{"H_f(s) = w0 / (s^2 + c1 s + w0), the state-variable filter of (2.21)-(2.23)",
                                {
                                    number("w0_per_s2", std::nullopt, "1/s^2", "w0", positive()),
                                    number("c1_per_s", std::nullopt, "1/s", "c1", positive()),
                                }};
  return spec;
}

const SectionSpec& feedforward_spec() {
  static const learning::AdaptiveRippleFeedforwardConfig adaptive{};
  static const std::string one = "give exactly one of ripple_frequency_per_mm and ripple_frequency_from";
  static const SectionSpec spec{
      "feedforward added to the feedback's control signal",
      {
          choice("type", {"none", "inverse_model", "adaptive_ripple"}, std::nullopt,
                 "inverse_model: the fixed inverse of (2.10) (section 3.4); adaptive_ripple: (2.18) from online RLS "
                 "estimates (chapter 2)"),
          number("a_per_s", std::nullopt, "1/s", "a of the model (2.10)").only_when(kInverse),
          number("b_m_per_V_s2", std::nullopt, "m/(V s^2)", "b of the model (2.10)",
                 rule("!= 0", [](double v) { return v != 0.0; }, "must not be zero"))
              .only_when(kInverse),
          number("ripple_frequency_per_mm", std::nullopt, "1/mm", "the ripple's spatial frequency", positive())
              .if_absent(one)
              .only_when(kAdaptive),
          text("ripple_frequency_from", std::nullopt,
               "an identification.json (relative to the config's folder) whose dominant_frequency_per_mm is used")
              .if_absent(one)
              .only_when(kAdaptive),
          section("filter", filter_spec(), "the RLS regressor's filter (default: the library's)").only_when(kAdaptive),
          numbers("initial_estimate", "[a b A1 A2]", "", "theta(0) of the RLS")
              .if_absent("[0, 1, 0, 0]")
              .only_when(kAdaptive),
          number("initial_covariance", std::nullopt, "", "P(0) = this times I", positive()).only_when(kAdaptive),
          number("min_gain_estimate", adaptive.min_gain_estimate_m_per_V_s2, "m/(V s^2)",
                 "b-hat below this (or non-finite) is not used: the last good one is",
                 rule("> 0", [](double v) { return v > 0.0; }, "must be positive: b-hat divides (2.18)"))
              .only_when(kAdaptive),
          whole("publish_every", ControllerConfig{}.publish_estimates_every, "samples",
                "samples between ParameterEstimates on DDS", at_least(1))
              .only_when(kAdaptive),
      }};
  return spec;
}

void read_adaptive(Section& f, ExperimentConfig& c) {
  auto& ctl = c.controller;
  ctl.feedforward = FeedforwardType::kAdaptiveRipple;
  auto& a = ctl.adaptive;
  a.sample_time_s = c.sample_time_s;
  if (f.has("ripple_frequency_per_mm") == f.has("ripple_frequency_from")) {
    f.fail_missing("ripple_frequency_per_mm", "give exactly one of ripple_frequency_per_mm and ripple_frequency_from");
  }
  if (f.has("ripple_frequency_per_mm")) {
    a.ripple_spatial_frequency_per_m = learning::spatial_frequency_per_m_from_per_mm(f.number("ripple_frequency_per_mm"));
    f.mark_used("ripple_frequency_from");
  } else {
    ctl.ripple_frequency_from = f.text("ripple_frequency_from");  // read by resolve_files
    f.mark_used("ripple_frequency_per_mm");
  }
  if (f.has_child("filter")) {
    Section h = f.child("filter");
    a.filter.w0_per_s2 = h.number("w0_per_s2");
    a.filter.c1_per_s = h.number("c1_per_s");
    h.done();
  }
  if (f.has("initial_estimate")) {
    const auto v = f.numbers("initial_estimate", 4);
    a.initial_estimate << v[0], v[1], v[2], v[3];
  }
  a.initial_covariance = f.number("initial_covariance") * Eigen::Matrix4d::Identity();
  a.min_gain_estimate_m_per_V_s2 = f.number("min_gain_estimate");
  if (a.initial_estimate(1) < a.min_gain_estimate_m_per_V_s2) {
    f.fail("initial_estimate", "b-hat(0) is below min_gain_estimate");
  }
  ctl.publish_estimates_every = f.whole("publish_every");
}

}  // namespace

const SectionSpec& controller_spec() {
  static const SectionSpec spec{
      "the feedback controller",
      {
          choice("type", {"pid", "none"}, std::nullopt,
                 "pid: PID feedback (PD when ki = 0); none: no feedback law (RC and predictive ILC act on the open "
                 "loop)"),
          number("kp_V_per_um", std::nullopt, "V/um", "proportional gain, per um of error",
                 rule(">= 0", [](double v) { return v >= 0.0; }, "must be >= 0"))
              .only_when("controller.type: pid"),
          number("ki_V_per_um_s", 0.0, "V/(um s)", "integral gain", non_negative()).only_when("controller.type: pid"),
          number("kd_V_s_per_um", 0.0, "V s/um", "derivative gain", non_negative()).only_when("controller.type: pid"),
          section("feedforward", feedforward_spec(), "feedforward (default: none)"),
      }};
  return spec;
}

void read_controller(Section& top, ExperimentConfig& c) {
  Section s = top.child("controller");
  auto& ctl = c.controller;
  ctl.feedback = s.choice("type") == "pid";
  if (ctl.feedback) {
    ctl.gains.kp_V_per_um = s.number("kp_V_per_um");  // required; ki and kd default to 0
    ctl.gains.ki_V_per_um_s = s.number("ki_V_per_um_s");
    ctl.gains.kd_V_s_per_um = s.number("kd_V_s_per_um");
  }
  if (s.has_child("feedforward")) {
    Section f = s.child("feedforward");
    const std::string type = f.choice("type");
    if (type == "inverse_model") {
      ctl.feedforward = FeedforwardType::kInverseModel;
      ctl.feedforward_model.a_per_s = f.number("a_per_s");
      ctl.feedforward_model.b_m_per_V_s2 = f.number("b_m_per_V_s2");
    } else if (type == "adaptive_ripple") {
      read_adaptive(f, c);
    }
    f.done();
  }
  s.done();
}

}  // namespace iterum::config::sections
