// DerivativeChainKF and StackedCrackleKF: F and Q against closed forms / independent
// computations, the Joseph update against the information form, Monte-Carlo NEES/NIS on data
// drawn from the filter's own model, per-axis == stacked.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include "estimation/derivative_chain_kf.hpp"
#include "estimation/fusion.hpp"
#include "estimation/stacked_crackle_kf.hpp"
#include "estimation_test_util.hpp"

namespace ffibvs::estimation {
namespace {

using test::gaussian;
using test::mean_chi2_band95;

// Matrix exponential through Eigen's MatrixFunctions, dynamic size (one instantiation).
Eigen::MatrixXd expm(const Eigen::MatrixXd& A) { return A.exp(); }

template <int N>
Eigen::Matrix<double, N, N> shift_matrix() {
  Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Zero();
  for (int i = 0; i + 1 < N; ++i) A(i, i + 1) = 1.0;
  return A;
}

// Q by quadrature of e^{A s} G q G^T e^{A^T s} over [0, dt], e^{A s} from Eigen's matrix
// exponential (independent of the closed form); 8-point Gauss-Legendre on 4 panels is exact
// for the degree-2(N-1) polynomial integrand.
template <int N>
Eigen::Matrix<double, N, N> q_by_quadrature(double dt, double q) {
  using Mat = Eigen::Matrix<double, N, N>;
  static const double xg[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                               -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                               0.7966664774136267,  0.9602898564975363};
  static const double wg[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                               0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                               0.2223810344533745, 0.1012285362903763};
  const Mat A = shift_matrix<N>();
  Eigen::Matrix<double, N, 1> G = Eigen::Matrix<double, N, 1>::Zero();
  G[N - 1] = 1.0;
  Mat Q = Mat::Zero();
  const int panels = 4;
  const double h = dt / panels;
  for (int p = 0; p < panels; ++p)
    for (int k = 0; k < 8; ++k) {
      const double s = h * (p + 0.5 + 0.5 * xg[k]);
      const Mat E = expm(A * s);
      Q += 0.5 * h * wg[k] * (E * G) * q * (E * G).transpose();
    }
  return Q;
}

// Van Loan: exp([[-A, G q G^T], [0, A^T]] dt) = [[., F^-1 Q], [0, F^T]].
template <int N>
Eigen::Matrix<double, N, N> q_by_van_loan(double dt, double q) {
  using Big = Eigen::Matrix<double, 2 * N, 2 * N>;
  Big C = Big::Zero();
  C.template topLeftCorner<N, N>() = -shift_matrix<N>();
  C(N - 1, 2 * N - 1) = q;  // G q G^T
  C.template bottomRightCorner<N, N>() = shift_matrix<N>().transpose();
  const Big E = expm(C * dt);
  const Eigen::Matrix<double, N, N> Ft = E.template bottomRightCorner<N, N>();
  return Ft.transpose() * E.template topRightCorner<N, N>();
}

template <int Order>
void check_transition() {
  using KF = DerivativeChainKF<Order>;
  constexpr int N = KF::N;
  for (double dt : {0.0, 0.01, 0.1, 0.7, 2.0, -0.05}) {
    const typename KF::Mat F = KF::transition(dt);
    const typename KF::Mat Fexp = expm(shift_matrix<N>() * dt);
    EXPECT_LT((F - Fexp).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + Fexp.cwiseAbs().maxCoeff()))
        << "Order " << Order << " dt " << dt;
  }
  // Semigroup: F(a) F(b) = F(a + b), F(-a) = F(a)^-1.
  const typename KF::Mat Fab = KF::transition(0.3) * KF::transition(0.45);
  EXPECT_LT((Fab - KF::transition(0.75)).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((KF::transition(-0.3) * KF::transition(0.3) - KF::Mat::Identity()).cwiseAbs()
                .maxCoeff(),
            1e-14);
}

TEST(DerivativeChainKF, TransitionEqualsMatrixExponentialOfShift) {
  check_transition<1>();
  check_transition<2>();
  check_transition<5>();
  check_transition<7>();
}

TEST(DerivativeChainKF, TransitionIsEquation7Pattern) {
  const CrackleKF::Mat F = CrackleKF::transition(0.1);
  EXPECT_DOUBLE_EQ(F(0, 5), std::pow(0.1, 5) / 120.0);
  EXPECT_DOUBLE_EQ(F(1, 5), std::pow(0.1, 4) / 24.0);
  EXPECT_DOUBLE_EQ(F(0, 2), 0.01 / 2.0);
  EXPECT_DOUBLE_EQ(F(3, 3), 1.0);
  EXPECT_DOUBLE_EQ(F(5, 0), 0.0);
}

template <int Order>
void check_process_noise() {
  using KF = DerivativeChainKF<Order>;
  constexpr int N = KF::N;
  for (double dt : {0.05, 0.1, 1.0, 3.0})
    for (double q : {1.0, 250.0}) {
      const typename KF::Mat Q = KF::process_noise(dt, q);
      const typename KF::Mat Qi = q_by_quadrature<N>(dt, q);
      const typename KF::Mat Qv = q_by_van_loan<N>(dt, q);
      // Entrywise relative comparison (entries span many decades).
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
          EXPECT_NEAR(Q(i, j), Qi(i, j), 1e-11 * std::abs(Qi(i, j)))
              << "Order " << Order << " dt " << dt << " (" << i << "," << j << ")";
          EXPECT_NEAR(Q(i, j), Qv(i, j), 1e-8 * std::abs(Qv(i, j)) + 1e-15 * Qv.norm());
        }
      EXPECT_EQ(Q, Q.transpose());
    }
  // Composition: Q(a + b) = F(b) Q(a) F(b)^T + Q(b).
  const double a = 0.07, b = 0.11, q = 3.0;
  const typename KF::Mat lhs = KF::process_noise(a + b, q);
  const typename KF::Mat rhs = KF::transition(b) * KF::process_noise(a, q) *
                                   KF::transition(b).transpose() +
                               KF::process_noise(b, q);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) EXPECT_NEAR(lhs(i, j), rhs(i, j), 1e-12 * std::abs(lhs(i, j)));
  EXPECT_EQ(KF::process_noise(0.0, q), KF::Mat::Zero());
}

