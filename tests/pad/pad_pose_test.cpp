// The pad's pose from one frame (pad/pad_pose.hpp) against ground truth: exact recovery without
// noise over heights 0.3-20 m, deck and UAV tilts and partial tag sets (with lens distortion);
// Monte-Carlo NEES with chi-square bounds; the planar ambiguity and the prior; every rejection;
// validate() keys; the same minimum as OpenCV's solvePnP; rendered and detected images. Also
// the SO(3) helpers (core/so3.hpp) and the DLT homography the estimator starts from.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/so3.hpp"
#include "pad/pad_pose.hpp"
#include "vision/detector.hpp"
#include "vision/renderer.hpp"
#include "vision/scene.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>  // after Eigen

using namespace ffibvs;
using namespace ffibvs::pad;

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// The paper's 2048 x 1536 camera (HFOV 1.79 rad) with a barrel lens.
camera::PinholeParams distorted_params() {
  camera::PinholeParams p = camera::pinhole_from_hfov(1.79, 2048, 1536);
  p.distortion = camera::Distortion{-0.05, 0.01, 2e-4, -1e-4, 0.0};
  return p;
}
const camera::PinholeCamera kCam(distorted_params());
const PadLayout kPad = PadLayout::paper_default();

// Deck at the world origin with attitude `deck`; camera at (dx, dy, -h) on a UAV with attitude
// `uav`, looking down through the body mount.
vision::ViewPose view_at(double h, double dx, double dy, const Euler& uav, const Euler& deck) {
  vision::ViewPose v;
  v.R_W_D = rotation_from_euler(deck);
  v.p_W_cam_m = Vec3(dx, dy, -h);
  v.R_W_C = rotation_from_euler(uav) * R_body_cam_down();
  return v;
}

// The detections of `all` whose tag satisfies `keep`.
CameraFrame subset(const CameraFrame& all, const std::function<bool(const Tag&)>& keep) {
  CameraFrame f;
  f.t_s = all.t_s;
  for (int i = 0; i < all.count; ++i) {
    const Detection& d = all.detections[static_cast<std::size_t>(i)];
    if (keep(kPad.tags[static_cast<std::size_t>(kPad.find(d.id))])) f.add(d);
  }
  return f;
}

void add_noise(CameraFrame& f, double sigma_px, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, sigma_px);
  for (int i = 0; i < f.count; ++i)
    for (Vec2& c : f.detections[static_cast<std::size_t>(i)].corners_px) c += Vec2(n(rng), n(rng));
}

// The error (w, dp) of the convention of pad_pose.hpp: R_true = R exp([w]x), p_true = p + dp.
Vec6 pose_error(const PadPose& est, const vision::ViewPose& v) {
  Vec6 e;
  e.head<3>() = so3_log(est.R_C_D.transpose() * v.R_C_D());
  e.tail<3>() = v.p_C_pad_m() - est.p_C_pad_m;
  return e;
}

double nees(const PadPose& est, const vision::ViewPose& v) {
  const Vec6 e = pose_error(est, v);
  return e.dot(est.cov_w_p.ldlt().solve(e));
}

// Wilson-Hilferty quantile of chi-square with k degrees of freedom at standard-normal z.
double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

// A random view with the pad in sight: height h [m], deck roll/pitch up to 20/10 deg, UAV
// roll/pitch up to 35 deg, the camera offset so the pad centre stays within the image.
vision::ViewPose random_view(double h, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Euler deck{deg2rad(20) * u(rng), deg2rad(10) * u(rng), kPi * u(rng)};
  for (;;) {
    const Euler uav{deg2rad(35) * u(rng), deg2rad(35) * u(rng), kPi * u(rng)};
    const vision::ViewPose v = view_at(h, 0.6 * h * u(rng), 0.6 * h * u(rng), uav, deck);
    Vec2 px;
    if (kCam.project(v.p_C_pad_m(), px) && kCam.in_image(px) && v.height_above_deck_m() > 0.1) return v;
  }
}

const std::array<double, 10> kHeights{0.3, 0.5, 0.8, 1.5, 3.0, 5.0, 8.0, 12.0, 16.0, 20.0};

}  // namespace

// ---------------------------------------------------------------------------------------------
// SO(3) helpers and the homography.

TEST(So3, ExpAndLogAreInversesFromZeroToPi) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double angle : {0.0, 1e-12, 1e-9, 1e-5, 0.3, 2.0, 3.0, kPi - 1e-6, kPi - 1e-10}) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
      const Vec3 w = angle * axis;
      const Mat3 R = so3_exp(w);
      EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-14);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
      EXPECT_LT((R - Eigen::AngleAxisd(angle, axis).toRotationMatrix()).norm(), 1e-14);
      EXPECT_LT((so3_log(R) - w).norm(), 1e-9 * std::max(1.0, 1e3 * angle)) << angle;
    }
  }
  EXPECT_NEAR(so3_log(rot_z(kPi)).norm(), kPi, 1e-12);
  EXPECT_EQ(skew(Vec3(1, 2, 3)) * Vec3(-4, 5, 0.5), Vec3(1, 2, 3).cross(Vec3(-4, 5, 0.5)));
}

