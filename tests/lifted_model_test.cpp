#include "learning/lifted_model.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

using iterum::learning::LiftedModel;
using iterum::learning::LiftedModelOptions;

namespace {

Eigen::MatrixXd random_matrix(std::mt19937_64& g, Eigen::Index rows, Eigen::Index cols, double scale = 1.0) {
  std::uniform_real_distribution<double> d(-scale, scale);  // values only need to be generic
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < M.size(); ++i) M(i) = d(g);
  return M;
}

// Output of x(t+1) = A x + B u, y = C x + D u directly in the original time index:
// y(0..T-1) for inputs u(0..T-1) (inputs past the given ones are zero).
Eigen::VectorXd simulate_original(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                                  const Eigen::MatrixXd& D, const Eigen::VectorXd& u, const Eigen::VectorXd& x0, int T) {
  const Eigen::Index p = B.cols(), q = C.rows(), samples = u.size() / p;
  Eigen::VectorXd y(T * q), x = x0;
  for (int t = 0; t < T; ++t) {
    const Eigen::VectorXd ut = t < samples ? Eigen::VectorXd(u.segment(t * p, p)) : Eigen::VectorXd::Zero(p);
    y.segment(t * q, q) = C * x + D * ut;
    x = A * x + B * ut;
  }
  return y;
}

}  // namespace

TEST(LiftedModel, FirstOrderPlantByHand) {
  // y(t+1) = a y(t) + b u(t), a = 0.5, b = 2, N = 3: y = [y(1) y(2) y(3)], u = [u(0) u(1) u(2)].
  Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D(1, 1);
  A << 0.5;
  B << 2.0;
  C << 1.0;
  D << 0.0;
  const auto m = LiftedModel::time_invariant(A, B, C, D, 3);
  EXPECT_EQ(m.relative_degree(), 1);
  Eigen::MatrixXd G(3, 3), G0(3, 1);
  G << 2.0, 0.0, 0.0,   // y(1) = b u(0)
      1.0, 2.0, 0.0,    // y(2) = a b u(0) + b u(1)
      0.5, 1.0, 2.0;    // y(3) = a^2 b u(0) + a b u(1) + b u(2)
  G0 << 0.5, 0.25, 0.125;  // a, a^2, a^3
  EXPECT_EQ(m.G(), G);
  EXPECT_EQ(m.G0(), G0);
  Eigen::VectorXd markov(4);
  markov << 0.0, 2.0, 1.0, 0.5;  // h_0 = D, h_1 = b, h_2 = a b, h_3 = a^2 b
  EXPECT_EQ(m.markov_parameters(), markov);
  Eigen::VectorXd u(3), x0(1);
  u << 1.0, -1.0, 3.0;
  x0 << 4.0;
  const Eigen::VectorXd y = m.simulate(u, x0);
  EXPECT_DOUBLE_EQ(y[0], 0.5 * 4 + 2 * 1);
  EXPECT_DOUBLE_EQ(y[1], 0.5 * y[0] + 2 * -1);
  EXPECT_DOUBLE_EQ(y[2], 0.5 * y[1] + 2 * 3);
}

TEST(LiftedModel, RelativeDegreeTwoByHand) {
  // x1(t+1) = a x1 + u, x2(t+1) = x1, y = x2: y(t+2) = a x1(t) + u(t); h_1 = 0, h_2 = 1, h_3 = a.
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  A << 0.3, 0.0, 1.0, 0.0;
  B << 1.0, 0.0;
  C << 0.0, 1.0;
  const auto m = LiftedModel::time_invariant(A, B, C, D, 3);
  EXPECT_EQ(m.relative_degree(), 2);
  Eigen::MatrixXd G(3, 3), G0(3, 2);
  G << 1.0, 0.0, 0.0, 0.3, 1.0, 0.0, 0.09, 0.3, 1.0;
  G0 << 0.3, 0.0, 0.09, 0.0, 0.027, 0.0;  // y(2) = x1(1) = 0.3 x1(0), ...
  EXPECT_TRUE(m.G().isApprox(G, 1e-15));
  EXPECT_TRUE(m.G0().isApprox(G0, 1e-15));

  LiftedModelOptions wrong;
  wrong.relative_degree = 1;
  EXPECT_THROW(LiftedModel::time_invariant(A, B, C, D, 3, wrong), std::invalid_argument);
  LiftedModelOptions right;
  right.relative_degree = 2;
  EXPECT_EQ(LiftedModel::time_invariant(A, B, C, D, 3, right).relative_degree(), 2);
}