TEST(DerivativeChainKF, ProcessNoiseEqualsIntegralOfContinuousNoise) {
  check_process_noise<1>();
  check_process_noise<3>();
  check_process_noise<5>();
}

TEST(DerivativeChainKF, ProcessNoiseUnitsScaleLikeDerivation) {
  // Q_00 = q dt^11 / (5!^2 11) and Q_55 = q dt: the units of q are m^2/s^11 (Order 5).
  const double dt = 0.1, q = 7.0;
  const CrackleKF::Mat Q = CrackleKF::process_noise(dt, q);
  EXPECT_NEAR(Q(0, 0), q * std::pow(dt, 11) / (120.0 * 120.0 * 11.0), 1e-30);
  EXPECT_NEAR(Q(5, 5), q * dt, 1e-15);
  EXPECT_NEAR(Q(4, 5), q * dt * dt / 2.0, 1e-15);
}

TEST(DerivativeChainKF, PredictIsFPFtPlusQ) {
  std::mt19937_64 g(1);
  const CrackleKF::Mat P0 = test::random_spd<6>(g);
  CrackleKF::Vec x0;
  x0 << 1, 2, 3, 4, 5, 6;
  CrackleKF kf(x0, P0);
  kf.predict(0.2, 5.0);
  const CrackleKF::Mat F = CrackleKF::transition(0.2);
  EXPECT_LT((kf.x() - F * x0).norm(), 1e-13);
  EXPECT_LT((kf.P() - (F * P0 * F.transpose() + CrackleKF::process_noise(0.2, 5.0))).norm(),
            1e-12);
}

TEST(DerivativeChainKF, StructuredPropagateEqualsDenseProducts) {
  std::mt19937_64 g(7);
  std::normal_distribution<double> nd;
  for (double dt : {0.0, 0.1, -0.07, 1.3}) {
    CrackleKF::Mat A;  // not symmetric (cross-covariances are not)
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) A(i, j) = nd(g);
    const CrackleKF::Mat F = CrackleKF::transition(dt);
    const CrackleKF::Mat dense = F * A * F.transpose();
    EXPECT_LT((CrackleKF::propagate(dt, A) - dense).norm(), 1e-13 * (1.0 + dense.norm()));
  }
  using KF3 = DerivativeChainKF<3>;
  const KF3::Mat A = test::random_spd<4>(g);
  const KF3::Mat F = KF3::transition(0.4);
  EXPECT_LT((KF3::propagate(0.4, A) - F * A * F.transpose()).norm(), 1e-13);
}

