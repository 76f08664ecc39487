#include "learning/cross_coupled_ilc.hpp"

namespace iterum::learning {

CrossCoupling::CrossCoupling(const LearningFilter& l, const QFilter& q, double sample_time_s)
    : filter_(l, q, sample_time_s) {}

UpdateStatus CrossCoupling::update(const Eigen::Ref<const Eigen::VectorXd>& e1,
                                   const Eigen::Ref<const Eigen::VectorXd>& e2, Eigen::Ref<Eigen::VectorXd> u1_next,
                                   Eigen::Ref<Eigen::VectorXd> u2_next) {
  const Eigen::Index n = e1.size();
  if (n < 1 || e2.size() != n || u1_next.size() != n || u2_next.size() != n) return UpdateStatus::kSizeMismatch;
  if (skew_.size() != n) {  // sized on the first trial, reused after
    skew_.resize(n);
    zero_ = Eigen::VectorXd::Zero(n);
    correction_.resize(n);
  }
  skew_ = e1 - e2;
  const UpdateStatus s = filter_.update(zero_, skew_, correction_);
  if (s != UpdateStatus::kOk) return s;
  u1_next += correction_;
  u2_next -= correction_;
  return UpdateStatus::kOk;
}

}  // namespace iterum::learning