TEST(LiftedModel, LiftedResponseEqualsRecursionForRandomInput) {
  std::mt19937_64 g(7);
  const int N = 40;
  for (int case_id = 0; case_id < 3; ++case_id) {
    const Eigen::Index n = 3;
    Eigen::MatrixXd A = random_matrix(g, n, n, 0.5), B = random_matrix(g, n, 1), C = random_matrix(g, 1, n);
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(1, 1);
    if (case_id == 0) D(0, 0) = 0.7;  // r = 0
    if (case_id == 2) {               // r = 2: make C B = 0
      B.setZero();
      B(0, 0) = 1.0;
      C(0, 0) = 0.0;
    }
    const auto m = LiftedModel::time_invariant(A, B, C, D, N);
    const int r = case_id;
    ASSERT_EQ(m.relative_degree(), r);
    const Eigen::VectorXd u = random_matrix(g, N, 1), x0 = random_matrix(g, n, 1);
    const Eigen::VectorXd y_full = simulate_original(A, B, C, D, u, x0, N + r);
    const Eigen::VectorXd window = y_full.tail(N);  // y(r..r+N-1)
    const Eigen::VectorXd lifted = m.G() * u + m.G0() * x0;
    EXPECT_LT((lifted - window).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + window.lpNorm<Eigen::Infinity>())) << case_id;
    EXPECT_LT((m.simulate(u, x0) - window).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + window.lpNorm<Eigen::Infinity>()));
    // Diagonal: the first non-zero Markov parameter.
    EXPECT_EQ(m.G().diagonal(), Eigen::VectorXd::Constant(N, m.markov_parameters()(r)));
  }
}

