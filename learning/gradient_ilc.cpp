#include "learning/gradient_ilc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iterum::learning {

GradientIlc::GradientIlc(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C,
                         int relative_degree, double beta, Eigen::Index n_inputs)
    : beta_(beta), n_(n_inputs) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n || B.size() != n || C.size() != n) throw std::invalid_argument("GradientIlc: sizes of A, B, C");
  if (relative_degree < 1) throw std::invalid_argument("GradientIlc: relative degree must be >= 1");
  if (!(beta > 0.0) || !std::isfinite(beta)) throw std::invalid_argument("GradientIlc: beta must be > 0");
  if (n_inputs < 1) throw std::invalid_argument("GradientIlc: the trial window must hold a sample");
  at_ = A.transpose();
  ct_ = C.transpose();
  br_ = B;
  for (int i = 1; i < relative_degree; ++i) br_ = A * br_;  // A^{r-1} B
  mu_.setZero(n);
  scratch_.setZero(n);
}

GradientIlc::GradientIlc(const Eigen::VectorXd& markov, int relative_degree, double beta, Eigen::Index n_inputs)
    : beta_(beta), n_(n_inputs) {
  if (relative_degree < 1) throw std::invalid_argument("GradientIlc: relative degree must be >= 1");
  if (!(beta > 0.0) || !std::isfinite(beta)) throw std::invalid_argument("GradientIlc: beta must be > 0");
  if (n_inputs < 1) throw std::invalid_argument("GradientIlc: the trial window must hold a sample");
  if (markov.size() <= relative_degree || !markov.allFinite()) {
    throw std::invalid_argument("GradientIlc: the Markov parameters must be finite and reach the relative degree");
  }
  const Eigen::Index have = std::min<Eigen::Index>(n_inputs, markov.size() - relative_degree);
  markov_ = Eigen::VectorXd::Zero(n_inputs);
  markov_.head(have) = markov.segment(relative_degree, have);  // markov_[m] = g[m + r]
}

UpdateStatus GradientIlc::apply_transpose(const Eigen::Ref<const Eigen::VectorXd>& e, Eigen::Ref<Eigen::VectorXd> out) {
  if (e.size() != n_ || out.size() != n_) return UpdateStatus::kSizeMismatch;
  if (!e.allFinite()) return UpdateStatus::kNonFinite;
  if (markov_.size() > 0) {  // (G^T e)_j = sum_{k >= j} g[k - j + r] e_k
    for (Eigen::Index j = 0; j < n_; ++j) out[j] = markov_.head(n_ - j).dot(e.tail(n_ - j));
    return out.allFinite() ? UpdateStatus::kOk : UpdateStatus::kNonFinite;
  }
  mu_.setZero();
  for (Eigen::Index j = n_; j-- > 0;) {  // the adjoint, backwards in time
    scratch_.noalias() = at_ * mu_;
    mu_ = scratch_ + ct_ * e[j];
    out[j] = br_.dot(mu_);
  }
  return out.allFinite() ? UpdateStatus::kOk : UpdateStatus::kNonFinite;
}

UpdateStatus GradientIlc::update(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& e,
                                 Eigen::Ref<Eigen::VectorXd> next) {
  if (u.size() != n_ || next.size() != n_) return UpdateStatus::kSizeMismatch;
  if (!u.allFinite()) return UpdateStatus::kNonFinite;
  if (const auto s = apply_transpose(e, next); s != UpdateStatus::kOk) return s;
  next = u + beta_ * next;
  return UpdateStatus::kOk;
}

}  // namespace iterum::learning
