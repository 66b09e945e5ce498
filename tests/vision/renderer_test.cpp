// The renderer against the exact projection: rendered-and-detected corners land on
// sim::FeatureCamera's noise-free corners; photometry (exposure, noise), sky, distortion.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "sim/sensors.hpp"
#include "vision/detector.hpp"
#include "vision/renderer.hpp"

using namespace ffibvs;
using namespace ffibvs::vision;

namespace {

const camera::PinholeParams kCam = camera::pinhole_from_hfov(1.79, 2048, 1536);

/// Camera h above the pad, offset and tilted, looking down.
ViewPose view_at(double h, double dx, double dy, const Euler& uav, const Euler& deck) {
  ViewPose v;
  v.p_W_pad_m = Vec3(3.0, -2.0, 0.5);
  v.R_W_D = rotation_from_euler(deck);
  v.p_W_cam_m = v.p_W_pad_m + Vec3(dx, dy, -h);
  v.R_W_C = rotation_from_euler(uav) * R_body_cam_down();
  return v;
}

struct Errors {
  double se = 0, sx = 0, sy = 0, max = 0;
  int n = 0;
  void add(const Vec2& e) {
    se += e.squaredNorm();
    sx += e.x();
    sy += e.y();
    max = std::max(max, e.norm());
    ++n;
  }
  double rms() const { return n ? std::sqrt(se / n) : NAN; }
};

/// Corner errors of the detections of `found` against `truth`, for tags whose shortest true
/// side is at least min_side_px. Returns how many truth tags of that size were not found.
int compare(const pad::CameraFrame& found, const pad::CameraFrame& truth, double min_side, Errors& e) {
  int missing = 0;
  for (int j = 0; j < truth.count; ++j) {
    const pad::Detection& t = truth.detections[static_cast<std::size_t>(j)];
    if (min_side_px(t.corners_px) < min_side) continue;
    bool hit = false;
    for (int i = 0; i < found.count; ++i) {
      const pad::Detection& d = found.detections[static_cast<std::size_t>(i)];
      if (d.id != t.id) continue;
      hit = true;
      for (std::size_t k = 0; k < 4; ++k) e.add(d.corners_px[k] - t.corners_px[k]);
    }
    missing += !hit;
  }
  return missing;
}

}  // namespace

TEST(ProjectPad, IsFeatureCamerasNoiseFreeOutput) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  sim::FeatureCameraParams fp;
  fp.pixel_noise_px = 0.0;
  fp.min_tag_px = 15.0;
  const Mat3 R_B_C = R_body_cam_down();
  const Vec3 p_B_cam(0.05, -0.02, 0.1);
  const sim::FeatureCamera fc(kCam, R_B_C, p_B_cam, fp);
  const camera::PinholeCamera cam(kCam);
  std::mt19937_64 rng(3);
  for (const double h : {0.6, 2.0, 5.0, 12.0}) {
    sim::DeckState d;
    d.p_W_pad_m = Vec3(10, 4, 1);
    d.R_W_D = rotation_from_euler({0.15, -0.05, 0.4});
    const Vec3 p_W_uav = d.p_W_pad_m + Vec3(0.2 * h, -0.1 * h, -h);
    const Mat3 R_W_B = rotation_from_euler({0.05, 0.08, 1.0});
    pad::CameraFrame a;
    ASSERT_TRUE(fc.capture(1.5, p, d, p_W_uav, R_W_B, rng, a));
    ViewPose v;
    v.p_W_pad_m = d.p_W_pad_m;
    v.R_W_D = d.R_W_D;
    v.p_W_cam_m = p_W_uav + R_W_B * p_B_cam;
    v.R_W_C = R_W_B * R_B_C;
    const pad::CameraFrame b = project_pad(cam, p, v, 1.5, fp.min_tag_px);
    ASSERT_EQ(a.count, b.count) << "h " << h;
    ASSERT_GT(a.count, 0);
    for (int i = 0; i < a.count; ++i) {
      EXPECT_EQ(a.detections[static_cast<std::size_t>(i)].id, b.detections[static_cast<std::size_t>(i)].id);
      for (std::size_t k = 0; k < 4; ++k)
        EXPECT_LT((a.detections[static_cast<std::size_t>(i)].corners_px[k] - b.detections[static_cast<std::size_t>(i)].corners_px[k]).norm(), 1e-9);
    }
  }
}