TEST(LiftedModel, MultivariableBlocksEqualRecursion) {
  std::mt19937_64 g(11);
  const int N = 15;
  const Eigen::MatrixXd A = random_matrix(g, 4, 4, 0.4), B = random_matrix(g, 4, 2), C = random_matrix(g, 3, 4);
  const Eigen::MatrixXd D = Eigen::MatrixXd::Zero(3, 2);
  const auto m = LiftedModel::time_invariant(A, B, C, D, N);
  ASSERT_EQ(m.relative_degree(), 1);
  EXPECT_EQ(m.G().rows(), 3 * N);
  EXPECT_EQ(m.G().cols(), 2 * N);
  EXPECT_TRUE(m.G().block(3, 0, 3, 2).isApprox(C * A * B, 1e-14));  // block (1, 0) = C A B
  const Eigen::VectorXd u = random_matrix(g, 2 * N, 1), x0 = random_matrix(g, 4, 1);
  const Eigen::VectorXd window = simulate_original(A, B, C, D, u, x0, N + 1).tail(3 * N);
  EXPECT_LT((m.G() * u + m.G0() * x0 - window).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(LiftedModel, TimeVaryingEqualsRecursionAndReducesToLti) {
  std::mt19937_64 g(3);
  const int N = 25, r = 1;
  std::vector<Eigen::MatrixXd> A, B, C;
  for (int t = 0; t < N + r; ++t) {
    A.push_back(random_matrix(g, 3, 3, 0.5));
    B.push_back(random_matrix(g, 3, 1));
    C.push_back(random_matrix(g, 1, 3));
  }
  const auto m = LiftedModel::time_varying(A, B, C, N);
  EXPECT_FALSE(m.is_time_invariant());
  EXPECT_NEAR(m.G()(0, 0), (C[1] * B[0])(0, 0), 1e-15);                   // C(1) B(0), (6.3)
  EXPECT_NEAR(m.G()(2, 0), (C[3] * A[2] * A[1] * B[0])(0, 0), 1e-15);      // C(3) A(2) A(1) B(0)
  EXPECT_NEAR(m.G0()(1, 0), (C[2] * A[1] * A[0]).row(0)(0), 1e-15);        // C(2) A(1) A(0)
  const Eigen::VectorXd u = random_matrix(g, N, 1), x0 = random_matrix(g, 3, 1);
  Eigen::VectorXd x = x0, window(N);
  for (int t = 0; t < N; ++t) {
    x = A[t] * x + B[t] * u[t];
    window[t] = (C[t + 1] * x)(0, 0);  // y(t+1)
  }
  EXPECT_LT((m.G() * u + m.G0() * x0 - window).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT((m.simulate(u, x0) - window).lpNorm<Eigen::Infinity>(), 1e-12);

  // Constant matrices: the same G as the LTI builder.
  const std::vector<Eigen::MatrixXd> Ac(N + r, A[0]), Bc(N + r, B[0]), Cc(N + r, C[0]);
  const auto tv = LiftedModel::time_varying(Ac, Bc, Cc, N);
  const auto lti = LiftedModel::time_invariant(A[0], B[0], C[0], Eigen::MatrixXd::Zero(1, 1), N);
  EXPECT_TRUE(tv.G().isApprox(lti.G(), 1e-13));
  EXPECT_TRUE(tv.G0().isApprox(lti.G0(), 1e-13));
}

TEST(LiftedModel, TimeVaryingRelativeDegreeTwoIsChecked) {
  // x1(t+1) = a_t x1 + b_t u, x2(t+1) = c_t x1 + d_t x2, y = x2: C(t+1) B(t) = 0, r = 2.
  const int N = 12;
  std::vector<Eigen::MatrixXd> A, B, C;
  for (int t = 0; t < N + 2; ++t) {
    Eigen::MatrixXd At(2, 2), Bt(2, 1), Ct(1, 2);
    At << 0.5 + 0.01 * t, 0.0, 1.0 + 0.1 * t, 0.2;
    Bt << 1.0 + 0.05 * t, 0.0;
    Ct << 0.0, 1.0;
    A.push_back(At);
    B.push_back(Bt);
    C.push_back(Ct);
  }
  LiftedModelOptions two;
  two.relative_degree = 2;
  const auto m = LiftedModel::time_varying(A, B, C, N, two);
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(N, -1.0, 2.0), x0(2);
  x0 << 0.3, -0.2;
  Eigen::VectorXd x = x0, window(N);
  for (int t = 0; t < N + 1; ++t) {
    x = A[t] * x + B[t] * (t < N ? u[t] : 0.0);
    if (t >= 1) window[t - 1] = (C[t + 1] * x)(0, 0);  // y(t+1), t + 1 = 2..N+1
  }
  EXPECT_LT((m.G() * u + m.G0() * x0 - window).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_NEAR(m.G()(0, 0), (C[2] * A[1] * B[0])(0, 0), 1e-15);

  // r = 1 has a vanishing diagonal, r = 3 a non-zero lower-order Markov parameter.
  std::vector<Eigen::MatrixXd> A1(A.begin(), A.end() - 1), B1(B.begin(), B.end() - 1), C1(C.begin(), C.end() - 1);
  EXPECT_THROW(LiftedModel::time_varying(A1, B1, C1, N), std::invalid_argument);
  LiftedModelOptions three;
  three.relative_degree = 3;
  A.push_back(A.back());
  B.push_back(B.back());
  C.push_back(C.back());
  EXPECT_THROW(LiftedModel::time_varying(A, B, C, N, three), std::invalid_argument);
}

TEST(LiftedModel, RejectsBadModelsAndCanSkipTheDenseMatrix) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2) * 0.5, B = Eigen::MatrixXd::Ones(2, 1);
  const Eigen::MatrixXd C = Eigen::MatrixXd::Ones(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  EXPECT_THROW(LiftedModel::time_invariant(A, B, C, D, 0), std::invalid_argument);
  EXPECT_THROW(LiftedModel::time_invariant(A, Eigen::MatrixXd::Ones(3, 1), C, D, 5), std::invalid_argument);
  EXPECT_THROW(LiftedModel::time_invariant(A, B, C, Eigen::MatrixXd::Zero(2, 1), 5), std::invalid_argument);
  EXPECT_THROW(LiftedModel::time_invariant(A, Eigen::MatrixXd::Zero(2, 1), C, D, 5), std::invalid_argument);
  Eigen::MatrixXd bad = A;
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(LiftedModel::time_invariant(bad, B, C, D, 5), std::invalid_argument);
  const std::vector<Eigen::MatrixXd> As(5, A), Bs(5, B), Cs(5, C);
  EXPECT_THROW(LiftedModel::time_varying(As, Bs, Cs, 5), std::invalid_argument);  // needs N + r = 6
  LiftedModelOptions zero;
  zero.relative_degree = 0;
  EXPECT_THROW(LiftedModel::time_varying(As, Bs, Cs, 4, zero), std::invalid_argument);

  LiftedModelOptions lean;
  lean.build_dense = false;
  const auto m = LiftedModel::time_invariant(A, B, C, D, 6, lean);
  EXPECT_FALSE(m.has_dense());
  EXPECT_THROW(m.G(), std::logic_error);
  const auto full = LiftedModel::time_invariant(A, B, C, D, 6);
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(6, 0.0, 1.0), x0 = Eigen::VectorXd::Ones(2);
  EXPECT_LT((m.simulate(u, x0) - (full.G() * u + full.G0() * x0)).norm(), 1e-14);
  EXPECT_FALSE(full.structure_only().has_dense());
  EXPECT_THROW(m.simulate(Eigen::VectorXd::Zero(5), x0), std::invalid_argument);
}

// Ho-Kalman: a known fourth-order system's Markov parameters are realised at order 4 and
// reproduced over the whole response; a direct term or a response of no low order is refused.
TEST(RealiseMarkov, RecoversALowOrderSystemAndRefusesWhatHasNone) {
  Eigen::MatrixXd A(4, 4);
  A << 0.9, 0.2, 0.0, 0.0,  //
      -0.2, 0.9, 0.0, 0.0,  //
      0.0, 0.0, 0.5, 0.1,   //
      0.0, 0.0, 0.0, 0.3;
  Eigen::VectorXd B(4);
  B << 1.0, 0.0, 0.5, 1.0;
  Eigen::RowVectorXd C(4);
  C << 1.0, 0.3, 1.0, 2.0;
  const int n = 400;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd x = B;
  for (int k = 1; k < n; ++k) {
    g[k] = C.dot(x);
    x = A * x;
  }
  const auto r = iterum::learning::realise_markov(g);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(r.A.rows(), 4);
  Eigen::VectorXd z = r.B;
  for (int k = 1; k < n; ++k) {
    EXPECT_NEAR(r.C.dot(z), g[k], 1e-10) << k;
    z = r.A * z;
  }
  Eigen::VectorXd direct = g;
  direct[0] = 1.0;
  EXPECT_FALSE(iterum::learning::realise_markov(direct).ok);
  Eigen::VectorXd noise = Eigen::VectorXd::Random(n);
  noise[0] = 0.0;
  const auto none = iterum::learning::realise_markov(noise);
  EXPECT_FALSE(none.ok);
  EXPECT_FALSE(none.why.empty());
}
