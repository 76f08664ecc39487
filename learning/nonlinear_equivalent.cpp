#include "learning/nonlinear_equivalent.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace iterum::learning {
namespace {

void check_terms(const EquivalentTerms& t) {
  if (t.ripple_harmonics < 0) throw std::invalid_argument("EquivalentTerms: ripple harmonics must be >= 0");
  if (t.ripple_harmonics > 0 && !(t.ripple_period_m > 0.0 && std::isfinite(t.ripple_period_m))) {
    throw std::invalid_argument("EquivalentTerms: the ripple period must be positive and finite");
  }
}

}  // namespace

void equivalent_term_regressors(const EquivalentTerms& t, double x_d_m, double v_d_m_s, Eigen::Ref<Eigen::VectorXd> out) {
  out[0] = v_d_m_s > 0.0 ? 1.0 : v_d_m_s < 0.0 ? -1.0 : 0.0;  // sign(v_d): Coulomb friction (3.55)
  constexpr double kTwoPi = 6.283185307179586;
  for (int j = 1; j <= t.ripple_harmonics; ++j) {
    const double phase = kTwoPi * j * x_d_m / t.ripple_period_m;  // (4.15)'s 2π x/τ, harmonic j
    out[2 * j - 1] = std::sin(phase);
    out[2 * j] = std::cos(phase);
  }
}

Eigen::VectorXd equivalent_feedforward_V(const EquivalentTerms& t, const Eigen::Ref<const Eigen::VectorXd>& c,
                                         const Eigen::Ref<const Eigen::VectorXd>& x_d_m,
                                         const Eigen::Ref<const Eigen::VectorXd>& v_d_m_s) {
  check_terms(t);
  if (c.size() != t.count() || v_d_m_s.size() != x_d_m.size()) {
    throw std::invalid_argument("equivalent_feedforward_V: sizes do not match the terms");
  }
  Eigen::VectorXd u(x_d_m.size()), phi(t.count());
  for (Eigen::Index k = 0; k < x_d_m.size(); ++k) {
    equivalent_term_regressors(t, x_d_m[k], v_d_m_s[k], phi);
    u[k] = phi.dot(c);
  }
  return u;
}

EquivalentFitResult fit_nonlinear_equivalent(const PidAutotuner& tuner, const EquivalentTerms& terms,
                                             const Eigen::Ref<const Eigen::VectorXd>& e_um,
                                             const Eigen::Ref<const Eigen::VectorXd>& delta_u_V,
                                             const Eigen::Ref<const Eigen::VectorXd>& x_d_m,
                                             const Eigen::Ref<const Eigen::VectorXd>& v_d_m_s, Eigen::Index first,
                                             Eigen::Index count) {
  check_terms(terms);
  EquivalentFitResult r;
  const Eigen::Index n = e_um.size();
  if (delta_u_V.size() != n || x_d_m.size() != n || v_d_m_s.size() != n) {
    r.status = PidFitStatus::kSizeMismatch;
    return r;
  }
  if (first < 0 || count <= 0 || first + count > n) {
    r.status = PidFitStatus::kEmptyWindow;
    return r;
  }
  const Eigen::Index end = first + count;
  if (!e_um.head(end).allFinite() || !delta_u_V.head(end).allFinite() || !x_d_m.head(end).allFinite() ||
      !v_d_m_s.head(end).allFinite()) {
    r.status = PidFitStatus::kNonFinite;
    return r;
  }
  const Eigen::Index m = terms.count(), p = 3 + m;

  // As PidAutotuner::fit: φ_f(k) = [PID columns, H_f of each term], two passes, nothing of length N kept.
  PidRegressorPass pass = tuner.regressor_pass();
  std::vector<EstimatorFilter> term_filters(static_cast<std::size_t>(m), tuner.filter());
  Eigen::Vector3d pid_phi;
  Eigen::VectorXd raw(m), phi(p);
  auto begin_pass = [&] {
    pass.reset();
    for (auto& f : term_filters) f.reset();
  };
  auto regressor = [&](Eigen::Index k) {
    const double u = pass.next(e_um[k], delta_u_V[k], pid_phi);
    equivalent_term_regressors(terms, x_d_m[k], v_d_m_s[k], raw);
    phi.head<3>() = pid_phi;
    for (Eigen::Index j = 0; j < m; ++j) {
      auto& f = term_filters[static_cast<std::size_t>(j)];
      f.update(raw[j]);
      phi[3 + j] = f.output();
    }
    return u;
  };

  // (4.12), column-equilibrated as the linear fit: a term that never varies against the
  // others (e.g. sign(v_d) where v_d never reverses, against ∫e) shows as a large condition number.
  Eigen::VectorXd theta;
  detail::two_pass_fit<Eigen::MatrixXd>(first, count, tuner.config().max_condition_number, begin_pass, regressor, phi,
                                        theta, r);
  if (r.status != PidFitStatus::kOk) return r;
  r.pid2 = {theta(0), theta(1), theta(2)};
  r.coefficients_V = theta.tail(m);
  return r;
}

}  // namespace iterum::learning
