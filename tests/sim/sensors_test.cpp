#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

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
