#include "pad/pad_pose.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdint>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/so3.hpp"

namespace ffibvs::pad {

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Smallest ratio of the two principal second moments of a point set (deck plane or normalised
/// image) below which it counts as collinear: an extent ratio of 1e-5.
constexpr double kMinSpreadRatio = 1e-10;
/// Smallest ratio of the information matrix's eigenvalues: below it the pose is unobservable
/// (tested through the bound trace(H) trace(H^-1) >= lambda_max / lambda_min).
constexpr double kMinInformationRatio = 1e-14;
/// Two converged candidates closer than this many step_tolerance, in standard deviations of the
/// pose (Mahalanobis under sigma^2 H^-1 of the better one), are one minimum: each stops within
/// about step_tolerance sigma of it.
constexpr double kSameSolutionSteps = 30.0;
/// Levenberg-Marquardt damping (Marquardt's scaling: (H + mu diag H) d = -g).
constexpr double kMuStart = 1e-4, kMuMin = 1e-12, kMuMax = 1e12;

/// The corners of one frame: deck-plane coordinates, detected pixels, normalised coordinates.
struct Points {
  std::array<Vec2, kMaxPosePoints> D;   ///< (x, y) in D [m], z_D = 0
  std::array<Vec2, kMaxPosePoints> px;  ///< detected (distorted) pixels [px]
  std::array<Vec2, kMaxPosePoints> xn;  ///< undistorted normalised coordinates
  int n = 0;
};

/// One starting point and where Levenberg-Marquardt took it.
struct Candidate {
  Mat3 R = Mat3::Identity();  ///< R_C_D
  Vec3 t = Vec3::Zero();      ///< p_C_pad [m]
  bool refined = false;       ///< every point was in front of the camera at the start
  bool converged = false;
  double cost = std::numeric_limits<double>::infinity();  ///< sum of squared residuals [px^2]
  int iterations = 0;
  Mat6 H = Mat6::Zero();  ///< J^T J at (R, t) (the information matrix / sigma^-2 once converged)
};

/// Ratio of the smaller to the larger eigenvalue of a point set's 2x2 second moment about its
/// centroid (0 for collinear points); the centroid in `mean`.
double spread_ratio(const Vec2* p, int n, Vec2& mean) {
  mean.setZero();
  for (int i = 0; i < n; ++i) mean += p[i];
  mean /= n;
  double a = 0, b = 0, c = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2 d = p[i] - mean;
    a += d.x() * d.x();
    b += d.x() * d.y();
    c += d.y() * d.y();
  }
  const double half_tr = 0.5 * (a + c), r = std::hypot(0.5 * (a - c), b);
  const double hi = half_tr + r, lo = half_tr - r;
  return hi > 0.0 ? std::max(lo, 0.0) / hi : 0.0;
}

/// Cost, and optionally the Gauss-Newton normal equations H = J^T J, g = J^T r, of the pose
/// (R, t) with the residuals r_i = project(R (x_i, y_i, 0) + t) - px_i [px]. J is taken with
/// respect to (w, dp) for R exp([w]x), t + dp. False when a point is not in front of the camera.
bool evaluate(const Points& P, const camera::PinholeCamera& cam, const Mat3& R, const Vec3& t,
              double& cost, Mat6* H = nullptr, Vec6* g = nullptr) {
  cost = 0.0;
  Mat6 H_acc;  // upper triangle accumulated, mirrored at the end
  if (H) H_acc.setZero();
  if (g) g->setZero();
  Eigen::Matrix<double, 2, 3> J_px_p;
  for (int i = 0; i < P.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double x = P.D[k].x(), y = P.D[k].y();  // q = (x, y, 0)
    Vec2 px;
    if (!cam.project(R.col(0) * x + R.col(1) * y + t, px, H ? &J_px_p : nullptr)) return false;
    const Vec2 r = px - P.px[k];
    cost += r.squaredNorm();
    if (!H) continue;
    // d p_C / d w = -R [q]x; row m of J_px_p R times -[q]x is q x m (q = (x, y, 0)).
    const Eigen::Matrix<double, 2, 3> M = J_px_p * R;
    Eigen::Matrix<double, 2, 6> J;
    for (int row = 0; row < 2; ++row) {
      J(row, 0) = y * M(row, 2);
      J(row, 1) = -x * M(row, 2);
      J(row, 2) = x * M(row, 1) - y * M(row, 0);
    }
    J.rightCols<3>() = J_px_p;
    for (int a = 0; a < 6; ++a)
      for (int b = a; b < 6; ++b) H_acc(a, b) += J(0, a) * J(0, b) + J(1, a) * J(1, b);
    g->noalias() += J.transpose() * r;
  }
  if (H) {
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < a; ++b) H_acc(a, b) = H_acc(b, a);
    *H = H_acc;
  }
  return true;
}

