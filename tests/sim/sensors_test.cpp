#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "sim/sensors.hpp"

using namespace ffibvs;
using namespace ffibvs::sim;

TEST(GaussMarkov3, StationaryStdAndCorrelationTimeMatchTheModel) {
  GpsErrorParams p;  // Beard & McLain defaults, driving noise given at Ts_ref = 1 s
  p.k_per_s = 1.0 / 50.0;  // shorter correlation time so a long run holds many correlation times
  const double ts = 0.2;   // a rate other than the reference one: the rescaling must hold
  std::mt19937_64 rng(11);
  GaussMarkov3 gm(p, ts, rng);
  const int n = 2'000'000;
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = gm.next(rng).x();
  double m = 0, v = 0;
  for (double e : x) m += e;
  m /= n;
  for (double e : x) v += (e - m) * (e - m);
  v /= n;
  EXPECT_NEAR(std::sqrt(v), p.stationary_sigma_ne_m(), 0.10 * p.stationary_sigma_ne_m());
  // Correlation time: lag at which the autocorrelation falls to 1/e.
  const int max_lag = static_cast<int>(3.0 / p.k_per_s / ts);
  double tau = 0;
  for (int lag = 1; lag < max_lag; ++lag) {
    double c = 0;
    for (int i = 0; i + lag < n; i += 7) c += (x[static_cast<std::size_t>(i)] - m) * (x[static_cast<std::size_t>(i + lag)] - m);
    c /= (n - lag) / 7.0 * v;
    if (c < std::exp(-1.0)) {
      tau = lag * ts;
      break;
    }
  }
  EXPECT_NEAR(tau, 1.0 / p.k_per_s, 0.10 / p.k_per_s);
}

TEST(GpsErrorParams, StationarySigmaOfTheBeardMcLainDefaults) {
  // sigma_ss = sigma_eta / sqrt(1 - exp(-2 k Ts)) with k = 1/1100, Ts = 1: 0.21 / 0.042622 = 4.93 m.
  const GpsErrorParams p;
  EXPECT_NEAR(p.stationary_sigma_ne_m(), 0.21 / std::sqrt(1.0 - std::exp(-2.0 / 1100.0)), 1e-12);
  EXPECT_NEAR(p.stationary_sigma_ne_m(), 4.927, 0.01);
}

TEST(FeatureCamera, SeesThePadFromAboveInTemplateOrder) {
  const auto cam = camera::pinhole_from_hfov(1.79, 2048, 1536);
  const FeatureCamera fc(cam, R_body_cam_down(), Vec3::Zero(), FeatureCameraParams{10, 0, 0.0, 15, 0});
  const pad::PadLayout pad = pad::PadLayout::paper_default();
  DeckState d;
  d.p_W_pad_m = Vec3(10, 5, 0);
  std::mt19937_64 rng(1);
  pad::CameraFrame f;
  ASSERT_TRUE(fc.capture(0.0, pad, d, Vec3(10, 5, -6), Mat3::Identity(), rng, f));
  EXPECT_EQ(f.count, 9);
  const auto feats = pad::extract_features(pad, f);
  for (const auto& lf : feats) {
    ASSERT_TRUE(lf.complete);
    // Template order: TL, TR, BR, BL in the image.
    EXPECT_LT(lf.points_px[0].x(), lf.points_px[1].x());
    EXPECT_LT(lf.points_px[1].y(), lf.points_px[2].y());
    EXPECT_GT(lf.points_px[2].x(), lf.points_px[3].x());
    EXPECT_GT(lf.points_px[3].y(), lf.points_px[0].y());
  }
  // Level-1 square side: 2.2 m at 6 m depth -> fx * 2.2 / 6 px.
  EXPECT_NEAR((feats[0].points_px[1] - feats[0].points_px[0]).norm(), cam.fx_px * 2.2 / 6.0, 1e-6);
  // From 20 m up the 0.2 m tags are 8 px (< 15 px) and vanish; the 0.5 m level-1 tags (20 px) stay.
  ASSERT_TRUE(fc.capture(0.0, pad, d, Vec3(10, 5, -20), Mat3::Identity(), rng, f));
  EXPECT_EQ(f.count, 4);
}

