// Standard recursive least squares of thesis (2.21)-(2.23) for a scalar measurement
// y(t) = φᵀ(t) θ + noise, with fixed dimension N (fixed-size Eigen types: no allocation).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

namespace iterum::learning {

enum class RlsStatus {
  kOk,
  kNonFiniteInput,          // φ or y not finite: nothing changed
  kLostPositiveDefiniteness  // the new P would not be symmetric positive definite: nothing changed
};

template <int N>
class RlsEstimator {
  static_assert(N >= 1, "RlsEstimator: dimension must be >= 1");

 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  // θ̂(0), P(0). P(0) must be symmetric positive definite (thesis 2.4.2: "positive definite
  // and sufficiently large"); throws std::invalid_argument otherwise.
  RlsEstimator(const Vector& initial_estimate, const Matrix& initial_covariance)
      : theta0_(initial_estimate), p0_(initial_covariance) {
    if (!theta0_.allFinite()) throw std::invalid_argument("RlsEstimator: initial estimate must be finite");
    if (!p0_.allFinite()) throw std::invalid_argument("RlsEstimator: initial covariance must be finite");
    if (!p0_.isApprox(p0_.transpose(), 1e-12)) {
      throw std::invalid_argument("RlsEstimator: initial covariance must be symmetric");
    }
    if (!positive_definite(p0_)) throw std::invalid_argument("RlsEstimator: initial covariance must be positive definite");
    reset();
  }

  void reset() {
    theta_ = theta0_;
    p_ = p0_;
    last_prediction_error_ = 0.0;
  }

  const Vector& estimate() const { return theta_; }
  const Matrix& covariance() const { return p_; }
  // y - φᵀ θ̂(t-1) of the last accepted update.
  double last_prediction_error() const { return last_prediction_error_; }

  // One step with regressor φ(t) and measurement y(t). On a status other than kOk the
  // estimate and covariance are left as they were.
  RlsStatus update(const Vector& regressor, double measurement) {
    if (!regressor.allFinite() || !std::isfinite(measurement)) return RlsStatus::kNonFiniteInput;
    const Vector p_phi = p_ * regressor;
    const double denominator = 1.0 + regressor.dot(p_phi);  // scalar 1 + φᵀPφ of (2.22)
    if (!(denominator > 0.0) || !std::isfinite(denominator)) return RlsStatus::kLostPositiveDefiniteness;
    const Vector gain = p_phi / denominator;  // thesis (2.22)
    // thesis (2.23): P(t) = P(t-1) - Pφ (1 + φᵀPφ)⁻¹ φᵀP, symmetrised against round-off.
    Matrix next_p = p_ - gain * p_phi.transpose();
    next_p = 0.5 * (next_p + next_p.transpose()).eval();
    if (!next_p.allFinite() || !positive_definite(next_p)) return RlsStatus::kLostPositiveDefiniteness;
    const double prediction_error = measurement - regressor.dot(theta_);
    const Vector next_theta = theta_ + gain * prediction_error;  // thesis (2.21)
    if (!next_theta.allFinite()) return RlsStatus::kNonFiniteInput;
    theta_ = next_theta;
    p_ = next_p;
    last_prediction_error_ = prediction_error;
    return RlsStatus::kOk;
  }

 private:
  static bool positive_definite(const Matrix& m) {
    const Eigen::LLT<Matrix> llt(m);
    return llt.info() == Eigen::Success;
  }

  Vector theta0_;
  Matrix p0_;
  Vector theta_;
  Matrix p_;
  double last_prediction_error_ = 0.0;
};

}  // namespace iterum::learning