TEST(HomographyDlt, RecoversAKnownHomographyAndFlagsCollinearPoints) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    Mat3 H_true;
    H_true << 800 + 50 * u(rng), 30 * u(rng), 1000 + 100 * u(rng), 30 * u(rng), 800 + 50 * u(rng),
        700 + 100 * u(rng), 0.1 * u(rng), 0.1 * u(rng), 1.0;
    std::array<Vec2, 9> src, dst;
    const int n = 4 + k % 6;
    for (int i = 0; i < n; ++i) {
      // No three points (nearly) collinear: that is the degenerate case, tested below.
      bool general = false;
      while (!general) {
        src[static_cast<std::size_t>(i)] = Vec2(2 * u(rng), 2 * u(rng));
        general = true;
        for (int a = 0; a < i; ++a)
          for (int b = 0; b < a; ++b) {
            const Vec2 e1 = src[static_cast<std::size_t>(a)] - src[static_cast<std::size_t>(i)];
            const Vec2 e2 = src[static_cast<std::size_t>(b)] - src[static_cast<std::size_t>(i)];
            general = general && std::abs(e1.x() * e2.y() - e1.y() * e2.x()) > 0.05;
          }
      }
      dst[static_cast<std::size_t>(i)] = (H_true * src[static_cast<std::size_t>(i)].homogeneous()).hnormalized();
    }
    const Mat3 H = homography_dlt(src.data(), dst.data(), n);
    for (int i = 0; i < 20; ++i) {
      const Vec2 x(2 * u(rng), 2 * u(rng));
      EXPECT_LT(((H * x.homogeneous()).hnormalized() - (H_true * x.homogeneous()).hnormalized()).norm(), 1e-6)
          << "case " << k << ", " << n << " points";
    }
  }
  const std::array<Vec2, 5> line{Vec2(0, 0), Vec2(1, 1), Vec2(2, 2), Vec2(3, 3), Vec2(-1, -1)};
  const std::array<Vec2, 4> three_on_a_line{Vec2(0, 0), Vec2(1, 1), Vec2(2, 2), Vec2(3, 0)};
  const std::array<Vec2, 5> img{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), Vec2(1, 1), Vec2(2, 3)};
  EXPECT_FALSE(homography_dlt(line.data(), img.data(), 5).allFinite());
  EXPECT_FALSE(homography_dlt(img.data(), img.data(), 3).allFinite());
  EXPECT_FALSE(homography_dlt(three_on_a_line.data(), img.data(), 4).allFinite());
}

// ---------------------------------------------------------------------------------------------
// Ground truth.

TEST(TagCorners, AreInArucoOrderAroundTheCentreInD) {
  const Tag t{7, 1, 0, Vec2(1.1, -1.1), 0.5};
  const auto c = tag_corners_D_m(t);
  EXPECT_LT((c[0] - Vec2(1.35, -1.35)).norm(), 1e-15);  // TL: toward the bow (+x) and port (-y)
  EXPECT_LT((c[1] - Vec2(1.35, -0.85)).norm(), 1e-15);  // TR
  EXPECT_LT((c[2] - Vec2(0.85, -0.85)).norm(), 1e-15);  // BR
  EXPECT_LT((c[3] - Vec2(0.85, -1.35)).norm(), 1e-15);  // BL
  EXPECT_LT((tag_corners_D_m(t, 0.05)[0] - Vec2(1.4, -1.4)).norm(), 1e-15);
}

TEST(PadPose, ExactWithoutNoiseAtEveryHeightTiltAndTagSubset) {
  std::mt19937_64 rng(11);
  const PadPoseOptions opt;
  // Subsets: every tag; each single tag; the first two tags seen; level 3 alone; level 1 alone.
  std::array<int, 5> solved{};
  for (double h : kHeights) {
    for (int k = 0; k < 12; ++k) {
      const vision::ViewPose v = random_view(h, rng);
      const CameraFrame all = vision::project_pad(kCam, kPad, v, 0.0, 15.0);
      std::array<CameraFrame, 5> sets;
      sets[0] = all;
      if (all.count > 0) {
        const int id = all.detections[static_cast<std::size_t>(k % all.count)].id;
        sets[1] = subset(all, [id](const Tag& t) { return t.id == id; });
      }
      for (int i = 0; i < std::min(2, all.count); ++i) sets[2].add(all.detections[static_cast<std::size_t>(i)]);
      if (all.count < 2) sets[2].count = 0;
      sets[3] = subset(all, [](const Tag& t) { return t.level == 3; });
      sets[4] = subset(all, [](const Tag& t) { return t.level == 1; });
      for (std::size_t s = 0; s < sets.size(); ++s) {
        if (sets[s].count == 0) continue;
        const PadPose p = estimate_pad_pose(kPad, kCam, sets[s], opt);
        ASSERT_TRUE(p.valid) << "h " << h << " set " << s << ": " << to_string(p.status);
        EXPECT_EQ(p.points, 4 * sets[s].count);
        EXPECT_EQ(p.tags, sets[s].count);
        const Vec6 e = pose_error(p, v);
        EXPECT_LT(e.head<3>().norm(), 1e-8) << "h " << h << " set " << s;
        EXPECT_LT(e.tail<3>().norm(), 1e-8 * v.p_C_pad_m().norm()) << "h " << h << " set " << s;
        EXPECT_LT(p.rms_px, 1e-8);
        EXPECT_LT((p.R_C_D.transpose() * p.R_C_D - Mat3::Identity()).norm(), 1e-12);
        EXPECT_NEAR(p.p_D_cam_m().z(), -v.height_above_deck_m(), 1e-8 * h);
        ++solved[s];
      }
    }
  }
  // Every kind of subset was exercised many times (single tags at every height).
  for (std::size_t s = 0; s < solved.size(); ++s) EXPECT_GE(solved[s], 20) << "set " << s;
}

