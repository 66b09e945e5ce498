// Track-to-track fusion: the paper's rule against its literal formula, P_fused <= P_i,
// Bar-Shalom-Campo = the best linear unbiased estimate given the joint covariance,
// covariance intersection consistent for any cross-correlation with omega minimising det.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include "estimation/fusion.hpp"
#include "estimation_test_util.hpp"

namespace ffibvs::estimation {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

Vec6 random_vec(std::mt19937_64& g) {
  std::normal_distribution<double> nd;
  Vec6 v;
  for (int i = 0; i < 6; ++i) v[i] = nd(g);
  return v;
}

// A random joint covariance of two tracks [e1; e2] with correlation scaled by rho in [0, 1]:
// Sigma = [[P1, rho C], [rho C^T, P2]] built from a random 12x12 SPD matrix (so PD).
Mat12 random_joint(std::mt19937_64& g, double rho) {
  Mat12 S = test::random_spd<12>(g, 0.05, 20.0);
  S.topRightCorner<6, 6>() *= rho;
  S.bottomLeftCorner<6, 6>() *= rho;
  return S;
}

TEST(Fusion, PaperRuleEqualsLiteralInverseFormula) {
  std::mt19937_64 g(1);
  for (int t = 0; t < 50; ++t) {
    const Mat6 P1 = test::random_spd<6>(g), P2 = test::random_spd<6>(g);
    const Vec6 x1 = random_vec(g), x2 = random_vec(g);
    const FusedEstimate<6> f = fuse_paper<6, 6>(x1, P1, x2, P2);
    ASSERT_TRUE(f.ok);
    const Mat6 P = (P1.inverse() + P2.inverse()).inverse();
    const Vec6 x = P * (P1.inverse() * x1 + P2.inverse() * x2);
    EXPECT_LT((f.P - P).norm(), 1e-10 * P.norm());
    EXPECT_LT((f.x - x).norm(), 1e-10 * (1.0 + x.norm()));
    EXPECT_TRUE(std::isnan(f.omega));
    // The K = 2 marginal is the top block of the full fusion.
    const FusedEstimate<2> f2 = fuse_paper<2, 6>(x1, P1, x2, P2);
    EXPECT_LT((f2.x - f.x.head<2>()).norm(), 1e-13 * (1.0 + x.norm()));
    EXPECT_LT((f2.P - f.P.topLeftCorner<2, 2>()).norm(), 1e-13 * P.norm());
  }
}

TEST(Fusion, FusedCovarianceNoLargerThanEitherInputPaperAndBarShalomCampo) {
  std::mt19937_64 g(2);
  for (int t = 0; t < 100; ++t) {
    const Mat12 S = random_joint(g, t % 2 ? 0.7 : 0.0);
    const Mat6 P1 = S.topLeftCorner<6, 6>(), P2 = S.bottomRightCorner<6, 6>(),
               P12 = S.topRightCorner<6, 6>();
    const Vec6 x1 = random_vec(g), x2 = random_vec(g);
    const FusedEstimate<6> fp = fuse_paper<6, 6>(x1, P1, x2, P2);
    const FusedEstimate<6> fb = fuse_bar_shalom_campo<6, 6>(x1, P1, x2, P2, P12);
    ASSERT_TRUE(fp.ok && fb.ok);
    const double tol = 1e-10 * S.norm();
    EXPECT_GT(test::min_eig<Mat6>(P1 - fp.P), -tol);
    EXPECT_GT(test::min_eig<Mat6>(P2 - fp.P), -tol);
    EXPECT_GT(test::min_eig<Mat6>(P1 - fb.P), -tol);
    EXPECT_GT(test::min_eig<Mat6>(P2 - fb.P), -tol);
    EXPECT_GT(test::min_eig<Mat6>(fb.P), 0.0);
  }
}

TEST(Fusion, BarShalomCampoIsTheBestLinearUnbiasedEstimate) {
  // Stack z = [x1; x2] = [I; I] x + e, cov(e) = Sigma: the BLUE is
  // P = (J^T Sigma^-1 J)^-1, x = P J^T Sigma^-1 z, J = [I; I].
  std::mt19937_64 g(3);
  Eigen::Matrix<double, 12, 6> J;
  J << Mat6::Identity(), Mat6::Identity();
  for (int t = 0; t < 50; ++t) {
    const Mat12 S = random_joint(g, 0.9);
    const Vec6 x1 = random_vec(g), x2 = random_vec(g);
    Eigen::Matrix<double, 12, 1> z;
    z << x1, x2;
    const Mat12 Si = S.inverse();
    const Mat6 P = (J.transpose() * Si * J).inverse();
    const Vec6 x = P * J.transpose() * Si * z;
    const FusedEstimate<6> f = fuse_bar_shalom_campo<6, 6>(
        x1, S.topLeftCorner<6, 6>(), x2, S.bottomRightCorner<6, 6>(), S.topRightCorner<6, 6>());
    ASSERT_TRUE(f.ok);
    EXPECT_LT((f.P - P).norm(), 1e-9 * P.norm());
    EXPECT_LT((f.x - x).norm(), 1e-9 * (1.0 + x.norm()));
    // With zero cross-covariance it is the paper's rule.
    const FusedEstimate<6> f0 = fuse_bar_shalom_campo<6, 6>(
        x1, S.topLeftCorner<6, 6>(), x2, S.bottomRightCorner<6, 6>(), Mat6::Zero());
    const FusedEstimate<6> fp =
        fuse_paper<6, 6>(x1, S.topLeftCorner<6, 6>(), x2, S.bottomRightCorner<6, 6>());
    EXPECT_EQ(f0.x, fp.x);
    EXPECT_EQ(f0.P, fp.P);
  }
}

// CI literal: P^-1 = w P1^-1 + (1-w) P2^-1.
Mat6 ci_literal_P(const Mat6& P1, const Mat6& P2, double w) {
  return (w * P1.inverse() + (1.0 - w) * P2.inverse()).inverse();
}

TEST(Fusion, CovarianceIntersectionConsistentForAnyCrossCorrelation) {
  std::mt19937_64 g(4);
  int interior = 0;
  for (int t = 0; t < 200; ++t) {
    const double rho = (t % 5) / 4.0;  // 0 .. 1
    const Mat12 S = random_joint(g, rho);
    const Mat6 P1 = S.topLeftCorner<6, 6>(), P2 = S.bottomRightCorner<6, 6>();
    const Vec6 x1 = random_vec(g), x2 = random_vec(g);
    const FusedEstimate<6> f = fuse_covariance_intersection<6, 6>(x1, P1, x2, P2);
    ASSERT_TRUE(f.ok);
    ASSERT_GE(f.omega, 0.0);
    ASSERT_LE(f.omega, 1.0);
    if (f.omega > 0.0 && f.omega < 1.0) ++interior;
    // Matches the literal CI formula at its omega.
    const Mat6 Pl = ci_literal_P(P1, P2, f.omega);
    const Vec6 xl = Pl * (f.omega * P1.inverse() * x1 + (1.0 - f.omega) * P2.inverse() * x2);
    EXPECT_LT((f.P - Pl).norm(), 1e-9 * Pl.norm());
    EXPECT_LT((f.x - xl).norm(), 1e-9 * (1.0 + xl.norm()));
    // True error covariance of x = W1 x1 + W2 x2 under the joint Sigma: P_CI - P_true >= 0.
    const Mat6 W1 = f.omega * Pl * P1.inverse(), W2 = (1.0 - f.omega) * Pl * P2.inverse();
    Eigen::Matrix<double, 6, 12> W;
    W << W1, W2;
    const Mat6 Ptrue = W * S * W.transpose();
    EXPECT_GT(test::min_eig<Mat6>(f.P - Ptrue), -1e-9 * S.norm()) << "rho " << rho;
    // omega minimises det P over [0, 1] (grid check).
    const double d_opt = ci_literal_P(P1, P2, f.omega).determinant();
    for (int k = 0; k <= 100; ++k)
      EXPECT_LE(d_opt, ci_literal_P(P1, P2, k / 100.0).determinant() * (1.0 + 1e-9));
    // Marginal (K = 2) is the top block.
    const FusedEstimate<2> f2 = fuse_covariance_intersection<2, 6>(x1, P1, x2, P2);
    EXPECT_LT((f2.P - f.P.topLeftCorner<2, 2>()).norm(), 1e-12 * f.P.norm());
    EXPECT_NEAR(f2.omega, f.omega, 1e-15);
  }
  EXPECT_GT(interior, 100);  // the interesting case (0 < omega < 1) is exercised
}

TEST(Fusion, CovarianceIntersectionPicksTheDominantTrack) {
  std::mt19937_64 g(5);
  const Mat6 P2 = test::random_spd<6>(g, 1.0, 2.0);
  const Mat6 P1 = 0.01 * P2;  // track 1 better in every direction
  const Vec6 x1 = random_vec(g), x2 = random_vec(g);
  const FusedEstimate<6> f = fuse_covariance_intersection<6, 6>(x1, P1, x2, P2);
  EXPECT_EQ(f.omega, 1.0);
  EXPECT_LT((f.x - x1).norm(), 1e-10);
  EXPECT_LT((f.P - P1).norm(), 1e-10);
  const FusedEstimate<6> fr = fuse_covariance_intersection<6, 6>(x2, P2, x1, P1);
  EXPECT_EQ(fr.omega, 0.0);
  EXPECT_LT((fr.x - x1).norm(), 1e-10);
}

TEST(Fusion, NonPositiveDefiniteInputFallsBackToTrackOne) {
  const Vec6 x1 = Vec6::Constant(1.0), x2 = Vec6::Constant(2.0);
  const Mat6 P = Mat6::Identity();
  // Identical, fully correlated tracks: U = P1 + P2 - 2 P12 = 0.
  const FusedEstimate<6> f = fuse_bar_shalom_campo<6, 6>(x1, P, x2, P, P);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.x, x1);
  const FusedEstimate<6> c = fuse_covariance_intersection<6, 6>(x1, P, x2, -P);
  EXPECT_FALSE(c.ok);
}

