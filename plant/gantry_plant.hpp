// An H-type gantry: two parallel PMLM axes (LD3810, thesis (3.10) or (2.1)-(2.3) each, with
// its own friction and force ripple) carrying a cross beam with a load on it. The beam is
// joined to the two carriages by rotational flexures (stiffness k_θ, damping c_θ): the
// carriages may run apart by a small skew y1 - y2, which yaws the beam by θ = (y1 - y2) / L.
// The model of a flexure-linked dual-drive gantry as in Teo, Tan, Lim, Huang and Tay,
// "Dynamic modeling and adaptive control of a H-type gantry stage", Mechatronics 17 (2007),
// and García-Herreros et al., "Model-based decoupling control method for dual-drive gantry
// stages", Control Engineering Practice 21 (2013), reduced to the two rail coordinates.
//
// Coordinates q = (y1, y2), the carriages' positions along their rails. The beam (mass m_b,
// inertia J_b about its centre) and the load (point mass m_l at c from the centre, towards
// axis 1) move rigidly with the beam: a point s along the beam is at y_b + s θ, with
// y_b = (y1 + y2) / 2. With their centre of mass at c_G = m_l c / m_B (m_B = m_b + m_l),
// α = 1/2 + c_G / L, β = 1/2 - c_G / L and J_G = J_b + m_b c_G² + m_l (c - c_G)²:
//   T = ½ m1 ẏ1² + ½ m2 ẏ2² + ½ m_B (α ẏ1 + β ẏ2)² + ½ J_G (ẏ1 - ẏ2)² / L²,
//   V = ½ k_θ θ²,  dissipation ½ c_θ θ̇²
// give M q̈ = F(q, q̇, u) - (k_θ q_skew + c_θ q̇_skew) / L² [1, -1]ᵀ, with
//   M = [[m1 + m_B α² + J_G/L², m_B α β - J_G/L²], [m_B α β - J_G/L², m2 + m_B β² + J_G/L²]],
// q_skew = y1 - y2, and F_i axis i's motor force less its friction and ripple (PmlmPlant's).
// Limits: no beam (m_B = J = k_θ = 0) is two independent PMLMs; k_θ → ∞ one mass m1 + m2 + m_B
// driven by F1 + F2; a load at c = ±L/2 on a massless beam adds m_l to that axis alone.
// Pure: SI units throughout, no I/O, no clocks.
#pragma once

#include <array>

#include <Eigen/Core>

#include "plant/pmlm_plant.hpp"

namespace iterum::plant {

struct GantryParameters {
  double beam_length_m = 0.6;                // L: between the two rails
  double beam_mass_kg = 0.0;                 // m_b
  double beam_inertia_kg_m2 = 0.0;           // J_b about the beam's centre (uniform beam: m_b L² / 12)
  double load_mass_kg = 0.0;                 // m_l: the cross carriage and its tool, a point mass
  double load_position_m = 0.0;              // c: from the beam's centre towards axis 1, |c| <= L / 2
  double yaw_stiffness_N_m_per_rad = 0.0;    // k_θ: the flexures' rotational stiffness (0: none)
  double yaw_damping_N_m_s_per_rad = 0.0;    // c_θ
};

class GantryPlant {
 public:
  static constexpr int kAxes = 2;
  // axes[i]: axis i's motor and carriage (mass_kg: the carriage alone, the beam's share is
  // in M). Throws std::invalid_argument on non-physical parameters (as PmlmPlant) or a load
  // off the beam.
  GantryPlant(const std::array<PmlmParameters, kAxes>& axes, const GantryParameters& gantry, double sample_time_s,
              int substeps);

  void reset(const std::array<PmlmState, kAxes>& state) { state_ = state; }
  void step(const std::array<double, kAxes>& voltage_V);  // advance one sample period (RK4)

  const PmlmState& state(int axis) const { return state_[static_cast<std::size_t>(axis)]; }
  double position_m(int axis) const { return state(axis).position_m; }
  bool force_limited(int axis) const { return force_limited_[static_cast<std::size_t>(axis)]; }
  // θ = (y1 - y2) / L, the beam's yaw (small angles).
  double yaw_rad() const { return (state_[0].position_m - state_[1].position_m) / g_.beam_length_m; }

  const Eigen::Matrix2d& mass_matrix() const { return mass_; }  // M above, kg
  // The undamped yaw mode: the nonzero eigenvalue of M⁻¹ K, ω² (rad/s)²; 0 without flexure.
  double yaw_frequency_rad_s() const;
  const GantryParameters& parameters() const { return g_; }
  const PmlmParameters& axis_parameters(int axis) const { return motors_[static_cast<std::size_t>(axis)].parameters(); }

  using State = std::array<PmlmState, kAxes>;
  State derivative(const State& x, const std::array<double, kAxes>& voltage_V) const;

 private:
  std::array<PmlmPlant, kAxes> motors_;  // each axis' force terms (drive, friction, ripple)
  GantryParameters g_;
  Eigen::Matrix2d mass_, mass_inverse_;
  double sample_time_s_, dt_;
  int substeps_;
  State state_{};
  std::array<bool, kAxes> force_limited_{};
};

}  // namespace iterum::plant