TEST(PadPose, ExactFromOneLevel1TagAtTheImageEdge) {
  // Level-1 corner tags far off to the side: the UAV above a level-2 tag at 2.5 m, pitched so
  // that only one or two level-1 tags are in the image, near its border.
  int edge_cases = 0;
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 400 && edge_cases < 30; ++k) {
    const double h = 2.0 + 1.5 * u(rng);
    const vision::ViewPose v = view_at(h, 1.5 * u(rng), 1.5 * u(rng),
                                       Euler{deg2rad(30) * u(rng), deg2rad(30) * u(rng), kPi * u(rng)},
                                       Euler{deg2rad(20) * u(rng), deg2rad(10) * u(rng), 0.3 * u(rng)});
    const CameraFrame all = vision::project_pad(kCam, kPad, v, 0.0, 15.0);
    for (int i = 0; i < all.count; ++i) {
      const Detection& d = all.detections[static_cast<std::size_t>(i)];
      if (kPad.tags[static_cast<std::size_t>(kPad.find(d.id))].level != 1) continue;
      double border = 1e9;
      for (const Vec2& c : d.corners_px)
        border = std::min({border, c.x(), c.y(), kCam.width() - c.x(), kCam.height() - c.y()});
      if (border > 60.0) continue;
      CameraFrame one;
      one.add(d);
      const PadPose p = estimate_pad_pose(kPad, kCam, one, PadPoseOptions{});
      ASSERT_TRUE(p.valid) << to_string(p.status);
      const Vec6 e = pose_error(p, v);
      EXPECT_LT(e.head<3>().norm(), 1e-8);
      EXPECT_LT(e.tail<3>().norm(), 1e-8 * h);
      ++edge_cases;
    }
  }
  EXPECT_GE(edge_cases, 30);
}

// ---------------------------------------------------------------------------------------------
// Consistency: NEES by Monte Carlo.

TEST(PadPose, NeesIsChiSquareWithSixDofOverNoiseDraws) {
  // Configurations in the linear regime of their noise: every tag at 8 and 16 m (level 1),
  // level 2 + 3 at 3 m with a 35 deg UAV tilt, level 3 alone at 1 m, one level-1 tag at 4 m.
  struct Case {
    const char* name;
    vision::ViewPose view;
    std::function<bool(const Tag&)> keep;
  };
  const Euler deck{deg2rad(15), deg2rad(-8), 0.4};
  const std::array<Case, 5> cases{{
      {"all tags at 8 m", view_at(8.0, 0.5, -0.3, Euler{0.1, -0.05, 0.3}, deck), [](const Tag&) { return true; }},
      {"all tags at 16 m", view_at(16.0, 2.0, 1.0, Euler{-0.2, 0.1, 1.0}, deck), [](const Tag&) { return true; }},
      {"levels 2+3 at 3 m, tilted 35 deg", view_at(3.0, -1.5, 0.0, Euler{0.0, deg2rad(35), 0.0}, deck),
       [](const Tag& t) { return t.level >= 2; }},
      {"level 3 at 1 m", view_at(1.0, 0.1, 0.1, Euler{0.1, 0.2, -0.5}, deck), [](const Tag& t) { return t.level == 3; }},
      {"one level-1 tag at 4 m", view_at(4.0, 1.0, -1.0, Euler{0.2, 0.1, 0.0}, deck), [](const Tag& t) { return t.id == 0; }},
  }};
  const int kDraws = 400;
  const double sigma = 0.5;
  PadPoseOptions opt;
  opt.corner_sigma_px = sigma;
  std::mt19937_64 rng(13);
  for (const Case& c : cases) {
    const CameraFrame exact = subset(vision::project_pad(kCam, kPad, c.view, 0.0), c.keep);
    ASSERT_GT(exact.count, 0) << c.name;
    double sum = 0.0;
    int inside95 = 0;
    for (int k = 0; k < kDraws; ++k) {
      CameraFrame f = exact;
      add_noise(f, sigma, rng);
      const PadPose p = estimate_pad_pose(kPad, kCam, f, opt);
      ASSERT_TRUE(p.valid) << c.name << ": " << to_string(p.status);
      const double q = nees(p, c.view);
      sum += q;
      inside95 += q < chi2_quantile(6.0, 1.6449) ? 1 : 0;  // chi2(6) 95 % = 12.59
    }
    // The sum of kDraws chi2(6) is chi2(6 kDraws): two-sided 99.9 % bounds (z = 3.29).
    const double k = 6.0 * kDraws;
    EXPECT_GT(sum, chi2_quantile(k, -3.29)) << c.name << ": mean NEES " << sum / kDraws;
    EXPECT_LT(sum, chi2_quantile(k, 3.29)) << c.name << ": mean NEES " << sum / kDraws;
    // The share inside the 95 % bound: binomial, +- 3.3 sd.
    const double sd = std::sqrt(0.95 * 0.05 / kDraws);
    EXPECT_NEAR(inside95 / static_cast<double>(kDraws), 0.95, 3.3 * sd) << c.name;
  }
}

// ---------------------------------------------------------------------------------------------
// The planar ambiguity.

