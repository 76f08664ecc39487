#include "learning/predictive_ilc.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace iterum::learning {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

void check_weights(int horizon, double gamma, const char* who) {
  if (horizon < 1) fail(std::string(who) + ": prediction horizon h must be >= 1");
  if (!(gamma > 0.0) || !std::isfinite(gamma)) fail(std::string(who) + ": gamma must be positive and finite");
}

// b (a G'G + gamma I)^-1 G', via a Cholesky factor of the symmetric positive definite
// a G'G + gamma I (only its lower triangle is formed).
Eigen::MatrixXd dense_learning_matrix(const Eigen::MatrixXd& G, double a, double b, double gamma) {
  const Eigen::Index cols = G.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(cols, cols) * gamma;
  M.selfadjointView<Eigen::Lower>().rankUpdate(G.transpose(), a);
  const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(M);
  if (llt.info() != Eigen::Success) fail("PredictiveIlc: a G'G + gamma I is not positive definite (non-finite G?)");
  Eigen::MatrixXd L = llt.solve(G.transpose());
  L *= b;
  return L;
}

}  // namespace

double predictive_a(int h) {
  if (h < 1) fail("predictive_a: horizon must be >= 1");
  return h * (h + 1.0) * (2.0 * h + 1.0) / 6.0;  // (6.17)
}

double predictive_b(int h) {
  if (h < 1) fail("predictive_b: horizon must be >= 1");
  return h * (h + 1.0) / 2.0;  // (6.19)
}

// ---- PredictiveIlc ---------------------------------------------------------------------

PredictiveIlc::PredictiveIlc(const LiftedModel& model, int horizon, double gamma, PredictiveIlcSolver solver)
    : model_(model.structure_only()), horizon_(horizon), gamma_(gamma), solver_(solver) {
  check_weights(horizon, gamma, "PredictiveIlc");
  a_ = predictive_a(horizon);
  b_ = predictive_b(horizon);
  x_.setZero(model_.states());
  xn_.setZero(model_.states());

  if (solver_ == PredictiveIlcSolver::kDense) {
    if (!model.has_dense()) fail("PredictiveIlc: kDense needs a LiftedModel built with build_dense = true");
    L_ = dense_learning_matrix(model.G(), a_, b_, gamma_);
    return;
  }
  // kRiccati: du = (b/a) argmin ||e - G du||^2 + mu ||du||^2, mu = gamma / a.
  riccati_.emplace(model_, gamma_ / a_);
}

const Eigen::MatrixXd& PredictiveIlc::learning_matrix() const {
  if (solver_ != PredictiveIlcSolver::kDense) throw std::logic_error("PredictiveIlc: learning_matrix() needs kDense");
  return L_;
}

UpdateStatus PredictiveIlc::increment(const Eigen::Ref<const Eigen::VectorXd>& error,
                                      Eigen::Ref<Eigen::VectorXd> du) const {
  if (error.size() != error_size() || du.size() != input_size()) return UpdateStatus::kSizeMismatch;
  if (!error.allFinite()) return UpdateStatus::kNonFinite;
  if (solver_ == PredictiveIlcSolver::kDense) {
    du.noalias() = L_ * error;  // (6.20)
  } else {
    riccati_->solve(model_, error, du);
    du *= b_ / a_;
  }
  return UpdateStatus::kOk;
}

UpdateStatus PredictiveIlc::update(const Eigen::Ref<const Eigen::VectorXd>& u,
                                   const Eigen::Ref<const Eigen::VectorXd>& error,
                                   Eigen::Ref<Eigen::VectorXd> next) const {
  if (u.size() != input_size()) return UpdateStatus::kSizeMismatch;
  if (!u.allFinite()) return UpdateStatus::kNonFinite;
  const UpdateStatus status = increment(error, next);
  if (status != UpdateStatus::kOk) return status;
  next += u;  // (6.20): u_{i+1} = u_i + du
  return UpdateStatus::kOk;
}

UpdateStatus PredictiveIlc::apply_model(const Eigen::Ref<const Eigen::VectorXd>& du,
                                        Eigen::Ref<Eigen::VectorXd> y) const {
  if (du.size() != input_size() || y.size() != error_size()) return UpdateStatus::kSizeMismatch;
  if (!du.allFinite()) return UpdateStatus::kNonFinite;
  const Eigen::Index p = model_.inputs(), q = model_.outputs();
  x_.setZero();
  for (int t = 0; t < model_.trial_samples(); ++t) {
    const auto dut = du.segment(Eigen::Index{t} * p, p);
    auto yt = y.segment(Eigen::Index{t} * q, q);
    yt.noalias() = model_.shifted_C(t) * x_;
    yt.noalias() += model_.shifted_D(t) * dut;
    xn_.noalias() = model_.A(t) * x_;
    xn_.noalias() += model_.B(t) * dut;
    x_.swap(xn_);
  }
  return UpdateStatus::kOk;
}

// ---- PredictiveIlcObserver -------------------------------------------------------------

