// Linear piezoelectric motor (LPM, Steinmeyer stage with an SP-8 motor) of thesis
// chapter 4: the simulation model (4.14) with the friction of (3.55) and the ripple of
// (4.15), and the stage specifications of Table 4.1.
// Pure model: SI units throughout (m, m/s, V, N), no I/O, no clocks.
//
// (4.14) is printed without units: 5.4 ẍ = -35.1 ẋ + 8.1 u - f_fric - f_ripple - f_nl.
// Read in SI (x in m, u in V, forces in N) it is consistent with Table 4.1: 40 N of
// output force needs u ≈ 4.9 V, and the section 4.3 PID gains are then in V/µm as in
// chapter 3. (4.15) writes the ripple with x in µm (period 71200 µm); here the period is
// 0.0712 m. f_nl has no value in the thesis and is 0.
#pragma once

#include <cstdint>
#include <random>

namespace iterum::plant {

struct LpmParameters {
  // Model (4.14): M ẍ = -c ẋ + k_u u - f_fric(ẋ) - f_ripple(x)
  double mass_kg = 5.4;                      // 5.4 of (4.14)
  double damping_N_s_per_m = 35.1;           // 35.1 of (4.14)
  double force_gain_N_per_V = 8.1;           // 8.1 of (4.14)
  double coulomb_friction_N = 3.0;           // f_c, section 4.3 into (3.55)
  double viscous_friction_N_s_per_m = 10.0;  // f_v, section 4.3 ("10N", per m/s as in chapter 3)
  double ripple_amplitude_N = 3.0;           // (4.15)
  double ripple_period_m = 0.0712;           // (4.15): 71.2 mm

  // Table 4.1 (stage and motor specifications). Only used when the flags below ask.
  double travel_m = 0.200;
  double max_velocity_m_s = 0.250;
  double resolution_m = 0.1e-6;
  double max_output_force_N = 40.0;
  bool limit_output_force = false;    // clip k_u u to ±max_output_force_N (the thesis' simulation shows no limit)
  bool quantise_measurement = false;  // round the reported position to resolution_m (encoder counts)

  // Gaussian noise added to the reported position only (section 4.3 "measurement
  // noise"; the thesis gives no level). 0 disables it and leaves the generator untouched.
  double measurement_noise_std_m = 0.0;
  std::uint64_t noise_seed = 0;
};

struct LpmState {
  double position_m = 0.0;
  double velocity_m_s = 0.0;
};

// Discrete-time wrapper: the input voltage is held over one sample period (zero-order
// hold) and (4.14) is integrated with `substeps` classical RK4 steps. A fresh noise
// sample is drawn for every reported position (after each step and on reset), by
// Box-Muller on the raw mt19937_64 output, so a seed gives the same noise with every
// standard library (std::normal_distribution's algorithm is implementation-defined).
class LpmPlant {
 public:
  // Throws std::invalid_argument on non-physical parameters.
  LpmPlant(const LpmParameters& params, double sample_time_s, int substeps);

  void reset(const LpmState& state);
  void step(double voltage_V);  // advance one sample period

  const LpmState& state() const { return state_; }
  double position_m() const { return state_.position_m; }  // true position
  double measured_position_m() const;                      // what the encoder reports
  double measurement_noise_m() const { return noise_m_; }  // noise on the current report
  double sample_time_s() const { return sample_time_s_; }
  const LpmParameters& parameters() const { return p_; }

  // Model terms, exposed for tests and feedforward design.
  double friction_force_N(double velocity_m_s) const;  // thesis (3.55)
  double ripple_force_N(double position_m) const;      // thesis (4.15)
  double drive_force_N(double voltage_V) const;        // k_u u, clipped if limit_output_force
  LpmState derivative(const LpmState& x, double voltage_V) const;  // thesis (4.14)

 private:
  void draw_noise();
  double standard_normal();

  LpmParameters p_;
  double sample_time_s_;
  int substeps_;
  double dt_;
  LpmState state_{};
  std::mt19937_64 rng_;
  double spare_normal_ = 0.0;  // Box-Muller's second value
  bool has_spare_ = false;
  double noise_m_ = 0.0;
};

}  // namespace iterum::plant