TEST(PadPose, ThePriorNormalResolvesThePlanarAmbiguityOfASmallTarget) {
  // One 0.20 m tag at 4 m (~40 px) near the image centre, the deck rolled 20 deg: with 0.5 px
  // noise the mirrored solution (the deck normal reflected about the line of sight) often fits
  // about as well as the true one. An estimate is "mirrored" when its normal is nearer the
  // mirror normal than the true normal.
  const vision::ViewPose v = view_at(4.0, 0.2, 0.1, Euler{0.0, 0.0, 0.3}, Euler{deg2rad(20), 0.0, 0.0});
  const CameraFrame exact = subset(vision::project_pad(kCam, kPad, v, 0.0), [](const Tag& t) { return t.level == 3; });
  ASSERT_EQ(exact.count, 1);
  const Vec3 z_true = v.R_C_D().col(2);
  const Vec3 ray = v.p_C_pad_m().normalized();
  const Vec3 z_mirror = 2.0 * z_true.dot(ray) * ray - z_true;
  ASSERT_GT(rad2deg(std::acos(z_true.dot(z_mirror))), 35.0);
  // A prior 5 deg off the truth (a level-deck assumption would be 20 deg off, nearer the truth
  // than the mirror still).
  const Vec3 prior = rot_x(deg2rad(5)) * z_true;
  std::mt19937_64 rng(14);
  PadPoseOptions opt;
  int mirrored_free = 0, mirrored_prior = 0, ambiguous = 0;
  const int kDraws = 300;
  for (int k = 0; k < kDraws; ++k) {
    CameraFrame f = exact;
    add_noise(f, 0.5, rng);
    const PadPose a = estimate_pad_pose(kPad, kCam, f, opt);
    const PadPose b = estimate_pad_pose(kPad, kCam, f, opt, prior);
    ASSERT_TRUE(a.valid && b.valid);
    EXPECT_EQ(a.ambiguous, b.ambiguous);
    ambiguous += a.ambiguous ? 1 : 0;
    const auto mirrored = [&](const PadPose& p) { return p.R_C_D.col(2).dot(z_mirror) > p.R_C_D.col(2).dot(z_true); };
    mirrored_free += mirrored(a) ? 1 : 0;
    mirrored_prior += mirrored(b) ? 1 : 0;
    if (!a.ambiguous) {
      EXPECT_EQ(a.R_C_D, b.R_C_D);  // the prior only acts on ambiguous frames
    } else {
      EXPECT_FALSE(mirrored(b));  // and there it picks the branch of the truth
    }
    if (a.alt_rms_px >= 0) {
      EXPECT_GE(a.alt_rms_px, a.rms_px);  // without a prior: the lower cost
    }
  }
  EXPECT_GT(ambiguous, kDraws / 2);         // the case is ambiguous (the test exercises the prior)
  EXPECT_GT(mirrored_free, kDraws / 10);    // and the lower cost alone often picks the mirror
  EXPECT_LT(mirrored_prior, mirrored_free / 5);  // the prior removes most of those
}

// ---------------------------------------------------------------------------------------------
// Rejections.

namespace {
const vision::ViewPose kView = view_at(6.0, 0.4, -0.2, Euler{0.1, -0.1, 0.2}, Euler{0.1, 0.05, 0.0});
}

TEST(PadPose, RejectsTooFewPoints) {
  const PadPoseOptions opt;
  EXPECT_EQ(estimate_pad_pose(kPad, kCam, CameraFrame{}, opt).status, PadPoseStatus::kTooFewPoints);
  CameraFrame f = vision::project_pad(kCam, kPad, kView, 0.0);
  ASSERT_GE(f.count, 2);
  for (int i = 0; i < f.count; ++i) f.detections[static_cast<std::size_t>(i)].id += 100;  // not ours
  PadPose p = estimate_pad_pose(kPad, kCam, f, opt);
  EXPECT_FALSE(p.valid);
  EXPECT_EQ(p.status, PadPoseStatus::kTooFewPoints);
  EXPECT_EQ(p.points, 0);
  // A non-finite corner removes its tag (sim fault injection: poison_first_corner).
  CameraFrame one = subset(vision::project_pad(kCam, kPad, kView, 0.0), [](const Tag& t) { return t.level == 3; });
  one.detections[0].corners_px[2].x() = std::numeric_limits<double>::quiet_NaN();
  p = estimate_pad_pose(kPad, kCam, one, opt);
  EXPECT_EQ(p.status, PadPoseStatus::kTooFewPoints);
  EXPECT_EQ(p.tags_skipped, 1);
  // ...and the others still give the pose; a repeated id is skipped too.
  CameraFrame two = vision::project_pad(kCam, kPad, kView, 0.0);
  const int n = two.count;
  two.detections[0].corners_px[0].y() = std::numeric_limits<double>::infinity();
  two.add(two.detections[1]);
  p = estimate_pad_pose(kPad, kCam, two, opt);
  EXPECT_TRUE(p.valid);
  EXPECT_EQ(p.tags, n - 1);
  EXPECT_EQ(p.tags_skipped, 2);
  EXPECT_LT(pose_error(p, kView).norm(), 1e-8);
}

