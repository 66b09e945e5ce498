// Tests of lib/tune/estimator_fit: the likelihood and velocity-error noise fits on data drawn
// from the filter's own model with known noise.
#include "tune/estimator_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace ffibvs::tune {
namespace {

// The truth: the constant-crackle model with q = 1 m^2/s^11, GPS sigma 0.2 m / 0.05 m/s, 10 Hz,
// no pseudo-measurement (it is not part of the data-generating model).
estimation::SourceParams truth() {
  estimation::SourceParams p;
  p.q_psd = 1.0;
  p.r_pos_m2 = 0.04;
  p.r_vel_m2s2 = 0.0025;
  p.r_pseudo = INFINITY;
  p.init_vel_var = 0.01;
  return p;
}

std::vector<NoiseSeries> data(NoiseSource src, int series, int steps, std::uint64_t seed) {
  std::vector<NoiseSeries> d;
  for (int i = 0; i < series; ++i)
    d.push_back(synthesize_series(src, truth(), 0.1, steps, seed + static_cast<std::uint64_t>(i)));
  return d;
}

estimation::SourceParams wrong_start() {
  estimation::SourceParams p = truth();
  p.q_psd = 20.0;   // 20x too large
  p.r_pos_m2 = 0.2;  // 5x
  p.r_vel_m2s2 = 0.0004;  // 1/6
  return p;
}

TEST(SynthesizeSeries, IsDeterministicAndHasTheStatedNoise) {
  const NoiseSeries a = synthesize_series(NoiseSource::Gps, truth(), 0.1, 2000, 7);
  const NoiseSeries b = synthesize_series(NoiseSource::Gps, truth(), 0.1, 2000, 7);
  ASSERT_EQ(a.steps.size(), 2000u);
  double s2 = 0.0;
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    EXPECT_EQ(a.steps[k].p_NE_m, b.steps[k].p_NE_m);
    const Vec2 e = a.steps[k].v_NE_mps - a.steps[k].v_true_NE_mps;
    s2 += e.squaredNorm();
  }
  // Velocity measurement noise: variance 0.0025 per axis; 4000 samples -> +-2.2 % (1 sigma).
  EXPECT_NEAR(s2 / 4000.0, 0.0025, 0.0025 * 0.1);
}

TEST(NegativeLogLikelihood, IsLowestNearTheTruth) {
  const auto d = data(NoiseSource::Gps, 1, 3000, 11);
  const double at_truth = negative_log_likelihood(d[0], truth());
  for (double f : {0.25, 4.0}) {
    estimation::SourceParams p = truth();
    p.q_psd *= f;
    EXPECT_GT(negative_log_likelihood(d[0], p), at_truth) << "q x " << f;
    p = truth();
    p.r_pos_m2 *= f;
    EXPECT_GT(negative_log_likelihood(d[0], p), at_truth) << "r_pos x " << f;
  }
}

// Recovery of the spectral density within 20 %. Tolerance: the test below measures the scatter
// of the ML estimate of q over 6 seeds of this exact set-up (4 GPS series x 3000 steps at
// 10 Hz) and requires it under 8 % (1 sigma; measured 3.8 %, mean 0.99 of the truth), so 20 %
// is > 2.5 sigma even at the limit and ~5 sigma as measured, while a fit
// that mis-weights the innovations (a wrong S, a wrong Q(dt)) misses by far more; r_pos_m2 and
// r_vel_m2s2 are pinned much more tightly by 24000 measurements: 10 %.
TEST(FitSourceNoise, LikelihoodRecoversTheKnownNoise) {
  const auto d = data(NoiseSource::Gps, 4, 3000, 101);
  NoiseFitOptions o;
  o.objective = NoiseObjective::Likelihood;
  o.fit = {"q_psd", "r_pos_m2", "r_vel_m2s2"};
  const NoiseFitResult r = fit_source_noise(d, wrong_start(), o);
  ASSERT_TRUE(r.usable) << r.full_report;
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_NEAR(r.fitted.q_psd / truth().q_psd, 1.0, 0.20) << r.brief_report;
  EXPECT_NEAR(r.fitted.r_pos_m2 / truth().r_pos_m2, 1.0, 0.10);
  EXPECT_NEAR(r.fitted.r_vel_m2s2 / truth().r_vel_m2s2, 1.0, 0.10);
  EXPECT_FALSE(r.trace.empty());
}

