#pragma once
/// \file interaction.hpp
/// Point-feature interaction matrices (image Jacobians) in pixel units and the truncated
/// pseudo-inverse used by the IBVS command (paper Sec. "IBVS", notes items 2 and 3).
///
/// Features are pixel offsets from the principal point, x' = u - cx, y' = v - cy [px], of a
/// static point at depth Z [m] seen by a moving camera. The camera twist is expressed in the
/// camera frame, order (vx, vy, vz [m/s], wx, wy, wz [rad/s]), and moves the point as
/// Pdot = -v - w x P (paper Eq. (5)). Then sdot = L * twist (Chaumette & Hutchinson 2006):
///   row x': [-fx/Z, 0, x'/Z,  x'y'/fy, -(fx + x'^2/fx),  fx y'/fy]
///   row y': [0, -fy/Z, y'/Z,  fy + y'^2/fy, -x'y'/fx,   -fy x'/fx]
/// which for square pixels (fx = fy = f) is the textbook [.., x'y'/f, -(f^2 + x'^2)/f, y'] form
/// (the printed paper matrix mixes units, see notes item 2).

#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "core/frames.hpp"

namespace ffibvs::ibvs {

/// 6-DOF interaction matrix [px/m | px/rad] of one point: xy_px = (x', y') offsets from the
/// principal point [px], depth Z_m [m] > 0, focal lengths [px]. Columns (vx, vy, vz, wx, wy, wz)
/// of the camera twist in the camera frame.
inline Eigen::Matrix<double, 2, 6> interaction_matrix_6dof(const Vec2& xy_px, double Z_m,
                                                           double fx_px, double fy_px) {
  const double x = xy_px.x(), y = xy_px.y(), iz = 1.0 / Z_m;
  Eigen::Matrix<double, 2, 6> L;
  L << -fx_px * iz, 0.0, x * iz, x * y / fy_px, -(fx_px + x * x / fx_px), fx_px * y / fy_px,
      0.0, -fy_px * iz, y * iz, fy_px + y * y / fy_px, -x * y / fx_px, -fy_px * x / fx_px;
  return L;
}

/// 4-DOF interaction matrix of one point for a level (virtual) camera whose roll and pitch
/// rates are zero: the (vx, vy, vz, wz) columns of interaction_matrix_6dof(), i.e.
/// [-fx/Z, 0, x'/Z, fx y'/fy; 0, -fy/Z, y'/Z, -fy x'/fx] (notes item 3 with fx = fy = f).
inline Eigen::Matrix<double, 2, 4> interaction_matrix_4dof(const Vec2& xy_px, double Z_m,
                                                           double fx_px, double fy_px) {
  const double x = xy_px.x(), y = xy_px.y(), iz = 1.0 / Z_m;
  Eigen::Matrix<double, 2, 4> L;
  L << -fx_px * iz, 0.0, x * iz, fx_px * y / fy_px,
      0.0, -fy_px * iz, y * iz, -fy_px * x / fx_px;
  return L;
}

/// 2N x 4 stacked 4-DOF interaction matrix of N points (rows 2i, 2i+1 = point i), each with its
/// own depth Z_m[i] [m].
template <std::size_t N>
Eigen::Matrix<double, 2 * static_cast<int>(N), 4> stack_4dof(const std::array<Vec2, N>& xy_px,
                                                             const std::array<double, N>& Z_m,
                                                             double fx_px, double fy_px) {
  Eigen::Matrix<double, 2 * static_cast<int>(N), 4> L;
  for (std::size_t i = 0; i < N; ++i)
    L.template block<2, 4>(2 * static_cast<int>(i), 0) =
        interaction_matrix_4dof(xy_px[i], Z_m[i], fx_px, fy_px);
  return L;
}

/// As stack_4dof() above with one depth Z_m [m] for every point (level pad, level camera).
template <std::size_t N>
Eigen::Matrix<double, 2 * static_cast<int>(N), 4> stack_4dof(const std::array<Vec2, N>& xy_px,
                                                             double Z_m, double fx_px,
                                                             double fy_px) {
  Eigen::Matrix<double, 2 * static_cast<int>(N), 4> L;
  for (std::size_t i = 0; i < N; ++i)
    L.template block<2, 4>(2 * static_cast<int>(i), 0) =
        interaction_matrix_4dof(xy_px[i], Z_m, fx_px, fy_px);
  return L;
}

/// Truncated pseudo-inverse applied to a vector: returns L^+ e for a Rows x 4 matrix L, where
/// singular values below min_singular_ratio * sigma_max are treated as zero (their directions
/// get no command). Computed from the SVD of L (fixed size, no heap allocation) as
/// sum_i v_i (v_i^T L^T e) / sigma_i^2 over the kept singular values, which equals
/// V Sigma^+ U^T e without forming U. If condition_number is given it receives
/// sigma_max / sigma_min of L over its min(Rows, 4) singular values (+inf when sigma_min = 0).
/// Non-finite L returns NaN (and a NaN condition number).
template <int Rows>
Vec4 truncated_pinv_apply(const Eigen::Matrix<double, Rows, 4>& L,
                          const Eigen::Matrix<double, Rows, 1>& e, double min_singular_ratio,
                          double* condition_number = nullptr) {
  static_assert(Rows > 0, "fixed-size matrices only");
  const Eigen::JacobiSVD<Eigen::Matrix<double, Rows, 4>> svd(L, Eigen::ComputeFullV);
  if (svd.info() != Eigen::Success) {  // non-finite input
    if (condition_number) *condition_number = std::numeric_limits<double>::quiet_NaN();
    return Vec4::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const auto& sigma = svd.singularValues();  // sorted, decreasing
  constexpr int kDiag = Rows < 4 ? Rows : 4;
  const double s_max = sigma(0), s_min = sigma(kDiag - 1);
  if (condition_number) {
    *condition_number = s_min > 0.0 ? s_max / s_min : std::numeric_limits<double>::infinity();
  }
  const Vec4 Lt_e = L.transpose() * e;
  const auto& V = svd.matrixV();
  const double threshold = min_singular_ratio * s_max;
  Vec4 out = Vec4::Zero();
  for (int i = 0; i < kDiag; ++i) {
    if (!(sigma(i) > threshold) || !(sigma(i) > 0.0)) break;
    out += V.col(i) * (V.col(i).dot(Lt_e) / (sigma(i) * sigma(i)));
  }
  return out;
}

/// 4-DOF IBVS velocity command of N points, v = -lambda L^+ (s - s_d), with L = stack_4dof(s,
/// Z_m) evaluated at the current features s (offsets from the principal point [px]), desired
/// features s_d [px], one depth Z_m [m], gain lambda [1/s] and pseudo-inverse truncation
/// min_singular_ratio. Returns (vx, vy, vz [m/s], wz [rad/s]) in the (virtual) camera frame.
/// With sdot = L v this gives edot = -lambda e for e = s - s_d in the range of L (see
/// ibvs_step() for the sign convention).
template <std::size_t N>
Vec4 command_4dof(const std::array<Vec2, N>& s_px, const std::array<Vec2, N>& s_desired_px,
                  double Z_m, double fx_px, double fy_px, double lambda,
                  double min_singular_ratio, double* condition_number = nullptr) {
  constexpr int kRows = 2 * static_cast<int>(N);
  const Eigen::Matrix<double, kRows, 4> L = stack_4dof<N>(s_px, Z_m, fx_px, fy_px);
  Eigen::Matrix<double, kRows, 1> e;
  for (std::size_t i = 0; i < N; ++i)
    e.template segment<2>(2 * static_cast<int>(i)) = s_px[i] - s_desired_px[i];
  return -lambda * truncated_pinv_apply<kRows>(L, e, min_singular_ratio, condition_number);
}

}  // namespace ffibvs::ibvs