TEST(PadPose, RejectsCollinearCorners) {
  // A "tag" whose corners lie on one image line (the deck seen edge-on).
  CameraFrame f;
  Detection d;
  d.id = kPad.tags[8].id;
  d.corners_px = {Vec2(900, 700), Vec2(950, 720), Vec2(1000, 740), Vec2(1050, 760)};
  f.add(d);
  const camera::PinholeCamera ideal(camera::pinhole_from_hfov(1.79, 2048, 1536));  // lines stay lines
  const PadPose p = estimate_pad_pose(kPad, ideal, f, PadPoseOptions{});
  EXPECT_FALSE(p.valid);
  EXPECT_EQ(p.status, PadPoseStatus::kDegenerate);
}

TEST(PadPose, RejectsMirroredTagsAndAPadBehindTheCamera) {
  // One tag's corners in the mirrored order (TL, BL, BR, TR): exactly a view from under the deck.
  CameraFrame f = subset(vision::project_pad(kCam, kPad, kView, 0.0), [](const Tag& t) { return t.level == 3; });
  ASSERT_EQ(f.count, 1);
  std::swap(f.detections[0].corners_px[1], f.detections[0].corners_px[3]);
  PadPose p = estimate_pad_pose(kPad, kCam, f, PadPoseOptions{});
  EXPECT_FALSE(p.valid);
  EXPECT_EQ(p.status, PadPoseStatus::kBackSide);
  EXPECT_LT(p.rms_px, 1e-6);
  EXPECT_GT(p.p_D_cam_m().z(), 0.0);
  // Every tag mirrored in place: no pose fits at all.
  f = vision::project_pad(kCam, kPad, kView, 0.0);
  for (int i = 0; i < f.count; ++i) std::swap(f.detections[static_cast<std::size_t>(i)].corners_px[1],
                                              f.detections[static_cast<std::size_t>(i)].corners_px[3]);
  EXPECT_FALSE(estimate_pad_pose(kPad, kCam, f, PadPoseOptions{}).valid);
  // A pad 6 m behind the camera (pinhole without distortion: x = X/Z with Z < 0) has the image of
  // the pad reflected through the optical centre, R -> -R diag(1, 1, -1), p -> -p. Camera above
  // the deck looking away from it: the reflection is seen from below, rejected.
  const camera::PinholeCamera ideal(camera::pinhole_from_hfov(1.79, 2048, 1536));
  const auto image_of = [&](const Mat3& R_C_D, const Vec3& p_C_pad) {
    CameraFrame out;
    for (const Tag& t : kPad.tags) {
      Detection d;
      d.id = t.id;
      const auto c = tag_corners_D_m(t);
      for (std::size_t j = 0; j < 4; ++j) {
        const Vec3 q = R_C_D * Vec3(c[j].x(), c[j].y(), 0.0) + p_C_pad;
        d.corners_px[j] = ideal.ideal_pixel_from_normalized(q.head<2>() / q.z());
      }
      out.add(d);
    }
    return out;
  };
  const Vec3 p_behind(0.3, -0.2, -6.0);
  const Mat3 R_up = rot_x(kPi + 0.1) * rot_y(-0.1);  // z_D (down) along -z_C: the deck behind
  p = estimate_pad_pose(kPad, ideal, image_of(R_up, p_behind), PadPoseOptions{});
  EXPECT_FALSE(p.valid);
  EXPECT_EQ(p.status, PadPoseStatus::kBackSide);
  EXPECT_LT(p.rms_px, 1e-6);  // it fits: the data really are that view
  // Camera below the deck looking away from it: the reflection is an ordinary view from above,
  // which no estimator can tell from the real one; it is that pose that comes out.
  const Mat3 R_down = rot_x(0.1) * rot_y(-0.1);
  p = estimate_pad_pose(kPad, ideal, image_of(R_down, p_behind), PadPoseOptions{});
  ASSERT_TRUE(p.valid);
  const Mat3 R_reflected = -R_down * Eigen::Vector3d(1, 1, -1).asDiagonal();
  EXPECT_LT(so3_log(p.R_C_D.transpose() * R_reflected).norm(), 1e-9);
  EXPECT_LT((p.p_C_pad_m + p_behind).norm(), 1e-9);
}

TEST(PadPose, RejectsNonConvergenceAndLargeResiduals) {
  std::mt19937_64 rng(15);
  CameraFrame f = vision::project_pad(kCam, kPad, kView, 0.0);
  add_noise(f, 0.5, rng);
  PadPoseOptions opt;
  opt.max_iterations = 1;
  PadPose p = estimate_pad_pose(kPad, kCam, f, opt);
  EXPECT_FALSE(p.valid);
  EXPECT_EQ(p.status, PadPoseStatus::kNotConverged);
  EXPECT_EQ(p.iterations, 1);
  opt = PadPoseOptions{};
  p = estimate_pad_pose(kPad, kCam, f, opt);
  ASSERT_TRUE(p.valid);
  EXPECT_GT(p.iterations, 1);
  EXPECT_NEAR(p.rms_px, 0.5, 0.1);
  // One tag's corners 15 px off (a wrong id, a bad corner): the residual betrays it.
  for (Vec2& c : f.detections[2].corners_px) c += Vec2(12.0, -9.0);
  p = estimate_pad_pose(kPad, kCam, f, opt);
  EXPECT_FALSE(p.valid);
  EXPECT_EQ(p.status, PadPoseStatus::kResidualTooLarge);
  EXPECT_GT(p.rms_px, opt.max_rms_px);
  opt.max_rms_px = 10.0;
  EXPECT_TRUE(estimate_pad_pose(kPad, kCam, f, opt).valid);
}