// Two axes sharing the covariance = two independent one-axis filters.
TEST(DerivativeChainKF, TwoAxisFilterEqualsTwoOneAxisFilters) {
  std::mt19937_64 g(8);
  std::normal_distribution<double> nd;
  const CrackleKF::Mat P0 = test::random_spd<6>(g, 0.1, 10.0);
  CrackleKF::Vec xn, xe;
  for (int i = 0; i < 6; ++i) {
    xn[i] = nd(g);
    xe[i] = nd(g);
  }
  DerivativeChainKF<5, 2>::State X0 = DerivativeChainKF<5, 2>::State::Zero();
  X0 << xn, xe;
  DerivativeChainKF<5, 2> both(X0, P0);
  CrackleKF n(xn, P0), e(xe, P0);
  Eigen::Matrix<double, 3, 6> H;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) H(i, j) = nd(g);
  const Eigen::Matrix3d R = test::random_spd<3>(g, 0.1, 1.0);
  for (int k = 0; k < 50; ++k) {
    both.predict(0.1, 30.0);
    n.predict(0.1, 30.0);
    e.predict(0.1, 30.0);
    Eigen::Matrix<double, 3, 2> Z;
    for (int i = 0; i < 3; ++i) Z(i, 0) = nd(g), Z(i, 1) = nd(g);
    const UpdateResult rb = both.update(Z, H, R);
    const UpdateResult rn = n.update(Eigen::Vector3d(Z.col(0)), H, R);
    const UpdateResult re = e.update(Eigen::Vector3d(Z.col(1)), H, R);
    EXPECT_NEAR(rb.nis, rn.nis + re.nis, 1e-9 * rb.nis);
    EXPECT_EQ(rb.dof, 6);
  }
  EXPECT_LT((both.x(0) - n.x()).norm(), 1e-9 * (1.0 + n.x().norm()));
  EXPECT_LT((both.x(1) - e.x()).norm(), 1e-9 * (1.0 + e.x().norm()));
  EXPECT_LT((both.P() - n.P()).norm(), 1e-12 * n.P().norm());
  EXPECT_EQ(n.P(), e.P());
}

// NIS over the leading G rows: the NIS of the first G measurements alone.
TEST(DerivativeChainKF, NisOverLeadingRowsIgnoresTrailingPseudoRows) {
  std::mt19937_64 g(9);
  std::normal_distribution<double> nd;
  const CrackleKF::Mat P0 = test::random_spd<6>(g, 0.1, 10.0);
  Eigen::Matrix<double, 3, 6> H;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) H(i, j) = nd(g);
  const Eigen::Vector3d Rd(0.3, 0.2, 5.0);
  const Eigen::Matrix3d R = Rd.asDiagonal();
  const Eigen::Vector3d z(nd(g), nd(g), nd(g));
  CrackleKF kf(CrackleKF::Vec::Zero(), P0), full(CrackleKF::Vec::Zero(), P0);
  const UpdateResult r = kf.update<3, 2>(z, H, R);
  const Eigen::Matrix<double, 2, 6> H2 = H.topRows<2>();
  const Eigen::Matrix2d S2 = H2 * P0 * H2.transpose() + R.topLeftCorner<2, 2>();
  EXPECT_NEAR(r.nis, z.head<2>().dot(S2.inverse() * z.head<2>()), 1e-12);
  EXPECT_EQ(r.dof, 2);
  // The update itself uses all three rows.
  full.update(z, H, R);
  EXPECT_LT((kf.P() - full.P()).norm(), 1e-14);
  // The gate acts on the leading rows only: a huge pseudo-row innovation is not gated.
  CrackleKF gated(CrackleKF::Vec::Zero(), P0);
  EXPECT_TRUE((gated.update<3, 2>(Eigen::Vector3d(0.0, 0.0, 1e6), H, R, 1.0).accepted));
}

