// A nonlinear equivalent of chapter 4's ILC: besides the PID2 of (4.4), the two nonlinear
// terms the thesis holds responsible for the tuned PID's compromise (section 4.3: friction and
// force ripple are position- and direction-dependent, a PID of e is not), fitted by the
// same least squares (4.8)-(4.12) on the same ILC trial with extra regressors:
//
//   Δu ≈ PID2[e] + f_c sign(v_d) + Σ_{j=1..J} (a_j sin(2π j x_d/τ) + b_j cos(2π j x_d/τ))
//
// f_c (V) compensates Coulomb friction (3.55) by the sign of the REFERENCE velocity, the
// a_j, b_j (V) the ripple's spatial harmonics at the plant's ripple pitch τ (4.15). Positions
// and velocities are the reference's x_d, v_d, not the measured x: the terms are then a pure
// feedforward (fixed before the trial, noise-free, outside the feedback loop, so the loop's
// stability stays the PID's), and x - x_d (µm) is negligible against τ/2π (11 mm for the LPM).
// The controller it gives is u = PID_eq[e] + u_nl(x_d, v_d) with PID_eq = PID1 + PID2 (4.13).
//
// Each extra column passes through the same H_f as e and Δu (both sides of (4.7)), so a Δu
// that IS such a controller's output is fitted exactly (to rounding).
// Units: e in µm, Δu and the coefficients in V, x_d in m, v_d in m/s, τ in m.
#pragma once

#include <Eigen/Core>

#include "learning/pid_autotuner.hpp"

namespace iterum::learning {

struct EquivalentTerms {
  int ripple_harmonics = 1;      // J; 0: the Coulomb term alone
  double ripple_period_m = 0.0;  // τ; must be > 0 when J > 0
  // Number of term coefficients: f_c, then a_1, b_1, ..., a_J, b_J.
  Eigen::Index count() const { return 1 + 2 * static_cast<Eigen::Index>(ripple_harmonics); }
};

// The term regressors at one sample, in the coefficient order above (out has count() rows).
void equivalent_term_regressors(const EquivalentTerms& terms, double x_d_m, double v_d_m_s,
                                Eigen::Ref<Eigen::VectorXd> out);

// The nonlinear feedforward u_nl(x_d, v_d) (V) of the given coefficients, per sample.
Eigen::VectorXd equivalent_feedforward_V(const EquivalentTerms& terms, const Eigen::Ref<const Eigen::VectorXd>& coefficients_V,
                                         const Eigen::Ref<const Eigen::VectorXd>& x_d_m,
                                         const Eigen::Ref<const Eigen::VectorXd>& v_d_m_s);

struct EquivalentFitResult {
  PidFitStatus status = PidFitStatus::kEmptyWindow;
  PidTheta pid2;                       // zero unless kOk
  Eigen::VectorXd coefficients_V;      // f_c, a_1, b_1, ...; empty unless kOk
  double residual_rms_V = 0.0;         // rms of U - Φθ̂ (filtered Δu units)
  double filtered_delta_u_rms_V = 0.0;
  double condition_number = 0.0;       // of the column-equilibrated ΦᵀΦ
  Eigen::Index samples_used = 0;
};

// (4.8)-(4.12) with the extra columns, over samples [first, first + count) (filters from
// sample 0, as PidAutotuner::fit). Throws std::invalid_argument on J < 0, or J > 0 without a
// positive finite τ; bad data are a status. Uses the tuner's filter, form and condition limit.
EquivalentFitResult fit_nonlinear_equivalent(const PidAutotuner& tuner, const EquivalentTerms& terms,
                                             const Eigen::Ref<const Eigen::VectorXd>& e_um,
                                             const Eigen::Ref<const Eigen::VectorXd>& delta_u_V,
                                             const Eigen::Ref<const Eigen::VectorXd>& x_d_m,
                                             const Eigen::Ref<const Eigen::VectorXd>& v_d_m_s, Eigen::Index first,
                                             Eigen::Index count);

}  // namespace iterum::learning
