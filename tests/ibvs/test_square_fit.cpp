// Tests of ibvs/square_fit.hpp: exact recovery of random similarities, the corner-order
// convention, and equality with a brute-force numerical least-squares fit (Ceres) under noise.
#include "ibvs/square_fit.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>
#include <vector>

namespace ffibvs::ibvs {
namespace {

TEST(FitSquare, ExactRecoveryUnderRandomSimilarity) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int n = 0; n < 1000; ++n) {
    const Vec2 c(800.0 * U(rng), 600.0 * U(rng));
    const double side = 5.0 + 400.0 * (1.0 + U(rng));
    const double angle = kPi * U(rng);
    const SquareFit f = fit_square(square_corners(c, side, angle));
    ASSERT_LT((f.centre_px - c).norm(), 1e-9);
    ASSERT_NEAR(f.side_px, side, 1e-9);
    ASSERT_NEAR(wrap_pi(f.angle_rad - angle), 0.0, 1e-12);
    ASSERT_LT(f.rms_residual_px, 1e-9);
  }
}

TEST(FitSquare, CornerOrderConvention) {
  // Axis-aligned square in image coordinates (x right, y down): TL, TR, BR, BL.
  const std::array<Vec2, 4> pts = {Vec2(10.0, 20.0), Vec2(30.0, 20.0), Vec2(30.0, 40.0),
                                   Vec2(10.0, 40.0)};
  const SquareFit f = fit_square(pts);
  EXPECT_NEAR(f.angle_rad, 0.0, 1e-15);
  EXPECT_NEAR(f.side_px, 20.0, 1e-12);
  EXPECT_LT((f.centre_px - Vec2(20.0, 30.0)).norm(), 1e-12);
  for (int i = 0; i < 4; ++i) EXPECT_LT((f.corners_px[i] - pts[i]).norm(), 1e-12) << i;
  // The same square labelled one step further round (TR, BR, BL, TL) is the template turned
  // by +90 deg (x toward y); reversed labelling (a mirror image) is not a square at all.
  const std::array<Vec2, 4> shifted = {pts[1], pts[2], pts[3], pts[0]};
  const SquareFit g = fit_square(shifted);
  EXPECT_NEAR(g.angle_rad, kPi / 2.0, 1e-12);
  EXPECT_NEAR(g.side_px, 20.0, 1e-12);
  const std::array<Vec2, 4> mirrored = {pts[1], pts[0], pts[3], pts[2]};
  EXPECT_NEAR(fit_square(mirrored).side_px, 0.0, 1e-12);
  // square_corners() at angle 0 produces TL, TR, BR, BL.
  const auto q = square_corners(Vec2(0.0, 0.0), 2.0, 0.0);
  EXPECT_EQ(q[0], Vec2(-1.0, -1.0));
  EXPECT_EQ(q[1], Vec2(1.0, -1.0));
  EXPECT_EQ(q[2], Vec2(1.0, 1.0));
  EXPECT_EQ(q[3], Vec2(-1.0, 1.0));
}

// Residual of one point against the similarity (cx, cy, side, angle) applied to template t.
struct CornerResidual {
  CornerResidual(const Vec2& p, double tx, double ty) : p_(p), tx_(tx), ty_(ty) {}
  template <typename T>
  bool operator()(const T* const c, const T* const side, const T* const angle, T* r) const {
    const T h = 0.5 * side[0];
    const T ca = ceres::cos(angle[0]), sa = ceres::sin(angle[0]);
    r[0] = c[0] + h * (ca * tx_ - sa * ty_) - p_.x();
    r[1] = c[1] + h * (sa * tx_ + ca * ty_) - p_.y();
    return true;
  }
  Vec2 p_;
  double tx_, ty_;
};

TEST(FitSquare, EqualsNumericalLeastSquaresUnderNoise) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    const Vec2 c(800.0 * U(rng), 600.0 * U(rng));
    const double side = 40.0 + 300.0 * (1.0 + U(rng));
    const double angle = kPi * U(rng);
    const double sigma = 0.02 * side * (1.0 + U(rng));  // up to 4 % of the side: clearly not a square
    std::array<Vec2, 4> pts = square_corners(c, side, angle);
    for (auto& p : pts) p += sigma * Vec2(noise(rng), noise(rng));
    const SquareFit f = fit_square(pts);

    double cc[2] = {c.x() + 3.0, c.y() - 2.0}, s = side * 1.05, a = angle + 0.05;
    ceres::Problem problem;
    for (int i = 0; i < 4; ++i) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<CornerResidual, 2, 2, 1, 1>(
              new CornerResidual(pts[i], kSquareTemplate[i][0], kSquareTemplate[i][1])),
          nullptr, cc, &s, &a);
    }
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::DENSE_QR;
    opt.function_tolerance = 1e-30;
    opt.gradient_tolerance = 1e-30;
    opt.parameter_tolerance = 1e-30;
    opt.max_num_iterations = 200;
    ceres::Solver::Summary summary;
    ceres::Solve(opt, &problem, &summary);
    ASSERT_NE(summary.termination_type, ceres::FAILURE) << summary.BriefReport();
    // Trust-region steps are accepted on the cost, which resolves the parameters only to about
    // sqrt(eps) relative; finish with plain Gauss-Newton steps on Ceres' autodiff Jacobian.
    EXPECT_LT((f.centre_px - Vec2(cc[0], cc[1])).norm(), 1e-5);
    for (int it = 0; it < 10; ++it) {
      std::vector<double> r;
      ceres::CRSMatrix Jcrs;
      problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &r, nullptr, &Jcrs);
      Eigen::Matrix<double, 8, 4> J = Eigen::Matrix<double, 8, 4>::Zero();
      for (int row = 0; row < Jcrs.num_rows; ++row)
        for (int k = Jcrs.rows[row]; k < Jcrs.rows[row + 1]; ++k)
          J(row, Jcrs.cols[k]) = Jcrs.values[k];
      const Eigen::Matrix<double, 8, 1> rv = Eigen::Map<Eigen::Matrix<double, 8, 1>>(r.data());
      const Vec4 step = J.colPivHouseholderQr().solve(-rv);  // order: cc (2), side, angle
      cc[0] += step(0);
      cc[1] += step(1);
      s += step(2);
      a += step(3);
    }

    EXPECT_LT((f.centre_px - Vec2(cc[0], cc[1])).norm(), 1e-9);
    EXPECT_NEAR(f.side_px, s, 1e-9);
    EXPECT_NEAR(wrap_pi(f.angle_rad - a), 0.0, 1e-9 / side);
    const auto ceres_corners = square_corners(Vec2(cc[0], cc[1]), s, a);
    double ss = 0.0;
    for (int i = 0; i < 4; ++i) {
      EXPECT_LT((f.corners_px[i] - ceres_corners[i]).norm(), 1e-9);
      ss += (pts[i] - ceres_corners[i]).squaredNorm();
    }
    EXPECT_NEAR(f.rms_residual_px, std::sqrt(ss / 4.0), 1e-9);
    EXPECT_GT(f.rms_residual_px, 0.0);
  }
}

}  // namespace
}  // namespace ffibvs::ibvs
