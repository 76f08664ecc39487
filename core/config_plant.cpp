// plant: the PMLM (2.10), the LPM (4.14) or an LTI model of chapters 5-6, its limits, noise
// and disturbances.
#include <cmath>

#include "core/config_sections.hpp"

namespace iterum::config::sections {
using namespace schema;

namespace {

const std::string kMotors = "plant.type: pmlm, lpm";

const SectionSpec& friction_spec() {
  static const SectionSpec spec{"friction (3.55)",
                                {
                                    number("coulomb_N", 0.0, "N", "Coulomb friction", non_negative()),
                                    number("viscous_N_s_per_m", 0.0, "N s/m", "viscous friction", non_negative()),
                                }};
  return spec;
}

// A ripple harmonic: amplitude and either its period or its spatial frequency per mm (the
// thesis quotes 0.0143 /mm, i.e. a 69.93 mm period). The LPM's one ripple has no phase.
const SectionSpec& harmonic_spec() {
  static const SectionSpec spec{
      "a force-ripple harmonic A sin(2 pi x / period + phase)",
      {
          number("amplitude_N", std::nullopt, "N", "amplitude A"),
          number("period_m", std::nullopt, "m", "spatial period (or spatial_frequency_per_mm; the LPM: period_m)",
                 positive())
              .if_absent("give exactly one of period_m and spatial_frequency_per_mm"),
          number("spatial_frequency_per_mm", std::nullopt, "1/mm", "spatial frequency, instead of period_m",
                 positive())
              .if_absent("give exactly one of period_m and spatial_frequency_per_mm")
              .only_when("plant.type: pmlm"),
          number("phase_rad", 0.0, "rad", "phase").only_when("plant.type: pmlm"),
      }};
  return spec;
}

const SectionSpec& limits_spec() {
  static const SectionSpec spec{
      "physical limits the plant enforces, counted per trial (safety)",
      {
          number("input_max", 1e300, "V (motors)", "input saturation |u| (no limit unless given)", positive()),
          number("force_N", 1e300, "N", "the drive's force limit (no limit unless given; not for an LTI plant)",
                 positive()),
          numbers("end_stops_m", "[low, high]", "m", "positions where the axis hits its stops (not for an LTI plant)")
              .if_absent("no end stops"),
      }};
  return spec;
}

// The flexible drive (plant/two_inertia_plant.hpp): two masses, a spring and dampers, in SI.
const SectionSpec& two_inertia_spec() {
  static const plant::TwoInertiaParameters d{};
  static const SectionSpec spec{
      "m_m x_m'' = k_u u - b_m x_m' - k (x_m - x_l) - c (x_m' - x_l'), m_l x_l'' = -b_l x_l' + k (x_m - x_l) + "
      "c (x_m' - x_l'); the load position x_l is measured",
      {
          number("motor_mass_kg", std::nullopt, "kg", "m_m, the motor side (kg m^2 for a rotary drive)", positive()),
          number("load_mass_kg", std::nullopt, "kg", "m_l, the load side", positive()),
          number("stiffness_N_per_m", std::nullopt, "N/m", "k, the belt or coupling", positive()),
          number("coupling_damping_N_s_per_m", d.coupling_damping_N_s_per_m, "N s/m", "c, across the spring",
                 non_negative()),
          number("motor_damping_N_s_per_m", d.motor_damping_N_s_per_m, "N s/m", "b_m, viscous on the motor side",
                 non_negative()),
          number("load_damping_N_s_per_m", d.load_damping_N_s_per_m, "N s/m", "b_l, viscous on the load side",
                 non_negative()),
          number("force_gain_N_per_V", std::nullopt, "N/V", "k_u, amplifier gain times force constant", positive()),
      }};
  return spec;
}

const SectionSpec& motor_initial_state_spec() {
  static const SectionSpec spec{"the axis at every reset (pmlm, lpm; two_inertia: both masses, the spring relaxed)",
                                {
                                    number("position_m", 0.0, "m", "initial position"),
                                    number("velocity_m_s", 0.0, "m/s", "initial velocity"),
                                }};
  return spec;
}

const SectionSpec& disturbance_spec() {
  static const SectionSpec spec{"a sinusoidal disturbance amplitude sin(frequency_rad_s t), t since the last reset",
                                {
                                    number("amplitude", std::nullopt, "output or input unit", "amplitude"),
                                    number("frequency_rad_s", std::nullopt, "rad/s", "angular frequency"),
                                }};
  return spec;
}

const SectionSpec& initial_state_error_spec() {
  static const SectionSpec spec{
      "Gaussian error of the initial state at every reset, seeded",
      {
          number("std_dev", 0.0, "m (motors) or state unit", "spread on the position (motors) or on every state (LTI)",
                 non_negative()),
          whole("seed", 1, "", "random seed", at_least(0)),
      }};
  return spec;
}

const SectionSpec& measurement_noise_spec() {
  static const SectionSpec spec{
      "noise and quantisation of the measured output, seeded",
      {
          number("std_dev_m", 0.0, "m (or output unit)", "Gaussian noise's standard deviation", non_negative()),
          number("resolution_m", 0.0, "m (or output unit)", "quantisation step (0: none)", non_negative()),
          whole("seed", 1, "", "random seed", at_least(0)),
      }};
  return spec;
}

const SectionSpec& poles_spec() {
  static const SectionSpec spec{
      "gain / prod(s - p)",
      {
          number("gain", std::nullopt, "", "the numerator"),
          numbers("list", "", "rad/s", "the poles; a complex pair as [real, imag] (one member of the pair)")
              .typed("list of numbers or [real, imag] pairs"),
      }};
  return spec;
}

const SectionSpec& transfer_function_spec() {
  static const SectionSpec spec{"numerator(s) / denominator(s)",
                                {
                                    numbers("numerator", "", "", "coefficients, highest power first"),
                                    numbers("denominator", "", "", "coefficients, highest power first"),
                                }};
  return spec;
}

const SectionSpec& state_space_spec() {
  static const SectionSpec spec{"x' = A x + B u, y = C x + D u",
                                {
                                    numbers("A", "", "", "square matrix, a list of rows").typed("list of lists"),
                                    numbers("B", "(one per state)", "", "input vector"),
                                    numbers("C", "(one per state)", "", "output vector"),
                                    number("D", 0.0, "", "feedthrough"),
                                }};
  return spec;
}

plant::RippleHarmonic read_harmonic(Section& r) {
  plant::RippleHarmonic h;
  h.amplitude_N = r.number("amplitude_N");
  if (r.has("period_m") == r.has("spatial_frequency_per_mm")) {
    r.fail_missing("period_m", "give exactly one of period_m and spatial_frequency_per_mm");
  }
  h.period_m = r.has("period_m") ? r.number("period_m") : 1e-3 / r.number("spatial_frequency_per_mm");
  r.mark_used("period_m");
  r.mark_used("spatial_frequency_per_mm");
  h.phase_rad = r.number("phase_rad");
  return h;
}

// The ripple is a list of harmonics: [{amplitude_N, period_m, phase_rad}, ...], or one.
void read_pmlm_ripple(Section& s, plant::PmlmParameters& p) {
  if (!s.has("ripple")) return;
  const YAML::Node list = s.node_of("ripple");
  if (list.IsMap()) {
    Section r = s.entry("ripple", list, "");
    p.ripple[0] = read_harmonic(r);
    p.ripple_harmonics = 1;
    r.done();
  } else if (list.IsSequence()) {
    if (list.size() > plant::PmlmParameters::kMaxRippleHarmonics) {
      s.fail("ripple", "at most " + std::to_string(plant::PmlmParameters::kMaxRippleHarmonics) +
                           " harmonics are supported");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      Section r = s.entry("ripple", list[i], "[" + std::to_string(i) + "]");
      if (!list[i].IsMap()) r.fail_at(list[i], "", "expected {amplitude_N, period_m}");
      p.ripple[i] = read_harmonic(r);
      r.done();
    }
    p.ripple_harmonics = list.size();
  } else {
    s.fail("ripple", "expected a harmonic {amplitude_N, period_m} or a list of them");
  }
}

void read_friction(Section& s, double& coulomb_N, double& viscous_N_s_per_m) {
  if (!s.has_child("friction")) return;
  Section f = s.child("friction");
  coulomb_N = f.number("coulomb_N");
  viscous_N_s_per_m = f.number("viscous_N_s_per_m");
  f.done();
}

// (4.14): M x'' = -c x' + k_u u - f_fric(x') - f_ripple(x), Table 4.1's stage
void read_lpm(Section& s, PlantConfig& plant) {
  auto& q = plant.lpm;
  q.mass_kg = s.number("mass_kg");
  q.damping_N_s_per_m = s.number("damping_N_s_per_m");
  q.force_gain_N_per_V = s.number("force_gain_N_per_V");
  q.travel_m = s.number("travel_m");
  plant.travel_m = q.travel_m;
  read_friction(s, q.coulomb_friction_N, q.viscous_friction_N_s_per_m);
  if (s.has_child("ripple")) {
    Section r = s.child("ripple");
    q.ripple_amplitude_N = r.number("amplitude_N");
    q.ripple_period_m = r.number("period_m");
    r.done();
  } else {
    q.ripple_amplitude_N = 0.0;
  }
}

void read_two_inertia(Section& s, PlantConfig& plant) {
  Section t = s.child("two_inertia");
  auto& q = plant.two_inertia;
  q.motor_mass_kg = t.number("motor_mass_kg");
  q.load_mass_kg = t.number("load_mass_kg");
  q.stiffness_N_per_m = t.number("stiffness_N_per_m");
  q.coupling_damping_N_s_per_m = t.number("coupling_damping_N_s_per_m");
  q.motor_damping_N_s_per_m = t.number("motor_damping_N_s_per_m");
  q.load_damping_N_s_per_m = t.number("load_damping_N_s_per_m");
  q.force_gain_N_per_V = t.number("force_gain_N_per_V");
  t.done();
  plant.travel_m = s.number("travel_m");
}

void read_pmlm(Section& s, PlantConfig& plant) {
  auto& p = plant.pmlm;
  p.force_constant_N_per_A = s.number("force_constant_N_per_A");
  p.resistance_ohm = s.number("resistance_ohm");
  p.back_emf_V_s_per_m = s.number("back_emf_V_s_per_m");
  p.mass_kg = s.number("mass_kg");
  p.electrical_dynamics = s.boolean("electrical_dynamics");
  p.inductance_H = p.electrical_dynamics ? s.number_as("inductance_H", std::nullopt, positive())
                                         : s.number("inductance_H");
  plant.travel_m = s.number("travel_m");
  read_friction(s, p.coulomb_friction_N, p.viscous_friction_N_s_per_m);
  s.mark_used("ripple");  // validated per harmonic after the section
}

void read_limits(Section& s, PlantConfig& plant) {
  if (!s.has_child("limits")) {
    s.mark_used("limits");
    return;
  }
  Section l = s.child("limits");
  auto& lim = plant.limits;
  lim.input_max = l.number("input_max");
  lim.force_N = l.number("force_N");
  if (l.has("force_N") && plant.type == PlantType::kLti) l.fail("force_N", "an LTI plant has no drive force");
  if (l.has("end_stops_m")) {
    if (plant.type == PlantType::kLti) l.fail("end_stops_m", "an LTI plant has no travel");
    const auto e = l.numbers("end_stops_m", 2);
    if (!(e[0] < e[1])) l.fail("end_stops_m", "expected [low, high] with low < high");
    lim.end_stops = true;
    lim.end_stop_low_m = e[0];
    lim.end_stop_high_m = e[1];
  } else {
    l.mark_used("end_stops_m");
  }
  l.done();
  plant.pmlm.max_force_N = lim.force_N;
  plant.two_inertia.max_force_N = lim.force_N;
  if (lim.force_N < 1e300) {
    plant.lpm.limit_output_force = true;
    plant.lpm.max_output_force_N = lim.force_N;
  }
}

// What every plant may have: initial state (motors), disturbances, noise, reset.
void read_common(Section& s, PlantConfig& plant) {
  if (plant.type != PlantType::kLti && s.has_child("initial_state")) {
    Section i = s.child("initial_state");
    plant.initial_state.position_m = i.number("position_m");
    plant.initial_state.velocity_m_s = i.number("velocity_m_s");
    i.done();
  }
  auto disturbance = [&s](const std::string& key, Disturbance& d) {
    if (!s.has_child(key)) return;
    Section x = s.child(key);  // amplitude sin(frequency_rad_s t)
    d.amplitude = x.number("amplitude");
    d.frequency_rad_s = x.number("frequency_rad_s");
    x.done();
  };
  disturbance("output_disturbance", plant.output_disturbance);
  disturbance("input_disturbance", plant.input_disturbance);
  if (s.has_child("initial_state_error")) {
    Section e = s.child("initial_state_error");
    plant.initial_state_error.std_dev_m = e.number("std_dev");
    plant.initial_state_error.seed = static_cast<std::uint64_t>(e.integer("seed"));
    e.done();
  }
  plant.reset_between_trials = s.boolean("reset_between_trials");
  if (s.has_child("measurement_noise")) {
    Section n = s.child("measurement_noise");
    plant.noise.std_dev_m = n.number("std_dev_m");
    plant.noise.resolution_m = n.number("resolution_m");
    plant.noise.seed = static_cast<std::uint64_t>(n.integer("seed"));
    n.done();
  }
}

}  // namespace

std::vector<Key> lti_keys(const std::string& when) {
  const std::string one = "give exactly one of transfer_function, state_space and poles";
  return {
      section("transfer_function", transfer_function_spec(), "the model as a transfer function")
          .if_absent(one)
          .only_when(when),
      section("state_space", state_space_spec(), "the model in state space").if_absent(one).only_when(when),
      section("poles", poles_spec(), "the model as gain and poles").if_absent(one).only_when(when),
      number("input_delay_s", 0.0, "s", "input delay (chapter 5)", non_negative()).only_when(when),
      numbers("initial_state", "(one per state)", "", "x0 at every reset").if_absent("zero").only_when(when),
  };
}

const SectionSpec& external_model_spec() {
  static const SectionSpec spec = [] {
    SectionSpec s{"an LTI model of the external plant (its own units)", {}};
    for (auto& k : lti_keys("")) {
      if (k.name != "initial_state") s.keys.push_back(std::move(k));
    }
    return s;
  }();
  return spec;
}

const SectionSpec& plant_spec() {
  static const SectionSpec spec = [] {
    SectionSpec s{
        "the plant the nodes simulate",
        {
            choice("type", {"pmlm", "lti", "lpm", "two_inertia", "external"}, std::nullopt,
                   "pmlm: permanent-magnet linear motor (2.10); lpm: linear piezoelectric motor (4.14); lti: a "
                   "transfer function or state space (chapters 5-6); two_inertia: a flexible (two-mass) drive, "
                   "load position measured; external: a drive node of its own is the plant (docs/PLANT-PROTOCOL.md)"),
            number("join_timeout_s", 60.0, "s", "how long iterum run waits for the external drive node", positive())
                .only_when("plant.type: external"),
            section("model", external_model_spec(),
                    "the external plant's model, for iterum check and the model-based laws (an LTI model)")
                .if_absent("none: only laws that need no model (p_type_ilc, filtered_ilc with a gain or PD L, "
                           "model_free_ilc, repetitive_control)")
                .only_when("plant.type: external"),
            number("force_constant_N_per_A", std::nullopt, "N/A", "K_f", positive()).only_when("plant.type: pmlm"),
            number("resistance_ohm", std::nullopt, "ohm", "R", positive()).only_when("plant.type: pmlm"),
            number("back_emf_V_s_per_m", 0.0, "V s/m", "K_e", non_negative()).only_when("plant.type: pmlm"),
            number("mass_kg", std::nullopt, "kg", "moving mass M", positive()).only_when(kMotors),
            flag("electrical_dynamics", false, "model the winding's L di/dt (false: the reduced model (2.10))")
                .only_when("plant.type: pmlm"),
            number("inductance_H", 0.0, "H", "L; required and > 0 with electrical_dynamics: true", non_negative())
                .only_when("plant.type: pmlm"),
            number("damping_N_s_per_m", 0.0, "N s/m", "damping c", non_negative()).only_when("plant.type: lpm"),
            number("force_gain_N_per_V", std::nullopt, "N/V", "force gain k_u", positive()).only_when("plant.type: lpm"),
            number("travel_m", std::nullopt, "m", "usable length of travel (lti: optional, no travel unless given)",
                   positive()),
            section("friction", friction_spec(), "friction (motors)").only_when(kMotors),
            section("two_inertia", two_inertia_spec(), "the flexible drive's parameters")
                .if_absent("required with type: two_inertia")
                .only_when("plant.type: two_inertia"),
            entries("ripple", harmonic_spec(),
                    "force ripple: pmlm a harmonic or a list of them (at most " +
                        std::to_string(plant::PmlmParameters::kMaxRippleHarmonics) + "); lpm one {amplitude_N, period_m}")
                .if_absent("no ripple")
                .typed("section or list of sections")
                .only_when(kMotors),
        }};
    for (auto& k : lti_keys("plant.type: lti")) {
      if (k.name != "initial_state") s.keys.push_back(std::move(k));
    }
    s.keys.push_back(whole("substeps", 1, "", "RK4 steps per sample period", between(1, 1000)));
    s.keys.push_back(section("limits", limits_spec(), "physical limits"));
    s.keys.push_back(section("initial_state", motor_initial_state_spec(), "the state at every reset")
                         .typed("section (pmlm, lpm) or list of numbers, one per state (lti; default zero)"));
    s.keys.push_back(section("output_disturbance", disturbance_spec(), "added to the measured output"));
    s.keys.push_back(section("input_disturbance", disturbance_spec(), "added to the input the plant receives"));
    s.keys.push_back(section("initial_state_error", initial_state_error_spec(), "initial-state error"));
    s.keys.push_back(flag("reset_between_trials", true, "reset the plant at each trial (false: repetitive control)"));
    s.keys.push_back(section("measurement_noise", measurement_noise_spec(), "measurement noise"));
    return s;
  }();
  return spec;
}

void read_lti(Section& s, LtiConfig& lti, double sample_time_s) {
  const bool tf = s.has_child("transfer_function"), ss = s.has_child("state_space"), pz = s.has_child("poles");
  if (tf + ss + pz != 1) s.fail_missing("transfer_function", "give exactly one of transfer_function, state_space and poles");
  auto list = [](Section& sec, const std::string& key) {
    const YAML::Node n = sec.node_of(key);
    if (!n.IsSequence() || n.size() == 0) sec.fail(key, "expected a list of numbers");
    return sec.numbers(key, n.size());
  };
  if (pz) {
    // poles: {gain, list}: gain / prod(s - p); a complex pair as [real, imag] (one member)
    Section t = s.child("poles");
    const double gain = t.number("gain");
    const YAML::Node list = t.node_of("list");
    if (!list.IsSequence() || list.size() == 0) t.fail("list", "expected a list of poles: numbers or [real, imag] pairs");
    std::vector<plant::PolePair> poles;
    for (const auto& p : list) {
      try {
        if (p.IsSequence() && p.size() == 2) {
          poles.push_back({p[0].as<double>(), std::abs(p[1].as<double>())});
        } else {
          poles.push_back({p.as<double>(), 0.0});
        }
      } catch (const YAML::Exception&) {
        t.fail("list", "expected a list of poles: numbers or [real, imag] pairs");
      }
    }
    try {
      lti.model = plant::cascade_state_space(gain, poles);
    } catch (const std::exception& e) {
      t.fail("list", e.what());
    }
    t.done();
    s.mark_used("transfer_function");
    s.mark_used("state_space");
  } else if (tf) {
    Section t = s.child("transfer_function");
    plant::TransferFunction f{list(t, "numerator"), list(t, "denominator")};
    try {
      lti.model = plant::to_state_space(f);
    } catch (const std::exception& e) {
      t.fail("denominator", e.what());
    }
    t.done();
    s.mark_used("state_space");
    s.mark_used("poles");
  } else {
    Section m = s.child("state_space");
    const YAML::Node a = m.node_of("A");
    if (!a.IsSequence() || a.size() == 0) m.fail("A", "expected a square matrix, a list of rows");
    const auto n = static_cast<Eigen::Index>(a.size());
    lti.model.A.resize(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!a[static_cast<std::size_t>(i)].IsSequence() || a[static_cast<std::size_t>(i)].size() != static_cast<std::size_t>(n)) {
        m.fail("A", "expected a square matrix, a list of rows");
      }
      for (Eigen::Index j = 0; j < n; ++j) {
        lti.model.A(i, j) = a[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)].as<double>();
      }
    }
    m.mark_used("A");
    const auto b = m.numbers("B", static_cast<std::size_t>(n));
    const auto cc = m.numbers("C", static_cast<std::size_t>(n));
    lti.model.B = Eigen::Map<const Eigen::VectorXd>(b.data(), n);
    lti.model.C = Eigen::Map<const Eigen::RowVectorXd>(cc.data(), n);
    lti.model.D = m.number("D");
    m.done();
    s.mark_used("transfer_function");
    s.mark_used("poles");
  }
  lti.input_delay_s = s.number("input_delay_s");
  if (s.has("initial_state")) {
    const YAML::Node x0 = s.node_of("initial_state");
    lti.initial_state = s.numbers("initial_state", x0.IsSequence() ? x0.size() : 0);
    if (static_cast<Eigen::Index>(lti.initial_state.size()) != lti.model.A.rows()) {
      s.fail("initial_state", "expected " + std::to_string(lti.model.A.rows()) + " numbers, one per state");
    }
  }
  try {
    plant::LtiPlant probe(lti.model, sample_time_s, plant::LtiPlantOptions{lti.input_delay_s, 0.0, 0, {}, {}});
  } catch (const std::exception& e) {
    s.fail_missing("transfer_function", e.what());
  }
}