namespace {

DeckState deck_at(const Vec3& p, double yaw) {
  DeckState d;
  d.p_W_pad_m = p;
  d.v_W_pad_mps = Vec3(5.14, 0.0, 0.2);
  d.attitude_rad = Euler{0.05, -0.02, yaw};
  d.R_W_D = rotation_from_euler(d.attitude_rad);
  return d;
}

template <class F>
std::string key_of(F&& make) {
  try {
    make();
  } catch (const InvalidParameter& e) {
    return e.key();
  }
  return "(no throw)";
}

}  // namespace

// The two receivers' position errors are sqrt(f) common + sqrt(1 - f) own: over independent
// runs (each error starts stationary) the variance of one error is f s_u^2 + (1 - f) s_own^2
// (common part with the UAV receiver's parameters) and that of their difference
// (1 - f) (s_ship^2 + s_uav^2). Monte Carlo over 4000 seeds: the relative standard error of a
// variance is sqrt(2 / n) = 2.2 %, the bounds are 4 of them.
TEST(ShipNavSensor, CommonModeMixHasTheStatedVariances) {
  GpsErrorParams ship, uav;
  ship.sigma_ne_m = 0.30;  // differs from the UAV receiver's 0.21
  const double f = 0.8;
  const int n = 4000;
  double var_ship = 0, var_uav = 0, var_diff = 0;
  const Vec3 p_true(100.0, -20.0, -3.0);
  for (int i = 0; i < n; ++i) {
    const auto seed = static_cast<std::uint64_t>(i);
    CommonGpsError common(uav, 1000 + seed);
    ShipNavSensor s(ship, 0.0, f, 2000 + seed);
    UavNavSensor u(uav, 0.0, f, 3000 + seed);
    const double es = s.sample(0.25, deck_at(p_true, 0.0), common).p_W_m.x() - p_true.x();
    const double eu = u.sample(0.25, p_true, Vec3::Zero(), Euler{}, common).p_W_m.x() - p_true.x();
    var_ship += es * es / n;
    var_uav += eu * eu / n;
    var_diff += (es - eu) * (es - eu) / n;
  }
  const double s2_ship = std::pow(ship.stationary_sigma_ne_m(), 2), s2_uav = std::pow(uav.stationary_sigma_ne_m(), 2);
  const double tol = 4.0 * std::sqrt(2.0 / n);
  EXPECT_NEAR(var_ship / (f * s2_uav + (1 - f) * s2_ship), 1.0, tol);
  EXPECT_NEAR(var_uav / s2_uav, 1.0, tol);
  EXPECT_NEAR(var_diff / ((1 - f) * (s2_ship + s2_uav)), 1.0, tol);
}

TEST(ShipNavSensor, FullyCommonErrorIsTheSameForBothReceivers) {
  GpsErrorParams p;
  CommonGpsError common(p, 7);
  ShipNavSensor s(p, 0.0, 1.0, 8);
  UavNavSensor u(p, 0.0, 1.0, 9);
  const Vec3 p_true(3.0, 4.0, -5.0);
  for (double t : {0.0, 0.05, 0.1, 2.37, 10.0}) {
    const stack::ShipNavSample a = s.sample(t, deck_at(p_true, 0.0), common);
    const stack::UavNavSample b = u.sample(t, p_true, Vec3::Zero(), Euler{}, common);
    EXPECT_EQ(a.p_W_m, b.p_W_m) << t;
    EXPECT_GT((a.p_W_m - p_true).norm(), 0.1) << t;  // there is an error, and it is shared
    EXPECT_EQ(a.t_s, t);
  }
}

