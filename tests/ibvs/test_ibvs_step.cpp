// Tests of ibvs/ibvs.hpp, one step at a time: closed-form commands for a shifted, scaled and
// rotated square (sign convention), square compensation, depth sources, adaptive gain,
// saturation, degenerate input, world_command() frames and feed-forward, validate() rules.
#include "ibvs/ibvs.hpp"

#include <gtest/gtest.h>

#include <random>

namespace ffibvs::ibvs {
namespace {

constexpr double kF = 820.0;

IbvsParams plain_params() {
  IbvsParams p;
  p.adaptive_gain = false;
  p.square_compensation = true;
  p.depth = DepthSource::MarkerGeometry;
  p.max_vxy_mps = 1e3;
  p.max_vz_mps = 1e3;
  p.max_yaw_rate_radps = 1e3;
  p.min_singular_ratio = 1e-9;
  return p;
}

LevelParams level1() {
  LevelParams l;
  l.lambda = 0.8;
  l.side_m = 2.2;
  l.desired_altitude_m = 8.0;
  return l;
}

TEST(DesiredSidePx, ClosedForm) {
  EXPECT_DOUBLE_EQ(desired_side_px(level1(), kF), kF * 2.2 / 8.0);
}

TEST(IbvsStep, ShiftedSquareCommandsHorizontalVelocityTowardThePad) {
  const LevelParams l = level1();
  const double h_d = 0.5 * desired_side_px(l, kF);
  const Vec2 delta(30.0, -20.0);  // pad right of and above the image centre
  const auto s = square_corners(delta, 2.0 * h_d, 0.0);
  const IbvsOutput out = ibvs_step(plain_params(), l, kF, kF, s, 0.0);
  ASSERT_TRUE(out.valid);
  const double Z = l.desired_altitude_m;
  EXPECT_NEAR(out.depth_m, Z, 1e-12);
  // e = delta at every point; L v = e has v = -(Z/f) delta; command = -lambda v.
  EXPECT_NEAR(out.v_VC(0), l.lambda * Z * delta.x() / kF, 1e-12);
  EXPECT_NEAR(out.v_VC(1), l.lambda * Z * delta.y() / kF, 1e-12);
  EXPECT_NEAR(out.v_VC(2), 0.0, 1e-12);
  EXPECT_NEAR(out.v_VC(3), 0.0, 1e-12);
  EXPECT_GT(out.v_VC(0), 0.0);  // move right, toward the pad
  EXPECT_LT(out.v_VC(1), 0.0);  // move toward the image top
  for (int i = 0; i < 4; ++i) EXPECT_LT((out.error_px.segment<2>(2 * i) - delta).norm(), 1e-12);
  EXPECT_NEAR(out.centre_offset_px, delta.norm(), 1e-12);
  EXPECT_NEAR(out.side_error_px, 0.0, 1e-12);
  EXPECT_FALSE(out.saturated);
}

TEST(IbvsStep, LargeSquareCommandsClimbSmallSquareDescent) {
  const LevelParams l = level1();
  const double side_d = desired_side_px(l, kF);
  for (const double ratio : {1.25, 0.8}) {
    const double side = ratio * side_d;
    const IbvsOutput out =
        ibvs_step(plain_params(), l, kF, kF, square_corners(Vec2::Zero(), side, 0.0), 0.0);
    ASSERT_TRUE(out.valid);
    const double Z = kF * l.side_m / side;  // marker-geometry depth
    EXPECT_NEAR(out.depth_m, Z, 1e-12);
    // e_i = (h - h_d) t_i, vz column = h t_i / Z  ->  L^+ e = Z (1 - h_d/h) along vz.
    EXPECT_NEAR(out.v_VC(2), -l.lambda * Z * (1.0 - side_d / side), 1e-12);
    EXPECT_NEAR(out.v_VC.head<2>().norm(), 0.0, 1e-12);
    EXPECT_NEAR(out.v_VC(3), 0.0, 1e-12);
    if (ratio > 1.0) EXPECT_LT(out.v_VC(2), 0.0);  // too close: climb (z_VC is down)
    else EXPECT_GT(out.v_VC(2), 0.0);              // too far: descend
    EXPECT_NEAR(out.side_error_px, std::abs(side - side_d), 1e-12);
  }
}

TEST(IbvsStep, RotatedSquareCommandsYawRate) {
  const LevelParams l = level1();
  const double side_d = desired_side_px(l, kF);
  const double alpha = 0.3;  // features turned x toward y (clockwise on screen)
  const IbvsOutput out =
      ibvs_step(plain_params(), l, kF, kF, square_corners(Vec2::Zero(), side_d, alpha), 0.0);
  ASSERT_TRUE(out.valid);
  const double Z = l.desired_altitude_m;
  // e_i = (1 - cos a) s_i + sin a J s_i with J s = (-y, x); the wz column is -J s, the vz
  // column s / Z: L^+ e = (0, 0, Z (1 - cos a), -sin a).
  EXPECT_NEAR(out.v_VC(3), l.lambda * std::sin(alpha), 1e-12);
  EXPECT_NEAR(out.v_VC(2), -l.lambda * Z * (1.0 - std::cos(alpha)), 1e-12);
  EXPECT_NEAR(out.v_VC.head<2>().norm(), 0.0, 1e-12);
}

TEST(IbvsStep, SquareCompensationRemovesNonSquareDeformation) {
  const LevelParams l = level1();
  const auto square = square_corners(Vec2(40.0, -25.0), 1.1 * desired_side_px(l, kF), 0.1);
  // Keystone deformation with zero mean and orthogonal to every similarity of the template:
  // top corners pulled in, bottom corners pushed out (what a pitched pad looks like).
  std::array<Vec2, 4> keystone = square;
  const double d = 6.0;
  keystone[0] += Vec2(d, 0.0);
  keystone[1] += Vec2(-d, 0.0);
  keystone[2] += Vec2(d, 0.0);
  keystone[3] += Vec2(-d, 0.0);
  IbvsParams p = plain_params();
  p.depth = DepthSource::Altitude;  // same depth for both
  const IbvsOutput ref = ibvs_step(p, l, kF, kF, square, 9.0);
  const IbvsOutput comp = ibvs_step(p, l, kF, kF, keystone, 9.0);
  EXPECT_LT((comp.v_VC - ref.v_VC).norm(), 1e-12);
  p.square_compensation = false;
  const IbvsOutput raw = ibvs_step(p, l, kF, kF, keystone, 9.0);
  EXPECT_GT((raw.v_VC - ref.v_VC).norm(), 1e-3);
  // Without compensation the error is taken from the raw features.
  EXPECT_NEAR(raw.error_px(0) - comp.error_px(0), d, 1e-12);
}

TEST(IbvsStep, DepthSources) {
  const LevelParams l = level1();
  const double side = 150.0;
  const auto s = square_corners(Vec2(-60.0, 35.0), side, -0.2);
  IbvsParams p = plain_params();
  const IbvsOutput geo = ibvs_step(p, l, kF, kF, s, 123.0);  // altitude ignored
  EXPECT_NEAR(geo.depth_m, kF * l.side_m / side, 1e-12);
  p.depth = DepthSource::Altitude;
  const IbvsOutput alt_same = ibvs_step(p, l, kF, kF, s, geo.depth_m);
  EXPECT_LT((alt_same.v_VC - geo.v_VC).norm(), 1e-12);
  const IbvsOutput alt_other = ibvs_step(p, l, kF, kF, s, 2.0 * geo.depth_m);
  EXPECT_EQ(alt_other.depth_m, 2.0 * geo.depth_m);
  EXPECT_GT((alt_other.v_VC - geo.v_VC).norm(), 1e-3);
}

TEST(IbvsStep, AdaptiveGainScalesOnlyVz) {
  const LevelParams l = level1();
  const auto s = square_corners(Vec2(200.0, -150.0), 0.9 * desired_side_px(l, kF), 0.15);
  IbvsParams p = plain_params();
  const IbvsOutput off = ibvs_step(p, l, kF, kF, s, 0.0);
  p.adaptive_gain = true;
  p.k_per_px = 0.01;
  p.c0_px = 100.0;
  const IbvsOutput on = ibvs_step(p, l, kF, kF, s, 0.0);
  const double c = 250.0;  // |(200, -150)|
  EXPECT_NEAR(on.centre_offset_px, c, 1e-12);
  EXPECT_NEAR(on.ad_z, 1.0 / (1.0 + std::exp(0.01 * (c - 100.0))), 1e-15);
  EXPECT_EQ(off.ad_z, 1.0);
  EXPECT_NEAR(on.v_VC(2), on.ad_z * off.v_VC(2), 1e-12);
  EXPECT_NEAR(on.v_VC(0), off.v_VC(0), 1e-12);
  EXPECT_NEAR(on.v_VC(1), off.v_VC(1), 1e-12);
  EXPECT_NEAR(on.v_VC(3), off.v_VC(3), 1e-12);
  EXPECT_GT(std::abs(off.v_VC(2)), 1e-3);
}

TEST(IbvsStep, SaturationKeepsHorizontalDirection) {
  const LevelParams l = level1();
  const auto s = square_corners(Vec2(600.0, -450.0), 2.0 * desired_side_px(l, kF), 1.0);
  IbvsParams p = plain_params();
  const IbvsOutput free = ibvs_step(p, l, kF, kF, s, 0.0);
  ASSERT_FALSE(free.saturated);
  p.max_vxy_mps = 0.25 * free.v_VC.head<2>().norm();
  p.max_vz_mps = 0.5 * std::abs(free.v_VC(2));
  p.max_yaw_rate_radps = 0.5 * std::abs(free.v_VC(3));
  const IbvsOutput sat = ibvs_step(p, l, kF, kF, s, 0.0);
  EXPECT_TRUE(sat.saturated);
  EXPECT_NEAR(sat.v_VC.head<2>().norm(), p.max_vxy_mps, 1e-12);
  EXPECT_NEAR(sat.v_VC.head<2>().normalized().dot(free.v_VC.head<2>().normalized()), 1.0, 1e-12);
  EXPECT_NEAR(sat.v_VC(2), std::copysign(p.max_vz_mps, free.v_VC(2)), 1e-15);
  EXPECT_NEAR(sat.v_VC(3), std::copysign(p.max_yaw_rate_radps, free.v_VC(3)), 1e-15);
  // One axis at a time also sets the flag.
  IbvsParams q = plain_params();
  q.max_yaw_rate_radps = p.max_yaw_rate_radps;
  const IbvsOutput yaw_only = ibvs_step(q, l, kF, kF, s, 0.0);
  EXPECT_TRUE(yaw_only.saturated);
  EXPECT_NEAR(yaw_only.v_VC.head<3>().norm(), free.v_VC.head<3>().norm(), 1e-12);
}

TEST(IbvsStep, ConditionNumberIsThatOfTheStackedMatrix) {
  const LevelParams l = level1();
  const auto s = square_corners(Vec2(80.0, 20.0), 180.0, 0.4);
  const IbvsOutput out = ibvs_step(plain_params(), l, kF, kF, s, 0.0);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(stack_4dof(s, out.depth_m, kF, kF)));
  const auto sv = svd.singularValues();
  EXPECT_NEAR(out.condition_number, sv(0) / sv(3), 1e-9 * out.condition_number);
}

TEST(IbvsStep, NonSquarePixelsUseIsotropicCoordinates) {
  // A level camera with fx != fy above a level pad sees a rectangle in pixels; the step must
  // treat it as the exact square it is: a pure image shift gives no vz and no wz.
  const double fx = 800.0, fy = 760.0, Z = 8.0, side_m = 2.2;
  LevelParams l = level1();
  l.desired_altitude_m = Z;
  const Vec2 offset_m(0.7, -0.4);  // pad centre offset in the camera frame [m]
  std::array<Vec2, 4> s;
  for (int i = 0; i < 4; ++i) {
    const double X = offset_m.x() + 0.5 * side_m * kSquareTemplate[i][0];
    const double Y = offset_m.y() + 0.5 * side_m * kSquareTemplate[i][1];
    s[i] = Vec2(fx * X / Z, fy * Y / Z);
  }
  const IbvsOutput out = ibvs_step(plain_params(), l, fx, fy, s, 0.0);
  ASSERT_TRUE(out.valid);
  EXPECT_NEAR(out.depth_m, Z, 1e-12);
  EXPECT_NEAR(out.side_px, fx * side_m / Z, 1e-12);
  EXPECT_NEAR(out.side_error_px, 0.0, 1e-12);
  EXPECT_NEAR(out.v_VC(0), l.lambda * offset_m.x(), 1e-12);  // moves by lambda * offset
  EXPECT_NEAR(out.v_VC(1), l.lambda * offset_m.y(), 1e-12);
  EXPECT_NEAR(out.v_VC(2), 0.0, 1e-12);
  EXPECT_NEAR(out.v_VC(3), 0.0, 1e-12);
}

TEST(IbvsStep, DegenerateInputGivesInvalidZeroCommand) {
  const LevelParams l = level1();
  IbvsParams p = plain_params();
  std::array<Vec2, 4> same;
  same.fill(Vec2(10.0, 10.0));  // side 0 -> infinite marker depth
  IbvsOutput out = ibvs_step(p, l, kF, kF, same, 0.0);
  EXPECT_FALSE(out.valid);
  EXPECT_EQ(out.v_VC, Vec4::Zero());
  auto nan_pts = square_corners(Vec2::Zero(), 100.0, 0.0);
  nan_pts[2].x() = std::nan("");
  out = ibvs_step(p, l, kF, kF, nan_pts, 0.0);
  EXPECT_FALSE(out.valid);
  EXPECT_EQ(out.v_VC, Vec4::Zero());
  p.depth = DepthSource::Altitude;
  const auto good = square_corners(Vec2::Zero(), 100.0, 0.0);
  EXPECT_FALSE(ibvs_step(p, l, kF, kF, good, 0.0).valid);
  EXPECT_FALSE(ibvs_step(p, l, kF, kF, good, -3.0).valid);
  EXPECT_TRUE(ibvs_step(p, l, kF, kF, good, 3.0).valid);
}

TEST(IbvsStep, CollinearOrDuplicatedFeaturesAreRejectedByTheResidualGate) {
  // Four features on a line (or a duplicated pair) "fit" a square whose rms residual is of the
  // order of its side: the fit must not be trusted, whatever the depth source says.
  IbvsParams p = plain_params();
  p.depth = DepthSource::Altitude;
  const LevelParams l = level1();
  const std::array<Vec2, 4> line{Vec2(-150, 0), Vec2(-50, 0), Vec2(50, 0), Vec2(150, 0)};
  const SquareFit f = fit_square(line);
  EXPECT_GT(f.rms_residual_px, p.max_fit_residual_ratio * f.side_px);
  EXPECT_FALSE(square_fit_plausible(f, p.max_fit_residual_ratio));
  IbvsOutput out = ibvs_step(p, l, kF, kF, line, 5.0);
  EXPECT_FALSE(out.valid);
  EXPECT_EQ(out.v_VC, Vec4::Zero());
  std::array<Vec2, 4> dup = square_corners(Vec2(20, -10), 120.0, 0.3);
  dup[3] = dup[1];  // a corner reported twice
  out = ibvs_step(p, l, kF, kF, dup, 5.0);
  EXPECT_FALSE(out.valid);
  // A noisy but real square passes (0.5 px noise on a 60 px square: ratio ~0.01).
  std::array<Vec2, 4> noisy = square_corners(Vec2(5, 5), 60.0, -0.2);
  const double e[4][2] = {{0.5, -0.4}, {-0.3, 0.6}, {0.4, 0.2}, {-0.6, -0.5}};
  for (int i = 0; i < 4; ++i) noisy[i] += Vec2(e[i][0], e[i][1]);
  EXPECT_TRUE(ibvs_step(p, l, kF, kF, noisy, 5.0).valid);
}

TEST(FitSquareIsotropic, SquareThroughAnAnisotropicPixelGridIsFitAsASquare) {
  // fy = 1.02 fx: a square's image is 2 % taller than wide; in isotropic pixels it is a square
  // of side fx s / Z exactly, with zero residual.
  const double fx = 800.0, fy = 816.0, Z = 7.0, side_m = 2.2;
  std::array<Vec2, 4> s;
  for (int i = 0; i < 4; ++i)
    s[i] = Vec2(fx * 0.5 * side_m * kSquareTemplate[i][0] / Z, fy * 0.5 * side_m * kSquareTemplate[i][1] / Z);
  const SquareFit raw = fit_square(s), iso = fit_square_isotropic(s, fx, fy);
  EXPECT_NEAR(iso.side_px, fx * side_m / Z, 1e-9);
  EXPECT_NEAR(iso.rms_residual_px, 0.0, 1e-9);
  EXPECT_GT(std::abs(raw.side_px - fx * side_m / Z), 2.0);  // the defect this fixes: ~2.5 px
}

TEST(WorldCommand, DownCameraAxes) {
  const Mat3 R_B_C = R_body_cam_down();
  const Vec2 none = Vec2::Zero();
  // Yaw 0: image right = east, image down = south (top toward the nose), z_VC = down.
  EXPECT_LT((world_command(Vec4(1, 0, 0, 0), 0.0, R_B_C, none) - Vec4(0, 1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((world_command(Vec4(0, 1, 0, 0), 0.0, R_B_C, none) - Vec4(-1, 0, 0, 0)).norm(), 1e-15);
  EXPECT_LT((world_command(Vec4(0, 0, 1, 0), 0.0, R_B_C, none) - Vec4(0, 0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((world_command(Vec4(0, 0, 0, 0.3), 0.0, R_B_C, none) - Vec4(0, 0, 0, 0.3)).norm(),
            1e-15);
  // Heading east (yaw +90 deg): image right = south, image down = west.
  const double yaw = kPi / 2.0;
  EXPECT_LT((world_command(Vec4(1, 0, 0, 0), yaw, R_B_C, none) - Vec4(-1, 0, 0, 0)).norm(), 1e-15);
  EXPECT_LT((world_command(Vec4(0, 1, 0, 0), yaw, R_B_C, none) - Vec4(0, -1, 0, 0)).norm(), 1e-15);
}

TEST(WorldCommand, FeedForwardAddsShipHorizontalVelocity) {
  const Vec4 v_VC(0.2, -0.4, 0.3, -0.1);
  const Vec2 v_ship(5.14, -0.7);
  const Vec4 a = world_command(v_VC, 0.8, R_body_cam_down(), Vec2::Zero());
  const Vec4 b = world_command(v_VC, 0.8, R_body_cam_down(), v_ship);
  EXPECT_LT((b - a - Vec4(v_ship.x(), v_ship.y(), 0.0, 0.0)).norm(), 1e-15);
}

TEST(WorldCommand, GeneralMounting) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    const Mat3 R_B_C = rotation_from_euler(Euler{kPi * U(rng), 0.5 * kPi * U(rng), kPi * U(rng)});
    const double yaw = kPi * U(rng);
    const Vec4 v_VC(U(rng), U(rng), U(rng), U(rng));
    const Vec2 ff(U(rng), U(rng));
    const Vec4 w = world_command(v_VC, yaw, R_B_C, ff);
    const Vec3 expected = rot_z(yaw) * R_B_C * v_VC.head<3>() + Vec3(ff.x(), ff.y(), 0.0);
    ASSERT_LT((w.head<3>() - expected).norm(), 1e-14);
    // Yaw rate = down component of the commanded angular velocity wz z_VC.
    const Vec3 omega_W = rot_z(yaw) * R_B_C * Vec3(0.0, 0.0, v_VC(3));
    ASSERT_NEAR(w(3), omega_W.z(), 1e-14);
  }
  // Camera mounted upside down (optical axis up): a positive wz is a negative yaw rate.
  const Mat3 R_up = R_body_cam_down() * rot_x(kPi);
  EXPECT_NEAR(world_command(Vec4(0, 0, 0, 0.4), 0.3, R_up, Vec2::Zero())(3), -0.4, 1e-15);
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

TEST(LevelParams, ValidateRules) {
  EXPECT_NO_THROW(level1().validate("ibvs.level1"));
  EXPECT_NO_THROW(LevelParams{}.validate("ibvs.level1"));
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  auto bad = [](auto mutate, const std::string& key) {
    LevelParams l = level1();
    mutate(l);
    expect_key([&] { l.validate("ibvs.level1"); }, key);
  };
  bad([](LevelParams& l) { l.lambda = 0.0; }, "ibvs.level1.lambda");
  bad([&](LevelParams& l) { l.lambda = nan; }, "ibvs.level1.lambda");
  bad([](LevelParams& l) { l.side_m = -2.2; }, "ibvs.level1.side_m");
  bad([&](LevelParams& l) { l.side_m = inf; }, "ibvs.level1.side_m");
  bad([](LevelParams& l) { l.desired_altitude_m = 0.0; }, "ibvs.level1.desired_altitude_m");
}

TEST(IbvsParams, ValidateRules) {
  EXPECT_NO_THROW(IbvsParams{}.validate("ibvs"));
  EXPECT_NO_THROW(plain_params().validate("ibvs"));
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  auto bad = [](auto mutate, const std::string& key) {
    IbvsParams p;
    mutate(p);
    expect_key([&] { p.validate("ibvs"); }, key);
  };
  bad([](IbvsParams& p) { p.k_per_px = -0.01; }, "ibvs.k_per_px");
  bad([&](IbvsParams& p) { p.k_per_px = inf; }, "ibvs.k_per_px");
  bad([&](IbvsParams& p) { p.c0_px = nan; }, "ibvs.c0_px");
  bad([&](IbvsParams& p) { p.c0_px = -inf; }, "ibvs.c0_px");
  bad([](IbvsParams& p) { p.max_vxy_mps = 0.0; }, "ibvs.max_vxy_mps");
  bad([](IbvsParams& p) { p.max_vz_mps = -1.0; }, "ibvs.max_vz_mps");
  bad([&](IbvsParams& p) { p.max_yaw_rate_radps = nan; }, "ibvs.max_yaw_rate_radps");
  bad([](IbvsParams& p) { p.min_singular_ratio = 0.0; }, "ibvs.min_singular_ratio");
  bad([](IbvsParams& p) { p.min_singular_ratio = 1.0; }, "ibvs.min_singular_ratio");
  bad([](IbvsParams& p) { p.max_fit_residual_ratio = 0.0; }, "ibvs.max_fit_residual_ratio");
  bad([](IbvsParams& p) { p.max_fit_residual_ratio = 1.5; }, "ibvs.max_fit_residual_ratio");
  bad([&](IbvsParams& p) { p.max_fit_residual_ratio = nan; }, "ibvs.max_fit_residual_ratio");
  IbvsParams ok;
  ok.k_per_px = 0.0;  // constant ad_z = 0.5 is allowed
  ok.c0_px = -50.0;
  EXPECT_NO_THROW(ok.validate("ibvs"));
}

}  // namespace
}  // namespace ffibvs::ibvs
