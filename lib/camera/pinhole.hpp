#pragma once
/// \file pinhole.hpp
/// Pinhole camera with OpenCV's 5-coefficient radial-tangential distortion.
///
/// Frames and units: points p_C are in the OpenCV optical frame C (x right in the image, y down,
/// z along the optical axis) [m]; pixels (u, v) [px] have u to the right and v down, with the
/// image covering u in [0, width_px), v in [0, height_px) (pixel i spans [i, i+1), so a centred
/// principal point is (width/2, height/2)). Normalised coordinates xn = (X/Z, Y/Z) are
/// dimensionless.
///
/// Distortion (OpenCV, "plumb bob"): with x = X/Z, y = Y/Z, r^2 = x^2 + y^2,
///   radial = 1 + k1 r^2 + k2 r^4 + k3 r^6,
///   xd = x radial + 2 p1 x y + p2 (r^2 + 2 x^2),
///   yd = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y,
///   u = fx xd + cx,  v = fy yd + cy.

#include <cmath>
#include <limits>
#include <string_view>

#include "core/error.hpp"
#include "core/frames.hpp"

namespace ffibvs::camera {

/// OpenCV's 5-coefficient radial-tangential distortion (k1, k2, p1, p2, k3), dimensionless,
/// acting on normalised coordinates. All zero = ideal pinhole.
struct Distortion {
  double k1 = 0.0;  ///< radial, r^2 term
  double k2 = 0.0;  ///< radial, r^4 term
  double p1 = 0.0;  ///< tangential
  double p2 = 0.0;  ///< tangential
  double k3 = 0.0;  ///< radial, r^6 term

  /// True when every coefficient is zero (no distortion).
  bool is_zero() const { return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0; }

  /// Every coefficient must be finite. Keys: prefix + ".k1" ... ".k3".
  void validate(std::string_view prefix) const {
    check::finite(prefix, "k1", k1);
    check::finite(prefix, "k2", k2);
    check::finite(prefix, "p1", p1);
    check::finite(prefix, "p2", p2);
    check::finite(prefix, "k3", k3);
  }
};

/// Intrinsics of a pinhole camera: image size [px], focal lengths [px], principal point [px]
/// and lens distortion.
struct PinholeParams {
  int width_px = 2048;    ///< image width [px]
  int height_px = 1536;   ///< image height [px]
  double fx_px = 1000.0;  ///< focal length along u [px]
  double fy_px = 1000.0;  ///< focal length along v [px]
  double cx_px = 1024.0;  ///< principal point u [px]
  double cy_px = 768.0;   ///< principal point v [px]
  Distortion distortion;  ///< lens distortion (zero = none)

  /// Sizes and focal lengths > 0, principal point inside the image (cx in [0, width],
  /// cy in [0, height]), distortion coefficients finite. Throws InvalidParameter naming
  /// prefix + "." + field (distortion: prefix + ".distortion.k1" ...).
  void validate(std::string_view prefix) const {
    check::positive(prefix, "width_px", width_px);
    check::positive(prefix, "height_px", height_px);
    check::positive(prefix, "fx_px", fx_px);
    check::positive(prefix, "fy_px", fy_px);
    check::closed(prefix, "cx_px", cx_px, 0.0, static_cast<double>(width_px));
    check::closed(prefix, "cy_px", cy_px, 0.0, static_cast<double>(height_px));
    distortion.validate(check::join_key(prefix, "distortion"));
  }
};

/// Ideal camera from a horizontal field of view [rad] and an image size [px]: square pixels,
/// principal point at the image centre (cx = width/2, cy = height/2),
/// fx = fy = (width/2) / tan(hfov/2), no distortion.
/// Throws InvalidParameter "camera.hfov_rad" unless hfov is in (0, pi), and
/// "camera.width_px"/"camera.height_px" for a non-positive size.
inline PinholeParams pinhole_from_hfov(double hfov_rad, int width_px, int height_px) {
  check::open("camera", "hfov_rad", hfov_rad, 0.0, kPi);
  check::positive("camera", "width_px", width_px);
  check::positive("camera", "height_px", height_px);
  PinholeParams p;
  p.width_px = width_px;
  p.height_px = height_px;
  p.fx_px = 0.5 * width_px / std::tan(0.5 * hfov_rad);
  p.fy_px = p.fx_px;
  p.cx_px = 0.5 * width_px;
  p.cy_px = 0.5 * height_px;
  p.validate("camera");
  return p;
}

/// Pinhole camera with distortion: projection (with analytic Jacobian), undistortion and the
/// ideal (distortion-free) pixel map. Immutable after construction; all methods are
/// allocation-free and thread-safe.
class PinholeCamera {
 public:
  /// Newton iterations used at most by normalized_from_pixel().
  static constexpr int kUndistortMaxIterations = 20;
  /// normalized_from_pixel() stops when the Newton step is below this [normalised units]
  /// (1e-14 is ~1e-11 px for fx ~ 1000 px; the last step then leaves a round-off-level error).
  static constexpr double kUndistortStepTolerance = 1e-14;

  /// Validates params (InvalidParameter keys prefixed by `prefix`).
  explicit PinholeCamera(const PinholeParams& params, std::string_view prefix = "camera")
      : p_(params) {
    p_.validate(prefix);
  }

  const PinholeParams& params() const { return p_; }
  double fx() const { return p_.fx_px; }
  double fy() const { return p_.fy_px; }
  double cx() const { return p_.cx_px; }
  double cy() const { return p_.cy_px; }
  int width() const { return p_.width_px; }
  int height() const { return p_.height_px; }