TEST(ShipNavSensor, VelocityAndHeadingErrorsAreWhiteWithTheirStds) {
  GpsErrorParams p;
  p.sigma_vel_mps = 0.07;
  CommonGpsError common(p, 1);
  ShipNavSensor s(p, 0.004, 0.5, 2);
  const DeckState d = deck_at(Vec3(1, 2, 3), kPi - 0.001);  // the noise wraps the heading
  const int n = 20000;
  double vv = 0, hh = 0, lag1 = 0, prev = 0;
  bool wrapped = false;
  for (int i = 0; i < n; ++i) {
    const stack::ShipNavSample m = s.sample(0.1 * i, d, common);
    const double dv = m.v_W_mps.y() - d.v_W_pad_mps.y();
    const double dh = wrap_pi(m.heading_rad - d.attitude_rad.yaw);
    EXPECT_LE(std::abs(m.heading_rad), kPi);
    wrapped |= m.heading_rad < 0.0;
    vv += dv * dv / n;
    hh += dh * dh / n;
    lag1 += dh * prev / n;
    prev = dh;
  }
  const double tol = 4.0 * std::sqrt(2.0 / n);
  EXPECT_NEAR(std::sqrt(vv) / 0.07, 1.0, tol);
  EXPECT_NEAR(std::sqrt(hh) / 0.004, 1.0, tol);
  EXPECT_NEAR(lag1 / hh, 0.0, 4.0 / std::sqrt(n));  // white
  EXPECT_TRUE(wrapped);
}

TEST(UavNavSensor, AttitudeErrorsHaveTheirStdAndYawIsWrapped) {
  GpsErrorParams p;
  CommonGpsError common(p, 1);
  UavNavSensor u(p, 0.01, 0.95, 3);
  const Euler a{0.1, -0.2, -kPi + 0.002};
  const int n = 20000;
  double rr = 0, yy = 0;
  for (int i = 0; i < n; ++i) {
    const stack::UavNavSample m = u.sample(0.1 * i, Vec3::Zero(), Vec3::Zero(), a, common);
    EXPECT_LE(std::abs(m.attitude_rad.yaw), kPi);
    rr += std::pow(m.attitude_rad.roll - a.roll, 2) / n;
    yy += std::pow(wrap_pi(m.attitude_rad.yaw - a.yaw), 2) / n;
  }
  const double tol = 4.0 * std::sqrt(2.0 / n);
  EXPECT_NEAR(std::sqrt(rr) / 0.01, 1.0, tol);
  EXPECT_NEAR(std::sqrt(yy) / 0.01, 1.0, tol);
}

// The order of the three draws of a vector is fixed (z, y, x: GCC's former evaluation order of
// Vec3(n(), n(), n())), so the simulator's output does not depend on the compiler.
TEST(GpsReceiver, ThreeDrawsAreSequencedZYX) {
  GpsErrorParams p;
  GpsReceiver a(p, 0.5, 42), b(p, 0.5, 42);
  const double z = a.standard_normal(), y = a.standard_normal(), x = a.standard_normal();
  EXPECT_EQ(b.standard_normal3(), Vec3(x, y, z));
}

TEST(GpsReceiver, ConstructorsNameTheBadKey) {
  GpsErrorParams p;
  GpsErrorParams bad = p;
  bad.rate_hz = 0.0;
  EXPECT_EQ(key_of([&] { GpsReceiver(bad, 0.5, 1); }), "sensors.gps.rate_hz");
  EXPECT_EQ(key_of([&] { GpsReceiver(p, 1.5, 1); }), "sensors.gps_common_mode_fraction");
  EXPECT_EQ(key_of([&] { GpsReceiver(p, -0.1, 1); }), "sensors.gps_common_mode_fraction");
  EXPECT_EQ(key_of([&] { ShipNavSensor(p, -0.1, 0.5, 1); }), "sensors.ship_nav.heading_noise_rad");
  EXPECT_EQ(key_of([&] { UavNavSensor(p, -0.1, 0.5, 1); }), "sensors.uav_nav.attitude_noise_rad");
  EXPECT_EQ(key_of([&] { UavNavSensor(bad, 0.1, 0.5, 1); }), "sensors.gps.rate_hz");
}

