// Permanent magnet linear motor (LD 3810) per thesis (2.1)-(2.3) / (3.10).
// Pure model: SI units throughout (m, m/s, A, V, N), no I/O, no clocks.
#pragma once

#include <array>
#include <cstddef>

namespace iterum::plant {

// One harmonic of the position-periodic force ripple: A sin(2π x / period + phase).
struct RippleHarmonic {
  double amplitude_N = 0.0;
  double period_m = 1.0;
  double phase_rad = 0.0;
};

struct PmlmParameters {
  double force_constant_N_per_A = 130.0;   // K_f, Table 2.1
  double resistance_ohm = 16.8;            // R
  double back_emf_V_s_per_m = 123.0;       // K_e
  double mass_kg = 5.4;                    // M
  double max_force_N = 1e300;              // the drive's peak force (LD3810: 1300 N); the amplifier's current limit
  double inductance_H = 17.4e-3;           // L, only with electrical_dynamics
  bool electrical_dynamics = false;        // false: (3.10), L ignored; true: (2.1)-(2.3)
  double coulomb_friction_N = 0.0;         // f_c of (3.55)
  double viscous_friction_N_s_per_m = 0.0; // f_v of (3.55)
  static constexpr std::size_t kMaxRippleHarmonics = 4;
  std::array<RippleHarmonic, kMaxRippleHarmonics> ripple{};
  std::size_t ripple_harmonics = 0;
};

struct PmlmState {
  double position_m = 0.0;
  double velocity_m_s = 0.0;
  double current_A = 0.0;  // state only with electrical dynamics
};

// Discrete-time wrapper: the input voltage is held over one sample period (zero-order
// hold) and the continuous dynamics are integrated with `substeps` classical RK4 steps.
class PmlmPlant {
 public:
  // Throws std::invalid_argument on non-physical parameters.
  PmlmPlant(const PmlmParameters& params, double sample_time_s, int substeps);

  void reset(const PmlmState& state) { state_ = state; }
  void step(double voltage_V);  // advance one sample period

  const PmlmState& state() const { return state_; }
  // The last step() reached max_force_N (the drive force was clipped).
  bool force_limited() const { return force_limited_; }
  double position_m() const { return state_.position_m; }
  double sample_time_s() const { return sample_time_s_; }

  // Model terms, exposed for tests and feedforward design.
  double ripple_force_N(double position_m) const;
  double friction_force_N(double velocity_m_s) const;  // thesis (3.55)
  PmlmState derivative(const PmlmState& x, double voltage_V) const;
  // K_f i, clipped to max_force_N: the current i from the state (electrical dynamics) or
  // from the voltage at once (3.10).
  double drive_force_N(const PmlmState& x, double voltage_V) const;
  // The carriage's net force, drive minus ripple and friction (2.3), and the current's rate
  // (2.1; 0 without electrical dynamics): derivative()'s terms, for a plant (the H-gantry)
  // that joins carriages through its own mass matrix.
  double net_force_N(const PmlmState& x, double voltage_V) const;
  double current_rate_A_per_s(const PmlmState& x, double voltage_V) const;
  const PmlmParameters& parameters() const { return p_; }

 private:
  PmlmParameters p_;
  double sample_time_s_;
  int substeps_;
  double dt_;
  PmlmState state_{};
  bool force_limited_ = false;
};

}  // namespace iterum::plant
