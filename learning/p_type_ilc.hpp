// P-type iterative learning control of thesis (3.7)-(3.8), acting on the reference.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iterum::learning {

enum class UpdateStatus { kOk, kSizeMismatch, kNonFinite };

class PTypeIlc {
 public:
  // shift_steps: how far ahead the error is read, e_i(t + shift); (3.8) uses 1, the
  // relative degree of the sampled closed loop from reference to position.
  PTypeIlc(double gain, int shift_steps) : gain_(gain), shift_(shift_steps) {
    if (!std::isfinite(gain_)) throw std::invalid_argument("PTypeIlc: gain must be finite");
    if (shift_ < 0) throw std::invalid_argument("PTypeIlc: shift must be >= 0");
  }

  double gain() const { return gain_; }
  int shift_steps() const { return shift_; }

  // (3.8): x_ILC,i+1(t) = x_ILC,i(t) + K e_i(t + shift). Where t + shift runs past the
  // end of the trial, the last error sample is used. next must not alias applied.
  UpdateStatus update(const Eigen::Ref<const Eigen::VectorXd>& applied_offset,
                      const Eigen::Ref<const Eigen::VectorXd>& error,
                      Eigen::Ref<Eigen::VectorXd> next_offset) const {
    const Eigen::Index n = error.size();
    if (applied_offset.size() != n || next_offset.size() != n || n == 0) return UpdateStatus::kSizeMismatch;
    if (!error.allFinite() || !applied_offset.allFinite()) return UpdateStatus::kNonFinite;
    for (Eigen::Index t = 0; t < n; ++t) {
      const Eigen::Index src = std::min<Eigen::Index>(t + shift_, n - 1);
      next_offset[t] = applied_offset[t] + gain_ * error[src];
    }
    return UpdateStatus::kOk;
  }

 private:
  double gain_;
  int shift_;
};

}  // namespace iterum::learning
