#pragma once
/// \file ibvs.hpp
/// Feed-forward IBVS control law for an under-actuated multirotor (paper Secs. "IBVS for
/// under-actuated system", "Square compensation", "Feed-forward IBVS"; notes items 2-6).
///
/// Pipeline of one step (features already in the virtual, level, undistorted image, as offsets
/// from the principal point x' = u - cx, y' = v - cy [px], in template order TL, TR, BR, BL):
///  1. fit a square to the features (square_fit.hpp); with square compensation the fitted
///     corners replace the features;
///  2. depth Z of every point: from the marker geometry, Z = fx side_m / side_px (fitted side),
///     or the altitude of the camera above the pad;
///  3. desired features s_d: the template square centred on the principal point, angle 0,
///     side fx side_m / desired_altitude_m;
///  4. 4-DOF command v = -lambda diag(1, 1, ad_z, 1) L^+ e with e = s - s_d;
///  5. saturation; then world_command() turns it into NED velocities and adds the ship's
///     horizontal velocity (feed-forward).
///
/// Sign convention. The interaction matrix is defined by sdot = L v for a static point and a
/// camera moving with twist v (interaction.hpp). With the error e = s - s_d and a static s_d,
/// edot = sdot = L v; choosing v = -lambda L^+ e gives edot = -lambda L L^+ e = -lambda e
/// whenever e lies in the range of L, so e decays exponentially at rate lambda. (For four
/// features forming a square seen by a level camera e always lies in that range: the range is
/// spanned by the uniform shifts and the similarity deformations of the square.) The paper
/// writes e = s_d - s with the same v = -lambda L^+ e, which with sdot = L v drives the error
/// away; its controller is only consistent with e = s - s_d, which is what is used here.
/// Equivalently: with the paper's e_paper = s_d - s, v = +lambda L^+ e_paper.
///
/// Pixel aspect. When fx != fy the fit is done in isotropic coordinates (x', y' fx/fy), in
/// which a fronto-parallel square stays a square; side_px and desired_side_px are in those
/// units (pixels along x).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include "core/error.hpp"
#include "core/frames.hpp"
#include "ibvs/adaptive_gain.hpp"
#include "ibvs/interaction.hpp"
#include "ibvs/square_fit.hpp"

namespace ffibvs::ibvs {

/// Parameters of one IBVS level (level 1: four tags 2.2 m apart, level 2: 0.68 m, level 3: the
/// four corners of the central tag). Defaults are placeholders for level 1: the paper gives
/// neither lambda nor the desired altitudes. (When a level counts as complete is the state
/// machine's rule: mission::MissionParams::completion_threshold_px.)
struct LevelParams {
  double lambda = 0.5;                   ///< IBVS gain [1/s] > 0
  double side_m = 2.2;                   ///< physical side of the feature square on the pad [m]
  double desired_altitude_m = 7.0;       ///< camera height above the pad to converge to [m]

  /// All fields > 0 and finite; keys prefix + "." + field name.
  void validate(std::string_view prefix) const {
    check::positive(prefix, "lambda", lambda);
    check::positive(prefix, "side_m", side_m);
    check::positive(prefix, "desired_altitude_m", desired_altitude_m);
  }
};

/// Desired side of the feature square in the virtual image [px]: fx * side_m /
/// desired_altitude_m (the square seen from the desired altitude by a level camera).
inline double desired_side_px(const LevelParams& level, double fx_px) {
  return fx_px * level.side_m / level.desired_altitude_m;
}

/// Where the depth Z of the features comes from.
enum class DepthSource {
  MarkerGeometry,  ///< Z = fx * side_m / side_px of the fitted square (level camera and pad)
  Altitude,        ///< Z = camera height above the pad (argument of ibvs_step)
};

/// Controller parameters shared by the levels. k_per_px, the saturation limits and
/// min_singular_ratio are not in the paper (their defaults are placeholders for the tuner).
struct IbvsParams {
  double k_per_px = 0.005;            ///< adaptive-gain steepness k [1/px] >= 0
  double c0_px = 0.0;                 ///< adaptive-gain offset c0 [px] (paper: 0)
  bool adaptive_gain = true;          ///< scale vz by ad_z (else ad_z = 1)
  bool square_compensation = true;    ///< use the fitted square's corners as the features
  DepthSource depth = DepthSource::MarkerGeometry;  ///< source of the feature depth
  double max_vxy_mps = 3.0;           ///< limit on the norm of (vx, vy) [m/s] > 0
  double max_vz_mps = 1.0;            ///< limit on |vz| [m/s] > 0
  double max_yaw_rate_radps = 0.5;    ///< limit on |wz| [rad/s] > 0
  double min_singular_ratio = 1e-6;   ///< pseudo-inverse truncation, in (0, 1)
  /// A square fit whose rms residual exceeds this fraction of its side is not a square (collinear,
  /// duplicated or mismatched features): the features are rejected (square_fit_plausible). With
  /// 0.5 px noise a real square's ratio is below 0.01; 0.2 rejects only degenerate sets. In (0, 1].
  double max_fit_residual_ratio = 0.2;

