// Phase 2 of thesis chapter 4 (section 4.2.2): identify PID_2 by least squares from one
// trial of the ILC-augmented loop, then form the tuned PID = PID_1 + PID_2 (4.13).
//
// Which signals (Figures 4.2 and 4.3):
//   Figure 4.2: the ILC adds Δx_d,i to the reference (4.2) and PID_1 acts on
//     x'_d,i - x = (x_d - x) + Δx_d,i, so u = PID_1[e] + PID_1[Δx_d,i] with
//   e   = x_d - x, the tracking error to the ORIGINAL reference, as measured (µm);
//   Δu  = PID_1[Δx_d,i] (V): the output of the branch "ILC then PID_1 in series" that
//         Figure 4.3(a) draws in parallel with PID_1. By the linearity of PID_1 (both
//         runs from zero state at the trial start) this is the same signal as the total
//         control minus PID_1's response to e alone, u - PID_1[e]; the two descriptions
//         coincide. It is NOT the reference adjustment Δx_d itself (a position) and not
//         the total control u: (4.13)'s K_p = K_p1 + K_p2 = 0.045 + 0.7436 = 0.7886
//         confirms that PID_2 replaces only the parallel branch, input e, output Δu (4.4).
//   Both are recorded during the final ILC trial (the 20th in section 4.3) and both are
//   filtered by H_f(s) = ω²/(s² + 2ζωs + ω²), (4.16): ω = 40 rad/s, ζ = 1 (Figure 4.4).
//
// Regression (4.9)-(4.12): Δu_f = θᵀ φ_f, θ = [K_p2 K_i2 K_d2]ᵀ, θ̂ = (ΦᵀΦ)⁻¹ΦᵀU. Two
// realisations of the operators 1/p and p in φ_f = [H_f e, (1/p)H_f e, p H_f e] (4.10):
//   kSampledPid (default): 1/p and p are the rectangular sum I_k = I_{k-1} + h e_k and the
//     backward difference (e_k - e_{k-1})/h (0 on the first sample) that the sampled PID
//     uses (learning/pid_controller.hpp's conventions), applied before H_f. Then a Δu
//     that IS a sampled PID of e is fitted exactly (to rounding), i.e. Figure 4.3(b) is
//     made as close as possible to 4.3(a) for the PID that will actually run. Since H_f
//     and the difference commute, p H_f e is still the difference of the band-limited e_f,
//     which is the noise argument of section 4.2.2.
//   kContinuousTime: the literal state-variable form of (4.10): e drives the exact ZOH
//     discretisation of [ (1/p)H_f, H_f, p H_f ], whose states are ∫e_f, e_f, ė_f.
//     Fits the continuous gains of (4.4); differs from kSampledPid by O(h).
// Discretisation of H_f: exact zero-order hold of its state-space form (computed once by
// a matrix exponential), matching how the sampled e and Δu are held by the D/A; since
// the same filter is applied to both sides of (4.7), its discretisation only weights
// the fit and cannot bias it for an exact PID relation.
//
// Units: e in µm, Δu in V, gains in V/µm, V/(µm·s), V·s/µm (the thesis' units).
#pragma once

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <limits>

#include "learning/pid_controller.hpp"

namespace iterum::learning {

// θ of (4.4)/(4.5): the gains of a PID, also PID_1 and the final PID of (4.13).
using PidTheta = PidGains;

// Exact ZOH discretisation of the state-variable filter with states
// z = [(1/p)H_f u, H_f u, p H_f u] for H_f(s) = ω²/(s² + 2ζωs + ω²): z_{k+1} = A_d z_k + B_d u_k.
// After update(u_k) the getters return z_{k+1}, the filter state at the end of the hold
// of u_k; the autotuner uses that value as sample k of every filtered signal.
class EstimatorFilter {
 public:
  // Throws std::invalid_argument unless ω > 0, ζ > 0 and the sample time are finite and positive.
  EstimatorFilter(double natural_frequency_rad_s, double damping_ratio, double sample_time_s);

  void reset() { z_.setZero(); }
  void update(double input) { z_ = ad_ * z_ + bd_ * input; }  // thesis Figure 4.4, one sample
  double integral() const { return z_(0); }                   // (1/p) H_f u
  double output() const { return z_(1); }                     // H_f u
  double derivative() const { return z_(2); }                 // p H_f u
  const Eigen::Matrix3d& a_d() const { return ad_; }
  const Eigen::Vector3d& b_d() const { return bd_; }

