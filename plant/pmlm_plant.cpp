#include "plant/pmlm_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace iterum::plant {
namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

void require_positive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("PmlmPlant: ") + name + " must be positive and finite");
  }
}

double sign(double v) { return (v > 0.0) - (v < 0.0); }
}  // namespace

PmlmPlant::PmlmPlant(const PmlmParameters& params, double sample_time_s, int substeps)
    : p_(params), sample_time_s_(sample_time_s), substeps_(substeps) {
  require_positive(p_.force_constant_N_per_A, "force constant");
  require_positive(p_.resistance_ohm, "resistance");
  require_positive(p_.mass_kg, "mass");
  require_positive(p_.max_force_N, "max force");
  require_positive(sample_time_s_, "sample time");
  if (p_.back_emf_V_s_per_m < 0.0) throw std::invalid_argument("PmlmPlant: back EMF must be >= 0");
  if (p_.electrical_dynamics) require_positive(p_.inductance_H, "inductance");
  if (p_.coulomb_friction_N < 0.0 || p_.viscous_friction_N_s_per_m < 0.0) {
    throw std::invalid_argument("PmlmPlant: friction coefficients must be >= 0");
  }
  if (p_.ripple_harmonics > PmlmParameters::kMaxRippleHarmonics) {
    throw std::invalid_argument("PmlmPlant: too many ripple harmonics");
  }
  for (std::size_t i = 0; i < p_.ripple_harmonics; ++i) require_positive(p_.ripple[i].period_m, "ripple period");
  if (substeps_ < 1) throw std::invalid_argument("PmlmPlant: substeps must be >= 1");
  dt_ = sample_time_s_ / substeps_;
}

double PmlmPlant::ripple_force_N(double x) const {
  double f = 0.0;
  for (std::size_t i = 0; i < p_.ripple_harmonics; ++i) {
    const auto& h = p_.ripple[i];
    f += h.amplitude_N * std::sin(kTwoPi * x / h.period_m + h.phase_rad);
  }
  return f;
}

double PmlmPlant::friction_force_N(double v) const {
  return (p_.coulomb_friction_N + p_.viscous_friction_N_s_per_m * std::abs(v)) * sign(v);  // (3.55)
}

double PmlmPlant::drive_force_N(const PmlmState& x, double u) const {
  // (2.1)-(2.3): K_f i, the current following the voltage at once without electrical dynamics (3.10)
  const double i = p_.electrical_dynamics ? x.current_A : (u - p_.back_emf_V_s_per_m * x.velocity_m_s) / p_.resistance_ohm;
  return std::clamp(p_.force_constant_N_per_A * i, -p_.max_force_N, p_.max_force_N);
}

double PmlmPlant::net_force_N(const PmlmState& x, double u) const {
  return drive_force_N(x, u) - (ripple_force_N(x.position_m) + friction_force_N(x.velocity_m_s));
}

double PmlmPlant::current_rate_A_per_s(const PmlmState& x, double u) const {
  // (2.1) L di/dt = u - K_e v - R i; (3.10) with f_nl = 0: the current follows the voltage at once
  if (!p_.electrical_dynamics) return 0.0;
  return (u - p_.back_emf_V_s_per_m * x.velocity_m_s - p_.resistance_ohm * x.current_A) / p_.inductance_H;
}

PmlmState PmlmPlant::derivative(const PmlmState& x, double u) const {
  // (2.2)-(2.3) M a = K_f i - f_ripple - f_fric
  return {x.velocity_m_s, net_force_N(x, u) / p_.mass_kg, current_rate_A_per_s(x, u)};
}

void PmlmPlant::step(double u) {
  auto axpy = [](const PmlmState& x, double a, const PmlmState& k) {
    return PmlmState{x.position_m + a * k.position_m, x.velocity_m_s + a * k.velocity_m_s,
                     x.current_A + a * k.current_A};
  };
  force_limited_ = false;
  for (int s = 0; s < substeps_; ++s) {
    if (std::abs(drive_force_N(state_, u)) >= p_.max_force_N) force_limited_ = true;
    const PmlmState k1 = derivative(state_, u);
    const PmlmState k2 = derivative(axpy(state_, dt_ / 2, k1), u);
    const PmlmState k3 = derivative(axpy(state_, dt_ / 2, k2), u);
    const PmlmState k4 = derivative(axpy(state_, dt_, k3), u);
    state_.position_m += dt_ / 6 * (k1.position_m + 2 * k2.position_m + 2 * k3.position_m + k4.position_m);
    state_.velocity_m_s += dt_ / 6 * (k1.velocity_m_s + 2 * k2.velocity_m_s + 2 * k3.velocity_m_s + k4.velocity_m_s);
    state_.current_A += dt_ / 6 * (k1.current_A + 2 * k2.current_A + 2 * k3.current_A + k4.current_A);
  }
  if (!p_.electrical_dynamics) {
    state_.current_A = (u - p_.back_emf_V_s_per_m * state_.velocity_m_s) / p_.resistance_ohm;
  }
}

}  // namespace iterum::plant