void read_plant(Section& top, ExperimentConfig& c) {
  Section s = top.child("plant");
  const std::string ptype = s.choice("type");
  c.plant.type = ptype == "pmlm"                                ? PlantType::kPmlm
                 : ptype == "lti" || ptype == "external"        ? PlantType::kLti
                 : ptype == "two_inertia"                       ? PlantType::kTwoInertia
                                                                : PlantType::kLpm;
  if (ptype == "external") {
    // No simulator: the model (if any) is what the checks and the model-based laws use.
    c.plant.external = true;
    c.plant.join_timeout_s = s.number("join_timeout_s");
    c.plant.has_model = s.has_child("model");
    if (c.plant.has_model) {
      Section m = s.child("model");
      read_lti(m, c.plant.lti, c.sample_time_s);
      m.done();
    }
    c.plant.travel_m = 1e300;
    read_limits(s, c.plant);
    s.done();
    return;
  }
  if (c.plant.type == PlantType::kTwoInertia) {
    read_two_inertia(s, c.plant);
  } else if (c.plant.type == PlantType::kLpm) {
    read_lpm(s, c.plant);
  } else if (c.plant.type == PlantType::kPmlm) {
    read_pmlm(s, c.plant);
  } else {
    read_lti(s, c.plant.lti, c.sample_time_s);
    c.plant.travel_m = s.number_as("travel_m", 1e300, {});  // an abstract output has no travel unless given
  }
  c.plant.substeps = s.whole("substeps");
  read_limits(s, c.plant);
  read_common(s, c.plant);
  s.done();
  if (c.plant.type == PlantType::kPmlm) read_pmlm_ripple(s, c.plant.pmlm);
}

}  // namespace iterum::config::sections