PredictiveIlcObserver::PredictiveIlcObserver(const LiftedModel& model, int horizon, double gamma, double filter_gain,
                                             PredictiveIlcSolver solver)
    : law_(model, horizon, gamma, solver), k_scalar_(filter_gain) {
  if (!std::isfinite(filter_gain)) fail("PredictiveIlcObserver: filter gain must be finite");
  estimate_.setZero(law_.error_size());
  predicted_.setZero(law_.error_size());
  candidate_.setZero(law_.error_size());
  previous_u_.setZero(law_.input_size());
  du_.setZero(law_.input_size());
}

PredictiveIlcObserver::PredictiveIlcObserver(const LiftedModel& model, int horizon, double gamma,
                                             const Eigen::MatrixXd& filter_gain, PredictiveIlcSolver solver)
    : PredictiveIlcObserver(model, horizon, gamma, 0.0, solver) {
  const Eigen::Index m = law_.error_size();
  if (filter_gain.rows() != m || filter_gain.cols() != m) fail("PredictiveIlcObserver: K must be (N m) x (N m)");
  if (!filter_gain.allFinite()) fail("PredictiveIlcObserver: K must be finite");
  k_matrix_ = filter_gain;
}

UpdateStatus PredictiveIlcObserver::update(const Eigen::Ref<const Eigen::VectorXd>& u,
                                           const Eigen::Ref<const Eigen::VectorXd>& error,
                                           Eigen::Ref<Eigen::VectorXd> next) {
  if (u.size() != law_.input_size() || error.size() != law_.error_size() || next.size() != law_.input_size()) {
    return UpdateStatus::kSizeMismatch;
  }
  if (!u.allFinite() || !error.allFinite()) return UpdateStatus::kNonFinite;
  if (has_prior_) {
    du_ = u - previous_u_;
    law_.apply_model(du_, predicted_);
    predicted_ = estimate_ - predicted_;  // (6.22): e_{i/i-1} = e_{i-1/i-1} - G du_i
  } else {
    predicted_ = error;  // no prior: e_{0/-1} = e_0
  }
  // (6.23): e_{i/i} = e_{i/i-1} + K (e_i - e_{i/i-1}), built in candidate_ and kept only
  // if the update succeeds.
  if (k_matrix_.size() == 0) {
    candidate_ = predicted_ + k_scalar_ * (error - predicted_);
  } else {
    candidate_ = error - predicted_;
    predicted_.noalias() += k_matrix_ * candidate_;
    candidate_.swap(predicted_);
  }
  const UpdateStatus status = law_.update(u, candidate_, next);  // (6.21)
  if (status != UpdateStatus::kOk) return status;
  estimate_.swap(candidate_);
  previous_u_ = u;
  has_prior_ = true;
  return UpdateStatus::kOk;
}

void PredictiveIlcObserver::restore(bool has_prior, const Eigen::VectorXd& error_estimate,
                                    const Eigen::VectorXd& previous_input) {
  if (has_prior && (error_estimate.size() != law_.error_size() || previous_input.size() != law_.input_size())) {
    throw std::invalid_argument("PredictiveIlcObserver::restore: state of another size");
  }
  has_prior_ = has_prior;
  estimate_ = has_prior ? error_estimate : Eigen::VectorXd();
  previous_u_ = has_prior ? previous_input : Eigen::VectorXd();
}

// ---- Theorem 6.1 -----------------------------------------------------------------------

Eigen::MatrixXd closed_loop_matrix(const Eigen::MatrixXd& G, int horizon, double gamma) {
  check_weights(horizon, gamma, "closed_loop_matrix");
  if (G.size() == 0) fail("closed_loop_matrix: empty G");
  const Eigen::MatrixXd L = dense_learning_matrix(G, predictive_a(horizon), predictive_b(horizon), gamma);
  Eigen::MatrixXd E = Eigen::MatrixXd::Identity(G.rows(), G.rows());
  E.noalias() -= G * L;  // (6.24)
  return E;
}

Eigen::MatrixXd closed_loop_matrix(const Eigen::MatrixXd& G_true, const PredictiveIlc& law) {
  const Eigen::MatrixXd& L = law.learning_matrix();
  if (G_true.rows() != L.cols() || G_true.cols() != L.rows()) fail("closed_loop_matrix: G_true does not fit the law");
  Eigen::MatrixXd E = Eigen::MatrixXd::Identity(G_true.rows(), G_true.rows());
  E.noalias() -= G_true * L;  // e_{i+1} = (I - G_true L) e_i
  return E;
}

Eigen::VectorXcd closed_loop_eigenvalues(const Eigen::MatrixXd& E) {
  if (E.rows() != E.cols() || E.size() == 0) fail("closed_loop_eigenvalues: E must be square and non-empty");
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(E, false);
  if (solver.info() != Eigen::Success) throw std::runtime_error("closed_loop_eigenvalues: no convergence");
  return solver.eigenvalues();
}