// Pixel noise per corner is drawn y, then x (GCC's former evaluation order of Vec2(n(), n()),
// now sequenced), so the camera's output does not depend on the compiler either.
TEST(FeatureCamera, PixelNoiseDrawsYThenXPerCorner) {
  const auto cam = camera::pinhole_from_hfov(1.79, 2048, 1536);
  const FeatureCamera exact(cam, R_body_cam_down(), Vec3::Zero(), FeatureCameraParams{10, 0, 0.0, 15, 0});
  const FeatureCamera noisy(cam, R_body_cam_down(), Vec3::Zero(), FeatureCameraParams{10, 0, 1.0, 15, 0});
  const pad::PadLayout pad = pad::PadLayout::paper_default();
  DeckState d;
  pad::CameraFrame a, b;
  std::mt19937_64 rng_a(5), rng_b(5), rng_ref(5);
  ASSERT_TRUE(exact.capture(0.0, pad, d, Vec3(0, 0, -6), Mat3::Identity(), rng_a, a));
  ASSERT_TRUE(noisy.capture(0.0, pad, d, Vec3(0, 0, -6), Mat3::Identity(), rng_b, b));
  ASSERT_GT(a.count, 0);
  std::normal_distribution<double> n(0.0, 1.0);
  const double first = n(rng_ref), second = n(rng_ref);
  EXPECT_LT((b.detections[0].corners_px[0] - a.detections[0].corners_px[0] - Vec2(second, first)).norm(), 1e-9);
  EXPECT_GT(std::abs(first - second), 1e-3);  // the order is visible
}

TEST(DeckInsSensor, BiasAndNoiseHaveTheirStatisticsAndNoOtherColumnMoves) {
  // Over many independent sensors the error's variance is bias^2 + noise^2; the lag-1 correlation
  // of the error at 10 Hz is bias^2 phi / (bias^2 + noise^2).
  DeckInsParams p;
  const double dt = 0.1, phi = std::exp(-dt / p.bias_tau_s);
  double s2 = 0.0, c1 = 0.0;
  const int sensors = 2000, steps = 50;
  for (int i = 0; i < sensors; ++i) {
    DeckInsSensor ins(p, dt, 1000 + i);
    double prev = 0.0;
    for (int k = 0; k < steps; ++k) {
      const double e = ins.sample(Euler{0.1, -0.05, 0.0}).first - 0.1;
      s2 += e * e;
      if (k > 0) c1 += e * prev;
      prev = e;
    }
  }
  const double var = p.bias_sigma_rad * p.bias_sigma_rad + p.noise_rad * p.noise_rad;
  EXPECT_NEAR(s2 / (sensors * steps), var, 0.05 * var);
  EXPECT_NEAR(c1 / (sensors * (steps - 1)), p.bias_sigma_rad * p.bias_sigma_rad * phi, 0.05 * var);
  // The INS draws from its own stream: the GPS part of a ship sample is the same with or without it.
  GpsErrorParams g;
  DeckState d;
  d.attitude_rad = Euler{0.1, 0.02, 0.3};
  ShipNavSensor with(g, 0.002, 0.95, 7, p, 8), without(g, 0.002, 0.95, 7);
  CommonGpsError c_a(g, 9), c_b(g, 9);
  for (int k = 0; k < 20; ++k) {
    const auto a = with.sample(0.1 * k, d, c_a), b = without.sample(0.1 * k, d, c_b);
    ASSERT_EQ(a.p_W_m, b.p_W_m);
    ASSERT_EQ(a.v_W_mps, b.v_W_mps);
    ASSERT_EQ(a.heading_rad, b.heading_rad);
    EXPECT_TRUE(std::isfinite(a.roll_rad) && std::isfinite(a.pitch_rad));
    EXPECT_TRUE(std::isnan(b.roll_rad) && std::isnan(b.pitch_rad));
  }
  DeckInsParams bad;
  bad.bias_tau_s = 0.0;
  try {
    bad.validate("world.ship_nav.ins");
    ADD_FAILURE();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "world.ship_nav.ins.bias_tau_s");
  }
}
