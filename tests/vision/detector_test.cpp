// The detector: every visible tag found at several poses, an incomplete level reported as such,
// foreign ids ignored, the homography prediction, the fast path's search without a prediction.
// (The fast path against the full frame on a landing approach: sequence_test.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vision/detector.hpp"
#include "vision/renderer.hpp"
#include "vision/scenes.hpp"

using namespace ffibvs;
using namespace ffibvs::vision;

namespace {

const camera::PinholeParams kCam = camera::pinhole_from_hfov(1.79, 2048, 1536);

ViewPose view_at(double h, double dx, double dy, const Euler& uav, const Euler& deck) {
  ViewPose v;
  v.R_W_D = rotation_from_euler(deck);
  v.p_W_cam_m = Vec3(dx, dy, -h);
  v.R_W_C = rotation_from_euler(uav) * R_body_cam_down();
  return v;
}

bool has(const pad::CameraFrame& f, int id) {
  for (int i = 0; i < f.count; ++i)
    if (f.detections[static_cast<std::size_t>(i)].id == id) return true;
  return false;
}

}  // namespace

TEST(PadDetector, FindsEveryTagLargeEnoughAtSeveralPoses) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  PadDetector det(p);
  std::mt19937_64 rng(21);
  const ViewScatter scatter;
  int checked = 0;
  for (const double h : {0.5, 1.0, 2.0, 3.5, 5.0, 7.0, 10.0, 14.0}) {
    for (int k = 0; k < 2; ++k) {
      const ViewPose v = random_view(h, scatter, rng);
      pad::CameraFrame f;
      det.detect_full(r.render(v, rng), 0.0, f);
      const pad::CameraFrame truth = project_pad(r.camera(), p, v, 0.0);
      for (int j = 0; j < truth.count; ++j) {
        const pad::Detection& t = truth.detections[static_cast<std::size_t>(j)];
        const double side = min_side_px(t.corners_px);
        // Only tags clear of the border (quiet zone inside the image) and >= 25 px must be found.
        bool clear = true;
        for (const Vec2& c : t.corners_px)
          clear = clear && c.x() > side / 6 + 3 && c.y() > side / 6 + 3 && c.x() < 2048 - side / 6 - 3 &&
                  c.y() < 1536 - side / 6 - 3;
        if (side < 25.0 || !clear) continue;
        ++checked;
        EXPECT_TRUE(has(f, t.id)) << "h " << h << " id " << t.id << " side " << side;
      }
      // Nothing but the pad's tags, each once, each where it truly is.
      for (int i = 0; i < f.count; ++i) {
        const pad::Detection& d = f.detections[static_cast<std::size_t>(i)];
        ASSERT_TRUE(has(truth, d.id)) << "phantom id " << d.id;
        for (int j = 0; j < truth.count; ++j) {
          if (truth.detections[static_cast<std::size_t>(j)].id != d.id) continue;
          for (std::size_t q = 0; q < 4; ++q)
            EXPECT_LT((d.corners_px[q] - truth.detections[static_cast<std::size_t>(j)].corners_px[q]).norm(), 1.5);
        }
      }
    }
  }
  EXPECT_GT(checked, 80);
}

TEST(PadDetector, ReportsALevelWithATagOutsideTheImageAsIncomplete) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  PadDetector det(p);
  std::mt19937_64 rng(22);
  // 2.5 m up, shifted 1.6 m toward the bow: the two stern level-1 tags (slots 2, 3: -x) leave the
  // bottom of the image, the rest of the pad stays in view.
  const ViewPose v = view_at(2.5, 1.6, 0.0, {0, 0, 0}, {0, 0, 0});
  pad::CameraFrame f;
  det.detect_full(r.render(v, rng), 0.0, f);
  const auto lv = pad::extract_features(p, f);
  EXPECT_FALSE(lv[0].complete);
  EXPECT_TRUE(lv[1].complete);
  EXPECT_TRUE(lv[2].complete);
  EXPECT_TRUE(has(f, 0));
  EXPECT_TRUE(has(f, 1));
  EXPECT_FALSE(has(f, 2));
  EXPECT_FALSE(has(f, 3));
}

