// Altitude bands against closed forms (no distortion) and against the projection (distortion).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstring>
#include <numbers>
#include <sstream>

#include "vision/bands.hpp"
#include "vision/detection_curve.hpp"
#include "vision/scene.hpp"

using namespace ffibvs;
using namespace ffibvs::vision;

TEST(AltitudeBands, MatchTheClosedFormsOfAPinholeCamera) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  const camera::PinholeParams cam = camera::pinhole_from_hfov(1.79, 2048, 1536);
  BandParams bp;
  bp.min_tag_px = 20.0;
  const auto bands = altitude_bands(p, cam, bp);
  const double f = cam.fx_px;
  // Outer reach of each level's quiet zones from the pad centre along x and y [m].
  const std::array<double, 3> reach{1.1 + 0.25 + 0.5 / 6, 0.34 + 0.1 + 0.2 / 6, 0.1 + 0.2 / 6};
  const std::array<double, 3> size{0.5, 0.2, 0.2};
  for (std::size_t l = 0; l < 3; ++l) {
    // Highest: a tag parallel to the image plane has side f s / h.
    EXPECT_NEAR(bands[l].max_m, f * size[l] / bp.min_tag_px, 1e-3) << "level " << l + 1;
    EXPECT_NEAR(bands[l].max_m, height_for_tag_px(cam, size[l], bp.min_tag_px), 1e-3);
    // Lowest, bow up: the reach fits in the half height minus the border.
    EXPECT_NEAR(bands[l].min_aligned_m, f * reach[l] / (768.0 - bp.border_px), 1e-3) << "level " << l + 1;
    // Any yaw: worst at 45 deg, a quiet-zone corner (reach sqrt 2) toward the image top.
    EXPECT_NEAR(bands[l].min_any_yaw_m, f * reach[l] * std::sqrt(2.0) / (768.0 - bp.border_px), 1e-3)
        << "level " << l + 1;
    EXPECT_TRUE(bands[l].usable());
    EXPECT_DOUBLE_EQ(bands[l].tag_size_m, size[l]);
  }
}

TEST(AltitudeBands, LowestHeightIsWhereTheLevelJustFitsWithDistortion) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  camera::PinholeParams cp = camera::pinhole_from_hfov(1.79, 2048, 1536);
  cp.distortion.k1 = -0.25;
  cp.distortion.k2 = 0.06;
  const camera::PinholeCamera cam(cp);
  const BandParams bp;
  const auto bands = altitude_bands(p, cp, bp);
  const auto ideal = altitude_bands(p, camera::pinhole_from_hfov(1.79, 2048, 1536), bp);
  auto fits = [&](int level, double h) {
    ViewPose v;
    v.p_W_cam_m = Vec3(0, 0, -h);
    for (const pad::Tag& t : p.tags) {
      if (t.level != level) continue;
      for (const Vec2& c : pad::tag_corners_D_m(t, t.size_m / 6)) {
        Vec2 px;
        if (!cam.project(v.p_C(c), px)) return false;
        if (px.x() < 3 || px.y() < 3 || px.x() > 2045 || px.y() > 1533) return false;
      }
    }
    return true;
  };
  for (int l = 1; l <= 3; ++l) {
    const auto& b = bands[static_cast<std::size_t>(l - 1)];
    EXPECT_TRUE(fits(l, b.min_aligned_m + 1e-3)) << l;
    EXPECT_FALSE(fits(l, b.min_aligned_m - 1e-3)) << l;
    // Barrel distortion pulls the image inward: the level fits lower than with the ideal lens.
    EXPECT_LT(b.min_aligned_m, ideal[static_cast<std::size_t>(l - 1)].min_aligned_m) << l;
  }
}

TEST(BandParams, ValidateNamesTheKey) {
  BandParams b;
  b.min_tag_px = 0;
  try {
    b.validate("vision.bands");
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "vision.bands.min_tag_px");
  }
  b = BandParams{};
  b.border_px = -1;
  EXPECT_THROW(b.validate("vision.bands"), InvalidParameter);
  b = BandParams{};
  b.quiet_cells = -1;
  EXPECT_THROW(b.validate("vision.bands"), InvalidParameter);
}