namespace iterum::config::sections {
using namespace schema;

const SectionSpec& gantry_spec() {
  static const plant::GantryParameters d{};
  static const SectionSpec spec{
      "an H-type gantry: the two axes' carriages carry a cross beam with a load, joined by flexures that let it yaw "
      "(plant/gantry_plant.hpp); each axis' plant section is its motor and carriage",
      {
          number("beam_length_m", std::nullopt, "m", "L, the distance between the two rails", positive()),
          number("beam_mass_kg", std::nullopt, "kg", "m_b, the cross beam", non_negative()),
          number("beam_inertia_kg_m2", std::nullopt, "kg m^2", "J_b about the beam's centre", non_negative())
              .if_absent("a uniform beam's m_b L^2 / 12"),
          number("load_mass_kg", d.load_mass_kg, "kg", "m_l, the cross carriage and its tool", non_negative()),
          number("load_position_m", d.load_position_m, "m",
                 "c, the load's place from the beam's centre towards the first axis, |c| <= L / 2"),
          number("yaw_stiffness_N_m_per_rad", std::nullopt, "N m/rad", "k_theta, the flexures' rotational stiffness",
                 non_negative()),
          number("yaw_damping_N_m_s_per_rad", d.yaw_damping_N_m_s_per_rad, "N m s/rad", "c_theta", non_negative()),
      }};
  return spec;
}

void read_gantry(Section& top, ExperimentConfig& c) {
  if (!top.has_child("gantry")) return;
  Section s = top.child("gantry");
  auto& g = c.gantry.beam;
  c.gantry.enabled = true;
  g.beam_length_m = s.number("beam_length_m");
  g.beam_mass_kg = s.number("beam_mass_kg");
  g.beam_inertia_kg_m2 = s.has("beam_inertia_kg_m2") ? s.number("beam_inertia_kg_m2")
                                                     : g.beam_mass_kg * g.beam_length_m * g.beam_length_m / 12.0;
  s.mark_used("beam_inertia_kg_m2");
  g.load_mass_kg = s.number("load_mass_kg");
  g.load_position_m = s.number("load_position_m");
  if (std::abs(g.load_position_m) > g.beam_length_m / 2) {
    s.fail("load_position_m", "the load sits on the beam: |load_position_m| <= beam_length_m / 2");
  }
  g.yaw_stiffness_N_m_per_rad = s.number("yaw_stiffness_N_m_per_rad");
  g.yaw_damping_N_m_s_per_rad = s.number("yaw_damping_N_m_s_per_rad");
  if (c.plant.type != PlantType::kPmlm || c.plant.external) {
    Section p = top.child("plant");
    p.fail("type", "a gantry's axes are PMLMs (plant.type: pmlm)");
  }
  s.done();
}

}  // namespace iterum::config::sections
