// Altitude bands against closed forms (no distortion) and against the projection (distortion).
#include <gtest/gtest.h>

#include <cmath>

#include "vision/bands.hpp"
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