TEST(PadPose, StatusNamesAreStable) {
  EXPECT_STREQ(to_string(PadPoseStatus::kOk), "ok");
  EXPECT_STREQ(to_string(PadPoseStatus::kTooFewPoints), "too_few_points");
  EXPECT_STREQ(to_string(PadPoseStatus::kDegenerate), "degenerate");
  EXPECT_STREQ(to_string(PadPoseStatus::kBehindCamera), "behind_camera");
  EXPECT_STREQ(to_string(PadPoseStatus::kBackSide), "back_side");
  EXPECT_STREQ(to_string(PadPoseStatus::kNotConverged), "not_converged");
  EXPECT_STREQ(to_string(PadPoseStatus::kResidualTooLarge), "residual_too_large");
}

TEST(PadPoseOptions, ValidateNamesTheKey) {
  EXPECT_NO_THROW(PadPoseOptions{}.validate("estimator.pad_pose"));
  const auto expect_key = [](const std::function<void(PadPoseOptions&)>& spoil, const std::string& key) {
    PadPoseOptions o;
    spoil(o);
    try {
      o.validate("estimator.pad_pose");
      ADD_FAILURE() << key << " accepted";
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.key(), "estimator.pad_pose." + key);
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_key([](PadPoseOptions& o) { o.corner_sigma_px = 0.0; }, "corner_sigma_px");
  expect_key([&](PadPoseOptions& o) { o.corner_sigma_px = nan; }, "corner_sigma_px");
  expect_key([](PadPoseOptions& o) { o.max_rms_px = -1.0; }, "max_rms_px");
  expect_key([](PadPoseOptions& o) { o.max_iterations = 0; }, "max_iterations");
  expect_key([](PadPoseOptions& o) { o.max_iterations = 1001; }, "max_iterations");
  expect_key([](PadPoseOptions& o) { o.step_tolerance = 0.0; }, "step_tolerance");
  expect_key([](PadPoseOptions& o) { o.step_tolerance = 0.02; }, "step_tolerance");
  expect_key([](PadPoseOptions& o) { o.ambiguity_chi2 = -0.5; }, "ambiguity_chi2");
  expect_key([&](PadPoseOptions& o) { o.ambiguity_chi2 = nan; }, "ambiguity_chi2");
  expect_key([](PadPoseOptions& o) { o.warm_max_iterations = -1; }, "warm_max_iterations");
  expect_key([](PadPoseOptions& o) { o.warm_max_rms_sigma = 0.0; }, "warm_max_rms_sigma");
  expect_key([](PadPoseOptions& o) { o.warm_refresh_frames = -1; }, "warm_refresh_frames");
}

// ---------------------------------------------------------------------------------------------
// Against OpenCV and on rendered images.

TEST(PadPose, FindsTheSameMinimumAsOpenCvSolvePnP) {
  // The same noisy points, OpenCV's pixel convention (pixel centres on integers: ours - 0.5).
  const camera::PinholeParams& cp = kCam.params();
  const cv::Matx33d K(cp.fx_px, 0, cp.cx_px - 0.5, 0, cp.fy_px, cp.cy_px - 0.5, 0, 0, 1);
  const std::vector<double> dist{cp.distortion.k1, cp.distortion.k2, cp.distortion.p1, cp.distortion.p2,
                                 cp.distortion.k3};
  std::mt19937_64 rng(16);
  int compared = 0;
  for (double h : {1.0, 3.0, 8.0, 15.0}) {
    for (int k = 0; k < 5; ++k) {
      const vision::ViewPose v = random_view(h, rng);
      CameraFrame f = vision::project_pad(kCam, kPad, v, 0.0, 15.0);
      if (f.count == 0) continue;
      add_noise(f, 0.5, rng);
      const PadPose ours = estimate_pad_pose(kPad, kCam, f, PadPoseOptions{}, v.R_C_D().col(2));
      ASSERT_TRUE(ours.valid) << to_string(ours.status);
      std::vector<cv::Point3d> obj;
      std::vector<cv::Point2d> img;
      for (int i = 0; i < f.count; ++i) {
        const Detection& d = f.detections[static_cast<std::size_t>(i)];
        const auto c = tag_corners_D_m(kPad.tags[static_cast<std::size_t>(kPad.find(d.id))]);
        for (std::size_t j = 0; j < 4; ++j) {
          obj.emplace_back(c[j].x(), c[j].y(), 0.0);
          img.emplace_back(d.corners_px[j].x() - 0.5, d.corners_px[j].y() - 0.5);
        }
      }
      // Start OpenCV's Levenberg-Marquardt at our solution's branch: IPPE gives both, and the
      // planar ambiguity is not what this test compares.
      cv::Mat rvec, tvec;
      cv::Mat R_cv;
      cv::eigen2cv(Mat3(ours.R_C_D), R_cv);
      cv::Rodrigues(R_cv, rvec);
      cv::eigen2cv(Vec3(ours.p_C_pad_m + Vec3(0.01, -0.01, 0.02) * h), tvec);
      ASSERT_TRUE(cv::solvePnP(obj, img, K, dist, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE));
      cv::solvePnPRefineLM(obj, img, K, dist, rvec, tvec,
                           cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-14));
      cv::Rodrigues(rvec, R_cv);
      Mat3 R_C_D;
      Vec3 t;
      cv::cv2eigen(R_cv, R_C_D);
      cv::cv2eigen(tvec, t);
      // Both minimise the same sum of squares: the same pose, far inside the uncertainty.
      const double sd_w = std::sqrt(ours.cov_w_p.topLeftCorner<3, 3>().trace());
      const double sd_p = std::sqrt(ours.cov_w_p.bottomRightCorner<3, 3>().trace());
      EXPECT_LT(so3_log(ours.R_C_D.transpose() * R_C_D).norm(), 1e-3 * sd_w) << "h " << h;
      EXPECT_LT((t - ours.p_C_pad_m).norm(), 1e-3 * sd_p) << "h " << h;
      std::vector<cv::Point2d> re;
      cv::projectPoints(obj, rvec, tvec, K, dist, re);
      double cost_cv = 0;
      for (std::size_t i = 0; i < re.size(); ++i) cost_cv += std::pow(cv::norm(re[i] - img[i]), 2);
      EXPECT_LE(ours.rms_px, std::sqrt(cost_cv / (2.0 * static_cast<double>(re.size()))) * (1 + 1e-9));
      ++compared;
    }
  }
  EXPECT_GE(compared, 15);
}