double spectral_radius(const Eigen::MatrixXd& E) { return closed_loop_eigenvalues(E).cwiseAbs().maxCoeff(); }

Eigen::VectorXd theorem_6_1_eigenvalues(const Eigen::MatrixXd& G, int horizon, double gamma) {
  check_weights(horizon, gamma, "theorem_6_1_eigenvalues");
  if (G.size() == 0) fail("theorem_6_1_eigenvalues: empty G");
  const double a = predictive_a(horizon), b = predictive_b(horizon), mu = gamma / a;
  const Eigen::VectorXd sigma = Eigen::BDCSVD<Eigen::MatrixXd>(G).singularValues();
  Eigen::VectorXd lambda = Eigen::VectorXd::Ones(G.rows());  // rank-deficient directions: 1
  for (Eigen::Index k = 0; k < sigma.size(); ++k) {
    const double s2 = sigma[k] * sigma[k];
    lambda[k] = 1.0 - (b / a) * s2 / (s2 + mu);  // = 1 - (b/a) / (1 + (gamma/a) / sigma^2)
  }
  std::sort(lambda.data(), lambda.data() + lambda.size());
  return lambda;
}

// ---- Theorem 6.2 -----------------------------------------------------------------------

double matrix_norm(const Eigen::MatrixXd& M, MatrixNorm norm) {
  if (M.size() == 0) return 0.0;
  if (norm == MatrixNorm::kInfinity) return M.cwiseAbs().rowwise().sum().maxCoeff();
  return Eigen::BDCSVD<Eigen::MatrixXd>(M).singularValues()(0);
}

Eigen::MatrixXd lyapunov_solution(const Eigen::MatrixXd& E) {
  if (E.rows() != E.cols() || E.size() == 0) fail("lyapunov_solution: E must be square and non-empty");
  if ((E - E.transpose()).norm() > 1e-9 * E.norm()) fail("lyapunov_solution: E must be symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (E + E.transpose()));
  const Eigen::VectorXd lambda = eig.eigenvalues();
  if (!(lambda.cwiseAbs().maxCoeff() < 1.0)) fail("lyapunov_solution: spectral radius of E must be < 1");
  const Eigen::VectorXd w = (1.0 - lambda.array().square()).inverse().matrix();
  return eig.eigenvectors() * w.asDiagonal() * eig.eigenvectors().transpose();  // (6.28)
}

ModelErrorBound theorem_6_2_bound(const Eigen::MatrixXd& G, int horizon, double gamma, MatrixNorm norm) {
  check_weights(horizon, gamma, "theorem_6_2_bound");
  if (G.size() == 0) fail("theorem_6_2_bound: empty G");
  const double a = predictive_a(horizon), b = predictive_b(horizon), mu = gamma / a;
  // E of (6.24) and P of (6.28) from the SVD G = U S V': E = U diag(lambda) U' with
  // 1 - lambda = (b/a) s^2 / (s^2 + mu), computed directly so that lambda close to 1 (small
  // singular values) keeps its relative accuracy in 1 / (1 - lambda^2).
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(G, Eigen::ComputeFullU);
  const Eigen::VectorXd sigma = svd.singularValues();
  const Eigen::Index rows = G.rows();
  if (sigma.size() < rows || !(sigma.minCoeff() > 0.0)) fail("theorem_6_2_bound: G must have full row rank");
  Eigen::VectorXd lambda(rows), p_diag(rows);
  for (Eigen::Index k = 0; k < rows; ++k) {
    const double s2 = sigma[k] * sigma[k];
    const double one_minus = (b / a) * s2 / (s2 + mu);
    lambda[k] = 1.0 - one_minus;
    const double denom = one_minus * (1.0 + lambda[k]);  // 1 - lambda^2
    if (!(denom > 0.0)) fail("theorem_6_2_bound: E is not asymptotically stable in floating point");
    p_diag[k] = 1.0 / denom;
  }
  const Eigen::MatrixXd& U = svd.matrixU();
  const Eigen::MatrixXd P = U * p_diag.asDiagonal() * U.transpose();
  const Eigen::MatrixXd EtP = U * (lambda.cwiseProduct(p_diag)).asDiagonal() * U.transpose();  // E'P
  const Eigen::MatrixXd H = dense_learning_matrix(G, a, 1.0, gamma);  // (a G'G + gamma I)^-1 G'

  ModelErrorBound out;
  const double h_norm = matrix_norm(H, norm);
  out.P_norm = matrix_norm(P, norm);
  out.c = matrix_norm(EtP, norm) * h_norm;  // (6.30)
  out.d = h_norm * h_norm * out.P_norm;     // (6.31)
  const double root = std::sqrt(out.c * out.c + out.d);
  out.phi_lower = (-out.c - root) / out.d;  // (6.29)
  out.phi_upper = 1.0 / (out.c + root);     // (6.29) (-c + sqrt(c^2 + d)) / d, without cancellation
  out.phi_upper_with_b = out.phi_upper / b;
  return out;
}

}  // namespace iterum::learning
