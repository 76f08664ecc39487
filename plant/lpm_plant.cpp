#include "plant/lpm_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace iterum::plant {
namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

void require_positive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("LpmPlant: ") + name + " must be positive and finite");
  }
}

void require_non_negative(double v, const char* name) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("LpmPlant: ") + name + " must be >= 0 and finite");
  }
}

double sign(double v) { return (v > 0.0) - (v < 0.0); }
}  // namespace

LpmPlant::LpmPlant(const LpmParameters& params, double sample_time_s, int substeps)
    : p_(params), sample_time_s_(sample_time_s), substeps_(substeps), dt_(0.0), rng_(params.noise_seed) {
  require_positive(p_.mass_kg, "mass");
  require_positive(p_.force_gain_N_per_V, "force gain");
  require_non_negative(p_.damping_N_s_per_m, "damping");
  require_non_negative(p_.coulomb_friction_N, "Coulomb friction");
  require_non_negative(p_.viscous_friction_N_s_per_m, "viscous friction");
  if (!std::isfinite(p_.ripple_amplitude_N)) throw std::invalid_argument("LpmPlant: ripple amplitude must be finite");
  require_positive(p_.ripple_period_m, "ripple period");
  require_non_negative(p_.measurement_noise_std_m, "measurement noise std");
  if (p_.limit_output_force) require_positive(p_.max_output_force_N, "max output force");
  if (p_.quantise_measurement) require_positive(p_.resolution_m, "resolution");
  require_positive(sample_time_s_, "sample time");
  if (substeps_ < 1) throw std::invalid_argument("LpmPlant: substeps must be >= 1");
  dt_ = sample_time_s_ / substeps_;
  reset(LpmState{});
}

void LpmPlant::reset(const LpmState& state) {
  state_ = state;
  draw_noise();
}

double LpmPlant::standard_normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_normal_;
  }
  constexpr double kTwoTo53 = 9007199254740992.0;
  const double u1 = static_cast<double>((rng_() >> 11) + 1) / kTwoTo53;  // (0, 1]
  const double u2 = static_cast<double>(rng_() >> 11) / kTwoTo53;        // [0, 1)
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_normal_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

void LpmPlant::draw_noise() {
  noise_m_ = p_.measurement_noise_std_m > 0.0 ? p_.measurement_noise_std_m * standard_normal() : 0.0;
}

double LpmPlant::measured_position_m() const {
  const double y = state_.position_m + noise_m_;
  return p_.quantise_measurement ? std::round(y / p_.resolution_m) * p_.resolution_m : y;
}

double LpmPlant::friction_force_N(double v) const {
  return (p_.coulomb_friction_N + p_.viscous_friction_N_s_per_m * std::abs(v)) * sign(v);  // (3.55)
}

double LpmPlant::ripple_force_N(double x) const {
  return p_.ripple_amplitude_N * std::sin(kTwoPi * x / p_.ripple_period_m);  // (4.15)
}

double LpmPlant::drive_force_N(double u) const {
  const double f = p_.force_gain_N_per_V * u;
  return p_.limit_output_force ? std::clamp(f, -p_.max_output_force_N, p_.max_output_force_N) : f;
}

LpmState LpmPlant::derivative(const LpmState& x, double u) const {
  // (4.14) with f_nl = 0: M ẍ = -c ẋ + k_u u - f_fric - f_ripple
  const double force = -p_.damping_N_s_per_m * x.velocity_m_s + drive_force_N(u) -
                       friction_force_N(x.velocity_m_s) - ripple_force_N(x.position_m);
  return {x.velocity_m_s, force / p_.mass_kg};
}

void LpmPlant::step(double u) {
  auto axpy = [](const LpmState& x, double a, const LpmState& k) {
    return LpmState{x.position_m + a * k.position_m, x.velocity_m_s + a * k.velocity_m_s};
  };
  for (int s = 0; s < substeps_; ++s) {
    const LpmState k1 = derivative(state_, u);
    const LpmState k2 = derivative(axpy(state_, dt_ / 2, k1), u);
    const LpmState k3 = derivative(axpy(state_, dt_ / 2, k2), u);
    const LpmState k4 = derivative(axpy(state_, dt_, k3), u);
    state_.position_m += dt_ / 6 * (k1.position_m + 2 * k2.position_m + 2 * k3.position_m + k4.position_m);
    state_.velocity_m_s += dt_ / 6 * (k1.velocity_m_s + 2 * k2.velocity_m_s + 2 * k3.velocity_m_s + k4.velocity_m_s);
  }
  draw_noise();
}

}  // namespace iterum::plant