  /// Applies the distortion model to normalised coordinates x (dimensionless); optionally
  /// returns the 2x2 Jacobian d(xd)/d(x).
  Vec2 distort(const Vec2& x, Eigen::Matrix2d* J_xd_x = nullptr) const {
    const Distortion& d = p_.distortion;
    const double xx = x.x(), yy = x.y();
    const double r2 = xx * xx + yy * yy;
    const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    const Vec2 xd(xx * radial + 2.0 * d.p1 * xx * yy + d.p2 * (r2 + 2.0 * xx * xx),
                  yy * radial + d.p1 * (r2 + 2.0 * yy * yy) + 2.0 * d.p2 * xx * yy);
    if (J_xd_x) {
      const double dradial_dr2 = d.k1 + r2 * (2.0 * d.k2 + 3.0 * r2 * d.k3);
      (*J_xd_x)(0, 0) = radial + 2.0 * xx * xx * dradial_dr2 + 2.0 * d.p1 * yy + 6.0 * d.p2 * xx;
      (*J_xd_x)(0, 1) = 2.0 * xx * yy * dradial_dr2 + 2.0 * d.p1 * xx + 2.0 * d.p2 * yy;
      (*J_xd_x)(1, 0) = 2.0 * xx * yy * dradial_dr2 + 2.0 * d.p1 * xx + 2.0 * d.p2 * yy;
      (*J_xd_x)(1, 1) = radial + 2.0 * yy * yy * dradial_dr2 + 6.0 * d.p1 * yy + 2.0 * d.p2 * xx;
    }
    return xd;
  }

  /// Projects p_C [m] to the distorted pixel px [px]. Returns false (px and J untouched) when
  /// p_C.z() <= 0. If J_px_p is given it receives d(px)/d(p_C) [px/m], analytic.
  bool project(const Vec3& p_C, Vec2& px, Eigen::Matrix<double, 2, 3>* J_px_p = nullptr) const {
    const double z = p_C.z();
    if (!(z > 0.0)) return false;
    const double inv_z = 1.0 / z;
    const Vec2 x(p_C.x() * inv_z, p_C.y() * inv_z);
    if (J_px_p) {
      Eigen::Matrix2d J_xd_x;
      const Vec2 xd = distort(x, &J_xd_x);
      px = Vec2(p_.fx_px * xd.x() + p_.cx_px, p_.fy_px * xd.y() + p_.cy_px);
      Eigen::Matrix<double, 2, 3> J_x_p;
      J_x_p << inv_z, 0.0, -x.x() * inv_z, 0.0, inv_z, -x.y() * inv_z;
      J_xd_x.row(0) *= p_.fx_px;
      J_xd_x.row(1) *= p_.fy_px;
      *J_px_p = J_xd_x * J_x_p;
    } else {
      const Vec2 xd = distort(x);
      px = Vec2(p_.fx_px * xd.x() + p_.cx_px, p_.fy_px * xd.y() + p_.cy_px);
    }
    return true;
  }

  /// Normalised coordinates (dimensionless) of a distorted pixel px [px]: inverts the
  /// distortion with Newton's method on the 2x2 system distort(x) = xd, starting from x = xd,
  /// for at most kUndistortMaxIterations iterations, stopping once the step is below
  /// kUndistortStepTolerance. Exact inverse of pixel_from_normalized() wherever the distortion
  /// map is locally invertible (the whole image for any physically sensible calibration).
  Vec2 normalized_from_pixel(const Vec2& px) const {
    const Vec2 xd((px.x() - p_.cx_px) / p_.fx_px, (px.y() - p_.cy_px) / p_.fy_px);
    if (p_.distortion.is_zero()) return xd;
    Vec2 x = xd;
    Eigen::Matrix2d J;
    for (int it = 0; it < kUndistortMaxIterations; ++it) {
      const Vec2 r = distort(x, &J) - xd;
      const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
      if (!(std::abs(det) > 1e-300)) break;  // singular: outside the invertible region
      const Vec2 step((J(1, 1) * r.x() - J(0, 1) * r.y()) / det,
                      (J(0, 0) * r.y() - J(1, 0) * r.x()) / det);
      x -= step;
      if (step.lpNorm<Eigen::Infinity>() < kUndistortStepTolerance) break;
    }
    return x;
  }

  /// Distorted pixel [px] of normalised coordinates xn (dimensionless).
  Vec2 pixel_from_normalized(const Vec2& xn) const {
    const Vec2 xd = distort(xn);
    return Vec2(p_.fx_px * xd.x() + p_.cx_px, p_.fy_px * xd.y() + p_.cy_px);
  }

  /// Ideal (undistorted) pixel [px] of normalised coordinates xn: (fx xn.x + cx, fy xn.y + cy).
  Vec2 ideal_pixel_from_normalized(const Vec2& xn) const {
    return Vec2(p_.fx_px * xn.x() + p_.cx_px, p_.fy_px * xn.y() + p_.cy_px);
  }

  /// True when px lies in the image: u in [0, width_px), v in [0, height_px).
  bool in_image(const Vec2& px) const {
    return px.x() >= 0.0 && px.x() < p_.width_px && px.y() >= 0.0 && px.y() < p_.height_px;
  }

 private:
  PinholeParams p_;
};

}  // namespace ffibvs::camera