TEST(PadPose, OnRenderedAndDetectedImagesIsWithinItsCovariance) {
  // Rendered frames (blur, noise, the renderer's distortion) through the aruco detector: the
  // pose error is consistent with the detector's corner accuracy (docs/vision.md: <= 0.3 px).
  const camera::PinholeParams cp = distorted_params();
  vision::PadRenderer r(kPad, cp, vision::RenderParams{});
  vision::PadDetector det(kPad);
  std::mt19937_64 rng(17);
  PadPoseOptions opt;
  opt.corner_sigma_px = 0.3;
  int views = 0;
  for (double h : {0.6, 1.5, 3.0, 6.0, 10.0, 15.0}) {
    const vision::ViewPose v = random_view(h, rng);
    const cv::Mat img = r.render(v, rng);
    CameraFrame f;
    det.detect_full(img, 0.0, f);
    if (f.count == 0) continue;
    const PadPose p = estimate_pad_pose(kPad, r.camera(), f, opt, v.R_C_D().col(2));
    ASSERT_TRUE(p.valid) << "h " << h << ": " << to_string(p.status);
    EXPECT_LT(p.rms_px, 0.6) << "h " << h;
    EXPECT_LT(nees(p, v), chi2_quantile(6.0, 3.29)) << "h " << h << ", " << f.count << " tags";
    ++views;
  }
  EXPECT_GE(views, 5);
}

// ---------------------------------------------------------------------------------------------
// The warm start (PadPoseWarmStart, PadPoseTracker).

namespace {
// Mahalanobis distance between two poses under a's covariance [sigma].
double pose_distance_sigma(const PadPose& a, const PadPose& b) {
  Vec6 e;
  e.head<3>() = so3_log(a.R_C_D.transpose() * b.R_C_D);
  e.tail<3>() = b.p_C_pad_m - a.p_C_pad_m;
  return std::sqrt(e.dot(a.cov_w_p.ldlt().solve(e)));
}
}  // namespace

TEST(PadPoseWarm, TrackerGivesTheColdPoseOnASequenceAndRefreshesPeriodically) {
  // A descent from 10 m to 1 m over 300 frames (15 Hz, 20 s), the UAV swaying and the deck
  // rolling, 0.5 px noise; tags enter and leave the image as it goes. Every frame: the tracker's
  // pose and the cold solve of the same frame agree to a small fraction of sigma.
  std::mt19937_64 rng(21);
  const PadPoseOptions opt;
  PadPoseTracker tracker;
  int warm = 0, full = 0, valid = 0, warm_in_a_row = 0, max_in_a_row = 0;
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    const double s = k / 299.0, t = k / 15.0;
    const vision::ViewPose v =
        view_at(10.0 - 9.0 * s, 0.8 * std::sin(0.4 * t), 0.5 * std::cos(0.3 * t),
                Euler{0.15 * std::sin(1.1 * t), 0.1 * std::cos(0.9 * t), 0.3 + 0.02 * t},
                Euler{deg2rad(8) * std::sin(0.7 * t), deg2rad(4) * std::sin(0.5 * t), 0.0});
    CameraFrame f = vision::project_pad(kCam, kPad, v, 0.0, 15.0);
    add_noise(f, 0.5, rng);
    const PadPose cold = estimate_pad_pose(kPad, kCam, f, opt);
    const PadPose p = tracker.estimate(kPad, kCam, f, opt);
    ASSERT_EQ(p.valid, cold.valid) << "frame " << k << ": " << to_string(p.status);
    EXPECT_FALSE(cold.warm);
    if (!p.valid) continue;
    ++valid;
    const double d = pose_distance_sigma(cold, p);
    worst = std::max(worst, d);
    EXPECT_LT(d, 0.05) << "frame " << k << (p.warm ? " (warm)" : " (full)");
    EXPECT_NEAR(p.rms_px, cold.rms_px, 1e-3 * cold.rms_px);
    EXPECT_LT((p.cov_w_p - cold.cov_w_p).norm(), 0.05 * cold.cov_w_p.norm());
    EXPECT_LT(pose_error(p, v).dot(p.cov_w_p.ldlt().solve(pose_error(p, v))), 40.0);
    if (p.warm) {
      ++warm;
      EXPECT_FALSE(p.ambiguous);
      EXPECT_EQ(p.alt_rms_px, -1.0);
      max_in_a_row = std::max(max_in_a_row, ++warm_in_a_row);
    } else {
      ++full;
      warm_in_a_row = 0;
    }
  }
  EXPECT_GT(valid, 250);
  EXPECT_GT(warm, valid / 2) << "the warm start is the common case";
  EXPECT_GE(full, valid / (opt.warm_refresh_frames + 1));
  EXPECT_EQ(max_in_a_row, opt.warm_refresh_frames);  // then a full solve
  RecordProperty("worst_warm_vs_cold_sigma", std::to_string(worst));
}

