#include "learning/norm_optimal_ilc.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace iterum::learning {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("NormOptimalIlc: " + what); }

// Validated before any member is built (the model and the Riccati gains come after).
LiftedModel checked_model(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C,
                          int relative_degree, double q, double r, double s, Eigen::Index n_inputs) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n || B.size() != n || C.size() != n) fail("sizes of A, B, C");
  if (relative_degree < 1) fail("relative degree must be >= 1");
  if (!(q > 0.0) || !std::isfinite(q)) fail("q_weight must be positive and finite");
  if (!(r > 0.0) || !std::isfinite(r)) fail("r_weight must be positive and finite");
  if (!(s >= 0.0) || !std::isfinite(s)) fail("s_weight must be non-negative and finite");
  if (n_inputs < 1 || n_inputs > 100000000) fail("the trial window must hold a sample");
  LiftedModelOptions o;
  o.relative_degree = relative_degree;  // LiftedModel checks the lower Markov parameters vanish
  o.build_dense = false;
  return LiftedModel::time_invariant(A, Eigen::MatrixXd(B), Eigen::MatrixXd(C), Eigen::MatrixXd::Zero(1, 1),
                                     static_cast<int>(n_inputs), o);
}

}  // namespace

NormOptimalIlc::NormOptimalIlc(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C,
                               int relative_degree, double q_weight, double r_weight, double s_weight,
                               Eigen::Index n_inputs)
    : q_(q_weight),
      r_(r_weight),
      s_(s_weight),
      n_(n_inputs),
      model_(checked_model(A, B, C, relative_degree, q_weight, r_weight, s_weight, n_inputs)),
      riccati_(model_, (r_weight + s_weight) / q_weight) {}  // (NO-2): mu = (r + s) / q

UpdateStatus NormOptimalIlc::update(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& e,
                                    Eigen::Ref<Eigen::VectorXd> next) const {
  if (u.size() != n_ || e.size() != n_ || next.size() != n_) return UpdateStatus::kSizeMismatch;
  if (!u.allFinite() || !e.allFinite()) return UpdateStatus::kNonFinite;
  riccati_.solve(model_, e, next, -s_ / q_, u);  // du of (NO-2), v = -(s/q) u
  next += u;
  return next.allFinite() ? UpdateStatus::kOk : UpdateStatus::kNonFinite;
}

}  // namespace iterum::learning