TEST(PadDetector, IgnoresTagsThatAreNotOnItsPad) {
  const pad::PadLayout drawn = pad::PadLayout::paper_default();
  pad::PadLayout expected = drawn;
  expected.tags[8].id = 30;  // the detector's pad has another central tag
  PadRenderer r(drawn, kCam, RenderParams{});
  PadDetector det(expected);
  std::mt19937_64 rng(23);
  pad::CameraFrame f;
  det.detect_full(r.render(view_at(2.0, 0.1, 0.0, {0, 0, 0.2}, {0, 0, 0}), rng), 0.0, f);
  EXPECT_EQ(f.count, 8);
  EXPECT_FALSE(has(f, 8));
  const auto lv = pad::extract_features(expected, f);
  EXPECT_TRUE(lv[0].complete);
  EXPECT_TRUE(lv[1].complete);
  EXPECT_FALSE(lv[2].complete);
}

TEST(PadDetector, PredictsEveryTagFromOneThroughTheDeckHomography) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  const camera::PinholeCamera cam(kCam);
  PadDetector det(p);
  const ViewPose v = view_at(3.0, 0.4, -0.3, {0.1, -0.05, 0.7}, {0.12, 0.04, 0.0});
  const pad::CameraFrame truth = project_pad(cam, p, v, 0.0);
  ASSERT_EQ(truth.count, 9);
  for (int one = 0; one < truth.count; ++one) {
    pad::CameraFrame single;
    single.add(truth.detections[static_cast<std::size_t>(one)]);
    pad::CameraFrame all;
    ASSERT_TRUE(det.predict_all(single, all));
    ASSERT_EQ(all.count, 9);
    for (int i = 0; i < 9; ++i)
      for (std::size_t k = 0; k < 4; ++k)
        EXPECT_LT((all.detections[static_cast<std::size_t>(i)].corners_px[k] -
                   truth.detections[static_cast<std::size_t>(i)].corners_px[k]).norm(), 1e-7);
  }
  pad::CameraFrame none, out;
  EXPECT_FALSE(det.predict_all(none, out));
}

TEST(PadDetector, FastPathFindsABigTagAtTheImageBorder) {
  // The central tag (0.2 m) 0.9 m below the camera is ~180 px, large enough for decimation 4.
  // Its left edge sits 10 px from the image border: inside the full frame's 3-pixel border rule,
  // outside it in a 4x decimated image. The fast path must still find it, without the fallback.
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  PadDetector det(p);
  DetectorParams no_fallback;
  no_fallback.fallback_full = false;
  PadDetector fast_only(p, no_fallback);
  std::mt19937_64 rng(26);
  const double h = 0.9, y_cam = -0.1 + (1024.0 - 10.0) * h / kCam.fx_px;
  const ViewPose v = view_at(h, 0.0, y_cam, {0, 0, 0}, {0, 0, 0});
  const cv::Mat img = r.render(v, rng);
  pad::CameraFrame truth = project_pad(r.camera(), p, v, 0.0), full, fast;
  ASSERT_TRUE(has(truth, 8));
  det.detect_full(img, 0.0, full);
  ASSERT_TRUE(has(full, 8));
  for (int i = 0; i < truth.count; ++i)
    for (auto& c : truth.detections[static_cast<std::size_t>(i)].corners_px) c += Vec2(3.0, -2.0);
  DetectStats st = det.detect_predicted(img, 0.0, truth, fast);
  EXPECT_TRUE(st.predicted);
  EXPECT_FALSE(st.fell_back);
  EXPECT_TRUE(has(fast, 8));
  st = fast_only.detect_predicted(img, 0.0, truth, fast);
  EXPECT_TRUE(has(fast, 8));
}

