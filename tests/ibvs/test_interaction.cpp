// Tests of ibvs/interaction.hpp: the 6-DOF and 4-DOF interaction matrices against central
// finite differences of the projection of a static point seen by a camera moving with a
// twist, the stacking, and the truncated pseudo-inverse against Eigen's dynamic-size SVD.
#include "ibvs/interaction.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>

namespace ffibvs::ibvs {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr double kFx = 830.0, kFy = 790.0;  // non-square pixels catch fx/fy mix-ups

// Pixel offsets (fx X/Z, fy Y/Z) of the static point P_C0 (in the camera frame at time 0) seen
// from the camera moved for time t with the constant twist (v, w) expressed in its own frame:
// camera origin t v, orientation exp(t [w]x) relative to the time-0 frame.
Vec2 feature_after(const Vec3& P_C0, const Vec6& twist, double t) {
  const Vec3 v = twist.head<3>(), w = twist.tail<3>();
  const double angle = w.norm() * t;
  const Mat3 R_C0_Ct =
      w.norm() > 0.0 ? Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix() : Mat3::Identity();
  const Vec3 P_Ct = R_C0_Ct.transpose() * (P_C0 - t * v);
  return Vec2(kFx * P_Ct.x() / P_Ct.z(), kFy * P_Ct.y() / P_Ct.z());
}

Vec2 sdot_fd(const Vec3& P, const Vec6& twist) {
  const double h = 1e-5;
  return (feature_after(P, twist, h) - feature_after(P, twist, -h)) / (2.0 * h);
}

struct RandomPoint {
  Vec2 s;  // pixel offsets
  double Z;
  Vec3 P;
};

RandomPoint random_point(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  RandomPoint r;
  r.s = Vec2(1000.0 * U(rng), 760.0 * U(rng));
  r.Z = 1.0 + 24.5 * (1.0 + U(rng));
  r.P = Vec3(r.s.x() * r.Z / kFx, r.s.y() * r.Z / kFy, r.Z);
  return r;
}

TEST(InteractionMatrix6dof, MatchesFiniteDifferencesOfProjection) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int n = 0; n < 1000; ++n) {
    const RandomPoint p = random_point(rng);
    const Eigen::Matrix<double, 2, 6> L = interaction_matrix_6dof(p.s, p.Z, kFx, kFy);
    // Each column separately (a unit twist per axis) and a random combined twist.
    for (int k = 0; k < 6; ++k) {
      const Vec6 twist = Vec6::Unit(k);
      const Vec2 fd = sdot_fd(p.P, twist);
      ASSERT_LT((L.col(k) - fd).norm(), 1e-6 * fd.norm() + 1e-9) << "column " << k;
    }
    Vec6 twist;
    for (int k = 0; k < 6; ++k) twist(k) = U(rng);
    const Vec2 fd = sdot_fd(p.P, twist);
    ASSERT_LT((L * twist - fd).norm() / fd.norm(), 1e-6);
  }
}

TEST(InteractionMatrix6dof, SquarePixelTextbookForm) {
  // Chaumette & Hutchinson (2006), pixel units, fx = fy = f.
  const double f = 800.0, x = 120.0, y = -75.0, Z = 9.0;
  Eigen::Matrix<double, 2, 6> expected;
  expected << -f / Z, 0, x / Z, x * y / f, -(f * f + x * x) / f, y,  //
      0, -f / Z, y / Z, (f * f + y * y) / f, -x * y / f, -x;
  EXPECT_LT((interaction_matrix_6dof(Vec2(x, y), Z, f, f) - expected).norm(), 1e-12);
}

TEST(InteractionMatrix4dof, MatchesFiniteDifferencesOfProjection) {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int n = 0; n < 1000; ++n) {
    const RandomPoint p = random_point(rng);
    const Eigen::Matrix<double, 2, 4> L4 = interaction_matrix_4dof(p.s, p.Z, kFx, kFy);
    const Vec4 cmd(U(rng), U(rng), U(rng), U(rng));  // (vx, vy, vz, wz)
    Vec6 twist;
    twist << cmd(0), cmd(1), cmd(2), 0.0, 0.0, cmd(3);
    const Vec2 fd = sdot_fd(p.P, twist);
    ASSERT_LT((L4 * cmd - fd).norm() / fd.norm(), 1e-6);
    for (int k = 0; k < 4; ++k) {
      Vec6 unit = Vec6::Zero();
      unit(k < 3 ? k : 5) = 1.0;
      const Vec2 fdk = sdot_fd(p.P, unit);
      ASSERT_LT((L4.col(k) - fdk).norm(), 1e-6 * fdk.norm() + 1e-9) << "column " << k;
    }
  }
}

TEST(InteractionMatrix4dof, IsTheVxVyVzWzColumnsOf6dof) {
  const Vec2 s(-310.0, 222.0);
  const auto L6 = interaction_matrix_6dof(s, 6.5, kFx, kFy);
  const auto L4 = interaction_matrix_4dof(s, 6.5, kFx, kFy);
  EXPECT_EQ(L4.col(0), L6.col(0));
  EXPECT_EQ(L4.col(1), L6.col(1));
  EXPECT_EQ(L4.col(2), L6.col(2));
  EXPECT_EQ(L4.col(3), L6.col(5));
}

