#include "learning/model_inverse_filter.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iterum::learning {
namespace {

[[noreturn]] void fail(const char* what) { throw std::invalid_argument(std::string("ModelInverseFilter: ") + what); }

// prod (1 - root z^-1) scaled by lead: coefficients in powers of z^-1 (real for conjugate pairs).
std::vector<double> from_roots(const std::vector<std::complex<double>>& roots, double lead) {
  std::vector<std::complex<double>> p{lead};
  for (const auto& z : roots) {
    p.push_back(0.0);
    for (std::size_t i = p.size() - 1; i > 0; --i) p[i] -= z * p[i - 1];
  }
  std::vector<double> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) out[i] = p[i].real();
  return out;
}

// sum p_j x^j for x = e^{-jwh} (powers of z^-1) or its mirror e^{+jwh}.
std::complex<double> evaluate(const std::vector<double>& p, std::complex<double> x) {
  std::complex<double> sum = 0.0, power = 1.0;
  for (double c : p) {
    sum += c * power;
    power *= x;
  }
  return sum;
}

}  // namespace

ModelInverseFilter::ModelInverseFilter(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                                       const Eigen::RowVectorXd& C, int relative_degree)
    : r_(relative_degree) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n || B.size() != n || C.size() != n) fail("sizes of A, B, C");
  if (r_ < 1 || r_ > n) fail("relative degree must lie in 1 .. the model's order");
  // A(z^-1) = det(I - A z^-1) from the eigenvalues; numerator b_j = sum_i a_i g_{j-i}, g_j = C A^{j-1} B.
  const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  a_ = from_roots(std::vector<std::complex<double>>(poles.data(), poles.data() + n), 1.0);
  std::vector<double> g(static_cast<std::size_t>(n) + 1, 0.0);
  Eigen::VectorXd x = B;
  for (Eigen::Index j = 1; j <= n; ++j, x = A * x) g[static_cast<std::size_t>(j)] = C.dot(x);
  std::vector<double> b0;  // b_r .. b_n: B(z^-1) = z^-r (b0[0] + b0[1] z^-1 + ...)
  for (Eigen::Index j = r_; j <= n; ++j) {
    double bj = 0.0;
    for (Eigen::Index i = 0; i < j; ++i) bj += a_[static_cast<std::size_t>(i)] * g[static_cast<std::size_t>(j - i)];
    b0.push_back(bj);
  }
  if (!(std::abs(b0[0]) > 0.0) || !std::isfinite(b0[0])) fail("the first Markov parameter C A^{r-1} B is zero");
  double peak = 0.0;
  for (double c : b0) peak = std::max(peak, std::abs(c));
  while (b0.size() > 1 && std::abs(b0.back()) <= 1e-12 * peak) b0.pop_back();  // zeros at the origin
  // The zeros: roots of b0[0] z^m + ... + b0[m], from the companion matrix.
  const Eigen::Index m = static_cast<Eigen::Index>(b0.size()) - 1;
  std::vector<std::complex<double>> stable, unstable;
  if (m > 0) {
    Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(m, m);
    for (Eigen::Index j = 0; j < m; ++j) companion(0, j) = -b0[static_cast<std::size_t>(j) + 1] / b0[0];
    for (Eigen::Index i = 1; i < m; ++i) companion(i, i - 1) = 1.0;
    const Eigen::VectorXcd zeros = Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues();
    for (Eigen::Index i = 0; i < m; ++i) {
      if (std::abs(1.0 - zeros[i]) < 1e-9) fail("a zero at z = 1: B_u(1) = 0");
      (std::abs(zeros[i]) < 1.0 ? stable : unstable).push_back(zeros[i]);
    }
  }
  bs_ = from_roots(stable, b0[0]);
  bu_ = from_roots(unstable, 1.0);
  bu_at_one_ = 0.0;
  for (double c : bu_) bu_at_one_ += c;
}

void ModelInverseFilter::apply(const Eigen::Ref<const Eigen::VectorXd>& e, Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::Index n = e.size(), len = n - r_, mu = static_cast<Eigen::Index>(bu_.size()) - 1;
  if (out.size() != n || len < 1) throw std::invalid_argument("ModelInverseFilter: sizes");
  auto window = [&](Eigen::Index j) { return j < 0 ? 0.0 : e[r_ + std::min(j, len - 1)]; };  // e(r + j)
  if (w_.size() != n + mu) w_.resize(n + mu);
  for (Eigen::Index k = 0; k < n + mu; ++k) {  // A(z^-1) on e(r + k)
    double s = 0.0;
    for (std::size_t i = 0; i < a_.size(); ++i) s += a_[i] * window(k - static_cast<Eigen::Index>(i));
    w_[k] = s;
  }
  const double scale = 1.0 / (bu_at_one_ * bu_at_one_);
  for (Eigen::Index k = 0; k < n; ++k) {
    double p = 0.0;  // B_u(z): anti-causal, over the samples ahead
    for (Eigen::Index j = 0; j <= mu; ++j) p += bu_[static_cast<std::size_t>(j)] * w_[k + j];
    for (std::size_t j = 1; j < bs_.size(); ++j) {  // 1 / B_s(z^-1): causal and stable, from rest
      if (k >= static_cast<Eigen::Index>(j)) p -= bs_[j] * out[k - static_cast<Eigen::Index>(j)] / scale;
    }
    out[k] = scale * p / bs_[0];
  }
}

std::complex<double> ModelInverseFilter::response(double w, double h) const {
  const std::complex<double> back = std::polar(1.0, -w * h), ahead = std::polar(1.0, w * h);
  return std::polar(1.0, w * h * r_) * evaluate(a_, back) * evaluate(bu_, ahead) /
         (evaluate(bs_, back) * bu_at_one_ * bu_at_one_);
}

}  // namespace iterum::learning