TEST(MissionLevelUse, FromTheRendezvousZoneTopDownLevelByLevel) {
  const auto use = mission_level_use(16.0, 2.0, {7.0, 4.0, 1.5});
  EXPECT_EQ(use[0].from_m, 17.0);
  EXPECT_EQ(use[0].to_m, 7.0);
  EXPECT_EQ(use[1].from_m, 7.0);
  EXPECT_EQ(use[1].to_m, 4.0);
  EXPECT_EQ(use[2].from_m, 4.0);
  EXPECT_EQ(use[2].to_m, 1.5);
}

TEST(BandsText, SaysWhetherEachBandCoversItsUse) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  const camera::PinholeParams cam = camera::pinhole_from_hfov(1.79, 2048, 1536);
  const BandParams bp;
  const auto bands = altitude_bands(p, cam, bp);
  // Level 1 used exactly over its band, level 2 above its band's top, level 3 below its bottom.
  std::array<LevelUse, 3> use{{{bands[0].max_m, bands[0].min_any_yaw_m},
                               {bands[1].max_m + 0.5, bands[1].min_any_yaw_m},
                               {bands[2].max_m, bands[2].min_any_yaw_m - 0.1}}};
  const std::string t = bands_text(p, cam, bp, use);
  char l1[128], l2[128];
  std::snprintf(l1, sizeof l1, "level 1 from %.2f m down to %.2f m: covered\n", use[0].from_m, use[0].to_m);
  std::snprintf(l2, sizeof l2, "level 2 from %.2f m down to %.2f m: NOT covered (band %.2f .. %.2f m)\n",
                use[1].from_m, use[1].to_m, bands[1].min_any_yaw_m, bands[1].max_m);
  EXPECT_NE(t.find(l1), std::string::npos) << t;
  EXPECT_NE(t.find(l2), std::string::npos) << t;
  const auto l3 = t.find("level 3 from");
  ASSERT_NE(l3, std::string::npos);
  EXPECT_NE(t.substr(l3, t.find('\n', l3) - l3).find("NOT covered"), std::string::npos) << t;
  EXPECT_NE(t.find("camera 2048x1536 px"), std::string::npos);
}

TEST(ParseHeights, LogSpacedOrAListAndBadSpecsNameTheOption) {
  const auto a = parse_heights("1:100:3");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_DOUBLE_EQ(a[0], 1.0);
  EXPECT_NEAR(a[1], 10.0, 1e-12);
  EXPECT_DOUBLE_EQ(a[2], 100.0);
  EXPECT_EQ(parse_heights("2,4.5,7"), (std::vector<double>{2.0, 4.5, 7.0}));
  for (const char* bad : {"5,abc", "1:2", "0:2:3", "3:2:3", "1:2:1", "1:2:2.5", "1:x:3", "-1", "1,,2", "2,", "", "1e999"}) {
    try {
      parse_heights(bad, "--heights");
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.key(), "--heights") << bad;
      EXPECT_EQ(e.value(), bad);
    }
  }
}

// A small camera so that rendering is cheap: 640 x 480 px, 90 deg horizontal field of view.
camera::PinholeParams small_camera() { return camera::pinhole_from_hfov(std::numbers::pi / 2, 640, 480); }

