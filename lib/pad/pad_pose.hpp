#pragma once
/// \file pad_pose.hpp
/// The pad's 6-DOF pose relative to the camera from one camera frame: a planar PnP on every
/// corner of every detected tag of the layout (any level, any subset; one tag's four corners are
/// enough). Pure and allocation-free: fixed-capacity storage of kMaxTags x 4 points.
///
/// Method (docs/vision.md, "The pad's pose"): the corners are undistorted to normalised
/// coordinates, a normalised DLT homography from the deck plane to the image gives, through
/// IPPE's analytic decomposition (Collins & Bartoli 2014), the two candidate rotations of a
/// planar target; for each, the translation by linear least squares, then Levenberg-Marquardt on
/// the reprojection error in distorted pixels over the pose (R_C_D <- R_C_D exp([dw]x),
/// p_C_pad <- p_C_pad + dp). The candidate of lower cost wins; when the two are within
/// `ambiguity_chi2` sigma^2 of each other (small or far targets), a prior deck normal decides.
///
/// Covariance convention (core/so3.hpp): the error e = (w, dp) with
/// R_C_D_true = R_C_D exp([w]x) (w in D [rad]) and p_C_pad_true = p_C_pad_m + dp (dp in C [m]);
/// cov = corner_sigma_px^2 (J^T J)^-1, J the Jacobian of the stacked pixel residuals with respect
/// to (w, dp) at the solution.

#include <cstdint>
#include <optional>
#include <string_view>

#include "camera/pinhole.hpp"
#include "core/error.hpp"
#include "core/frames.hpp"
#include "pad/pad.hpp"

namespace ffibvs::pad {

/// Most corner points one pose uses: four per tag of a frame's capacity.
inline constexpr int kMaxPosePoints = 4 * kMaxTags;

/// Tuning of estimate_pad_pose. Keys: prefix + "." + field.
struct PadPoseOptions {
  /// Standard deviation of each corner coordinate (u and v, independent) [px]: scales the
  /// covariance. Set it to the detector's corner accuracy (sim: sensors.camera.pixel_noise_px).
  double corner_sigma_px = 0.5;
  /// A pose whose rms residual per coordinate exceeds this is rejected [px].
  double max_rms_px = 2.0;
  /// Levenberg-Marquardt iterations per starting point (>= 1).
  int max_iterations = 50;
  /// Converged when a step is shorter than this many standard deviations of the pose
  /// (dimensionless: sqrt(d^T J^T J d) / corner_sigma_px, d = (dw, dp)). With noise, Gauss-Newton
  /// converges linearly, so the criterion is relative to the pose's own uncertainty; 1e-2 leaves
  /// an error of about a hundredth of the noise's (and costs 1-2 iterations less than 1e-6).
  double step_tolerance = 1e-2;
  /// The two planar solutions count as ambiguous when their costs (sum of squared residuals)
  /// differ by less than ambiguity_chi2 * corner_sigma_px^2 (dimensionless, >= 0).
  double ambiguity_chi2 = 4.0;
  /// Warm start (PadPoseWarmStart): Levenberg-Marquardt iterations allowed from the previous
  /// pose before falling back to the full two-candidate solve; 0 disables the warm start.
  int warm_max_iterations = 8;
  /// A warm-started pose is kept only when its rms residual is at the noise level: at most this
  /// many corner_sigma_px (dimensionless); otherwise the full solve runs.
  double warm_max_rms_sigma = 1.5;
  /// PadPoseTracker: at most this many warm-started frames in a row, then a full solve (which
  /// re-checks the planar ambiguity), >= 0.
  int warm_refresh_frames = 10;

  /// corner_sigma_px > 0, max_rms_px > 0, max_iterations in [1, 1000], step_tolerance in
  /// (0, 1e-2], ambiguity_chi2 >= 0, warm_max_iterations in [0, 1000], warm_max_rms_sigma > 0,
  /// warm_refresh_frames in [0, 1000000]. Throws InvalidParameter naming prefix + "." + field.
  void validate(std::string_view prefix) const;
};

/// Why a pose is (not) valid.
enum class PadPoseStatus : std::uint8_t {
  kOk = 0,
  kTooFewPoints,      ///< fewer than 4 usable corners (no known tag with finite corners)
  kDegenerate,        ///< the points are collinear (deck plane or image) or the pose unobservable
  kBehindCamera,      ///< no candidate pose puts every used corner in front of the camera
  kBackSide,          ///< the best pose sees the deck from below (mirrored tags; also what a pad
                      ///< behind the camera gives, the image being the same)
  kNotConverged,      ///< Levenberg-Marquardt did not converge in max_iterations
  kResidualTooLarge,  ///< rms residual above max_rms_px (a wrong corner or id, a bad calibration)
};

/// Stable lower-case name of a status ("ok", "too_few_points", ...).
const char* to_string(PadPoseStatus s);

/// The pose of the pad frame D relative to the camera frame C (OpenCV optical frame).
/// R_C_D, p_C_pad_m, rms_px and iterations hold the best candidate whenever one was refined
/// (also for kNotConverged, kBackSide, kResidualTooLarge, for diagnosis); cov_w_p only when
/// valid. Counts are always filled.
struct PadPose {
  bool valid = false;
  PadPoseStatus status = PadPoseStatus::kTooFewPoints;
  Mat3 R_C_D = Mat3::Identity();   ///< Maps D coordinates to C.
  Vec3 p_C_pad_m = Vec3::Zero();   ///< Pad centre (origin of D) in C [m].
  /// Covariance of (w [rad], dp [m]): see the file comment for the convention.
  Eigen::Matrix<double, 6, 6> cov_w_p = Eigen::Matrix<double, 6, 6>::Zero();
  int points = 0;          ///< Corners used (4 per tag).
  int tags = 0;            ///< Tags used.
  int tags_skipped = 0;    ///< Detections of pad tags not used (a non-finite corner, a repeated id).
  double rms_px = 0.0;     ///< sqrt(sum of squared residuals / (2 points)) [px].
  int iterations = 0;      ///< LM iterations of the chosen candidate.
  bool ambiguous = false;  ///< The other planar solution fits within ambiguity_chi2 sigma^2.
  double alt_rms_px = -1;  ///< rms of the other planar solution [px]; -1 when none was found
                           ///< distinct from the chosen one, or not sought (warm).
  /// Refined from the warm start alone (no homography, one candidate): the other planar
  /// solution was not sought, so ambiguous is false and alt_rms_px -1. PadPoseTracker warm-starts
  /// only from a pose whose last full solve, on the same tags, was not ambiguous.
  bool warm = false;
  /// Layout indices of the tags used (bit i: pad.tags[i]; 0 when a used tag's index is >= 64).
  std::uint64_t tag_mask = 0;