TEST(PadDetector, FastPathFindsABigTurnedTagTouchingTheImageTop) {
  // A level-2 tag of 0.25 m seen from 0.82 m (~240 px) turned by 0.6 rad, its top corner 2.5 px
  // below the image top: the full frame finds it; so must the fast path, without the fallback.
  pad::PadLayout p = pad::PadLayout::paper_default();
  for (pad::Tag& t : p.tags)
    if (t.level == 2) t.size_m = 0.25;
  PadRenderer r(p, kCam, RenderParams{});
  DetectorParams no_fallback;
  no_fallback.fallback_full = false;
  PadDetector det(p), fast_only(p, no_fallback);
  const camera::PinholeCamera cam(kCam);
  const Vec2 c4_D = p.tags[static_cast<std::size_t>(p.find(4))].centre_D_m;
  // The camera s metres from above tag 4 along the image's down direction (horizontal): the tag
  // stays centred left-right and moves up the image as s grows.
  auto view_for = [&](double s) {
    ViewPose v = view_at(0.82, 0.0, 0.0, {0.02, -0.03, 0.6}, {0.05, 0.0, 0.0});
    Vec3 down_W = v.R_W_C.col(1);
    down_W.z() = 0.0;
    const Vec3 above = v.R_W_D * Vec3(c4_D.x(), c4_D.y(), 0.0);
    v.p_W_cam_m = Vec3(above.x(), above.y(), -0.82) + s * down_W.normalized();
    return v;
  };
  auto top_v = [&](double s) {  // smallest v of tag 4's corners, projected whether in the image or not
    const ViewPose v = view_for(s);
    double v_min = 1e9;
    for (const Vec2& c_D : pad::tag_corners_D_m(p.tags[static_cast<std::size_t>(p.find(4))])) {
      Vec2 px = Vec2::Zero();
      EXPECT_TRUE(cam.project(v.p_C(c_D), px));
      v_min = std::min(v_min, px.y());
    }
    return v_min;
  };
  double lo = 0.0, hi = 1.5;
  ASSERT_GT(top_v(lo), 2.5);
  ASSERT_LT(top_v(hi), 2.5);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (top_v(mid) > 2.5 ? lo : hi) = mid;
  }
  const ViewPose v = view_for(lo);
  ASSERT_NEAR(top_v(lo), 2.5, 0.05);
  std::mt19937_64 rng(28);
  const cv::Mat img = r.render(v, rng);
  pad::CameraFrame pred = project_pad(cam, p, v, 0.0), full, fast;
  ASSERT_TRUE(has(pred, 4));
  det.detect_full(img, 0.0, full);
  ASSERT_TRUE(has(full, 4));
  for (int i = 0; i < pred.count; ++i)
    for (auto& c : pred.detections[static_cast<std::size_t>(i)].corners_px) c += Vec2(6.0, -4.0);
  fast_only.detect_predicted(img, 0.0, pred, fast);
  EXPECT_TRUE(has(fast, 4));
}

TEST(TrackingDetector, SearchesTheFullFrameWithoutAPrediction) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  TrackingDetector fast(p);
  std::mt19937_64 rng(25);
  const cv::Mat img = r.render(view_at(4.0, 0.3, 0.2, {0, 0, 0.4}, {0, 0, 0}), rng);
  pad::CameraFrame f;
  DetectStats st = fast.detect(img, 0.0, f);
  EXPECT_FALSE(st.predicted);
  EXPECT_EQ(f.count, 9);
  st = fast.detect(img, 0.1, f);
  EXPECT_TRUE(st.predicted);
  EXPECT_FALSE(st.fell_back);
  EXPECT_EQ(f.count, 9);
  EXPECT_LT(st.pixels, 0.2 * static_cast<double>(img.total()));
  fast.reset();
  st = fast.detect(img, 0.2, f);
  EXPECT_FALSE(st.predicted);
}

TEST(DetectorParams, ValidateNamesTheKey) {
  auto key = [](DetectorParams p) {
    try {
      p.validate("vision.detector");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("(no throw)");
  };
  DetectorParams p;
  EXPECT_EQ(key(p), "(no throw)");
  p = {}; p.refine_window_cells = 0; EXPECT_EQ(key(p), "vision.detector.refine_window_cells");
  p = {}; p.refine_window_min_px = 0; EXPECT_EQ(key(p), "vision.detector.refine_window_min_px");
  p = {}; p.refine_window_max_px = 1; EXPECT_EQ(key(p), "vision.detector.refine_window_max_px");
  p = {}; p.refine_max_iterations = 0; EXPECT_EQ(key(p), "vision.detector.refine_max_iterations");
  p = {}; p.refine_epsilon_px = 0; EXPECT_EQ(key(p), "vision.detector.refine_epsilon_px");
  p = {}; p.roi_margin_sides = -1; EXPECT_EQ(key(p), "vision.detector.roi_margin_sides");
  p = {}; p.roi_margin_px = -1; EXPECT_EQ(key(p), "vision.detector.roi_margin_px");
  p = {}; p.decimation_target_px = 5; EXPECT_EQ(key(p), "vision.detector.decimation_target_px");
  p = {}; p.max_decimation = 0; EXPECT_EQ(key(p), "vision.detector.max_decimation");
  p = {}; p.threshold_window_cells = 0.1; EXPECT_EQ(key(p), "vision.detector.threshold_window_cells");
  p = {}; p.expect_min_side_px = -1; EXPECT_EQ(key(p), "vision.detector.expect_min_side_px");
}
