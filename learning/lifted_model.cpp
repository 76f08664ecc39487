#include "learning/lifted_model.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace iterum::learning {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("LiftedModel: " + what); }

double max_abs(const Eigen::MatrixXd& M) { return M.size() == 0 ? 0.0 : M.cwiseAbs().maxCoeff(); }

}  // namespace

LiftedModel LiftedModel::time_invariant(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                                        const Eigen::MatrixXd& D, int trial_samples, const LiftedModelOptions& options) {
  const Eigen::Index n = A.rows();
  if (n < 1 || A.cols() != n) fail("A must be square with at least one state");
  if (B.rows() != n || B.cols() < 1) fail("B must have n rows and at least one column");
  if (C.cols() != n || C.rows() < 1) fail("C must have n columns and at least one row");
  if (D.rows() != C.rows() || D.cols() != B.cols()) fail("D must be outputs x inputs");
  if (!A.allFinite() || !B.allFinite() || !C.allFinite() || !D.allFinite()) fail("non-finite model entries");
  if (trial_samples < 1) fail("trial must have at least one sample");
  if (!(options.markov_tolerance >= 0.0)) fail("markov_tolerance must be >= 0");
  if (options.relative_degree < -1) fail("relative_degree must be -1 (detect) or >= 0");

  LiftedModel m;
  m.n_samples_ = trial_samples;
  m.n_states_ = static_cast<int>(n);
  m.n_inputs_ = static_cast<int>(B.cols());
  m.n_outputs_ = static_cast<int>(C.rows());
  m.time_invariant_ = true;
  const Eigen::Index p = B.cols(), q = C.rows();

  // Markov parameters h_0 = D, h_k = C A^(k-1) B up to k = N + n (r <= n by Cayley-Hamilton).
  const Eigen::Index count = Eigen::Index{trial_samples} + n + 1;
  Eigen::MatrixXd markov(count * q, p);
  markov.topRows(q) = D;
  Eigen::MatrixXd AkB = B;  // A^(k-1) B
  for (Eigen::Index k = 1; k < count; ++k) {
    markov.middleRows(k * q, q).noalias() = C * AkB;
    AkB = A * AkB;
  }
  double scale = 0.0;
  for (Eigen::Index k = 0; k <= n; ++k) scale = std::max(scale, max_abs(markov.middleRows(k * q, q)));
  if (!(scale > 0.0)) fail("the first n + 1 Markov parameters vanish: no input reaches the output");
  const double zero = options.markov_tolerance * scale;
  auto is_zero = [&](Eigen::Index k) { return max_abs(markov.middleRows(k * q, q)) <= zero; };

  Eigen::Index detected = 0;
  while (is_zero(detected)) ++detected;  // terminates: some k <= n is non-zero
  if (options.relative_degree >= 0 && options.relative_degree != detected) {
    fail("relative degree " + std::to_string(options.relative_degree) + " requested, but the Markov parameters give " +
         std::to_string(detected));
  }
  const Eigen::Index r = detected;
  m.relative_degree_ = static_cast<int>(r);
  m.markov_ = markov.topRows((Eigen::Index{trial_samples} + r) * q);

  // Shifted system z(t) = y(t+r) = Cs x(t) + Ds u(t).
  Eigen::MatrixXd Ar = Eigen::MatrixXd::Identity(n, n);
  for (Eigen::Index k = 0; k < r; ++k) Ar = Ar * A;
  m.A_ = {A};
  m.B_ = {B};
  m.Cs_ = {C * Ar};                      // C A^r
  m.Ds_ = {markov.middleRows(r * q, q)};  // h_r: D (r = 0) or C A^(r-1) B
  m.build_G0();
  if (options.build_dense) m.build_dense_G();
  return m;
}

