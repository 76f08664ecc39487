#include "learning/filtered_ilc.hpp"

#include <cmath>
#include <stdexcept>

namespace iterum::learning {

FilteredIlc::FilteredIlc(const LearningFilter& l, const QFilter& q, double sample_time_s) : l_(l), h_(sample_time_s) {
  if (!std::isfinite(l.gamma_p) || !std::isfinite(l.gamma_d)) throw std::invalid_argument("FilteredIlc: gains must be finite");
  if (l.lead < 0) throw std::invalid_argument("FilteredIlc: lead must be >= 0");
  if (l.gamma_d != 0.0 && l.lead < 1) {
    throw std::invalid_argument("FilteredIlc: the derivative term needs lead >= 1 (it reads e(t + lead - 1))");
  }
  if (!(sample_time_s > 0.0)) throw std::invalid_argument("FilteredIlc: sample time must be > 0");
  if (q.order < 0) throw std::invalid_argument("FilteredIlc: Q-filter order must be >= 0");
  if (q.order > 0) q_.emplace(q.order, q.cutoff_hz, sample_time_s);
}

FilteredIlc::FilteredIlc(const ModelInverseFilter& inverse, double gain, const QFilter& q, double sample_time_s)
    : FilteredIlc(LearningFilter{gain, 0.0, 0}, q, sample_time_s) {
  inverse_.emplace(inverse);
}

UpdateStatus FilteredIlc::update(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& e,
                                 Eigen::Ref<Eigen::VectorXd> next) {
  const Eigen::Index n = u.size();
  if (n == 0 || e.size() != n || next.size() != n) return UpdateStatus::kSizeMismatch;
  if (!u.allFinite() || !e.allFinite()) return UpdateStatus::kNonFinite;
  auto at = [&](Eigen::Index k) { return e[std::min(k, n - 1)]; };  // past the end: the last sample
  if (unfiltered_.size() != n) unfiltered_.resize(n);
  if (inverse_) {
    if (n <= inverse_->relative_degree()) return UpdateStatus::kSizeMismatch;
    if (inverse_of_e_.size() != n) inverse_of_e_.resize(n);
    inverse_->apply(e, inverse_of_e_);
    unfiltered_ = u + l_.gamma_p * inverse_of_e_;
  }
  for (Eigen::Index k = 0; !inverse_ && k < n; ++k) {
    const Eigen::Index ahead = k + l_.lead;
    double le = l_.gamma_p * at(ahead);
    if (l_.gamma_d != 0.0) le += l_.gamma_d * (at(ahead) - at(ahead - 1));
    unfiltered_[k] = u[k] + le;
  }
  if (q_) {
    q_->apply(unfiltered_, next);
  } else {
    next = unfiltered_;
  }
  return next.allFinite() ? UpdateStatus::kOk : UpdateStatus::kNonFinite;
}

std::complex<double> FilteredIlc::l_response(double w) const {
  if (inverse_) return l_.gamma_p * inverse_->response(w, h_);
  const std::complex<double> z1 = std::polar(1.0, -w * h_);  // z^-1
  return std::polar(1.0, w * h_ * l_.lead) * (l_.gamma_p + l_.gamma_d * (1.0 - z1));
}

}  // namespace iterum::learning