TEST(PadRenderer, DetectedCornersLandOnTheTrueProjection) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  PadDetector det(p);
  std::mt19937_64 rng(11);
  Errors all, big;
  int missing = 0;
  const std::array<ViewPose, 6> views{
      view_at(0.8, 0.05, -0.02, {0.03, -0.02, 0.3}, {0.0, 0.0, 0.0}),
      view_at(1.6, 0.2, 0.1, {-0.08, 0.05, 2.0}, {0.15, 0.03, 0.1}),
      view_at(2.5, -0.3, 0.2, {0.1, 0.1, -1.0}, {-0.19, 0.05, 0.0}),
      view_at(4.0, 0.6, -0.5, {0.05, -0.12, 0.8}, {0.1, -0.05, 0.0}),
      view_at(6.0, -1.0, 0.8, {-0.15, 0.02, 3.0}, {0.0, 0.0, 0.7}),
      view_at(3.0, 1.5, 0.0, {0.0, 0.35, 0.0}, {0.05, 0.0, 0.0}),  // strongly oblique
  };
  for (const ViewPose& v : views) {
    const cv::Mat img = r.render(v, rng);
    ASSERT_EQ(img.type(), CV_8UC1);
    ASSERT_EQ(img.cols, 2048);
    ASSERT_EQ(img.rows, 1536);
    pad::CameraFrame f;
    det.detect_full(img, 0.0, f);
    const pad::CameraFrame truth = project_pad(r.camera(), p, v, 0.0);
    missing += compare(f, truth, 30.0, all);
    compare(f, truth, 100.0, big);
  }
  EXPECT_EQ(missing, 0);
  ASSERT_GT(all.n, 100);
  ASSERT_GT(big.n, 20);
  // The bound: < 0.5 px RMS for tags of 100 px and more; ours is well inside it.
  EXPECT_LT(big.rms(), 0.35);
  EXPECT_LT(all.rms(), 0.4);
  EXPECT_LT(all.max, 1.5);
  // No bias: a half-pixel convention slip would show here as 0.5 px.
  EXPECT_LT(std::abs(all.sx / all.n), 0.05);
  EXPECT_LT(std::abs(all.sy / all.n), 0.05);
}

TEST(PadRenderer, LevelFeaturesMatchTheNoiseFreeFeaturesToSubPixel) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  PadDetector det(p);
  std::mt19937_64 rng(12);
  for (const double h : {2.8, 4.5}) {
    const ViewPose v = view_at(h, 0.05 * h, -0.03 * h, {0.04, -0.03, 0.5}, {0.1, 0.02, 0.0});
    pad::CameraFrame f;
    det.detect_full(r.render(v, rng), 0.0, f);
    const auto got = pad::extract_features(p, f);
    const auto want = pad::extract_features(p, project_pad(r.camera(), p, v, 0.0));
    for (std::size_t l = 0; l < 3; ++l) {
      ASSERT_TRUE(want[l].complete);
      ASSERT_TRUE(got[l].complete) << "h " << h << " level " << l + 1;
      for (std::size_t k = 0; k < 4; ++k)
        EXPECT_LT((got[l].points_px[k] - want[l].points_px[k]).norm(), 0.5) << "h " << h << " level " << l + 1;
    }
  }
}

TEST(PadRenderer, AgreesWithTheProjectionThroughLensDistortion) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  camera::PinholeParams cp = camera::pinhole_from_hfov(deg2rad(102.0), 2048, 1536);
  cp.distortion = camera::Distortion{-0.28, 0.09, 1.2e-3, -0.8e-3, -0.012};
  PadRenderer r(p, cp, RenderParams{});
  PadDetector det(p);
  std::mt19937_64 rng(13);
  Errors e;
  int missing = 0;
  for (const ViewPose& v : {view_at(1.5, 0.6, 0.3, {0.05, 0.02, 0.2}, {0.1, 0.0, 0.0}),
                            view_at(3.0, -0.8, 0.9, {0.1, -0.05, -0.6}, {0.0, 0.05, 0.0})}) {
    pad::CameraFrame f;
    det.detect_full(r.render(v, rng), 0.0, f);
    missing += compare(f, project_pad(r.camera(), p, v, 0.0), 40.0, e);
  }
  EXPECT_EQ(missing, 0);
  ASSERT_GT(e.n, 40);
  EXPECT_LT(e.rms(), 0.5);
  EXPECT_LT(std::abs(e.sx / e.n), 0.1);
  EXPECT_LT(std::abs(e.sy / e.n), 0.1);
}

TEST(PadRenderer, ExposureAndNoiseSetTheGrayLevels) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  RenderParams rp;
  rp.blur_sigma_px = 0.0;
  rp.noise_sigma = 3.0;
  // Straight down at 1.2 m over the pad centre: the image centre is white board
  // (between the level-3 tag and the level-2 tags: 0.1 m < |x| < 0.24 m is board).
  ViewPose v = view_at(1.2, 0.0, 0.0, {0, 0, 0}, {0, 0, 0});
  const double px_per_m = kCam.fx_px / 1.2;
  const cv::Rect board_patch(1024 + static_cast<int>(0.13 * px_per_m), 748, 40, 40);  // y_D in (0.13, 0.19) m
  std::mt19937_64 rng(5);
  for (const double exposure : {0.6, 1.0}) {
    rp.exposure = exposure;
    PadRenderer r(p, kCam, rp);
    const cv::Mat img = r.render(v, rng);
    cv::Scalar mean, sd;
    cv::meanStdDev(img(board_patch), mean, sd);
    EXPECT_NEAR(mean[0], exposure * rp.white_level, 1.0) << exposure;
    EXPECT_NEAR(sd[0], rp.noise_sigma, 0.4) << exposure;
    // The level-3 tag's black border cell along its bow edge: rows just inside the edge.
    const int top = static_cast<int>(std::ceil(768 - 0.1 * px_per_m)) + 3;
    cv::meanStdDev(img(cv::Rect(1024 - 60, top, 120, 10)), mean, sd);
    EXPECT_NEAR(mean[0], exposure * rp.white_level * rp.ink_reflectance, 1.5) << exposure;
  }
  // Over-exposure saturates the board at 255 and the tags stay detectable.
  rp.exposure = 1.6;
  rp.noise_sigma = 2.0;
  PadRenderer r(p, kCam, rp);
  const cv::Mat img = r.render(v, rng);
  cv::Scalar mean = cv::mean(img(board_patch));
  EXPECT_GT(mean[0], 253.0);
  PadDetector det(p);
  pad::CameraFrame f;
  det.detect_full(img, 0.0, f);
  EXPECT_TRUE(pad::extract_features(p, f)[2].complete);
}