LiftedModel LiftedModel::time_varying(const std::vector<Eigen::MatrixXd>& A, const std::vector<Eigen::MatrixXd>& B,
                                      const std::vector<Eigen::MatrixXd>& C, int trial_samples,
                                      const LiftedModelOptions& options) {
  if (trial_samples < 1) fail("trial must have at least one sample");
  if (options.relative_degree == 0 || options.relative_degree < -1) {
    fail("time-varying model (6.2) has no feedthrough: relative_degree must be >= 1 (or -1 for 1)");
  }
  if (!(options.markov_tolerance >= 0.0)) fail("markov_tolerance must be >= 0");
  const int r = options.relative_degree < 0 ? 1 : options.relative_degree;
  const std::size_t len = static_cast<std::size_t>(trial_samples) + static_cast<std::size_t>(r);
  if (A.size() != len || B.size() != len || C.size() != len) {
    fail("A, B and C must each hold N + r = " + std::to_string(len) + " matrices (t = 0..N+r-1)");
  }
  const Eigen::Index n = A[0].rows(), p = B[0].cols(), q = C[0].rows();
  if (n < 1 || p < 1 || q < 1) fail("empty model matrices");
  for (std::size_t t = 0; t < len; ++t) {
    if (A[t].rows() != n || A[t].cols() != n || B[t].rows() != n || B[t].cols() != p || C[t].rows() != q ||
        C[t].cols() != n) {
      fail("matrix sizes change at t = " + std::to_string(t));
    }
    if (!A[t].allFinite() || !B[t].allFinite() || !C[t].allFinite()) fail("non-finite entries at t = " + std::to_string(t));
  }

  LiftedModel m;
  m.n_samples_ = trial_samples;
  m.relative_degree_ = r;
  m.n_states_ = static_cast<int>(n);
  m.n_inputs_ = static_cast<int>(p);
  m.n_outputs_ = static_cast<int>(q);
  m.time_invariant_ = false;
  const std::size_t N = static_cast<std::size_t>(trial_samples);
  m.A_.assign(A.begin(), A.begin() + static_cast<std::ptrdiff_t>(N));
  m.B_.assign(B.begin(), B.begin() + static_cast<std::ptrdiff_t>(N));
  m.Cs_.resize(N);
  m.Ds_.resize(N);
  std::vector<double> lower_order_max(static_cast<std::size_t>(r), 0.0);  // k = 1..r-1
  const std::size_t ur = static_cast<std::size_t>(r);
  for (std::size_t t = 0; t < N; ++t) {
    // M = C(t+r) A(t+r-1) ... A(t+1); Ds = M B(t); Cs = M A(t).
    Eigen::MatrixXd M = C[t + ur];
    for (std::size_t k = t + ur - 1; k > t; --k) M = M * A[k];
    m.Ds_[t] = M * B[t];
    m.Cs_[t] = M * A[t];
    // Lower-order Markov parameters C(t+k) A(t+k-1)...A(t+1) B(t), k = 1..r-1, must vanish.
    for (std::size_t k = 1; k < ur; ++k) {
      Eigen::MatrixXd L = C[t + k];
      for (std::size_t j = t + k - 1; j > t; --j) L = L * A[j];
      lower_order_max[k] = std::max(lower_order_max[k], max_abs(L * B[t]));
    }
  }
  double scale = 0.0;
  for (const auto& Ds : m.Ds_) scale = std::max(scale, max_abs(Ds));
  if (!(scale > 0.0)) fail("the Markov parameter of order r vanishes over the whole trial");
  for (std::size_t k = 1; k < ur; ++k) {
    if (lower_order_max[k] > options.markov_tolerance * scale) {
      fail("relative degree " + std::to_string(r) + " requested, but the Markov parameter of order " +
           std::to_string(k) + " is non-zero");
    }
  }
  m.build_G0();
  if (options.build_dense) m.build_dense_G();
  return m;
}

LiftedModel LiftedModel::structure_only() const {
  LiftedModel m;
  m.n_samples_ = n_samples_;
  m.relative_degree_ = relative_degree_;
  m.n_states_ = n_states_;
  m.n_inputs_ = n_inputs_;
  m.n_outputs_ = n_outputs_;
  m.time_invariant_ = time_invariant_;
  m.A_ = A_;
  m.B_ = B_;
  m.Cs_ = Cs_;
  m.Ds_ = Ds_;
  m.G0_ = G0_;
  m.markov_ = markov_;
  return m;
}

const Eigen::MatrixXd& LiftedModel::G() const {
  if (!has_dense()) throw std::logic_error("LiftedModel: dense G not built (build_dense = false)");
  return G_;
}

void LiftedModel::build_G0() {
  const Eigen::Index n = n_states_, q = n_outputs_;
  G0_.resize(Eigen::Index{n_samples_} * q, n);
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n);  // Phi(t, 0)
  for (int t = 0; t < n_samples_; ++t) {
    G0_.middleRows(Eigen::Index{t} * q, q).noalias() = shifted_C(t) * Phi;  // Cs(t) Phi(t, 0)
    Phi = A(t) * Phi;
  }
}

