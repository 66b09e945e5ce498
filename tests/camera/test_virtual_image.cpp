// Tests of camera/virtual_image.hpp: the de-rotated image of a tilted camera equals the image
// of a level camera (the defining property), the paper's Eq. (6) formula adapted to the
// frame conventions, and the to_virtual/from_virtual round trip.
#include "camera/virtual_image.hpp"

#include <gtest/gtest.h>

#include <random>

namespace ffibvs::camera {
namespace {

// Random distorted pixel inside the image, drawn as the image of a normalised point (so it
// lies where the distortion model is invertible).
Vec2 random_pixel(const PinholeCamera& cam, std::mt19937_64& rng, double span = 1.0) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (;;) {
    const Vec2 px = cam.pixel_from_normalized(Vec2(1.1 * span * U(rng), 0.8 * span * U(rng)));
    if (cam.in_image(px)) return px;
  }
}

PinholeParams wide_distorted() {
  PinholeParams p = pinhole_from_hfov(deg2rad(102.0), 2048, 1536);
  p.fy_px *= 0.995;
  p.cx_px += 9.0;
  p.cy_px += 4.0;
  p.distortion = Distortion{-0.28, 0.09, 1.2e-3, -0.8e-3, -0.012};
  return p;
}

// A tilted UAV (roll, pitch up to 30 deg, any yaw, random position) sees a world point with the
// down-looking camera; to_virtual() of that pixel must equal the ideal projection of the same
// point by the level camera at the same position and yaw (roll = pitch = 0).
void check_tilted_equals_level(const PinholeParams& params, std::uint64_t seed) {
  const PinholeCamera cam(params);
  const Mat3 R_B_C = R_body_cam_down();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int checked = 0;
  double worst = 0.0;
  while (checked < 2000) {
    const Euler att{deg2rad(30.0) * U(rng), deg2rad(30.0) * U(rng), kPi * U(rng)};
    const Vec3 p_W_C(100.0 * U(rng), 100.0 * U(rng), -5.0 - 20.0 * (1.0 + U(rng)));
    const Mat3 R_W_C = rotation_from_euler(att) * R_B_C;
    // A world point that the tilted camera sees inside its image.
    const Vec2 px_sample = random_pixel(cam, rng);
    const Vec2 xn = cam.normalized_from_pixel(px_sample);
    const double depth = 3.0 + 25.0 * (1.0 + U(rng));
    const Vec3 p_W = p_W_C + R_W_C * (depth * Vec3(xn.x(), xn.y(), 1.0));

    const Vec3 p_VC = (rot_z(att.yaw) * R_B_C).transpose() * (p_W - p_W_C);
    if (p_VC.z() < 0.3 * p_VC.norm()) continue;  // keep rays within ~72 deg of the level axis
    const Vec2 px_level = cam.ideal_pixel_from_normalized(p_VC.head<2>() / p_VC.z());

    Vec2 px_tilted;
    ASSERT_TRUE(cam.project(R_W_C.transpose() * (p_W - p_W_C), px_tilted));
    const Mat3 R_VC_C = R_virtual_from_cam(att.roll, att.pitch, R_B_C);
    const Vec2 px_virtual = to_virtual(cam, px_tilted, R_VC_C);
    worst = std::max(worst, (px_virtual - px_level).norm());
    ASSERT_LT((px_virtual - px_level).norm(), 1e-9)
        << "roll " << att.roll << " pitch " << att.pitch << " yaw " << att.yaw;
    ++checked;
  }
  ::testing::Test::RecordProperty("worst_px", std::to_string(worst));
}

TEST(ToVirtual, TiltedCameraDerotatedEqualsLevelCameraWithDistortion) {
  check_tilted_equals_level(wide_distorted(), 20240601);
}

TEST(ToVirtual, TiltedCameraDerotatedEqualsLevelCameraIdeal) {
  check_tilted_equals_level(pinhole_from_hfov(1.79, 2048, 1536), 7);
}

// Paper Eq. (6) as corrected in the notes: (x^r, y^r, z^r) = R(1, phi) R(2, theta) (u, v, f),
// p^r = f (x^r, y^r) / z^r. In this project's frames (R_B_C = R_body_cam_down()) the virtual
// rotation is R_VC_C = Rx(pitch) Ry(-roll), i.e. phi = pitch, theta = -roll.
TEST(ToVirtual, MatchesPaperFormulaAdaptedToConventions) {
  const PinholeParams params = pinhole_from_hfov(1.79, 2048, 1536);
  const PinholeCamera cam(params);
  const double f = params.fx_px;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int n = 0; n < 1000; ++n) {
    const double roll = deg2rad(30.0) * U(rng), pitch = deg2rad(30.0) * U(rng);
    const double u = 1000.0 * U(rng), v = 750.0 * U(rng);  // offsets from the principal point
    const double phi = pitch, theta = -roll;
    const double sp = std::sin(phi), cp = std::cos(phi), st = std::sin(theta),
                 ct = std::cos(theta);
    const double xr = u * ct + f * st;
    const double yr = u * sp * st + v * cp - f * sp * ct;
    const double zr = -u * cp * st + v * sp + f * cp * ct;
    if (zr < 0.3 * std::sqrt(xr * xr + yr * yr + zr * zr)) continue;
    const Vec2 paper(f * xr / zr, f * yr / zr);
    const Vec2 ours = to_virtual(cam, Vec2(u + params.cx_px, v + params.cy_px),
                                 R_virtual_from_cam(roll, pitch, R_body_cam_down())) -
                      Vec2(params.cx_px, params.cy_px);
    ASSERT_LT((ours - paper).norm(), 1e-9) << "roll " << roll << " pitch " << pitch;
  }
}