/// Levenberg-Marquardt from c's pose; fills cost, iterations, converged.
void refine(const Points& P, const camera::PinholeCamera& cam, const PadPoseOptions& opt,
            Candidate& c) {
  Mat6& H = c.H;
  Vec6 g;
  c.refined = evaluate(P, cam, c.R, c.t, c.cost, &H, &g);
  if (!c.refined) {
    c.cost = std::numeric_limits<double>::infinity();
    return;
  }
  double mu = kMuStart;
  Mat6 H_new;
  Vec6 g_new;
  for (int it = 1; it <= opt.max_iterations; ++it) {
    c.iterations = it;
    Mat6 A = H;
    A.diagonal() *= 1.0 + mu;
    const Vec6 d = A.ldlt().solve(-g);
    if (!d.allFinite()) return;
    // The step's length in standard deviations of the pose (Mahalanobis, under sigma^2 H^-1).
    const double step_px = std::sqrt(std::max(0.0, d.dot(H * d)));
    const bool small = step_px < opt.step_tolerance * opt.corner_sigma_px;
    const Mat3 R_new = c.R * so3_exp(d.head<3>());
    const Vec3 t_new = c.t + d.tail<3>();
    double cost_new = 0.0;
    if (evaluate(P, cam, R_new, t_new, cost_new, &H_new, &g_new) && cost_new <= c.cost) {
      c.R = R_new;
      c.t = t_new;
      c.cost = cost_new;
      H = H_new;
      g = g_new;
      mu = std::max(0.1 * mu, kMuMin);
    } else {
      mu *= 10.0;
      if (mu > kMuMax && !small) return;  // stuck away from a minimum
    }
    if (small) {  // accepted or not, the pose no longer moves: a minimum to round-off
      c.converged = true;
      return;
    }
  }
}

/// The translation p_C_pad [m] for a rotation R_C_D: linear least squares on the normalised
/// points (x_n (r3.q + t_z) = r1.q + t_x, y_n likewise), an algebraic error good enough to start.
Vec3 translation_for(const Points& P, const Mat3& R) {
  Mat3 N = Mat3::Zero();
  Vec3 b = Vec3::Zero();
  for (int i = 0; i < P.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3 q = R * Vec3(P.D[k].x(), P.D[k].y(), 0.0);
    const Vec2& x = P.xn[k];
    const Vec3 a0(-1.0, 0.0, x.x()), a1(0.0, -1.0, x.y());
    N.noalias() += a0 * a0.transpose() + a1 * a1.transpose();
    b += a0 * (q.x() - x.x() * q.z()) + a1 * (q.y() - x.y() * q.z());
  }
  return N.ldlt().solve(b);
}

/// The nearest rotation to M (polar decomposition by SVD, det +1).
Mat3 nearest_rotation(const Mat3& M) {
  const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 U = svd.matrixU();
  if ((U * svd.matrixV().transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
  return U * svd.matrixV().transpose();
}

/// IPPE (Collins & Bartoli 2014): the two rotations R_C_D of a plane whose homography to the
/// normalised image is H, H taking deck-plane points relative to `centre` (in D) to the image.
/// With v the image of the centre and J the homography's 2x2 Jacobian there, the rotation Rv
/// that takes the optical axis to the ray through v turns J into (s/d) times the upper-left 2x2
/// block of R' = Rv^T R (s = |(v, 1)|, d the centre's distance): that block's larger singular
/// value is 1, which fixes the scale; its third row follows from the unit columns up to one
/// common sign: the two solutions.
bool ippe_rotations(const Mat3& H, std::array<Mat3, 2>& R_out) {
  if (!(std::abs(H(2, 2)) > 1e-300)) return false;
  const Vec2 v(H(0, 2) / H(2, 2), H(1, 2) / H(2, 2));
  const Eigen::Matrix2d J =
      (H.topLeftCorner<2, 2>() - v * H.block<1, 2>(2, 0)) / H(2, 2);
  const Vec3 ray = Vec3(v.x(), v.y(), 1.0).normalized();
  const Mat3 Rv = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), ray).toRotationMatrix();
  Eigen::Matrix<double, 2, 3> P;
  P << 1.0, 0.0, -v.x(), 0.0, 1.0, -v.y();
  const Eigen::Matrix2d B = P * Rv.leftCols<2>();
  const double det_B = B.determinant();
  if (!(std::abs(det_B) > 1e-300)) return false;
  const Eigen::Matrix2d A = B.inverse() * J;
  const Eigen::Matrix2d AAt = A * A.transpose();
  const double gamma = std::sqrt(0.5 * (AAt.trace() + std::hypot(AAt(0, 0) - AAt(1, 1),
                                                                 2.0 * AAt(0, 1))));
  if (!(gamma > 0.0) || !std::isfinite(gamma)) return false;
  const Eigen::Matrix2d Rt = A / gamma;
  const double b0 = std::sqrt(std::max(0.0, 1.0 - Rt(0, 0) * Rt(0, 0) - Rt(1, 0) * Rt(1, 0)));
  double b1 = std::sqrt(std::max(0.0, 1.0 - Rt(0, 1) * Rt(0, 1) - Rt(1, 1) * Rt(1, 1)));
  if (Rt(0, 0) * Rt(0, 1) + Rt(1, 0) * Rt(1, 1) > 0.0) b1 = -b1;  // columns orthogonal
  for (std::size_t k = 0; k < 2; ++k) {
    const double s = k == 0 ? 1.0 : -1.0;
    const Vec3 c1(Rt(0, 0), Rt(1, 0), s * b0), c2(Rt(0, 1), Rt(1, 1), s * b1);
    Mat3 Rp;
    Rp << c1, c2, c1.cross(c2);
    R_out[k] = Rv * nearest_rotation(Rp);
  }
  return true;
}