void LiftedModel::build_dense_G() {
  const Eigen::Index N = n_samples_, p = n_inputs_, q = n_outputs_;
  G_.setZero(N * q, N * p);
  if (time_invariant_) {
    // Block Toeplitz: block (i, j) = h_(r + i - j), i >= j; block column j is h_r, h_(r+1), ...
    for (Eigen::Index j = 0; j < N; ++j) {
      G_.block(j * q, j * p, (N - j) * q, p) = markov_.middleRows(Eigen::Index{relative_degree_} * q, (N - j) * q);
    }
    return;
  }
  Eigen::MatrixXd X;
  for (int j = 0; j < n_samples_; ++j) {
    G_.block(Eigen::Index{j} * q, Eigen::Index{j} * p, q, p) = shifted_D(j);
    X = B(j);  // Phi(k, j+1) B(j) for k = j + 1
    for (int k = j + 1; k < n_samples_; ++k) {
      G_.block(Eigen::Index{k} * q, Eigen::Index{j} * p, q, p).noalias() = shifted_C(k) * X;
      X = A(k) * X;
    }
  }
}

Eigen::VectorXd LiftedModel::simulate(const Eigen::Ref<const Eigen::VectorXd>& u,
                                      const Eigen::Ref<const Eigen::VectorXd>& x0) const {
  if (u.size() != lifted_inputs() || x0.size() != n_states_) throw std::invalid_argument("LiftedModel::simulate: size mismatch");
  const Eigen::Index p = n_inputs_, q = n_outputs_;
  Eigen::VectorXd y(lifted_outputs()), x = x0, xn(n_states_);
  for (int t = 0; t < n_samples_; ++t) {
    const auto ut = u.segment(Eigen::Index{t} * p, p);
    y.segment(Eigen::Index{t} * q, q).noalias() = shifted_C(t) * x;
    y.segment(Eigen::Index{t} * q, q).noalias() += shifted_D(t) * ut;
    xn.noalias() = A(t) * x;
    xn.noalias() += B(t) * ut;
    x = xn;
  }
  return y;
}

MarkovRealisation realise_markov(const Eigen::Ref<const Eigen::VectorXd>& g, int hankel_size) {
  MarkovRealisation r;
  const Eigen::Index len = g.size();
  const double peak = len ? g.cwiseAbs().maxCoeff() : 0.0;
  if (!(peak > 0.0) || !g.allFinite()) {
    r.why = "the response is zero or not finite";
    return r;
  }
  if (std::abs(g[0]) > 1e-12 * peak) {
    r.why = "the response has a direct term (g[0] != 0)";
    return r;
  }
  const Eigen::Index m = std::min<Eigen::Index>(hankel_size, (len - 1) / 2);
  if (m < 2) {
    r.why = "the response is too short to realise";
    return r;
  }
  Eigen::MatrixXd h0(m, m), h1(m, m);  // H0[i][j] = g[i + j + 1], H1 shifted by one sample
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      h0(i, j) = g[i + j + 1];
      h1(i, j) = i + j + 2 < len ? g[i + j + 2] : 0.0;
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(h0, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::Index n = 0;
  while (n < s.size() && s[n] > 1e-10 * s[0]) ++n;
  if (n == 0 || n >= m) {
    r.why = "no low-order realisation (the Hankel matrix has full rank " + std::to_string(m) + ")";
    return r;
  }
  const Eigen::VectorXd root = s.head(n).cwiseSqrt(), inv_root = root.cwiseInverse();
  const Eigen::MatrixXd u1 = svd.matrixU().leftCols(n), v1 = svd.matrixV().leftCols(n);
  r.A = inv_root.asDiagonal() * (u1.transpose() * h1 * v1) * inv_root.asDiagonal();
  r.B = (root.asDiagonal() * v1.transpose()).col(0);
  r.C = (u1 * root.asDiagonal()).row(0);
  // The realisation's response over the whole trial against g.
  Eigen::VectorXd x = r.B;
  double worst = 0.0;
  for (Eigen::Index k = 1; k < len; ++k) {
    worst = std::max(worst, std::abs(r.C.dot(x) - g[k]));
    x = r.A * x;
  }
  if (!(worst <= 1e-9 * peak)) {
    char b[160];
    std::snprintf(b, sizeof b, "the order-%d realisation misses the response by %.3g of its peak (more than 1e-9)",
                  static_cast<int>(n), worst / peak);
    r.why = b;
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace iterum::learning