TEST(Fusion, RuleNamesRoundTrip) {
  for (FusionRule r : {FusionRule::Paper, FusionRule::BarShalomCampo,
                       FusionRule::CovarianceIntersection}) {
    FusionRule back = FusionRule::Paper;
    ASSERT_TRUE(fusion_rule_from_string(to_string(r), back));
    EXPECT_EQ(back, r);
  }
  FusionRule out = FusionRule::BarShalomCampo;
  EXPECT_FALSE(fusion_rule_from_string("paper", out));
  EXPECT_EQ(out, FusionRule::BarShalomCampo);
}

TEST(Fusion, DispatchSelectsTheRule) {
  std::mt19937_64 g(6);
  const Mat12 S = random_joint(g, 0.8);
  const Mat6 P1 = S.topLeftCorner<6, 6>(), P2 = S.bottomRightCorner<6, 6>(),
             P12 = S.topRightCorner<6, 6>();
  const Vec6 x1 = random_vec(g), x2 = random_vec(g);
  EXPECT_EQ((fuse_tracks<6, 6>(FusionRule::Paper, x1, P1, x2, P2, P12).P),
            (fuse_paper<6, 6>(x1, P1, x2, P2).P));
  EXPECT_EQ((fuse_tracks<6, 6>(FusionRule::BarShalomCampo, x1, P1, x2, P2, P12).P),
            (fuse_bar_shalom_campo<6, 6>(x1, P1, x2, P2, P12).P));
  EXPECT_EQ((fuse_tracks<6, 6>(FusionRule::CovarianceIntersection, x1, P1, x2, P2, P12).P),
            (fuse_covariance_intersection<6, 6>(x1, P1, x2, P2).P));
}

}  // namespace
}  // namespace ffibvs::estimation
