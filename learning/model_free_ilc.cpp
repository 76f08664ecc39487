#include "learning/model_free_ilc.hpp"

#include <cmath>
#include <stdexcept>

namespace iterum::learning {

ModelFreeIlc::ModelFreeIlc(double alpha, double beta, Eigen::Index n)
    : alpha_(alpha), beta_(beta), step_(beta / alpha), n_(n) {
  if (!(alpha > 0.0) || !std::isfinite(alpha)) throw std::invalid_argument("ModelFreeIlc: alpha must be > 0");
  if (!(beta > 0.0) || !std::isfinite(beta)) throw std::invalid_argument("ModelFreeIlc: beta must be > 0");
  if (!std::isfinite(step_)) throw std::invalid_argument("ModelFreeIlc: beta / alpha must be finite");
  if (n < 1) throw std::invalid_argument("ModelFreeIlc: the trial must hold a sample");
}

UpdateStatus ModelFreeIlc::mean_probe(const Eigen::Ref<const Eigen::VectorXd>& a, Eigen::Ref<Eigen::VectorXd> out) const {
  if (a.size() != n_ || out.size() != n_) return UpdateStatus::kSizeMismatch;
  if (!a.allFinite()) return UpdateStatus::kNonFinite;
  out.setConstant(a.mean());
  return UpdateStatus::kOk;
}

UpdateStatus ModelFreeIlc::perturbed_probe(const Eigen::Ref<const Eigen::VectorXd>& a,
                                           const Eigen::Ref<const Eigen::VectorXd>& e,
                                           Eigen::Ref<Eigen::VectorXd> out) const {
  if (a.size() != n_ || e.size() != n_ || out.size() != n_) return UpdateStatus::kSizeMismatch;
  if (!a.allFinite() || !e.allFinite()) return UpdateStatus::kNonFinite;
  const double mean = a.mean();  // before out is written: out may alias a
  out.array() = mean + alpha_ * e.reverse().array();
  return out.allFinite() ? UpdateStatus::kOk : UpdateStatus::kNonFinite;
}

UpdateStatus ModelFreeIlc::update(const Eigen::Ref<const Eigen::VectorXd>& a,
                                  const Eigen::Ref<const Eigen::VectorXd>& y_mean,
                                  const Eigen::Ref<const Eigen::VectorXd>& y_perturbed,
                                  Eigen::Ref<Eigen::VectorXd> next) const {
  if (a.size() != n_ || y_mean.size() != n_ || y_perturbed.size() != n_ || next.size() != n_) {
    return UpdateStatus::kSizeMismatch;
  }
  if (!a.allFinite() || !y_mean.allFinite() || !y_perturbed.allFinite()) return UpdateStatus::kNonFinite;
  next = a + step_ * (y_perturbed - y_mean).reverse();
  return next.allFinite() ? UpdateStatus::kOk : UpdateStatus::kNonFinite;
}

}  // namespace iterum::learning