// The estimator of q is (nearly) unbiased and its scatter over seeds is what the 20 % tolerance
// above assumes.
TEST(FitSourceNoise, LikelihoodScatterOverSeedsIsSmall) {
  NoiseFitOptions o;
  o.fit = {"q_psd", "r_pos_m2", "r_vel_m2s2"};
  std::vector<double> q;
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    q.push_back(fit_source_noise(data(NoiseSource::Gps, 4, 3000, 1000 * seed), wrong_start(), o).fitted.q_psd);
  double m = 0.0, v = 0.0;
  for (double x : q) m += x / q.size();
  for (double x : q) v += (x - m) * (x - m) / (q.size() - 1);
  std::cout << "q estimates / truth: mean " << m << ", std " << std::sqrt(v) << "\n";
  EXPECT_NEAR(m, truth().q_psd, 0.08);
  EXPECT_LT(std::sqrt(v), 0.08);
}

TEST(FitSourceNoise, LikelihoodRecoversCameraNoise) {
  const auto d = data(NoiseSource::Camera, 4, 3000, 201);
  NoiseFitOptions o;
  o.fit = {"q_psd", "r_pos_m2"};
  estimation::SourceParams s = wrong_start();
  s.init_vel_var = 100.0;
  const NoiseFitResult r = fit_source_noise(d, s, o);
  ASSERT_TRUE(r.usable);
  EXPECT_NEAR(r.fitted.q_psd / truth().q_psd, 1.0, 0.25);  // position only: q less well pinned
  EXPECT_NEAR(r.fitted.r_pos_m2 / truth().r_pos_m2, 1.0, 0.10);
}

// With truth: the velocity-error objective runs the stack's SourceFilter. Starting 20x off,
// the fit lowers the velocity error and moves q toward the truth (the MSE is flat near its
// minimum, so only a factor of 3 is asserted).
TEST(FitSourceNoise, VelocityErrorLowersTheErrorAndMovesTowardTheTruth) {
  const auto d = data(NoiseSource::Gps, 2, 1500, 301);
  estimation::SourceParams s = truth();
  s.q_psd = 20.0;
  s.r_pseudo = 1e12;  // SourceFilter: effectively off
  NoiseFitOptions o;
  o.objective = NoiseObjective::VelocityError;
  o.fit = {"q_psd"};
  const NoiseFitResult r = fit_source_noise(d, s, o);
  ASSERT_TRUE(r.usable);
  EXPECT_LT(r.final_cost, 0.9 * r.initial_cost);
  EXPECT_GT(r.fitted.q_psd, truth().q_psd / 3.0);
  EXPECT_LT(r.fitted.q_psd, truth().q_psd * 3.0);
}

TEST(FitSourceNoise, RunsTwiceToTheSameResult) {
  const auto d = data(NoiseSource::Gps, 1, 1000, 5);
  NoiseFitOptions o;
  o.fit = {"q_psd", "r_pos_m2"};
  const NoiseFitResult a = fit_source_noise(d, wrong_start(), o);
  const NoiseFitResult b = fit_source_noise(d, wrong_start(), o);
  EXPECT_EQ(a.fitted.q_psd, b.fitted.q_psd);
  EXPECT_EQ(a.fitted.r_pos_m2, b.fitted.r_pos_m2);
}

TEST(NoiseFitOptions, BadOptionsNameTheKey) {
  const auto key_of = [](NoiseFitOptions o, NoiseSource s) {
    try {
      o.validate("tune.estimator_noise", s);
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("(none)");
  };
  NoiseFitOptions o;
  EXPECT_EQ(key_of(o, NoiseSource::Gps), "(none)");
  EXPECT_EQ(key_of(o, NoiseSource::Camera), "tune.estimator_noise.fit[2]");  // r_vel: GPS only
  o.fit = {"q_psd", "q_psd"};
  EXPECT_EQ(key_of(o, NoiseSource::Gps), "tune.estimator_noise.fit[1]");
  o.fit = {"qq"};
  EXPECT_EQ(key_of(o, NoiseSource::Gps), "tune.estimator_noise.fit[0]");
  o = NoiseFitOptions{};
  o.range = 1.0;
  EXPECT_EQ(key_of(o, NoiseSource::Gps), "tune.estimator_noise.range");
  o = NoiseFitOptions{};
  o.max_iterations = 0;
  EXPECT_EQ(key_of(o, NoiseSource::Gps), "tune.estimator_noise.max_iterations");
}

}  // namespace
}  // namespace ffibvs::tune
