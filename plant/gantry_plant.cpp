#include "plant/gantry_plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace iterum::plant {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("GantryPlant: " + what);
}

bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

GantryPlant::GantryPlant(const std::array<PmlmParameters, kAxes>& axes, const GantryParameters& g,
                         double sample_time_s, int substeps)
    : motors_{PmlmPlant(axes[0], sample_time_s, substeps), PmlmPlant(axes[1], sample_time_s, substeps)},
      g_(g),
      sample_time_s_(sample_time_s),
      dt_(sample_time_s / substeps),
      substeps_(substeps) {
  require(axes[0].electrical_dynamics == axes[1].electrical_dynamics,
          "both axes with electrical dynamics or neither (one integrator for the two)");
  require(std::isfinite(g.beam_length_m) && g.beam_length_m > 0.0, "beam length must be positive and finite");
  require(finite_non_negative(g.beam_mass_kg) && finite_non_negative(g.beam_inertia_kg_m2) &&
              finite_non_negative(g.load_mass_kg),
          "beam mass, beam inertia and load mass must be >= 0 and finite");
  require(finite_non_negative(g.yaw_stiffness_N_m_per_rad) && finite_non_negative(g.yaw_damping_N_m_s_per_rad),
          "yaw stiffness and damping must be >= 0 and finite");
  require(std::isfinite(g.load_position_m) && std::abs(g.load_position_m) <= g.beam_length_m / 2,
          "the load must sit on the beam: |load_position_m| <= beam_length_m / 2");
  const double L = g.beam_length_m;
  const double m_B = g.beam_mass_kg + g.load_mass_kg;
  const double c_G = m_B > 0.0 ? g.load_mass_kg * g.load_position_m / m_B : 0.0;
  const double alpha = 0.5 + c_G / L, beta = 0.5 - c_G / L;
  const double J_G = g.beam_inertia_kg_m2 + g.beam_mass_kg * c_G * c_G +
                     g.load_mass_kg * (g.load_position_m - c_G) * (g.load_position_m - c_G);
  const double j = J_G / (L * L);
  mass_ << axes[0].mass_kg + m_B * alpha * alpha + j, m_B * alpha * beta - j,  //
      m_B * alpha * beta - j, axes[1].mass_kg + m_B * beta * beta + j;
  mass_inverse_ = mass_.inverse();
}

double GantryPlant::yaw_frequency_rad_s() const {
  // K = k_θ / L² [[1, -1], [-1, 1]] has rank one: M⁻¹ K's nonzero eigenvalue is its trace.
  const double k = g_.yaw_stiffness_N_m_per_rad / (g_.beam_length_m * g_.beam_length_m);
  const double w2 = k * (mass_inverse_(0, 0) - mass_inverse_(0, 1) - mass_inverse_(1, 0) + mass_inverse_(1, 1));
  return std::sqrt(w2);
}

GantryPlant::State GantryPlant::derivative(const State& x, const std::array<double, kAxes>& u) const {
  const double L2 = g_.beam_length_m * g_.beam_length_m;
  const double skew = x[0].position_m - x[1].position_m, skew_rate = x[0].velocity_m_s - x[1].velocity_m_s;
  const double coupling = (g_.yaw_stiffness_N_m_per_rad * skew + g_.yaw_damping_N_m_s_per_rad * skew_rate) / L2;
  Eigen::Vector2d f;
  State d;
  for (int i = 0; i < kAxes; ++i) {
    const auto a = static_cast<std::size_t>(i);
    const PmlmPlant& m = motors_[a];
    // Each axis' current follows its own voltage (2.1), its carriage's force as PmlmPlant's.
    d[a].position_m = x[a].velocity_m_s;
    d[a].current_A = m.current_rate_A_per_s(x[a], u[a]);
    f[i] = m.net_force_N(x[a], u[a]) + (i == 0 ? -coupling : coupling);
  }
  const Eigen::Vector2d acc = mass_inverse_ * f;
  d[0].velocity_m_s = acc[0];
  d[1].velocity_m_s = acc[1];
  return d;
}

void GantryPlant::step(const std::array<double, kAxes>& u) {
  auto axpy = [](const State& x, double a, const State& k) {
    State out;
    for (std::size_t i = 0; i < kAxes; ++i) {
      out[i] = {x[i].position_m + a * k[i].position_m, x[i].velocity_m_s + a * k[i].velocity_m_s,
                x[i].current_A + a * k[i].current_A};
    }
    return out;
  };
  force_limited_ = {};
  for (int s = 0; s < substeps_; ++s) {
    for (std::size_t i = 0; i < kAxes; ++i) {
      if (std::abs(motors_[i].drive_force_N(state_[i], u[i])) >= motors_[i].parameters().max_force_N) {
        force_limited_[i] = true;
      }
    }
    const State k1 = derivative(state_, u);
    const State k2 = derivative(axpy(state_, dt_ / 2, k1), u);
    const State k3 = derivative(axpy(state_, dt_ / 2, k2), u);
    const State k4 = derivative(axpy(state_, dt_, k3), u);
    for (std::size_t i = 0; i < kAxes; ++i) {
      auto& x = state_[i];
      x.position_m += dt_ / 6 * (k1[i].position_m + 2 * k2[i].position_m + 2 * k3[i].position_m + k4[i].position_m);
      x.velocity_m_s +=
          dt_ / 6 * (k1[i].velocity_m_s + 2 * k2[i].velocity_m_s + 2 * k3[i].velocity_m_s + k4[i].velocity_m_s);
      x.current_A += dt_ / 6 * (k1[i].current_A + 2 * k2[i].current_A + 2 * k3[i].current_A + k4[i].current_A);
    }
  }
  for (std::size_t i = 0; i < kAxes; ++i) {
    const auto& p = motors_[i].parameters();
    if (!p.electrical_dynamics) state_[i].current_A = (u[i] - p.back_emf_V_s_per_m * state_[i].velocity_m_s) / p.resistance_ohm;
  }
}

}  // namespace iterum::plant