 private:
  Eigen::Matrix3d ad_;
  Eigen::Vector3d bd_;
  Eigen::Vector3d z_ = Eigen::Vector3d::Zero();
};

enum class RegressorForm { kSampledPid, kContinuousTime };

// One pass over a trial producing, sample by sample, φ_f(k) of (4.10) and Δu_f(k) of (4.8),
// in the form chosen above (the filters start at rest: call reset() at the trial start).
// Shared by the linear fit and the nonlinear equivalent (learning/nonlinear_equivalent.hpp),
// so both regress on the very same PID columns.
class PidRegressorPass {
 public:
  PidRegressorPass(const EstimatorFilter& prototype, RegressorForm form, double sample_time_s)
      : fe_(prototype), fi_(prototype), fd_(prototype), fu_(prototype), sampled_(form == RegressorForm::kSampledPid),
        h_(sample_time_s) {}
  void reset() {
    fe_.reset();
    fi_.reset();
    fd_.reset();
    fu_.reset();
    integral_um_s_ = 0.0;
    previous_e_um_ = 0.0;
    k_ = 0;
  }
  // Sample k (counted since reset()): e (µm), Δu (V) in; φ_f(k) out; returns Δu_f(k).
  double next(double e, double delta_u, Eigen::Vector3d& phi) {
    fe_.update(e);
    fu_.update(delta_u);
    if (sampled_) {
      integral_um_s_ += h_ * e;
      const double diff_um_s = k_ > 0 ? (e - previous_e_um_) / h_ : 0.0;
      previous_e_um_ = e;
      fi_.update(integral_um_s_);
      fd_.update(diff_um_s);
      phi << fe_.output(), fi_.output(), fd_.output();
    } else {
      phi << fe_.output(), fe_.integral(), fe_.derivative();  // (4.10)
    }
    ++k_;
    return fu_.output();  // Δu_f of (4.8)
  }

