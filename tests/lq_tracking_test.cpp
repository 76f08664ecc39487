// The shared structured solve: (G'G + mu I) du = G'e + v_scale v on LTI, MIMO and time-varying
// models equals the dense lifted solve to 1e-9 relative (v = 0 is covered, through the
// predictive ILC, by tests/predictive_ilc_test.cpp).
#include "learning/lq_tracking.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

using namespace iterum::learning;

TEST(LqTracking, SolvesTheRegularisedNormalEquationsWithAnInputTerm) {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  auto random = [&](Eigen::Index r, Eigen::Index c, double scale) {
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index i = 0; i < M.size(); ++i) M(i) = scale * d(g);
    return M;
  };
  auto check = [&](const LiftedModel& m, const char* what) {
    const double mu = 0.07, v_scale = -0.4;
    const LqTracking lq(m, mu);
    const Eigen::VectorXd e = random(m.lifted_outputs(), 1, 1.0), v = random(m.lifted_inputs(), 1, 1.0);
    Eigen::VectorXd du(m.lifted_inputs());
    lq.solve(m, e, du, v_scale, v);
    const Eigen::MatrixXd& G = m.G();
    const Eigen::MatrixXd M = G.transpose() * G + mu * Eigen::MatrixXd::Identity(G.cols(), G.cols());
    const Eigen::VectorXd expected = M.llt().solve(G.transpose() * e + v_scale * v);
    EXPECT_LT((du - expected).norm(), 1e-9 * expected.norm()) << what;
    lq.solve(m, e, du);  // v_scale = 0: v unread
    EXPECT_LT((du - M.llt().solve(G.transpose() * e)).norm(), 1e-9 * expected.norm()) << what;
  };
  check(LiftedModel::time_invariant(random(3, 3, 0.5), random(3, 1, 1), random(1, 3, 1), Eigen::MatrixXd::Zero(1, 1), 50),
        "SISO");
  check(LiftedModel::time_invariant(random(4, 4, 0.4), random(4, 2, 1), random(2, 4, 1), Eigen::MatrixXd::Zero(2, 2), 30),
        "2 x 2 MIMO");
  std::vector<Eigen::MatrixXd> A, B, C;
  for (int t = 0; t < 41; ++t) {
    A.push_back(random(2, 2, 0.5));
    B.push_back(random(2, 1, 1));
    C.push_back(random(1, 2, 1));
  }
  check(LiftedModel::time_varying(A, B, C, 40), "time-varying");
  EXPECT_THROW(LqTracking(LiftedModel::time_invariant(random(2, 2, 0.5), random(2, 1, 1), random(1, 2, 1),
                                                      Eigen::MatrixXd::Zero(1, 1), 5),
                          0.0),
               std::invalid_argument);
}
