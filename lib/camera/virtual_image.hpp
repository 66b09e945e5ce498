#pragma once
/// \file virtual_image.hpp
/// Virtual (level) image plane, paper Eq. (6) and notes item 1.
///
/// The virtual camera VC shares the real camera's origin and its intrinsics fx, fy, cx, cy, has
/// no distortion, and is rotated so that the UAV's roll and pitch are removed:
/// R_W_VC = Rz(yaw) * R_B_C (lib/core/frames.hpp). A point seen by the real camera along the
/// ray p_C is seen by the virtual camera along p_VC = R_VC_C * p_C, with
/// R_VC_C = R_virtual_from_cam(roll, pitch, R_B_C) = R_B_C^T * Ry(pitch) * Rx(roll) * R_B_C.
///
/// For the down-looking camera (R_B_C = R_body_cam_down()) R_VC_C = Rx(pitch) * Ry(-roll) in
/// camera axes, so the paper's formula p^r = f (x^r, y^r) / z^r with
/// (x^r, y^r, z^r) = R(1, phi) R(2, theta) (u, v, f) holds with phi = pitch, theta = -roll and
/// (u, v) the undistorted offsets from the principal point (square pixels).

#include <limits>

#include "camera/pinhole.hpp"

namespace ffibvs::camera {

/// Pixel [px] in the virtual camera of the real camera's distorted pixel px [px]:
/// undistorts px, rotates the ray by R_VC_C and projects it with the ideal pinhole
/// (fx, fy, cx, cy). Returns (NaN, NaN) when the rotated ray does not point in front of the
/// virtual camera (z_VC <= 0). Allocation-free.
inline Vec2 to_virtual(const PinholeCamera& cam, const Vec2& px, const Mat3& R_VC_C) {
  const Vec2 xn_C = cam.normalized_from_pixel(px);
  const Vec3 ray_VC = R_VC_C * Vec3(xn_C.x(), xn_C.y(), 1.0);
  if (!(ray_VC.z() > 0.0)) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  return cam.ideal_pixel_from_normalized(ray_VC.head<2>() / ray_VC.z());
}

/// Inverse of to_virtual(): the real camera's distorted pixel [px] of a virtual-camera pixel
/// px_VC [px]. Returns (NaN, NaN) when the ray is not in front of the real camera.
/// Allocation-free.
inline Vec2 from_virtual(const PinholeCamera& cam, const Vec2& px_VC, const Mat3& R_VC_C) {
  const Vec3 ray_VC((px_VC.x() - cam.cx()) / cam.fx(), (px_VC.y() - cam.cy()) / cam.fy(), 1.0);
  const Vec3 ray_C = R_VC_C.transpose() * ray_VC;
  if (!(ray_C.z() > 0.0)) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  return cam.pixel_from_normalized(ray_C.head<2>() / ray_C.z());
}

}  // namespace ffibvs::camera