TEST(DerivativeChainKF, JosephUpdateEqualsInformationForm) {
  std::mt19937_64 g(2);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 20; ++trial) {
    const CrackleKF::Mat P0 = test::random_spd<6>(g, 0.01, 100.0);
    CrackleKF::Vec x0;
    for (int i = 0; i < 6; ++i) x0[i] = nd(g);
    Eigen::Matrix<double, 3, 6> H;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 6; ++j) H(i, j) = nd(g);
    const Eigen::Matrix3d R = test::random_spd<3>(g, 0.1, 2.0);
    Eigen::Vector3d z;
    for (int i = 0; i < 3; ++i) z[i] = nd(g);
    CrackleKF kf(x0, P0);
    CrackleKF::Mat IKH = CrackleKF::Mat::Identity();  // cross = I  ->  I - K H
    const UpdateResult r = kf.update(z, H, R, 0.0, &IKH);
    ASSERT_TRUE(r.accepted);
    EXPECT_EQ(r.dof, 3);
    const CrackleKF::Mat Yinfo = P0.inverse() + H.transpose() * R.inverse() * H;
    const CrackleKF::Mat Pi = Yinfo.inverse();
    const CrackleKF::Vec xi = Pi * (P0.inverse() * x0 + H.transpose() * R.inverse() * z);
    EXPECT_LT((kf.P() - Pi).norm(), 1e-10 * Pi.norm());
    EXPECT_LT((kf.x() - xi).norm(), 1e-10 * (1.0 + xi.norm()));
    const Eigen::Vector3d y = z - H * x0;
    const double nis = y.dot((H * P0 * H.transpose() + R).inverse() * y);
    EXPECT_NEAR(r.nis, nis, 1e-10 * nis);
    const Eigen::Matrix<double, 6, 3> K =
        P0 * H.transpose() * (H * P0 * H.transpose() + R).inverse();
    EXPECT_LT((IKH - (CrackleKF::Mat::Identity() - K * H)).norm(), 1e-10);
  }
}

// Diagonal R takes the sequential scalar path, any other R the joint path: same results.
TEST(DerivativeChainKF, SequentialScalarUpdatesEqualJointUpdate) {
  std::mt19937_64 g(12);
  std::normal_distribution<double> nd;
  using X2 = Eigen::Matrix<double, 6, 2>;
  for (int trial = 0; trial < 20; ++trial) {
    const CrackleKF::Mat P0 = test::random_spd<6>(g, 0.01, 100.0);
    X2 x0;
    for (int i = 0; i < 6; ++i) x0(i, 0) = nd(g), x0(i, 1) = nd(g);
    Eigen::Matrix<double, 3, 6> H;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 6; ++j) H(i, j) = nd(g);
    if (trial % 2) H.row(2) << 0, 0, 0, 0, 0, 1;  // a unit (pseudo-measurement) row
    const Eigen::Matrix3d R = Eigen::Vector3d(0.3, 0.05, 7.0).asDiagonal();
    Eigen::Matrix<double, 3, 2> Z;
    for (int i = 0; i < 3; ++i) Z(i, 0) = nd(g), Z(i, 1) = nd(g);
    X2 xs = x0, xj = x0;
    CrackleKF::Mat Ps = P0, Pj = P0, As = CrackleKF::Mat::Identity(), Aj = As;
    const UpdateResult rs =
        detail::joseph_update_sequential<6, 2, 3, 2>(xs, Ps, Z, H, R, 0.0, &As);
    const UpdateResult rj = detail::joseph_update_joint<6, 2, 3, 2>(xj, Pj, Z, H, R, 0.0, &Aj);
    ASSERT_TRUE(rs.accepted && rj.accepted);
    EXPECT_NEAR(rs.nis, rj.nis, 1e-10 * rj.nis);
    EXPECT_EQ(rs.dof, 4);
    EXPECT_LT((xs - xj).norm(), 1e-10 * (1.0 + xj.norm()));
    EXPECT_LT((Ps - Pj).norm(), 1e-10 * Pj.norm());
    EXPECT_LT((As - Aj).norm(), 1e-10 * (1.0 + Aj.norm()));
    // The dispatcher picks the sequential path for this R.
    X2 xd = x0;
    CrackleKF::Mat Pd = P0;
    detail::joseph_update<6, 2, 3, 2>(xd, Pd, Z, H, R, 0.0, nullptr);
    EXPECT_EQ(xd, xs);
    // Gated after its first row was applied: everything restored.
    X2 xg = x0;
    CrackleKF::Mat Pg = P0, Ag = CrackleKF::Mat::Identity();
    const UpdateResult rg =
        detail::joseph_update_sequential<6, 2, 3, 2>(xg, Pg, Z, H, R, 0.5 * rs.nis, &Ag);
    EXPECT_FALSE(rg.accepted);
    EXPECT_EQ(xg, x0);
    EXPECT_EQ(Pg, P0);
    EXPECT_EQ(Ag, CrackleKF::Mat::Identity());
  }
}