TEST(ToVirtual, RoundTripWithFromVirtual) {
  const PinholeCamera cam(wide_distorted());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst_a = 0.0, worst_b = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const Mat3 R_VC_C =
        R_virtual_from_cam(deg2rad(25.0) * U(rng), deg2rad(25.0) * U(rng), R_body_cam_down());
    const Vec2 px = random_pixel(cam, rng);
    const Vec2 px_VC = to_virtual(cam, px, R_VC_C);
    ASSERT_TRUE(px_VC.allFinite());
    worst_a = std::max(worst_a, (from_virtual(cam, px_VC, R_VC_C) - px).norm());
    // Other direction, from a virtual pixel near the centre of the virtual image.
    const Vec2 q_VC = cam.ideal_pixel_from_normalized(Vec2(0.5 * U(rng), 0.4 * U(rng)));
    const Vec2 q = from_virtual(cam, q_VC, R_VC_C);
    ASSERT_TRUE(q.allFinite());
    worst_b = std::max(worst_b, (to_virtual(cam, q, R_VC_C) - q_VC).norm());
  }
  EXPECT_LT(worst_a, 1e-9);
  EXPECT_LT(worst_b, 1e-9);
}

TEST(ToVirtual, LevelCameraIsUndistortionOnly) {
  const PinholeCamera cam(wide_distorted());
  const Vec2 px(300.0, 1200.0);
  const Vec2 expected = cam.ideal_pixel_from_normalized(cam.normalized_from_pixel(px));
  EXPECT_LT((to_virtual(cam, px, Mat3::Identity()) - expected).norm(), 1e-12);
}

TEST(ToVirtual, RayBehindVirtualCameraIsNaN) {
  const PinholeCamera cam(pinhole_from_hfov(1.5, 640, 480));
  const Mat3 R = rot_x(deg2rad(120.0));
  EXPECT_TRUE(to_virtual(cam, Vec2(320.0, 240.0), R).array().isNaN().all());
  EXPECT_TRUE(from_virtual(cam, Vec2(320.0, 240.0), R).array().isNaN().all());
}

}  // namespace
}  // namespace ffibvs::camera
