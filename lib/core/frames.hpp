#pragma once
/// \file frames.hpp
/// The one home of ffibvs's frame, rotation and unit conventions (documented in docs/frames.md).
///
/// Frames (all right-handed):
///  - W  world: local NED (x north, y east, z down), origin at a fixed reference point. [m]
///  - V1 vehicle-1: origin at the UAV, NED rotated by the UAV's yaw psi about z (down).
///  - B  UAV body: FRD (x forward, y right, z down).  R_W_B = Rz(psi) * Ry(theta) * Rx(phi).
///  - S  ship body: FRD about the ship's motion centre, R_W_S from the ship's roll, pitch, yaw
///       in the same ZYX order.
///  - D  deck / pad: origin at the pad centre, axes parallel to S (z down into the deck).
///  - C  camera: OpenCV optical frame (x right in the image, y down in the image, z along the
///       optical axis).  Looking down, the image top points to the UAV's nose: R_B_C below.
///  - VC virtual (level) camera: origin at C, R_W_VC = Rz(psi) * R_B_C, i.e. C with the UAV's
///       roll and pitch removed.
/// Names carry frames: R_A_B maps coordinates in B to coordinates in A (p_A = R_A_B * p_B);
/// p_X_Y is the position of Y expressed in X.  Units: SI, angles in radians, pixels [px].
/// Velocity commands are world-frame: (v_north, v_east, v_down) [m/s] and yaw rate about down
/// [rad/s] (positive = heading increasing, clockwise seen from above).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace ffibvs {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;

/// Standard gravity [m/s^2].
inline constexpr double kGravity = 9.80665;
inline constexpr double kPi = 3.14159265358979323846;

inline double deg2rad(double deg) { return deg * kPi / 180.0; }
inline double rad2deg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle to (-pi, pi] [rad].
inline double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

/// Elementary rotations (active, right-handed) [rad].
inline Mat3 rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
inline Mat3 rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
inline Mat3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

/// Roll, pitch, yaw (ZYX aerospace Euler angles) [rad].
struct Euler {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};

/// R_W_X = Rz(yaw) * Ry(pitch) * Rx(roll): maps frame-X coordinates to world coordinates.
inline Mat3 rotation_from_euler(const Euler& e) {
  return rot_z(e.yaw) * rot_y(e.pitch) * rot_x(e.roll);
}

/// Inverse of rotation_from_euler (pitch in [-pi/2, pi/2]).
inline Euler euler_from_rotation(const Mat3& R) {
  Euler e;
  e.pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  e.roll = std::atan2(R(2, 1), R(2, 2));
  e.yaw = std::atan2(R(1, 0), R(0, 0));
  return e;
}

/// Tilt part of the body attitude: R_V1_B = Ry(pitch) * Rx(roll).
inline Mat3 rotation_level_from_body(double roll, double pitch) {
  return rot_y(pitch) * rot_x(roll);
}

/// Camera mounted looking straight down, image top toward the nose: columns are the camera
/// axes in body coordinates (x_C = y_B, y_C = -x_B, z_C = z_B).
inline Mat3 R_body_cam_down() {
  Mat3 R;
  R << 0, -1, 0,
       1,  0, 0,
       0,  0, 1;
  return R;
}

/// Rotation taking camera coordinates to virtual-camera coordinates for a camera fixed to the
/// body by R_B_C: R_VC_C = R_B_C^T * Ry(pitch) * Rx(roll) * R_B_C.
inline Mat3 R_virtual_from_cam(double roll, double pitch, const Mat3& R_B_C) {
  return R_B_C.transpose() * rotation_level_from_body(roll, pitch) * R_B_C;
}

}  // namespace ffibvs