TEST(DerivativeChainKF, GateRejectsLargeNisAndLeavesStateUntouched) {
  CrackleKF::Vec x0 = CrackleKF::Vec::Zero();
  CrackleKF kf(x0, CrackleKF::Mat::Identity());
  Eigen::Matrix<double, 1, 6> H = Eigen::Matrix<double, 1, 6>::Zero();
  H(0, 0) = 1.0;
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(1.0);
  // S = 2, z = 4 -> NIS = 8 > 6.63 (chi2_1 99 %).
  CrackleKF::Mat IKH = CrackleKF::Mat::Identity();
  UpdateResult r = kf.update(Eigen::Matrix<double, 1, 1>::Constant(4.0), H, R, 6.63, &IKH);
  EXPECT_FALSE(r.accepted);
  EXPECT_NEAR(r.nis, 8.0, 1e-14);
  EXPECT_EQ(kf.x(), x0);
  EXPECT_EQ(kf.P(), CrackleKF::Mat::Identity());
  EXPECT_EQ(IKH, CrackleKF::Mat::Identity());  // cross-covariance left unchanged
  // Same measurement without a gate (0 and inf): accepted.
  CrackleKF kf2(x0, CrackleKF::Mat::Identity());
  EXPECT_TRUE(
      kf2.update(Eigen::Matrix<double, 1, 1>::Constant(4.0), H, R, INFINITY).accepted);
  EXPECT_NEAR(kf2.x()[0], 2.0, 1e-14);
  // Within the gate: accepted.
  CrackleKF kf3(x0, CrackleKF::Mat::Identity());
  EXPECT_TRUE(kf3.update(Eigen::Matrix<double, 1, 1>::Constant(3.0), H, R, 6.63).accepted);
  // NaN measurement: never applied.
  CrackleKF kf4(x0, CrackleKF::Mat::Identity());
  EXPECT_FALSE(kf4.update(Eigen::Matrix<double, 1, 1>::Constant(NAN), H, R).accepted);
  EXPECT_EQ(kf4.x(), x0);
}

// Monte-Carlo on the filter's own model: truth x_{k+1} = F x_k + w, w ~ N(0, Q); measurement
// of [p, p', p^(5)] with noise R (the same structure as the GPS filter's stacked measurement,
// the highest-derivative row being a real measurement here).  500 runs, mean NEES (dof 6) and
// mean NIS (dof 3) at the final step inside the two-sided 95 % chi-square band; a filter with a
// wrong q must leave the band (the test can fail).
struct McResult {
  double nees, nis;
};
McResult run_axis_mc(double q_truth, double q_filter, int runs, int steps, std::uint64_t seed) {
  const double dt = 0.1;
  std::mt19937_64 g(seed);
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H(0, 0) = 1.0;
  H(1, 1) = 1.0;
  H(2, 5) = 1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  R.diagonal() << 0.04, 0.0025, 4.0;
  CrackleKF::Mat P0 = CrackleKF::Mat::Zero();
  P0.diagonal() << 1.0, 1.0, 1.0, 1.0, 1.0, 1.0;
  const CrackleKF::Mat F = CrackleKF::transition(dt);
  const CrackleKF::Mat Qt = CrackleKF::process_noise(dt, q_truth);
  double nees = 0.0, nis = 0.0;
  for (int r = 0; r < runs; ++r) {
    CrackleKF::Vec x = gaussian<6>(g, P0);  // truth ~ prior N(0, P0)
    CrackleKF kf(CrackleKF::Vec::Zero(), P0);
    UpdateResult u;
    for (int k = 0; k < steps; ++k) {
      x = F * x + gaussian<6>(g, Qt);
      const Eigen::Vector3d z = H * x + gaussian<3>(g, R);
      kf.predict(dt, q_filter);
      u = kf.update(z, H, R);
    }
    const CrackleKF::Vec e = kf.x() - x;
    nees += e.dot(kf.P().ldlt().solve(e));
    nis += u.nis;
  }
  return {nees / runs, nis / runs};
}

