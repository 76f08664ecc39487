// Two-inertia flexible drive, the standard ILC benchmark (IterativeLearningControl2.jl's
// double_mass_model; Bristow, Tharayil and Alleyne 2006): a motor mass m_m driven by the force
// k_u u, joined to the load mass m_l by a spring k with damper c (a belt or a flexible coupling),
// each mass with its own viscous damping:
//     m_m ẍ_m = k_u u - b_m ẋ_m - k (x_m - x_l) - c (ẋ_m - ẋ_l)
//     m_l ẍ_l =       - b_l ẋ_l + k (x_m - x_l) + c (ẋ_m - ẋ_l)
// state x = [x_m, ẋ_m, x_l, ẋ_l], output y = x_l: the LOAD position, the non-collocated
// (harder) case, with the flexible mode between the actuator and the sensor.
// Linear stage units (kg, N/m, N s/m, m); a rotary drive reads them as kg m², N m/rad, N m s/rad, rad.
//
// Modes: a rigid-body mode (double integrator, 1 / ((m_m + m_l) s²) at low frequency, or
// 1 / ((b_m + b_l) s) once the viscous damping matters) and the resonance
//     ω_r = sqrt(k (1/m_m + 1/m_l)),  ζ_r = c / (2 sqrt(k μ)),  μ = m_m m_l / (m_m + m_l)
// (b_m = b_l = 0); the motor-side response also has the antiresonance ω_a = sqrt(k / m_l).
//
// Sampled exactly (zero-order hold): the model is an LtiPlant on the force, so its state is
// advanced by the one matrix exponential of plant/lti_plant.cpp. The drive's force limit is
// applied before the hold (a current amplifier's limit); the input clipped there counts as
// drive_limited(). Pure: no I/O, no clocks; measurement noise, the input rail and end stops are
// the plant role's (core/roles.hpp), as for the other models.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "plant/lti_plant.hpp"
#include "plant/plant.hpp"

namespace iterum::plant {

struct TwoInertiaParameters {
  double motor_mass_kg = 2.0;                 // m_m: motor carriage (or rotor and pulley, reflected)
  double load_mass_kg = 2.0;                  // m_l: load carriage
  double stiffness_N_per_m = 1.0e5;           // k: belt / coupling stiffness
  double coupling_damping_N_s_per_m = 30.0;   // c: damping across the spring
  double motor_damping_N_s_per_m = 10.0;      // b_m: viscous friction of the motor side
  double load_damping_N_s_per_m = 5.0;        // b_l: viscous friction of the load side
  double force_gain_N_per_V = 50.0;           // k_u: amplifier gain times force constant
  double max_force_N = 1e300;                 // the drive's force limit (none unless given)
};

class TwoInertiaPlant final : public Plant {
 public:
  // Throws std::invalid_argument on non-positive masses, stiffness, gain, force limit or
  // sample time, or negative damping.
  TwoInertiaPlant(const TwoInertiaParameters& p, double sample_time_s, double initial_position_m = 0.0,
                  double initial_velocity_m_s = 0.0);

  // The continuous model ẋ = A x + B F, y = C x, on the drive force F = k_u u in N.
  static StateSpace continuous_model(const TwoInertiaParameters& p);

  // plant::Plant
  std::unique_ptr<Plant> clone() const override { return std::make_unique<TwoInertiaPlant>(*this); }
  double output() const override { return model_.output(); }  // x_l in m
  void step(double u_V) override;
  bool drive_limited() const override { return limited_; }
  // Both masses at the configured position moved by one draw of initial_error (the spring
  // relaxed), both at the configured velocity.
  void reset(MeasurementNoise& initial_error) override;
  bool motion(double& position_m, double& velocity_m_s) const override;  // the load's
  void stop_at(double position_m) override;  // both masses there, at rest, the spring relaxed
  // The same drive at rest at the origin without the force limit: the model is linear otherwise.
  std::unique_ptr<Plant> linear_part() const override;

  // The typed API (tests, design).
  void reset_state(const Eigen::Vector4d& x);  // [x_m, ẋ_m, x_l, ẋ_l]
  Eigen::Vector4d state() const { return model_.state(); }
  const TwoInertiaParameters& parameters() const { return p_; }
  const LtiPlant& discrete_model() const { return model_; }  // on the force, N
  double resonance_rad_s() const;      // sqrt(k (1/m_m + 1/m_l))
  double antiresonance_rad_s() const;  // sqrt(k / m_l)
  // ½ m_m ẋ_m² + ½ m_l ẋ_l² + ½ k (x_m - x_l)², J
  double stored_energy_J() const;

 private:
  TwoInertiaParameters p_;
  double sample_time_s_;
  double initial_position_m_, initial_velocity_m_s_;
  LtiPlant model_;
  bool limited_ = false;
};

}  // namespace iterum::plant
