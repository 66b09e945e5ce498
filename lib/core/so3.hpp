#pragma once
/// \file so3.hpp
/// Rotation increments on SO(3): the skew matrix, the exponential and logarithm maps, and the
/// project's perturbation convention (docs/frames.md, "Rotation errors").
///
/// A rotation error or increment w [rad] (a rotation vector: axis times angle) perturbs a
/// rotation on the right: R_A_B <- R_A_B * so3_exp(w), so w is expressed in the frame B (the
/// frame the rotation maps from). The error of an estimate R_hat against the truth R is
/// w = so3_log(R_hat^T * R), i.e. R = R_hat * so3_exp(w).

#include <cmath>

#include "core/frames.hpp"

namespace ffibvs {

/// [w]x: the matrix with [w]x v = w x v.
inline Mat3 skew(const Vec3& w) {
  Mat3 S;
  S << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return S;
}

/// exp([w]x): the rotation by |w| [rad] about w (Rodrigues; a Taylor series below 1e-8 rad,
/// exact to round-off).
inline Mat3 so3_exp(const Vec3& w) {
  const double th2 = w.squaredNorm();
  const Mat3 S = skew(w);
  if (th2 < 1e-16) return Mat3::Identity() + S + 0.5 * S * S;
  const double th = std::sqrt(th2);
  return Mat3::Identity() + (std::sin(th) / th) * S + ((1.0 - std::cos(th)) / th2) * S * S;
}

/// The rotation vector w [rad] with so3_exp(w) = R, |w| in [0, pi]. R must be a rotation
/// (orthonormal, det +1). Accurate to round-off near 0 and near pi.
inline Vec3 so3_log(const Mat3& R) {
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const Vec3 v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(th) axis
  const double s = 0.5 * v.norm();
  const double th = std::atan2(s, c);
  if (c > -0.99) return th < 1e-8 ? Vec3(0.5 * v) : Vec3((th / s) * 0.5 * v);
  // Near pi: the axis from the symmetric part, R + R^T = 2 cos(th) I + 2 (1 - cos(th)) a a^T.
  const Mat3 A = 0.5 * (R + R.transpose()) - c * Mat3::Identity();
  int k = 0;
  A.diagonal().maxCoeff(&k);
  Vec3 a = A.col(k) / std::sqrt(std::max(A(k, k), 1e-300));
  a.normalize();
  if (a.dot(v) < 0.0) a = -a;  // the sign of the axis from the antisymmetric part
  return th * a;
}

}  // namespace ffibvs