TEST(DerivativeChainKF, MonteCarloNeesAndNisInsideChiSquareBand) {
  const int runs = 500;
  const McResult ok = run_axis_mc(50.0, 50.0, runs, 60, 11);
  const test::Band b6 = mean_chi2_band95(runs, 6), b3 = mean_chi2_band95(runs, 3);
  std::printf("axis MC: NEES %.3f in [%.3f, %.3f], NIS %.3f in [%.3f, %.3f]\n", ok.nees, b6.lo,
              b6.hi, ok.nis, b3.lo, b3.hi);
  EXPECT_TRUE(b6.contains(ok.nees)) << ok.nees;
  EXPECT_TRUE(b3.contains(ok.nis)) << ok.nis;
  // Power: a filter assuming 100x less process noise is overconfident.
  const McResult bad = run_axis_mc(50.0, 0.5, runs, 60, 11);
  EXPECT_GT(bad.nees, b6.hi);
  EXPECT_GT(bad.nis, b3.hi);
}

// Per-axis filters and the paper's stacked 12-state form on the same data must agree.
TEST(StackedCrackleKF, PerAxisFiltersEqualStackedForm) {
  std::mt19937_64 g(5);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> udt(0.02, 0.2);
  CrackleKF::Mat P0 = CrackleKF::Mat::Zero();
  P0.diagonal() << 0.3, 2.0, 5.0, 10.0, 20.0, 50.0;
  CrackleKF::Vec xn0, xe0;
  for (int i = 0; i < 6; ++i) {
    xn0[i] = nd(g);
    xe0[i] = nd(g);
  }
  CrackleKF gn(xn0, P0), ge(xe0, P0), cn(xn0, P0), ce(xe0, P0);
  DerivativeChainKF<5, 2>::State X2;
  X2 << xn0, xe0;
  DerivativeChainKF<5, 2> g2(X2, P0);
  StackedCrackleKF::Vec X0 = StackedCrackleKF::Vec::Zero();
  for (int k = 0; k < 6; ++k) {
    X0[2 * k] = xn0[k];
    X0[2 * k + 1] = xe0[k];
  }
  const StackedCrackleKF::Mat PS0 = StackedCrackleKF::kron_i2(P0);
  StackedCrackleKF sg(X0, PS0), sc(X0, PS0);
  const double q = 300.0, rp = 0.04, rv = 0.0025, rps = 100.0, rc = 0.01;
  Eigen::Matrix<double, 3, 6> Hg = Eigen::Matrix<double, 3, 6>::Zero();
  Hg(0, 0) = Hg(1, 1) = Hg(2, 5) = 1.0;
  Eigen::Matrix<double, 2, 6> Hc = Eigen::Matrix<double, 2, 6>::Zero();
  Hc(0, 0) = Hc(1, 5) = 1.0;
  const Eigen::Vector3d Rg_d(rp, rv, rps);
  const Eigen::Matrix3d Rg = Rg_d.asDiagonal();
  const Eigen::Matrix2d Rc = Eigen::Vector2d(rc, rps).asDiagonal();
  Eigen::Matrix<double, 6, 6> RG = Eigen::Matrix<double, 6, 6>::Zero();
  RG.diagonal() << rp, rp, rv, rv, rps, rps;
  Eigen::Matrix4d RC = Eigen::Matrix4d::Zero();
  RC.diagonal() << rc, rc, rps, rps;
  double worst = 0.0, worst2 = 0.0;
  auto compare = [&](const CrackleKF& n, const CrackleKF& e, const StackedCrackleKF& s) {
    for (int i = 0; i < 6; ++i) {
      worst = std::max(worst, std::abs(n.x()[i] - s.x()[2 * i]) / (1.0 + std::abs(n.x()[i])));
      worst = std::max(worst,
                       std::abs(e.x()[i] - s.x()[2 * i + 1]) / (1.0 + std::abs(e.x()[i])));
      for (int j = 0; j < 6; ++j) {
        const double sc_ij = 1e-300 + std::sqrt(n.P()(i, i) * n.P()(j, j));
        worst = std::max(worst, std::abs(n.P()(i, j) - s.P()(2 * i, 2 * j)) / sc_ij);
        worst = std::max(worst, std::abs(e.P()(i, j) - s.P()(2 * i + 1, 2 * j + 1)) /
                                    std::sqrt(e.P()(i, i) * e.P()(j, j)));
        worst = std::max(worst, std::abs(s.P()(2 * i, 2 * j + 1)) / sc_ij);  // axes decoupled
      }
    }
  };
  for (int k = 0; k < 200; ++k) {
    const double dt = udt(g);
    gn.predict(dt, q);
    ge.predict(dt, q);
    cn.predict(dt, q);
    ce.predict(dt, q);
    sg.predict(dt, q);
    sc.predict(dt, q);
    g2.predict(dt, q);
    const double pn = 5.0 * k * dt + nd(g), pe = nd(g), vn = 5.0 + nd(g), ve = nd(g);
    gn.update(Eigen::Vector3d(pn, vn, 0.0), Hg, Rg);
    ge.update(Eigen::Vector3d(pe, ve, 0.0), Hg, Rg);
    Eigen::Matrix<double, 6, 1> zg;
    zg << pn, pe, vn, ve, 0.0, 0.0;
    sg.update(zg, StackedCrackleKF::H_vel(), RG);
    Eigen::Matrix<double, 3, 2> Zg;
    Zg << pn, pe, vn, ve, 0.0, 0.0;
    g2.update(Zg, Hg, Rg);
    worst2 = std::max(worst2, (g2.x(0) - gn.x()).norm() / (1.0 + gn.x().norm()));
    worst2 = std::max(worst2, (g2.x(1) - ge.x()).norm() / (1.0 + ge.x().norm()));
    worst2 = std::max(worst2, (g2.P() - gn.P()).norm() / gn.P().norm());
    const double cpn = pn + 0.1 * nd(g), cpe = pe + 0.1 * nd(g);
    cn.update(Eigen::Vector2d(cpn, 0.0), Hc, Rc);
    ce.update(Eigen::Vector2d(cpe, 0.0), Hc, Rc);
    sc.update(Eigen::Vector4d(cpn, cpe, 0.0, 0.0), StackedCrackleKF::H_pos(), RC);
    compare(gn, ge, sg);
    compare(cn, ce, sc);
  }
  std::printf("per-axis vs stacked: worst normalised difference %.3g\n", worst);
  EXPECT_LT(worst, 1e-10);
  EXPECT_LT(worst2, 1e-10);  // and the two-axis shared-covariance filter

  // Fusion: per-axis paper rule (inverse-free form) vs the paper's literal 12x12 formula.
  StackedCrackleKF::Vec Xf;
  StackedCrackleKF::Mat Pf;
  StackedCrackleKF::fuse_paper(sg.x(), sg.P(), sc.x(), sc.P(), Xf, Pf);
  const FusedEstimate<6> fn = fuse_paper<6, 6>(gn.x(), gn.P(), cn.x(), cn.P());
  const FusedEstimate<6> fe = fuse_paper<6, 6>(ge.x(), ge.P(), ce.x(), ce.P());
  double worst_f = 0.0;
  for (int i = 0; i < 6; ++i) {
    worst_f = std::max(worst_f, std::abs(fn.x[i] - Xf[2 * i]) / std::sqrt(fn.P(i, i)));
    worst_f = std::max(worst_f, std::abs(fe.x[i] - Xf[2 * i + 1]) / std::sqrt(fe.P(i, i)));
    for (int j = 0; j < 6; ++j)
      worst_f = std::max(worst_f, std::abs(fn.P(i, j) - Pf(2 * i, 2 * j)) /
                                      std::sqrt(fn.P(i, i) * fn.P(j, j)));
  }
  std::printf("per-axis fusion vs literal 12x12 fusion: worst normalised difference %.3g\n",
              worst_f);
  EXPECT_LT(worst_f, 1e-8);
}

}  // namespace
}  // namespace ffibvs::estimation