TEST(PadRenderer, ShowsTheSkyAboveTheHorizon) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  RenderParams rp;
  rp.noise_sigma = 0.0;
  PadRenderer r(p, kCam, rp);
  // Camera 5 m up, pitched up 70 deg from straight down: the horizon crosses the image; the sky
  // is the top part (image top = nose = where the camera tilts to).
  ViewPose v = view_at(5.0, 0.0, 0.0, {0.0, deg2rad(70.0), 0.0}, {0, 0, 0});
  std::mt19937_64 rng(1);
  const cv::Mat img = r.render(v, rng);
  // The ray through pixel row y hits the deck iff its direction points down in W.
  const camera::PinholeCamera cam(kCam);
  int sky_rows = 0;
  for (int y = 5; y < 1536; y += 50) {
    const Vec2 xn = cam.normalized_from_pixel(Vec2(1024.5, y + 0.5));
    const Vec3 ray_W = v.R_W_C * Vec3(xn.x(), xn.y(), 1.0);
    const double g = img.at<std::uint8_t>(y, 1024);
    if (ray_W.z() < -0.02) {
      EXPECT_NEAR(g, rp.sky_reflectance * rp.white_level, 1.0) << "row " << y;
      ++sky_rows;
    } else if (ray_W.z() > 0.02) {
      EXPECT_LT(g, 0.9 * rp.sky_reflectance * rp.white_level) << "row " << y;  // deck or sea, darker
    }
  }
  EXPECT_GT(sky_rows, 3);
}

TEST(PadRenderer, IsDeterministicForASeed) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  const ViewPose v = view_at(3.0, 0.2, 0.1, {0.02, 0.01, 0.3}, {0.05, 0, 0});
  std::mt19937_64 a(9), b(9), c(10);
  const cv::Mat ia = r.render(v, a), ib = r.render(v, b), ic = r.render(v, c);
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(ia, ic, cv::NORM_INF), 0.0);
}

TEST(RenderParams, ValidateNamesTheKey) {
  auto key = [](RenderParams p) {
    try {
      p.validate("vision.render");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("(no throw)");
  };
  RenderParams p;
  EXPECT_EQ(key(p), "(no throw)");
  p = {}; p.exposure = 0; EXPECT_EQ(key(p), "vision.render.exposure");
  p = {}; p.white_level = 300; EXPECT_EQ(key(p), "vision.render.white_level");
  p = {}; p.ink_reflectance = -0.1; EXPECT_EQ(key(p), "vision.render.ink_reflectance");
  p = {}; p.deck_reflectance = 1.5; EXPECT_EQ(key(p), "vision.render.deck_reflectance");
  p = {}; p.deck_contrast = -1; EXPECT_EQ(key(p), "vision.render.deck_contrast");
  p = {}; p.sea_reflectance = 2; EXPECT_EQ(key(p), "vision.render.sea_reflectance");
  p = {}; p.sky_reflectance = -2; EXPECT_EQ(key(p), "vision.render.sky_reflectance");
  p = {}; p.deck_half_size_m = 0; EXPECT_EQ(key(p), "vision.render.deck_half_size_m");
  p = {}; p.deck_texel_m = 0; EXPECT_EQ(key(p), "vision.render.deck_texel_m");
  p = {}; p.deck_texel_m = 0.001; EXPECT_EQ(key(p), "vision.render.deck_texel_m");  // too many texels
  p = {}; p.board_margin_m = -0.1; EXPECT_EQ(key(p), "vision.render.board_margin_m");
  p = {}; p.blur_sigma_px = -1; EXPECT_EQ(key(p), "vision.render.blur_sigma_px");
  p = {}; p.noise_sigma = NAN; EXPECT_EQ(key(p), "vision.render.noise_sigma");
  p = {}; p.supersample = 5; EXPECT_EQ(key(p), "vision.render.supersample");
  // The deck must be larger than the board.
  RenderParams small;
  small.deck_half_size_m = 1.0;
  try {
    PadRenderer r(pad::PadLayout::paper_default(), kCam, small);
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "vision.render.deck_half_size_m");
  }
}