TEST(DetectionCurve, CountsAreConsistentAndDoNotDependOnTheDetectorChoice) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  DetectionCurveOptions o;
  o.heights_m = {2.5, 60.0};  // the pad large, then far too small for any level
  o.views = 2;
  o.seed = 5;
  o.detector = CurveDetector::Both;
  const DetectionCurve both = measure_detection_curve(p, small_camera(), RenderParams{}, DetectorParams{}, o);
  o.detector = CurveDetector::Full;
  const DetectionCurve full = measure_detection_curve(p, small_camera(), RenderParams{}, DetectorParams{}, o);
  ASSERT_EQ(both.rows.size(), 2u);
  EXPECT_EQ(both.frames, 4);
  EXPECT_EQ(both.render_ms, 0.0);  // no clock given
  int seen = 0;
  for (std::size_t h = 0; h < 2; ++h) {
    const CurveRow& b = both.rows[h];
    EXPECT_EQ(b.views, 2);
    for (std::size_t l = 0; l < 3; ++l) {
      EXPECT_LE(b.in_view[l], b.views);
      EXPECT_LE(b.detected[0][l], b.in_view[l]);
      EXPECT_LE(b.detected[1][l], b.in_view[l]);
      EXPECT_LE(b.fast_lost[l], b.detected[0][l]);
      // The same views and images whichever detectors run.
      EXPECT_EQ(full.rows[h].in_view[l], b.in_view[l]);
      EXPECT_EQ(full.rows[h].detected[0][l], b.detected[0][l]);
      EXPECT_EQ(full.rows[h].detected[1][l], 0);
      seen += b.detected[0][l];
    }
  }
  EXPECT_GT(seen, 0);  // something was detected at 2.5 m
  for (std::size_t l = 0; l < 3; ++l) EXPECT_EQ(both.rows[1].detected[0][l], 0) << "level " << l + 1 << " at 60 m";
  // Errors were binned, with plausible sub-pixel-to-pixel RMS.
  int corners = 0;
  for (const ErrorBin& b : full.bins) {
    corners += b.corners;
    if (b.corners > 0) {
      EXPECT_LT(std::sqrt(b.corner_se_px2 / b.corners), 3.0);
    }
  }
  EXPECT_GT(corners, 0);
  // The CSV has one column per header name on every row.
  const std::string csv = detection_curve_csv(both);
  const auto count = [](const std::string& line) { return std::count(line.begin(), line.end(), ','); };
  std::istringstream in(csv);
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("height_m,views,l1_in_view,l1_full_detected,l1_full_rate,l1_fast_detected,l1_fast_rate,"
                         "l1_fast_lost,l2_in_view",
                         0),
            0u);
  int rows = 0;
  while (std::getline(in, row)) {
    EXPECT_EQ(count(row), count(header)) << row;
    ++rows;
  }
  EXPECT_EQ(rows, 2);
  const std::string acc = accuracy_csv(full);
  EXPECT_EQ(std::count(acc.begin(), acc.end(), '\n'), 8);  // header + 7 bins
  // A rerun is identical (every draw from the seed).
  EXPECT_EQ(detection_curve_csv(measure_detection_curve(p, small_camera(), RenderParams{}, DetectorParams{}, o)),
            detection_curve_csv(full));
}

TEST(DetectionCurve, TextAndTimingWithAClock) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  DetectionCurveOptions o;
  o.heights_m = {3.0};
  o.views = 1;
  o.detector = CurveDetector::Fast;
  double t = 0.0;
  const DetectionCurve c =
      measure_detection_curve(p, small_camera(), RenderParams{}, DetectorParams{}, o, [&] { return t += 1.0; });
  EXPECT_EQ(c.render_ms, 1.0);  // one render between two readings 1 ms apart
  EXPECT_EQ(c.detect_ms[1], 1.0);
  EXPECT_EQ(c.detect_ms[0], 0.0);
  EXPECT_EQ(timing_text(c), "\n1 frames: render 1.0 ms, fast path 1.0 ms per frame (wall clock)\n");
  EXPECT_NE(detection_curve_text(c).find("measured detection (fast path, 1 random views per height, seed 1)"),
            std::string::npos);
  EXPECT_NE(accuracy_text(c).find("error of the fast path"), std::string::npos);
  o.views = 0;
  EXPECT_THROW(measure_detection_curve(p, small_camera(), RenderParams{}, DetectorParams{}, o), InvalidParameter);
  o.views = 1;
  o.heights_m = {3.0, -1.0};
  EXPECT_THROW(measure_detection_curve(p, small_camera(), RenderParams{}, DetectorParams{}, o), InvalidParameter);
}
