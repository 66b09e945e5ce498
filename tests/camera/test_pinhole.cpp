// Tests of camera/pinhole.hpp: projection Jacobian vs finite differences, undistortion round
// trip, closed-form values, pinhole_from_hfov and validate() rules.
#include "camera/pinhole.hpp"

#include <gtest/gtest.h>

#include <random>

namespace ffibvs::camera {
namespace {

// A wide-angle calibration of the kind a 102-deg 3.5 mm lens gives (OpenCV conventions).
PinholeParams distorted_params() {
  PinholeParams p = pinhole_from_hfov(deg2rad(102.0), 2048, 1536);
  p.fx_px *= 1.01;  // non-square pixels, off-centre principal point: catch fx/fy/cx/cy mix-ups
  p.cx_px += 13.0;
  p.cy_px -= 7.0;
  p.distortion = Distortion{-0.28, 0.09, 1.2e-3, -0.8e-3, -0.012};
  return p;
}

// Random point in front of the camera whose pixel falls inside the image.
Vec3 random_visible_point(const PinholeCamera& cam, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (;;) {
    const Vec2 xn((U(rng) - 0.5) * 2.2, (U(rng) - 0.5) * 1.6);
    const double z = 0.5 + 30.0 * U(rng);
    const Vec3 p(xn.x() * z, xn.y() * z, z);
    Vec2 px;
    if (cam.project(p, px) && cam.in_image(px)) return p;
  }
}

TEST(PinholeCamera, ProjectJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(1234);
  for (const bool with_distortion : {false, true}) {
    PinholeParams p = distorted_params();
    if (!with_distortion) p.distortion = Distortion{};
    const PinholeCamera cam(p);
    for (int n = 0; n < 500; ++n) {
      const Vec3 p_C = random_visible_point(cam, rng);
      Vec2 px;
      Eigen::Matrix<double, 2, 3> J;
      ASSERT_TRUE(cam.project(p_C, px, &J));
      Eigen::Matrix<double, 2, 3> J_fd;
      const double h = 1e-5 * p_C.norm();
      for (int k = 0; k < 3; ++k) {
        Vec3 dp = Vec3::Zero();
        dp(k) = h;
        Vec2 a, b;
        ASSERT_TRUE(cam.project(p_C + dp, a));
        ASSERT_TRUE(cam.project(p_C - dp, b));
        J_fd.col(k) = (a - b) / (2.0 * h);
      }
      EXPECT_LT((J - J_fd).norm() / J_fd.norm(), 1e-6) << "p_C = " << p_C.transpose();
      Vec2 px2;
      ASSERT_TRUE(cam.project(p_C, px2));
      EXPECT_EQ(px, px2);  // same pixel with and without the Jacobian
    }
  }
}

TEST(PinholeCamera, ProjectClosedFormWithoutDistortion) {
  PinholeParams p = distorted_params();
  p.distortion = Distortion{};
  const PinholeCamera cam(p);
  Vec2 px;
  ASSERT_TRUE(cam.project(Vec3(1.0, -2.0, 4.0), px));
  EXPECT_NEAR(px.x(), p.fx_px * 0.25 + p.cx_px, 1e-12);
  EXPECT_NEAR(px.y(), p.fy_px * -0.5 + p.cy_px, 1e-12);
}

TEST(PinholeCamera, DistortionMatchesOpenCvFormula) {
  // Hand-evaluated OpenCV model at one point (independent of the implementation's algebra).
  const PinholeParams p = distorted_params();
  const PinholeCamera cam(p);
  const Distortion& d = p.distortion;
  const double x = 0.3, y = -0.2, r2 = x * x + y * y;
  const double rad = 1 + d.k1 * r2 + d.k2 * r2 * r2 + d.k3 * r2 * r2 * r2;
  const double xd = x * rad + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x);
  const double yd = y * rad + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y;
  const Vec2 px = cam.pixel_from_normalized(Vec2(x, y));
  EXPECT_NEAR(px.x(), p.fx_px * xd + p.cx_px, 1e-9);
  EXPECT_NEAR(px.y(), p.fy_px * yd + p.cy_px, 1e-9);
}

TEST(PinholeCamera, ProjectRejectsPointsBehind) {
  const PinholeCamera cam(distorted_params());
  Vec2 px(7.0, 8.0);
  EXPECT_FALSE(cam.project(Vec3(0.1, 0.1, 0.0), px));
  EXPECT_FALSE(cam.project(Vec3(0.1, 0.1, -1.0), px));
  EXPECT_EQ(px, Vec2(7.0, 8.0));
}

TEST(PinholeCamera, UndistortDistortRoundTrip) {
  const PinholeCamera cam(distorted_params());
  std::mt19937_64 rng(99);
  double worst_px = 0.0, worst_n = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const Vec3 p_C = random_visible_point(cam, rng);
    const Vec2 xn = p_C.head<2>() / p_C.z();
    const Vec2 px = cam.pixel_from_normalized(xn);
    const Vec2 xn_back = cam.normalized_from_pixel(px);
    worst_n = std::max(worst_n, (xn_back - xn).norm());
    worst_px = std::max(worst_px, (cam.pixel_from_normalized(xn_back) - px).norm());
  }
  EXPECT_LT(worst_n, 1e-12);
  EXPECT_LT(worst_px, 1e-9);
}