/// Step 5 of estimate_pad_pose: copies candidate c into out, then the rejections and the
/// covariance sigma^2 (J^T J)^-1 from c.H (J^T J at c's pose).
void finish(const Points& P, const PadPoseOptions& opt, const Candidate& c, PadPose& out) {
  out.R_C_D = c.R;
  out.p_C_pad_m = c.t;
  out.iterations = c.iterations;
  out.rms_px = std::sqrt(c.cost / (2.0 * P.n));
  if (!c.converged) {
    out.status = PadPoseStatus::kNotConverged;
    return;
  }
  if (out.p_D_cam_m().z() >= 0.0) {
    out.status = PadPoseStatus::kBackSide;
    return;
  }
  // Unobservable when the information's condition number exceeds 1 / kMinInformationRatio,
  // bounded from above by trace(H) trace(H^-1) (at most 36 times the condition number).
  const Eigen::LLT<Mat6> llt(c.H);
  const Mat6 H_inv = llt.solve(Mat6::Identity());
  const double cond_bound = c.H.trace() * H_inv.trace();
  if (llt.info() != Eigen::Success || !H_inv.allFinite() ||
      !(cond_bound > 0.0 && cond_bound * kMinInformationRatio < 1.0)) {
    out.status = PadPoseStatus::kDegenerate;
    return;
  }
  if (!(out.rms_px <= opt.max_rms_px)) {
    out.status = PadPoseStatus::kResidualTooLarge;
    return;
  }
  const double s2 = opt.corner_sigma_px * opt.corner_sigma_px;
  out.cov_w_p = s2 * 0.5 * (H_inv + H_inv.transpose());
  out.valid = true;
  out.status = PadPoseStatus::kOk;
}

}  // namespace

void PadPoseOptions::validate(std::string_view prefix) const {
  check::positive(prefix, "corner_sigma_px", corner_sigma_px);
  check::positive(prefix, "max_rms_px", max_rms_px);
  check::closed(prefix, "max_iterations", max_iterations, 1, 1000);
  check::positive(prefix, "step_tolerance", step_tolerance);
  check::closed(prefix, "step_tolerance", step_tolerance, 0.0, 1e-2);
  check::non_negative(prefix, "ambiguity_chi2", ambiguity_chi2);
  check::closed(prefix, "warm_max_iterations", warm_max_iterations, 0, 1000);
  check::positive(prefix, "warm_max_rms_sigma", warm_max_rms_sigma);
  check::closed(prefix, "warm_refresh_frames", warm_refresh_frames, 0, 1000000);
}

const char* to_string(PadPoseStatus s) {
  switch (s) {
    case PadPoseStatus::kOk: return "ok";
    case PadPoseStatus::kTooFewPoints: return "too_few_points";
    case PadPoseStatus::kDegenerate: return "degenerate";
    case PadPoseStatus::kBehindCamera: return "behind_camera";
    case PadPoseStatus::kBackSide: return "back_side";
    case PadPoseStatus::kNotConverged: return "not_converged";
    case PadPoseStatus::kResidualTooLarge: return "residual_too_large";
  }
  return "unknown";
}