  /// The camera's optical centre in D [m] (z < 0: above the deck).
  Vec3 p_D_cam_m() const { return -(R_C_D.transpose() * p_C_pad_m); }
};

/// A previous frame's pose to warm-start estimate_pad_pose from.
struct PadPoseWarmStart {
  Mat3 R_C_D = Mat3::Identity();  ///< Maps D coordinates to C.
  Vec3 p_C_pad_m = Vec3::Zero();  ///< Pad centre in C [m].
  std::uint64_t tag_mask = 0;     ///< PadPose::tag_mask of that pose.
};

/// The pad's pose from the corners of every tag of `pad` detected in `frame`. Unknown ids are
/// ignored; a detection with a non-finite corner, or repeating an id already used, is skipped
/// (counted in tags_skipped). `z_D_in_C_prior`, when given, is the deck normal (the unit z axis
/// of D) expressed in C, e.g. R_C_W e_z (world down) from the UAV attitude and a level deck, or
/// the previous pose's R_C_D.col(2): it only decides between two ambiguous planar solutions.
/// `opt` must be valid (validate() it once where it is read). Allocation-free.
///
/// `warm`, when given (and opt.warm_max_iterations > 0), is a previous frame's pose on the same
/// tags (warm->tag_mask equal to this frame's, non-zero): Levenberg-Marquardt runs from it alone
/// for at most warm_max_iterations; the result is kept (`warm` set) when it converged, sees the
/// deck from above and its rms is at most warm_max_rms_sigma corner_sigma_px. Otherwise, or when
/// the tag set differs, the full solve runs as without a warm start. The warm result is the
/// local minimum nearest the previous pose: the caller must only pass one that was not
/// ambiguous (PadPoseTracker does this).
PadPose estimate_pad_pose(const PadLayout& pad, const camera::PinholeCamera& cam,
                          const CameraFrame& frame, const PadPoseOptions& opt,
                          const std::optional<Vec3>& z_D_in_C_prior = std::nullopt,
                          const PadPoseWarmStart* warm = nullptr);

/// Frame-to-frame pad pose: estimate_pad_pose warm-started from the previous frame's valid pose
/// when that pose (or the full solve it descends from) was not ambiguous, with at most
/// opt.warm_refresh_frames warm frames in a row before a full solve.
/// After an invalid pose or an ambiguous full solve the next frame gets a full solve; a changed
/// tag set gets one at once (estimate_pad_pose compares the tag masks). Pure (no clock, no I/O), allocation-free; one tracker per camera.
class PadPoseTracker {
 public:
  /// The pose of `frame` (arguments as estimate_pad_pose's); updates the warm-start state.
  PadPose estimate(const PadLayout& pad, const camera::PinholeCamera& cam, const CameraFrame& frame,
                   const PadPoseOptions& opt, const std::optional<Vec3>& z_D_in_C_prior = std::nullopt);
  /// Forgets the previous pose: the next estimate is a full solve.
  void reset() { have_warm_ = false; }

 private:
  bool have_warm_ = false;
  int warm_in_a_row_ = 0;
  PadPoseWarmStart warm_{};
};

/// The plane-to-image homography H (3x3, defined up to scale, normalised to |H|_F = 1) with
/// dst_i ~ H (src_i, 1), by the normalised DLT (Hartley: both point sets centred and scaled to
/// a mean distance sqrt(2)) over n >= 4 correspondences: the null vector of the 2n x 9 DLT system,
/// from its 9 x 9 normal matrix. NaN when n < 4, when the solution is not unique to working
/// precision (the system's second-smallest singular value below 1e-6 of its largest: collinear
/// points), or when it is singular (|det| < 1e-10 in normalised coordinates: three of four
/// points on a line, or the plane seen edge-on). Allocation-free.
Mat3 homography_dlt(const Vec2* src, const Vec2* dst, int n);

}  // namespace ffibvs::pad