 private:
  EstimatorFilter fe_, fi_, fd_, fu_;
  bool sampled_;
  double h_;
  double integral_um_s_ = 0.0, previous_e_um_ = 0.0;
  long k_ = 0;
};

struct PidAutotunerConfig {
  double sample_time_s = 0.0;
  double filter_natural_frequency_rad_s = 40.0;  // (4.16): 1600 = 40²
  double filter_damping_ratio = 1.0;             // (4.16): 80 = 2·1·40
  RegressorForm regressor_form = RegressorForm::kSampledPid;
  // Of the column-equilibrated ΦᵀΦ; above it the fit is refused (e.g. e ≡ 0).
  double max_condition_number = 1e12;
};

enum class PidFitStatus { kOk, kSizeMismatch, kEmptyWindow, kNonFinite, kIllConditioned };

namespace detail {
// (4.12) with column equilibration: θ = D (D ΦᵀΦ D)⁻¹ D ΦᵀU, D = diag(ΦᵀΦ)^-1/2, refused
// (kIllConditioned) above the condition limit of D ΦᵀΦ D. For the PID fit's 3 x 3 and the
// nonlinear equivalent's larger normal equations alike.
template <class Matrix, class Vector>
PidFitStatus equilibrated_least_squares(const Matrix& ptp, const Vector& ptu, double max_condition_number,
                                        Vector& theta, double& condition_number) {
  const Vector diag = ptp.diagonal();
  if (!(diag.minCoeff() > 0.0) || !diag.allFinite()) {
    condition_number = std::numeric_limits<double>::infinity();
    return PidFitStatus::kIllConditioned;
  }
  const Vector d = diag.cwiseSqrt().cwiseInverse();
  const Matrix scaled = d.asDiagonal() * ptp * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(scaled, Eigen::EigenvaluesOnly);
  const double lmin = eig.eigenvalues()(0), lmax = eig.eigenvalues()(ptp.rows() - 1);
  condition_number = lmin > 0.0 ? lmax / lmin : std::numeric_limits<double>::infinity();
  if (!(condition_number <= max_condition_number)) return PidFitStatus::kIllConditioned;
  theta = d.asDiagonal() * scaled.ldlt().solve(d.asDiagonal() * ptu);
  return theta.allFinite() ? PidFitStatus::kOk : PidFitStatus::kIllConditioned;
}

// (4.11)-(4.12) over samples [first, first + count) of one regressor pass: begin()
// restarts it (filters at rest), next(k) returns U(k) and leaves φ_f(k) in `phi`; the
// filters run from sample 0. Two passes, the normal equations then the residual, so nothing
// of length N is kept. Fills r's samples_used, filtered_delta_u_rms_V, condition_number,
// status and residual_rms_V (the PID fit's and the nonlinear equivalent's results); θ̂ in
// `theta` when kOk.
template <class Matrix, class Vector, class Begin, class Next, class Result>
void two_pass_fit(Eigen::Index first, Eigen::Index count, double max_condition_number, Begin begin, Next next,
                  const Vector& phi, Vector& theta, Result& r) {
  Matrix ptp = Matrix::Zero(phi.size(), phi.size());
  Vector ptu = Vector::Zero(phi.size());
  double utu = 0.0;
  begin();
  for (Eigen::Index k = 0; k < first + count; ++k) {
    const double u = next(k);
    if (k < first) continue;
    ptp.noalias() += phi * phi.transpose();
    ptu += phi * u;
    utu += u * u;
  }
  r.samples_used = count;
  r.filtered_delta_u_rms_V = std::sqrt(utu / static_cast<double>(count));
  r.status = equilibrated_least_squares(ptp, ptu, max_condition_number, theta, r.condition_number);
  if (r.status != PidFitStatus::kOk) return;
  double sum_sq = 0.0;
  begin();
  for (Eigen::Index k = 0; k < first + count; ++k) {
    const double u = next(k);
    if (k < first) continue;
    const double res = u - phi.dot(theta);
    sum_sq += res * res;
  }
  r.residual_rms_V = std::sqrt(sum_sq / static_cast<double>(count));
}
}  // namespace detail

struct PidFitResult {
  PidFitStatus status = PidFitStatus::kEmptyWindow;
  PidTheta pid2;                    // θ̂ of (4.12); zero unless kOk
  double residual_rms_V = 0.0;      // rms of U - Φθ̂ (filtered Δu units)
  double filtered_delta_u_rms_V = 0.0;  // rms of U, to judge the residual against
  double condition_number = 0.0;    // of the equilibrated ΦᵀΦ
  Eigen::Index samples_used = 0;    // N of (4.11)
};

class PidAutotuner {
 public:
  // Throws std::invalid_argument on a non-positive sample time or filter parameters, or
  // a condition limit below 1.
  explicit PidAutotuner(const PidAutotunerConfig& config);

  // (4.8)-(4.12) on a whole trial: e (µm) and Δu (V) as defined above, same length.
  PidFitResult fit(const Eigen::Ref<const Eigen::VectorXd>& e_um,
                   const Eigen::Ref<const Eigen::VectorXd>& delta_u_V) const;
  // As above, but only samples [first, first + count) enter (4.11); the filters still run
  // from sample 0 (zero initial state at the trial start, as the ∫_0^t of (4.4)), and
  // samples after the window are not read. Not in the thesis (which fits the whole
  // cycle); useful to leave out non-PID-like stretches such as friction reversals.
  PidFitResult fit(const Eigen::Ref<const Eigen::VectorXd>& e_um, const Eigen::Ref<const Eigen::VectorXd>& delta_u_V,
                   Eigen::Index first, Eigen::Index count) const;

  const PidAutotunerConfig& config() const { return cfg_; }
  const EstimatorFilter& filter() const { return prototype_; }  // H_f, discretised, at rest
  // The regressor pass of this tuner's filter and form (a copy: no allocation).
  PidRegressorPass regressor_pass() const {
    return PidRegressorPass(prototype_, cfg_.regressor_form, cfg_.sample_time_s);
  }

 private:
  PidAutotunerConfig cfg_;
  EstimatorFilter prototype_;  // discretised once; copied (no allocation) per fit
};

enum class FinalPidStatus {
  kOk,
  kNegativeGain  // some K_1 + K_2 < 0: not a PID to deploy (PidController refuses it too)
};

struct FinalPid {
  FinalPidStatus status = FinalPidStatus::kOk;
  PidTheta gains;
};

// Thesis (4.13), read as K_i = K_i1 + K_i2 (the print's "K_i1 + K_i1" is a typo: the
// section 4.3 numbers give 0.2912 = 0.03 + 0.2612).
FinalPid combine_pid1_pid2(const PidTheta& pid1, const PidTheta& pid2);

}  // namespace iterum::learning
