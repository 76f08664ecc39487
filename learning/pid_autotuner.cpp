#include "learning/pid_autotuner.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "learning/state_variable_filter.hpp"  // detail::small_matrix_exponential

namespace iterum::learning {
namespace {

void require_positive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string(what) + " must be positive and finite");
}

}  // namespace

EstimatorFilter::EstimatorFilter(double wn, double zeta, double h) {
  require_positive(wn, "EstimatorFilter: natural frequency");
  require_positive(zeta, "EstimatorFilter: damping ratio");
  require_positive(h, "EstimatorFilter: sample time");
  // ż0 = z1, ż1 = z2, ż2 = -ω² z1 - 2ζω z2 + ω² u: z1 = H_f u (thesis (4.16)), z0 its
  // integral, z2 its derivative. Exact ZOH: exp([[A B];[0 0]] h) = [[A_d B_d];[0 1]].
  Eigen::Matrix4d aug = Eigen::Matrix4d::Zero();
  aug(0, 1) = 1.0;
  aug(1, 2) = 1.0;
  aug(2, 1) = -wn * wn;
  aug(2, 2) = -2.0 * zeta * wn;
  aug(2, 3) = wn * wn;
  // The state-variable filter's exponential (bit for bit the one this file had): Eigen's
  // .exp() gives the same trials here but changes pid_tuning.json's gains in the last
  // digits (kp 0.743099134208927 -> 0.7430991342089218), so results would not be identical.
  const Eigen::Matrix4d e = detail::small_matrix_exponential<4>(aug * h);
  ad_ = e.topLeftCorner<3, 3>();
  bd_ = e.topRightCorner<3, 1>();
}

PidAutotuner::PidAutotuner(const PidAutotunerConfig& config)
    : cfg_(config),
      prototype_(config.filter_natural_frequency_rad_s, config.filter_damping_ratio, config.sample_time_s) {
  if (!(cfg_.max_condition_number >= 1.0)) throw std::invalid_argument("PidAutotuner: condition limit must be >= 1");
}

PidFitResult PidAutotuner::fit(const Eigen::Ref<const Eigen::VectorXd>& e_um,
                               const Eigen::Ref<const Eigen::VectorXd>& delta_u_V) const {
  return fit(e_um, delta_u_V, 0, e_um.size());
}

PidFitResult PidAutotuner::fit(const Eigen::Ref<const Eigen::VectorXd>& e_um,
                               const Eigen::Ref<const Eigen::VectorXd>& delta_u_V, Eigen::Index first,
                               Eigen::Index count) const {
  PidFitResult r;
  const Eigen::Index n = e_um.size();
  if (delta_u_V.size() != n) {
    r.status = PidFitStatus::kSizeMismatch;
    return r;
  }
  if (first < 0 || count <= 0 || first + count > n) {
    r.status = PidFitStatus::kEmptyWindow;
    return r;
  }
  if (!e_um.head(first + count).allFinite() || !delta_u_V.head(first + count).allFinite()) {
    r.status = PidFitStatus::kNonFinite;
    return r;
  }
  // One pass over the trial producing φ_f(k) and U(k) of (4.10)-(4.11), run twice.
  PidRegressorPass pass = regressor_pass();
  Eigen::Vector3d phi, theta;
  detail::two_pass_fit<Eigen::Matrix3d>(
      first, count, cfg_.max_condition_number, [&] { pass.reset(); },
      [&](Eigen::Index k) { return pass.next(e_um[k], delta_u_V[k], phi); }, phi, theta, r);
  if (r.status != PidFitStatus::kOk) return r;
  r.pid2 = {theta(0), theta(1), theta(2)};
  return r;
}

FinalPid combine_pid1_pid2(const PidTheta& pid1, const PidTheta& pid2) {
  FinalPid f;
  f.gains = {pid1.kp_V_per_um + pid2.kp_V_per_um, pid1.ki_V_per_um_s + pid2.ki_V_per_um_s,
             pid1.kd_V_s_per_um + pid2.kd_V_s_per_um};  // (4.13)
  const bool negative = f.gains.kp_V_per_um < 0.0 || f.gains.ki_V_per_um_s < 0.0 || f.gains.kd_V_s_per_um < 0.0;
  f.status = negative ? FinalPidStatus::kNegativeGain : FinalPidStatus::kOk;
  return f;
}

}  // namespace iterum::learning