Mat3 homography_dlt(const Vec2* src, const Vec2* dst, int n) {
  Mat3 nan_H;
  nan_H.setConstant(kNaN);
  if (n < 4) return nan_H;
  // Hartley normalisation: centroid to the origin, mean distance sqrt(2).
  auto normaliser = [n](const Vec2* p) {
    Vec2 m = Vec2::Zero();
    for (int i = 0; i < n; ++i) m += p[i];
    m /= n;
    double d = 0.0;
    for (int i = 0; i < n; ++i) d += (p[i] - m).norm();
    const double s = d > 0.0 ? std::sqrt(2.0) * n / d : kNaN;
    Mat3 T;
    T << s, 0, -s * m.x(), 0, s, -s * m.y(), 0, 0, 1;
    return T;
  };
  const Mat3 Ts = normaliser(src), Td = normaliser(dst);
  if (!Ts.allFinite() || !Td.allFinite()) return nan_H;
  // A^T A of the 2n x 9 DLT system A h = 0, accumulated row by row.
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> r0, r1;
  for (int i = 0; i < n; ++i) {
    const Vec2 a = (Ts * src[i].homogeneous()).hnormalized();
    const Vec2 b = (Td * dst[i].homogeneous()).hnormalized();
    const double x = a.x(), y = a.y(), u = b.x(), v = b.y();
    r0 << -x, -y, -1, 0, 0, 0, u * x, u * y, u;
    r1 << 0, 0, 0, -x, -y, -1, v * x, v * y, v;
    AtA.noalias() += r0 * r0.transpose() + r1 * r1.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(AtA);
  if (es.info() != Eigen::Success) return nan_H;
  // Eigenvalues ascending: a second (near-)zero one means a family of solutions (degenerate).
  if (!(es.eigenvalues()(1) > 1e-12 * es.eigenvalues()(8))) return nan_H;
  const Eigen::Matrix<double, 9, 1> h = es.eigenvectors().col(0);
  Mat3 Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  // |Hn|_F = 1: a singular map (a line to a point, a plane seen edge-on) has det ~ 0.
  if (!(std::abs(Hn.determinant()) > 1e-10)) return nan_H;
  Mat3 Td_inv;
  Td_inv << 1.0 / Td(0, 0), 0, -Td(0, 2) / Td(0, 0),  //
      0, 1.0 / Td(1, 1), -Td(1, 2) / Td(1, 1),         //
      0, 0, 1;
  const Mat3 H = Td_inv * Hn * Ts;
  return H / H.norm();
}

PadPose estimate_pad_pose(const PadLayout& pad, const camera::PinholeCamera& cam,
                          const CameraFrame& frame, const PadPoseOptions& opt,
                          const std::optional<Vec3>& z_D_in_C_prior,
                          const PadPoseWarmStart* warm) {
  PadPose out;
  // 1. Gather the corners of every known tag once, in D and in the image.
  Points P;
  std::array<int, kMaxTags> used_ids{};
  std::uint64_t mask = 0;
  bool mask_ok = true;
  for (int k = 0; k < frame.count && k < kMaxTags; ++k) {
    const Detection& d = frame.detections[static_cast<std::size_t>(k)];
    const int ti = pad.find(d.id);
    if (ti < 0) continue;
    bool finite = true, repeated = false;
    for (const Vec2& c : d.corners_px) finite = finite && c.allFinite();
    for (int j = 0; j < out.tags; ++j)
      repeated = repeated || used_ids[static_cast<std::size_t>(j)] == d.id;
    if (!finite || repeated) {
      ++out.tags_skipped;
      continue;
    }
    used_ids[static_cast<std::size_t>(out.tags++)] = d.id;
    mask = ti < 64 && mask_ok ? mask | (std::uint64_t{1} << ti) : 0;
    mask_ok = mask_ok && ti < 64;
    const std::array<Vec2, 4> c_D = tag_corners_D_m(pad.tags[static_cast<std::size_t>(ti)]);
    for (std::size_t j = 0; j < 4; ++j) {
      const auto i = static_cast<std::size_t>(P.n++);
      P.D[i] = c_D[j];
      P.px[i] = d.corners_px[j];
      P.xn[i] = cam.normalized_from_pixel(d.corners_px[j]);
    }
  }
  out.points = P.n;
  out.tag_mask = mask;
  if (P.n < 4) {
    out.status = PadPoseStatus::kTooFewPoints;
    return out;
  }
  // 2. Degenerate sets: collinear on the deck, or in the image (the deck seen edge-on).
  Vec2 centre_D, centre_xn;
  if (spread_ratio(P.D.data(), P.n, centre_D) < kMinSpreadRatio ||
      spread_ratio(P.xn.data(), P.n, centre_xn) < kMinSpreadRatio) {
    out.status = PadPoseStatus::kDegenerate;
    return out;
  }
  const double s2 = opt.corner_sigma_px * opt.corner_sigma_px;
  // 3w. Warm start: one candidate from the previous pose on the same tags, kept when it
  //     converges fast to a cost at the noise level, seen from above.
  if (warm && opt.warm_max_iterations > 0 && mask != 0 && warm->tag_mask == mask) {
    Candidate w;
    w.R = warm->R_C_D;
    w.t = warm->p_C_pad_m;
    PadPoseOptions o = opt;
    o.max_iterations = opt.warm_max_iterations;
    refine(P, cam, o, w);
    const double max_cost = 2.0 * P.n * s2 * opt.warm_max_rms_sigma * opt.warm_max_rms_sigma;
    if (w.refined && w.converged && w.cost <= max_cost &&
        (w.R.transpose() * w.t).z() > 0.0 /* p_D_cam z < 0 */) {
      out.warm = true;
      finish(P, opt, w, out);
      return out;
    }
  }
  // 3. The homography from the deck plane (about the corners' centroid) to the normalised image,
  //    its two IPPE rotations, a translation for each, then Levenberg-Marquardt from both.
  std::array<Vec2, kMaxPosePoints> rel_D;
  for (std::size_t i = 0; i < static_cast<std::size_t>(P.n); ++i) rel_D[i] = P.D[i] - centre_D;
  const Mat3 H = homography_dlt(rel_D.data(), P.xn.data(), P.n);
  std::array<Mat3, 2> R0;
  if (!H.allFinite() || !ippe_rotations(H, R0)) {
    out.status = PadPoseStatus::kDegenerate;
    return out;
  }
  std::array<Candidate, 2> cand;
  for (std::size_t k = 0; k < 2; ++k) {
    cand[k].R = R0[k];
    cand[k].t = translation_for(P, R0[k]);
    if (cand[k].t.allFinite()) refine(P, cam, opt, cand[k]);
  }
  if (!cand[0].refined && !cand[1].refined) {
    out.status = PadPoseStatus::kBehindCamera;
    return out;
  }
  // 4. The lower cost wins; a distinct second minimum within ambiguity_chi2 sigma^2 is ambiguous,
  //    and then the prior deck normal, if any, chooses.
  std::size_t best = cand[1].cost < cand[0].cost ? 1 : 0;
  const Candidate& other = cand[1 - best];
  if (other.refined && other.converged) {
    const Candidate& b = cand[best];
    Vec6 d;
    d.head<3>() = so3_log(b.R.transpose() * other.R);
    d.tail<3>() = other.t - b.t;
    const double d_sigma = std::sqrt(std::max(0.0, d.dot(b.H * d))) / opt.corner_sigma_px;
    const bool distinct = !(d_sigma <= kSameSolutionSteps * opt.step_tolerance);
    if (distinct) {
      out.alt_rms_px = std::sqrt(other.cost / (2.0 * P.n));
      out.ambiguous = b.converged && other.cost - b.cost < opt.ambiguity_chi2 * s2;
      if (out.ambiguous && z_D_in_C_prior &&
          other.R.col(2).dot(*z_D_in_C_prior) > b.R.col(2).dot(*z_D_in_C_prior)) {
        best = 1 - best;
        out.alt_rms_px = std::sqrt(cand[1 - best].cost / (2.0 * P.n));
      }
    }
  }
  finish(P, opt, cand[best], out);
  return out;
}

PadPose PadPoseTracker::estimate(const PadLayout& pad, const camera::PinholeCamera& cam,
                                 const CameraFrame& frame, const PadPoseOptions& opt,
                                 const std::optional<Vec3>& z_D_in_C_prior) {
  const bool use_warm = have_warm_ && warm_in_a_row_ < opt.warm_refresh_frames;
  const PadPose p = estimate_pad_pose(pad, cam, frame, opt, z_D_in_C_prior, use_warm ? &warm_ : nullptr);
  have_warm_ = p.valid && (p.warm || !p.ambiguous);
  warm_in_a_row_ = p.warm ? warm_in_a_row_ + 1 : 0;
  warm_ = PadPoseWarmStart{p.R_C_D, p.p_C_pad_m, p.tag_mask};
  return p;
}

}  // namespace ffibvs::pad