TEST(Stack4dof, RowsArePointsInOrder) {
  std::array<Vec2, 3> s = {Vec2(1.0, 2.0), Vec2(-30.0, 40.0), Vec2(500.0, -600.0)};
  std::array<double, 3> Z = {3.0, 5.0, 7.0};
  const Eigen::Matrix<double, 6, 4> L = stack_4dof(s, Z, kFx, kFy);
  const Eigen::Matrix<double, 6, 4> L1 = stack_4dof(s, 4.0, kFx, kFy);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix<double, 2, 4> Li = L.block<2, 4>(2 * i, 0);
    const Eigen::Matrix<double, 2, 4> L1i = L1.block<2, 4>(2 * i, 0);
    EXPECT_EQ(Li, interaction_matrix_4dof(s[i], Z[i], kFx, kFy));
    EXPECT_EQ(L1i, interaction_matrix_4dof(s[i], 4.0, kFx, kFy));
  }
}

template <int Rows>
void check_pinv_against_dynamic_svd(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    Eigen::Matrix<double, Rows, 4> L;
    Eigen::Matrix<double, Rows, 1> e;
    for (int r = 0; r < Rows; ++r) {
      for (int c = 0; c < 4; ++c) L(r, c) = G(rng) * (c == 3 ? 300.0 : 50.0);  // mixed scales
      e(r) = 100.0 * G(rng);
    }
    double cond = 0.0;
    const Vec4 ours = truncated_pinv_apply<Rows>(L, e, 1e-9, &cond);
    const Eigen::MatrixXd Ld = L;
    const Eigen::VectorXd ref = Ld.completeOrthogonalDecomposition().solve(Eigen::VectorXd(e));
    ASSERT_LT((ours - ref).norm() / ref.norm(), 1e-10);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ld);
    const auto sv = svd.singularValues();
    ASSERT_NEAR(cond, sv(0) / sv(3), 1e-9 * cond);
  }
}

TEST(TruncatedPinvApply, MatchesDynamicLeastSquares8Rows) { check_pinv_against_dynamic_svd<8>(1); }
TEST(TruncatedPinvApply, MatchesDynamicLeastSquares32Rows) {
  check_pinv_against_dynamic_svd<32>(2);
}

TEST(TruncatedPinvApply, DropsSingularValuesBelowRatio) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> G(0.0, 1.0);
  Eigen::Matrix<double, 8, 8> A;
  Eigen::Matrix4d B;
  for (int i = 0; i < 64; ++i) A(i) = G(rng);
  for (int i = 0; i < 16; ++i) B(i) = G(rng);
  const Eigen::Matrix<double, 8, 8> U = Eigen::HouseholderQR<Eigen::Matrix<double, 8, 8>>(A).householderQ();
  const Eigen::Matrix4d V = Eigen::HouseholderQR<Eigen::Matrix4d>(B).householderQ();
  const Vec4 sigma(10.0, 5.0, 1.0, 2e-6);
  const Eigen::Matrix<double, 8, 4> L = U.leftCols<4>() * sigma.asDiagonal() * V.transpose();
  Eigen::Matrix<double, 8, 1> e;
  for (int i = 0; i < 8; ++i) e(i) = G(rng);

  const Vec4 inv_keep3(1.0 / 10.0, 1.0 / 5.0, 1.0, 0.0);
  const Vec4 inv_keep4(1.0 / 10.0, 1.0 / 5.0, 1.0, 1.0 / 2e-6);
  const Vec4 truncated = V * inv_keep3.asDiagonal() * U.leftCols<4>().transpose() * e;
  const Vec4 full = V * inv_keep4.asDiagonal() * U.leftCols<4>().transpose() * e;

  double cond = 0.0;
  const Vec4 a = truncated_pinv_apply<8>(L, e, 1e-6, &cond);  // 2e-6/10 < 1e-6: dropped
  EXPECT_LT((a - truncated).norm(), 1e-9 * truncated.norm());
  EXPECT_NEAR(cond, 10.0 / 2e-6, 1e-3 * cond);
  const Vec4 b = truncated_pinv_apply<8>(L, e, 1e-8, nullptr);  // kept
  EXPECT_LT((b - full).norm(), 1e-6 * full.norm());
}

TEST(TruncatedPinvApply, ZeroAndNonFiniteMatrices) {
  double cond = 0.0;
  const Eigen::Matrix<double, 8, 4> Z = Eigen::Matrix<double, 8, 4>::Zero();
  const Eigen::Matrix<double, 8, 1> e = Eigen::Matrix<double, 8, 1>::Ones();
  EXPECT_EQ(truncated_pinv_apply<8>(Z, e, 1e-6, &cond), Vec4::Zero());
  EXPECT_TRUE(std::isinf(cond));
  Eigen::Matrix<double, 8, 4> N = Eigen::Matrix<double, 8, 4>::Ones();
  N(3, 2) = std::nan("");
  EXPECT_TRUE(truncated_pinv_apply<8>(N, e, 1e-6, &cond).array().isNaN().all());
  EXPECT_TRUE(std::isnan(cond));
}

TEST(Command4dof, RecoversTheTwistThatExplainsTheError) {
  // For e = L v_true (small, consistent error) the command is -lambda v_true exactly.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::array<Vec2, 16> s, s_d;
  for (auto& x : s) x = Vec2(900.0 * U(rng), 700.0 * U(rng));
  const double Z = 12.0, lambda = 0.7;
  const Vec4 v_true(0.3, -0.2, 0.1, 0.05);
  const Eigen::Matrix<double, 32, 4> L = stack_4dof(s, Z, kFx, kFy);
  const Eigen::Matrix<double, 32, 1> e = L * v_true;
  for (int i = 0; i < 16; ++i) s_d[i] = s[i] - e.segment<2>(2 * i);
  const Vec4 v = command_4dof(s, s_d, Z, kFx, kFy, lambda, 1e-9);
  EXPECT_LT((v + lambda * v_true).norm(), 1e-12 * 1e3);
}

}  // namespace
}  // namespace ffibvs::ibvs