TEST(PadPoseWarm, FallsBackToTheFullSolveFromAFarOffPriorOrAnotherTagSet) {
  std::mt19937_64 rng(22);
  const PadPoseOptions opt;
  CameraFrame f = vision::project_pad(kCam, kPad, kView, 0.0);
  add_noise(f, 0.5, rng);
  const PadPose cold = estimate_pad_pose(kPad, kCam, f, opt);
  ASSERT_TRUE(cold.valid);
  ASSERT_NE(cold.tag_mask, 0u);
  // A prior near the truth: warm, the same pose.
  PadPoseWarmStart near{kView.R_C_D() * so3_exp(Vec3(0.01, -0.02, 0.01)),
                        kView.p_C_pad_m() + Vec3(0.05, -0.03, 0.1), cold.tag_mask};
  PadPose p = estimate_pad_pose(kPad, kCam, f, opt, std::nullopt, &near);
  ASSERT_TRUE(p.valid);
  EXPECT_TRUE(p.warm);
  EXPECT_LT(pose_distance_sigma(cold, p), 0.05);
  // Far off: the deck seen from below and 90 deg turned, 5 m away, or 40 m off; or another tag
  // set (not even tried). Whenever the warm refinement does not converge to the noise level the
  // full solve runs and gives the cold pose bit for bit; when LM does find the minimum from there,
  // it is the cold one. With one warm iteration allowed, the far priors must fall back.
  const std::array<PadPoseWarmStart, 3> bad{{
      {kView.R_C_D() * rot_x(kPi) * rot_z(kPi / 2), kView.p_C_pad_m() + Vec3(3.0, -4.0, 0.0), cold.tag_mask},
      {near.R_C_D, near.p_C_pad_m, cold.tag_mask ^ 1u},
      {rot_x(deg2rad(80)), Vec3(0.0, 0.0, 40.0), cold.tag_mask},
  }};
  PadPoseOptions one = opt;
  one.warm_max_iterations = 1;
  for (std::size_t i = 0; i < 2 * bad.size(); ++i) {
    p = estimate_pad_pose(kPad, kCam, f, i < bad.size() ? opt : one, std::nullopt, &bad[i % bad.size()]);
    ASSERT_TRUE(p.valid) << to_string(p.status);
    if (i == 1 || i >= bad.size()) {
      EXPECT_FALSE(p.warm) << "prior " << i;
    }
    if (p.warm) {
      EXPECT_LT(pose_distance_sigma(cold, p), 0.05) << "prior " << i;
      continue;
    }
    EXPECT_EQ(p.R_C_D, cold.R_C_D) << "prior " << i;
    EXPECT_EQ(p.p_C_pad_m, cold.p_C_pad_m) << "prior " << i;
    EXPECT_EQ(p.cov_w_p, cold.cov_w_p) << "prior " << i;
    EXPECT_EQ(p.iterations, cold.iterations) << "prior " << i;
  }
  // warm_max_iterations = 0 disables it.
  PadPoseOptions off = opt;
  off.warm_max_iterations = 0;
  EXPECT_FALSE(estimate_pad_pose(kPad, kCam, f, off, std::nullopt, &near).warm);
}

TEST(PadPoseWarm, TrackerDoesNotWarmStartFromAnAmbiguousPose) {
  // The small target of the ambiguity test: after a full solve flagged ambiguous, the next
  // frame is a full solve too (so `ambiguous` is re-decided), and a warm pose is never flagged.
  const vision::ViewPose v = view_at(4.0, 0.2, 0.1, Euler{0.0, 0.0, 0.3}, Euler{deg2rad(20), 0.0, 0.0});
  const CameraFrame exact = subset(vision::project_pad(kCam, kPad, v, 0.0), [](const Tag& t) { return t.level == 3; });
  std::mt19937_64 rng(23);
  PadPoseTracker tracker;
  bool last_ambiguous = false, last_valid = false;
  int ambiguous = 0, after_ambiguous = 0;
  for (int k = 0; k < 200; ++k) {
    CameraFrame f = exact;
    add_noise(f, 0.5, rng);
    const PadPose p = tracker.estimate(kPad, kCam, f, PadPoseOptions{}, v.R_C_D().col(2));
    ASSERT_TRUE(p.valid);
    if (last_valid && last_ambiguous) {
      EXPECT_FALSE(p.warm) << "frame " << k;
      ++after_ambiguous;
    }
    if (p.warm) {
      EXPECT_FALSE(p.ambiguous);
    }
    ambiguous += p.ambiguous ? 1 : 0;
    last_ambiguous = p.ambiguous;
    last_valid = p.valid;
  }
  EXPECT_GT(ambiguous, 20);
  EXPECT_GT(after_ambiguous, 20);
}
