// Filtered ("heuristic") ILC: u_{i+1} = Q (u_i + L e_i), the law of MATLAB's Iterative
// Learning Control block (model-free form, R2024b) and of IterativeLearningControl2.jl's
// HeuristicILC (Bristow, Tharayil and Alleyne, IEEE CSM 2006, eq. (9)):
//  - L, the learning filter: a gain with a phase lead of `lead` samples, γ e_i(t + lead),
//    which is P-type ILC (3.8); or PD-type, γ_p e_i(t + lead) + γ_d (e_i(t + lead) - e_i(t + lead - 1)),
//    MATLAB's form with its lead of one sample generalised;
//  - or the model inverse of an LTI nominal model (ModelInverseFilter: the exact inverse when
//    minimum phase, Tomizuka's ZPETC otherwise), times a gain γ (1: one trial learns the window);
//  - Q, the robustness filter: a zero-phase Butterworth low-pass over the trial
//    (ZeroPhaseLowPass), or none (Q = 1: the unfiltered law).
// Where t + lead runs past the trial's end the last error sample is used (as PTypeIlc does).
// u is whatever is learned: a reference offset (chapters 3-4) or a feedforward input
// (chapters 5-6).
#pragma once

#include <complex>
#include <optional>

#include <Eigen/Core>

#include "learning/model_inverse_filter.hpp"
#include "learning/p_type_ilc.hpp"  // UpdateStatus
#include "learning/zero_phase_filter.hpp"

namespace iterum::learning {

struct LearningFilter {
  double gamma_p = 0.0;  // γ_p: the gain on e(t + lead)
  double gamma_d = 0.0;  // γ_d: the gain on the difference e(t + lead) - e(t + lead - 1); 0: P-type
  int lead = 1;          // phase lead in samples, >= 0 (>= 1 when gamma_d != 0)
};

struct QFilter {
  int order = 0;           // 0: no Q-filter
  double cutoff_hz = 0.0;  // Butterworth cutoff
};

class FilteredIlc {
 public:
  // Throws std::invalid_argument on non-finite gains, a negative lead, a derivative term
  // without a sample before t + lead, or a Q-filter ZeroPhaseLowPass refuses.
  FilteredIlc(const LearningFilter& l, const QFilter& q, double sample_time_s);
  // L = gain times the model inverse. Throws as above on a non-finite gain or a bad Q.
  FilteredIlc(const ModelInverseFilter& inverse, double gain, const QFilter& q, double sample_time_s);

  const LearningFilter& learning_filter() const { return l_; }  // gamma_p: the inverse's gain
  const ModelInverseFilter* model_inverse() const { return inverse_ ? &*inverse_ : nullptr; }
  bool has_q_filter() const { return q_.has_value(); }

  // u_{i+1} = Q (u_i + L e_i). next must not alias u; sizes equal and >= 1.
  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& error,
                      Eigen::Ref<Eigen::VectorXd> next);

  // The frequency responses the convergence condition needs (long trials):
  // L(e^{jwh}) = e^{j w lead h} (γ_p + γ_d (1 - e^{-jwh})) (or γ times the inverse's), and Q's zero-phase |H|^2 (1 without Q).
  std::complex<double> l_response(double w_rad_s) const;
  double q_gain(double w_rad_s) const { return q_ ? q_->zero_phase_gain(w_rad_s) : 1.0; }

 private:
  LearningFilter l_;
  double h_;
  std::optional<ZeroPhaseLowPass> q_;
  std::optional<ModelInverseFilter> inverse_;
  Eigen::VectorXd unfiltered_, inverse_of_e_;
};

}  // namespace iterum::learning
