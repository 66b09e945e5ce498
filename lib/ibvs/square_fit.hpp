#pragma once
/// \file square_fit.hpp
/// Square compensation (paper Sec. "Square compensation", notes item 6): closed-form
/// least-squares fit of a square (2-D similarity: centre, side, rotation) to four image points.
///
/// Template square, in feature order, in image coordinates (x right, y down):
///   t_0 = (-1, -1) top-left, t_1 = (+1, -1) top-right, t_2 = (+1, +1) bottom-right,
///   t_3 = (-1, +1) bottom-left.
/// Model: p_i = c + (side/2) R(angle) t_i, R(a) = [cos a, -sin a; sin a, cos a]; in image
/// coordinates a positive angle turns x toward y (clockwise as seen on screen).
/// Writing (side/2) R(angle) = [a, -b; b, a] makes the model linear in (c, a, b); since
/// sum t_i = 0 and sum |t_i|^2 = 8 the least-squares solution is
///   c = mean(p_i),  a = sum (q_i . t_i) / 8,  b = sum (t_i x q_i) / 8,  q_i = p_i - c,
/// side = 2 sqrt(a^2 + b^2), angle = atan2(b, a). This minimises sum |p_i - fit_i|^2 over all
/// centres, sides >= 0 and angles.

#include <array>
#include <cmath>

#include "core/frames.hpp"

namespace ffibvs::ibvs {

/// The template square's corners (unit half-side) in feature order: TL, TR, BR, BL.
inline constexpr std::array<std::array<double, 2>, 4> kSquareTemplate = {
    {{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}}};

/// Result of fit_square(): all lengths in the input's units (pixels).
struct SquareFit {
  Vec2 centre_px = Vec2::Zero();  ///< fitted centre (= centroid of the points) [px]
  double side_px = 0.0;           ///< fitted side length [px]
  double angle_rad = 0.0;         ///< rotation of the template, x toward y, in (-pi, pi] [rad]
  std::array<Vec2, 4> corners_px{};  ///< fitted corners in template order [px]
  double rms_residual_px = 0.0;  ///< sqrt(mean_i |p_i - corners_i|^2) [px]
};

/// Template corners of a square with the given centre [px], side [px] and angle [rad], in
/// feature order (TL, TR, BR, BL at angle 0).
inline std::array<Vec2, 4> square_corners(const Vec2& centre_px, double side_px,
                                          double angle_rad) {
  const double h = 0.5 * side_px;
  const double a = h * std::cos(angle_rad), b = h * std::sin(angle_rad);
  std::array<Vec2, 4> out;
  for (int i = 0; i < 4; ++i) {
    const double tx = kSquareTemplate[i][0], ty = kSquareTemplate[i][1];
    out[i] = centre_px + Vec2(a * tx - b * ty, b * tx + a * ty);
  }
  return out;
}

/// Closed-form least-squares square fit to four points given in template order (TL, TR, BR,
/// BL for an unrotated square). Allocation-free.
inline SquareFit fit_square(const std::array<Vec2, 4>& pts) {
  SquareFit f;
  f.centre_px = 0.25 * (pts[0] + pts[1] + pts[2] + pts[3]);
  double a = 0.0, b = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Vec2 q = pts[i] - f.centre_px;
    const double tx = kSquareTemplate[i][0], ty = kSquareTemplate[i][1];
    a += q.x() * tx + q.y() * ty;
    b += q.y() * tx - q.x() * ty;
  }
  a *= 0.125;
  b *= 0.125;
  f.side_px = 2.0 * std::hypot(a, b);
  f.angle_rad = std::atan2(b, a);
  double ss = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double tx = kSquareTemplate[i][0], ty = kSquareTemplate[i][1];
    f.corners_px[i] = f.centre_px + Vec2(a * tx - b * ty, b * tx + a * ty);
    ss += (pts[i] - f.corners_px[i]).squaredNorm();
  }
  f.rms_residual_px = std::sqrt(0.25 * ss);
  return f;
}

}  // namespace ffibvs::ibvs