  /// k_per_px >= 0, c0_px finite, limits > 0, min_singular_ratio in (0, 1),
  /// max_fit_residual_ratio in (0, 1]; keys prefix + "." + field name.
  void validate(std::string_view prefix) const {
    check::non_negative(prefix, "k_per_px", k_per_px);
    check::finite(prefix, "c0_px", c0_px);
    check::positive(prefix, "max_vxy_mps", max_vxy_mps);
    check::positive(prefix, "max_vz_mps", max_vz_mps);
    check::positive(prefix, "max_yaw_rate_radps", max_yaw_rate_radps);
    check::open(prefix, "min_singular_ratio", min_singular_ratio, 0.0, 1.0);
    if (!(max_fit_residual_ratio > 0.0 && max_fit_residual_ratio <= 1.0))
      throw InvalidParameter(check::join_key(prefix, "max_fit_residual_ratio"),
                             check::fmt(max_fit_residual_ratio), "(0, 1]");
  }
};

/// Square fit of four virtual-image features in isotropic pixels: the features' y offsets are
/// scaled by fx/fy first, so that a fronto-parallel square stays a square whatever the pixel
/// aspect; centre, side and corners are in those units (pixels along x). The one fit used by the
/// control law (ibvs_step) and by the landing stack's camera fix and level completion.
inline SquareFit fit_square_isotropic(const std::array<Vec2, 4>& s_VC_px, double fx_px, double fy_px) {
  const double iso = fx_px / fy_px;
  std::array<Vec2, 4> s_iso;
  for (int i = 0; i < 4; ++i) s_iso[i] = Vec2(s_VC_px[i].x(), s_VC_px[i].y() * iso);
  return fit_square(s_iso);
}

/// True when a fit describes a square: finite, a side > 0, and an rms residual of at most
/// max_residual_ratio x the side (collinear or duplicated features fit a "square" with a residual
/// of the order of its side).
inline bool square_fit_plausible(const SquareFit& fit, double max_residual_ratio) {
  return std::isfinite(fit.centre_px.x()) && std::isfinite(fit.centre_px.y()) && fit.side_px > 0.0 &&
         std::isfinite(fit.side_px) && fit.rms_residual_px <= max_residual_ratio * fit.side_px;
}

/// Result of one ibvs_step().
struct IbvsOutput {
  /// (vx, vy, vz [m/s] in the virtual camera frame, wz [rad/s] about z_VC) after gain and
  /// saturation; zero when !valid.
  Vec4 v_VC = Vec4::Zero();
  double condition_number = std::numeric_limits<double>::quiet_NaN();  ///< sigma_max/sigma_min of L
  double side_px = 0.0;          ///< side of the fitted square [px]
  double desired_side_px = 0.0;  ///< fx side_m / desired_altitude_m [px]
  double side_error_px = 0.0;    ///< |side_px - desired_side_px| [px] (level completion test)
  double centre_offset_px = 0.0; ///< c: |centroid of the features| in the virtual image [px]
  double ad_z = 1.0;             ///< vertical gain factor applied (1 when adaptive gain is off)
  double depth_m = 0.0;          ///< depth Z used for every point [m]
  Eigen::Matrix<double, 8, 1> error_px = Eigen::Matrix<double, 8, 1>::Zero();  ///< e = s - s_d [px]
  bool saturated = false;        ///< a limit was active
  /// False (and v_VC = 0) when the depth is not positive and finite (non-positive altitude), the
  /// features are not finite, or their square fit is implausible (square_fit_plausible).
  bool valid = false;
};

/// One IBVS step (see the file comment for the pipeline and the sign convention).
/// fx_px, fy_px: focal lengths of the virtual camera [px]; s_VC_px: the four features in the
/// virtual image as offsets from the principal point [px], template order; altitude_m: camera
/// height above the pad [m], used only when params.depth == DepthSource::Altitude.
/// Saturation: (vx, vy) is scaled down as a vector to norm max_vxy_mps (direction kept), vz and
/// wz are clipped per axis. No heap allocation.
inline IbvsOutput ibvs_step(const IbvsParams& params, const LevelParams& level, double fx_px,
                            double fy_px, const std::array<Vec2, 4>& s_VC_px,
                            double altitude_m) {
  IbvsOutput out;
  const double iso = fx_px / fy_px;  // y scale to isotropic (fx) pixels
  const SquareFit fit = fit_square_isotropic(s_VC_px, fx_px, fy_px);
  out.side_px = fit.side_px;
  out.desired_side_px = desired_side_px(level, fx_px);
  out.side_error_px = std::abs(fit.side_px - out.desired_side_px);
  out.centre_offset_px = std::hypot(fit.centre_px.x(), fit.centre_px.y() / iso);
  out.depth_m = params.depth == DepthSource::MarkerGeometry ? fx_px * level.side_m / fit.side_px
                                                            : altitude_m;
  if (!(out.depth_m > 0.0 && std::isfinite(out.depth_m)) ||
      !square_fit_plausible(fit, params.max_fit_residual_ratio))
    return out;

  std::array<Vec2, 4> s;
  std::array<Vec2, 4> s_d;
  const double h_d = 0.5 * out.desired_side_px;
  for (int i = 0; i < 4; ++i) {
    s[i] = params.square_compensation ? Vec2(fit.corners_px[i].x(), fit.corners_px[i].y() / iso)
                                      : s_VC_px[i];
    s_d[i] = Vec2(h_d * kSquareTemplate[i][0], h_d * kSquareTemplate[i][1] / iso);
    out.error_px.segment<2>(2 * i) = s[i] - s_d[i];
  }
  const Eigen::Matrix<double, 8, 4> L = stack_4dof<4>(s, out.depth_m, fx_px, fy_px);
  const Vec4 u =
      truncated_pinv_apply<8>(L, out.error_px, params.min_singular_ratio, &out.condition_number);
  out.ad_z = params.adaptive_gain
                 ? adaptive_gain(out.centre_offset_px, params.k_per_px, params.c0_px)
                 : 1.0;
  Vec4 v = -level.lambda * Vec4(u(0), u(1), out.ad_z * u(2), u(3));

  const double vxy = std::hypot(v(0), v(1));
  if (vxy > params.max_vxy_mps) {
    v.head<2>() *= params.max_vxy_mps / vxy;
    out.saturated = true;
  }
  if (std::abs(v(2)) > params.max_vz_mps) {
    v(2) = std::copysign(params.max_vz_mps, v(2));
    out.saturated = true;
  }
  if (std::abs(v(3)) > params.max_yaw_rate_radps) {
    v(3) = std::copysign(params.max_yaw_rate_radps, v(3));
    out.saturated = true;
  }
  out.v_VC = v;
  out.valid = true;
  return out;
}

/// Virtual-camera command to world command with feed-forward: returns (v_north, v_east,
/// v_down [m/s], yaw_rate [rad/s]).
/// Linear part: R_W_VC * v_VC.head<3>() + (v_ship_N, v_ship_E, 0) with R_W_VC = Rz(yaw) R_B_C.
/// Angular part: the commanded rate wz is about z_VC; the UAV can only turn about world down,
/// so the yaw rate is the down component of R_W_VC (0, 0, wz), i.e. R_B_C(2, 2) * wz. For the
/// down-looking camera (z_VC = down, R_B_C(2, 2) = 1) the yaw rate is wz unchanged.
/// yaw_rad: UAV heading [rad]; v_ship_NE_mps: ship velocity over ground (north, east) [m/s].
inline Vec4 world_command(const Vec4& v_VC, double yaw_rad, const Mat3& R_B_C,
                          const Vec2& v_ship_NE_mps) {
  const Mat3 R_W_VC = rot_z(yaw_rad) * R_B_C;
  Vec4 out;
  out.head<3>() = R_W_VC * v_VC.head<3>();
  out(0) += v_ship_NE_mps.x();
  out(1) += v_ship_NE_mps.y();
  out(3) = R_W_VC(2, 2) * v_VC(3);
  return out;
}

}  // namespace ffibvs::ibvs