TEST(PinholeCamera, IdealPixelAndInImage) {
  const PinholeCamera cam(distorted_params());
  const auto& p = cam.params();
  EXPECT_EQ(cam.ideal_pixel_from_normalized(Vec2(0.5, -0.25)),
            Vec2(0.5 * p.fx_px + p.cx_px, -0.25 * p.fy_px + p.cy_px));
  EXPECT_TRUE(cam.in_image(Vec2(0.0, 0.0)));
  EXPECT_TRUE(cam.in_image(Vec2(2047.9, 1535.9)));
  EXPECT_FALSE(cam.in_image(Vec2(2048.0, 10.0)));
  EXPECT_FALSE(cam.in_image(Vec2(10.0, 1536.0)));
  EXPECT_FALSE(cam.in_image(Vec2(-0.01, 10.0)));
  EXPECT_FALSE(cam.in_image(Vec2(10.0, -0.01)));
}

TEST(PinholeFromHfov, ClosedFormAndEdgeRay) {
  const PinholeParams p = pinhole_from_hfov(1.79, 2048, 1536);
  EXPECT_NEAR(p.fx_px, 1024.0 / std::tan(0.895), 1e-9);
  EXPECT_EQ(p.fx_px, p.fy_px);
  EXPECT_EQ(p.cx_px, 1024.0);
  EXPECT_EQ(p.cy_px, 768.0);
  EXPECT_TRUE(p.distortion.is_zero());
  // The ray at half the HFOV lands on the image's left and right edges.
  const PinholeCamera cam(p);
  Vec2 px;
  ASSERT_TRUE(cam.project(Vec3(std::tan(0.895), 0.0, 1.0), px));
  EXPECT_NEAR(px.x(), 2048.0, 1e-9);
  ASSERT_TRUE(cam.project(Vec3(-std::tan(0.895), 0.0, 1.0), px));
  EXPECT_NEAR(px.x(), 0.0, 1e-9);
}

template <class F>
void expect_key(F&& f, const std::string& key) {
  try {
    f();
    ADD_FAILURE() << "no InvalidParameter for " << key;
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), key);
  }
}

TEST(PinholeFromHfov, InvalidArguments) {
  expect_key([] { pinhole_from_hfov(0.0, 640, 480); }, "camera.hfov_rad");
  expect_key([] { pinhole_from_hfov(-0.1, 640, 480); }, "camera.hfov_rad");
  expect_key([] { pinhole_from_hfov(kPi, 640, 480); }, "camera.hfov_rad");
  expect_key([] { pinhole_from_hfov(std::nan(""), 640, 480); }, "camera.hfov_rad");
  expect_key([] { pinhole_from_hfov(1.0, 0, 480); }, "camera.width_px");
  expect_key([] { pinhole_from_hfov(1.0, 640, -1); }, "camera.height_px");
  EXPECT_NO_THROW(pinhole_from_hfov(3.1, 640, 480));
}

TEST(PinholeParams, ValidateRules) {
  const PinholeParams good = distorted_params();
  EXPECT_NO_THROW(good.validate("cam"));
  auto bad = [&](auto mutate, const std::string& key) {
    PinholeParams p = good;
    mutate(p);
    expect_key([&] { p.validate("cam"); }, key);
    expect_key([&] { PinholeCamera c(p, "cam"); }, key);  // the constructor validates too
  };
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  bad([](PinholeParams& p) { p.width_px = 0; }, "cam.width_px");
  bad([](PinholeParams& p) { p.width_px = -5; }, "cam.width_px");
  bad([](PinholeParams& p) { p.height_px = 0; }, "cam.height_px");
  bad([](PinholeParams& p) { p.fx_px = 0.0; }, "cam.fx_px");
  bad([](PinholeParams& p) { p.fx_px = -100.0; }, "cam.fx_px");
  bad([&](PinholeParams& p) { p.fx_px = inf; }, "cam.fx_px");
  bad([](PinholeParams& p) { p.fy_px = 0.0; }, "cam.fy_px");
  bad([&](PinholeParams& p) { p.fy_px = nan; }, "cam.fy_px");
  bad([](PinholeParams& p) { p.cx_px = -1.0; }, "cam.cx_px");
  bad([](PinholeParams& p) { p.cx_px = p.width_px + 1.0; }, "cam.cx_px");
  bad([](PinholeParams& p) { p.cy_px = -0.5; }, "cam.cy_px");
  bad([](PinholeParams& p) { p.cy_px = p.height_px + 0.5; }, "cam.cy_px");
  bad([&](PinholeParams& p) { p.distortion.k1 = nan; }, "cam.distortion.k1");
  bad([&](PinholeParams& p) { p.distortion.k2 = inf; }, "cam.distortion.k2");
  bad([&](PinholeParams& p) { p.distortion.p1 = nan; }, "cam.distortion.p1");
  bad([&](PinholeParams& p) { p.distortion.p2 = -inf; }, "cam.distortion.p2");
  bad([&](PinholeParams& p) { p.distortion.k3 = nan; }, "cam.distortion.k3");
  // Principal point on the border is allowed.
  PinholeParams edge = good;
  edge.cx_px = 0.0;
  edge.cy_px = edge.height_px;
  EXPECT_NO_THROW(edge.validate("cam"));
}

}  // namespace
}  // namespace ffibvs::camera
