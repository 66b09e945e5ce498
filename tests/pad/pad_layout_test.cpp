#include <gtest/gtest.h>

#include <random>

#include "pad/pad.hpp"

using namespace ffibvs;
using namespace ffibvs::pad;

TEST(PadLayout, PaperDefaultIsValidWithThePapersSquares) {
  const PadLayout p = PadLayout::paper_default();
  EXPECT_NO_THROW(p.validate("pad"));
  EXPECT_DOUBLE_EQ(p.feature_side_m(1), 2.2);
  EXPECT_DOUBLE_EQ(p.feature_side_m(2), 0.68);
  EXPECT_DOUBLE_EQ(p.feature_side_m(3), 0.20);
  const auto f1 = p.features_D_m(1);
  // Slot order (+x,-y), (+x,+y), (-x,+y), (-x,-y).
  EXPECT_EQ(f1[0], Vec2(1.1, -1.1));
  EXPECT_EQ(f1[1], Vec2(1.1, 1.1));
  EXPECT_EQ(f1[2], Vec2(-1.1, 1.1));
  EXPECT_EQ(f1[3], Vec2(-1.1, -1.1));
  const auto f3 = p.features_D_m(3);
  EXPECT_EQ(f3[0], Vec2(0.1, -0.1));
  EXPECT_EQ(f3[2], Vec2(-0.1, 0.1));
}

TEST(PadLayout, RejectsDuplicateIds) {
  PadLayout p = PadLayout::paper_default();
  p.tags[3].id = p.tags[1].id;
  try {
    p.validate("pad");
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "pad.tags[3].id");
  }
}

TEST(PadLayout, RejectsOverlappingTags) {
  PadLayout p = PadLayout::paper_default();
  p.tags[8].size_m = 0.6;  // central tag grows into the level-2 tags
  try {
    p.validate("pad");
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "pad.tags[8].centre_D_m");
  }
}

TEST(PadLayout, RejectsMissingOrMisplacedFeatures) {
  PadLayout p = PadLayout::paper_default();
  p.tags.erase(p.tags.begin() + 5);
  EXPECT_THROW(p.validate("pad"), InvalidParameter);
  p = PadLayout::paper_default();
  p.tags[0].centre_D_m = Vec2(-1.1, -1.1);  // slot 0 belongs in (+x,-y)
  EXPECT_THROW(p.validate("pad"), InvalidParameter);
  p = PadLayout::paper_default();
  p.tags[0].centre_D_m = Vec2(1.0, -1.1);  // not a square
  EXPECT_THROW(p.validate("pad"), InvalidParameter);
  p = PadLayout::paper_default();
  p.tags[2].size_m = 0.0;
  try {
    p.validate("pad");
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "pad.tags[2].size_m");
  }
}

TEST(TagCentre, IsTheProjectionOfTheCentreUnderPerspective) {
  // A square tag seen in perspective: the diagonal intersection is the projected centre, the
  // corner mean is not.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (int k = 0; k < 100; ++k) {
    const Mat3 R = rot_x(u(rng)) * rot_y(u(rng)) * rot_z(3 * u(rng));
    const Vec3 t(u(rng), u(rng), 2.0 + u(rng));
    auto proj = [&](const Vec3& p) { const Vec3 q = R * p + t; return Vec2(800 * q.x() / q.z(), 800 * q.y() / q.z()); };
    std::array<Vec2, 4> c{proj({-0.1, -0.1, 0}), proj({0.1, -0.1, 0}), proj({0.1, 0.1, 0}), proj({-0.1, 0.1, 0})};
    EXPECT_LT((tag_centre_px(c) - proj({0, 0, 0})).norm(), 1e-9);
  }
}

TEST(ExtractFeatures, CompleteOnlyWithAllFourSlots) {
  const PadLayout p = PadLayout::paper_default();
  CameraFrame f;
  for (int id = 0; id < 4; ++id) {
    Detection d;
    d.id = id;
    for (int c = 0; c < 4; ++c) d.corners_px[static_cast<std::size_t>(c)] = Vec2(100.0 * id + c, 50.0 + c);
    f.add(d);
  }
  Detection dup = f.detections[0];
  f.add(dup);  // a duplicate must not count as a fourth slot
  auto lf = extract_features(p, f);
  EXPECT_TRUE(lf[0].complete);
  EXPECT_FALSE(lf[1].complete);
  EXPECT_FALSE(lf[2].complete);
  CameraFrame g;
  for (int id : {4, 5, 6, 6, 42}) { Detection d; d.id = id; g.add(d); }
  lf = extract_features(p, g);
  EXPECT_FALSE(lf[1].complete);  // slot 3 (id 7) missing, duplicate id 6 and unknown id 42 ignored
  Detection c3;
  c3.id = 8;
  c3.corners_px = {Vec2(1, 2), Vec2(3, 4), Vec2(5, 6), Vec2(7, 8)};
  g.add(c3);
  lf = extract_features(p, g);
  EXPECT_TRUE(lf[2].complete);
  EXPECT_EQ(lf[2].points_px[3], Vec2(7, 8));
}
