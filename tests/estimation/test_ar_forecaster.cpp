// ArForecaster on signals with a known answer: pure sinusoids (an AR(2) without innovation each),
// Table 1's sum of sinusoids, an AR(2) process with known coefficients (fit, innovation variance,
// interval coverage), a frequency that drifts, and the rules for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.hpp"
#include "core/frames.hpp"
#include "estimation/deck/ar_forecaster.hpp"

namespace ffibvs::estimation {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

ArForecasterParams params(int order, double dt, double window_s) {
  ArForecasterParams p;
  p.order = order;
  p.sample_period_s = dt;
  p.window_s = window_s;
  p.refit_period_s = dt;
  p.horizon_s = 5.0;
  p.ridge = 0.0;
  return p;
}

template <class F>
void feed(ArForecaster& f, F&& x, double t0, double t1, double tick = 0.1) {
  for (long k = std::lround(t0 / tick); k * tick <= t1 + 1e-12; ++k) f.push(k * tick, x(k * tick));
}

TEST(ArForecaster, PureSinusoidIsForecastExactly) {
  const auto x = [](double t) { return 1.3 * std::sin(kTwoPi / 7.5 * t + 0.4) + 2.0; };
  ArForecaster f(params(4, 0.5, 40.0));
  EXPECT_FALSE(f.ready());
  feed(f, x, 0.0, 60.0);
  ASSERT_TRUE(f.ready());
  for (double h : {0.0, 0.3, 1.0, 2.0, 3.0, 4.9}) {
    const ArForecast fc = f.forecast(60.0, h);
    ASSERT_TRUE(fc.valid) << h;
    // The grid recursion is exact; the cubic interpolation between grid samples errs by
    // ~ A (w dt)^4 / 384 ~ 1e-4 of the amplitude at this w dt = 0.42.
    EXPECT_NEAR(fc.value, x(60.0 + h), 2e-3) << h;
    EXPECT_NEAR(fc.displacement, x(60.0 + h) - x(60.0), 2e-3) << h;
    const double rate = 1.3 * kTwoPi / 7.5 * std::cos(kTwoPi / 7.5 * (60.0 + h) + 0.4);
    EXPECT_NEAR(fc.rate, rate, 5e-3) << h;
  }
}

TEST(ArForecaster, TableOneHeaveAndPitchLeverArmSumIsForecastToMillimetres) {
  // Six sinusoids: heave (11.3, 6.25, 3.75 s) and 20 m x pitch (6.3, 3.75, 2.28 s), as the pad's
  // height at the paper's stern pad; an AR(12) holds them exactly, order 16 with room.
  const double A[6] = {1.0, 0.33, 0.12, 20 * deg2rad(3.1), 20 * deg2rad(1.54), 20 * deg2rad(0.5)};
  const double T[6] = {11.3, 6.25, 3.75, 6.3, 3.75 * 1.0001, 2.28};
  const double ph[6] = {0.1, 1.2, 2.3, 3.4, 4.5, 5.6};
  const auto x = [&](double t) {
    double s = 0.0;
    for (int i = 0; i < 6; ++i) s += A[i] * std::sin(kTwoPi / T[i] * t + ph[i]);
    return s;
  };
  ArForecaster f(params(16, 0.5, 90.0));
  feed(f, x, 0.0, 120.0);
  ASSERT_TRUE(f.ready());
  double worst = 0.0;
  for (double h : {1.0, 2.0, 3.0}) {
    const ArForecast fc = f.forecast(120.0, h);
    ASSERT_TRUE(fc.valid);
    worst = std::max(worst, std::abs(fc.value - x(120.0 + h)));
  }
  EXPECT_LT(worst, 0.02);  // against a signal of +-2.5 m
}

// Heave-like signal for the gap tests: two sinusoids an AR(16) holds exactly.
double two_tone(double t) { return std::sin(kTwoPi / 11.3 * t + 0.3) + 0.4 * std::sin(kTwoPi / 3.75 * t + 1.1); }
ArForecasterParams gap_params() {
  ArForecasterParams p = params(16, 0.5, 90.0);
  p.ridge = 1e-6;  // the default: two tones leave an AR(16)'s normal equations singular
  return p;
}

TEST(ArForecaster, AGapIsBridgedOnTheForecastAndNeverScored) {
  // 3 s not measured (NaN pushes at every tick), then measured again: the gap's grid samples are
  // the forecast bridged onto both ends, so the forecast after it stays exact and the calibration
  // (empirical_rms) does not see the gap. A fill by splicing the two ends together (or by pushing
  // a runaway prediction) would show at once in both.
  ArForecaster f(gap_params());
  feed(f, two_tone, 0.0, 100.0);
  ASSERT_TRUE(f.ready());
  const double rms_before = f.empirical_rms(4);
  for (double t = 100.1; t < 103.0; t += 0.1) f.push(t, std::nan(""));
  feed(f, two_tone, 103.0, 106.0);
  ASSERT_TRUE(f.ready());
  for (double h : {1.0, 2.0, 4.0}) {
    const ArForecast fc = f.forecast(106.0, h);
    ASSERT_TRUE(fc.valid) << h;
    EXPECT_NEAR(fc.value, two_tone(106.0 + h), 0.01) << h;
    EXPECT_LT(fc.sigma, 0.05) << h;
  }
  EXPECT_LT(f.empirical_rms(4), std::max(0.01, 3.0 * rms_before));
}

TEST(ArForecaster, AGapBeyondTheForecastsReachRestartsTheWindow) {
  ArForecaster f(gap_params());
  feed(f, two_tone, 0.0, 100.0);
  ASSERT_TRUE(f.ready());
  f.push(100.1, std::nan(""));
  feed(f, two_tone, 110.0, 111.0);  // 10 s later: beyond the 5 s horizon
  EXPECT_FALSE(f.ready());
  EXPECT_FALSE(f.forecast(111.0, 1.0).valid);
  feed(f, two_tone, 111.0, 150.0);  // a new window fills: 2 (p + 1) rows after p samples
  ASSERT_TRUE(f.ready());
  EXPECT_NEAR(f.forecast(150.0, 2.0).value, two_tone(152.0), 0.01);
}

TEST(ArForecaster, Ar2ProcessCoefficientsInnovationVarianceAndCoverage) {
  // x_k = 1.6 x_{k-1} - 0.8 x_{k-2} + e_k, e ~ N(0, 0.1^2), pushed on the grid itself.
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n(0.0, 0.1);
  ArForecasterParams p = params(2, 0.5, 250.0);  // 500 samples
  p.horizon_s = 3.0;
  ArForecaster f(p);
  double x1 = 0.0, x2 = 0.0;
  std::vector<double> xs;
  for (int k = 0; k < 4000; ++k) {
    const double x = 1.6 * x1 - 0.8 * x2 + n(rng);
    xs.push_back(x);
    x2 = x1;
    x1 = x;
  }
  int inside = 0, total = 0;
  double e1 = 0.0;
  int n1 = 0;
  for (int k = 0; k < 4000; ++k) {
    f.push(0.5 * k, xs[static_cast<std::size_t>(k)]);
    if (k > 600 && k + 4 < 4000) {
      const ArForecast fc = f.forecast(0.5 * k, 2.0);  // 4 steps ahead
      ASSERT_TRUE(fc.valid);
      const double truth = xs[static_cast<std::size_t>(k + 4)];
      inside += std::abs(fc.value - truth) <= 1.96 * fc.sigma;
      ++total;
      const ArForecast f1 = f.forecast(0.5 * k, 0.5);
      e1 += std::pow(f1.value - xs[static_cast<std::size_t>(k + 1)], 2);
      ++n1;
    }
  }
  const Eigen::VectorXd a = f.coefficients();
  EXPECT_NEAR(a(0), 1.6, 0.06);
  EXPECT_NEAR(a(1), -0.8, 0.06);
  EXPECT_NEAR(f.innovation_variance(), 0.01, 0.002);
  EXPECT_NEAR(e1 / n1, 0.01, 0.0015);  // the one-step error is the innovation
  const double coverage = static_cast<double>(inside) / total;
  EXPECT_GT(coverage, 0.92);
  EXPECT_LT(coverage, 0.98);
}

TEST(ArForecaster, SlidingWindowFollowsADriftingFrequency) {
  // Period 9 s at t = 0 falling to 6 s at t = 400 s: the window (60 s) keeps the fit current.
  const auto phase = [](double t) { return kTwoPi * (t / 9.0 + (1.0 / 6.0 - 1.0 / 9.0) * t * t / 800.0); };
  const auto x = [&](double t) { return std::sin(phase(t)); };
  ArForecaster f(params(6, 0.5, 60.0));
  double worst = 0.0;
  for (long k = 0; k <= 4000; ++k) {
    const double t = 0.1 * k;
    f.push(t, x(t));
    if (t > 100.0 && k % 10 == 0) {
      const ArForecast fc = f.forecast(t, 2.0);
      ASSERT_TRUE(fc.valid);
      worst = std::max(worst, std::abs(fc.value - x(t + 2.0)));
    }
  }
  EXPECT_LT(worst, 0.05);
}

TEST(ArForecaster, InvalidForecastsAndInputs) {
  ArForecaster f(params(4, 0.5, 40.0));
  EXPECT_FALSE(f.forecast(0.0, 1.0).valid);  // nothing fitted
  const auto x = [](double t) { return std::sin(t); };
  feed(f, x, 0.0, 50.0);
  ASSERT_TRUE(f.forecast(50.0, 1.0).valid);
  EXPECT_FALSE(f.forecast(50.0, 5.5).valid);                         // past the horizon
  EXPECT_FALSE(f.forecast(50.0, -0.1).valid);                        // negative horizon
  EXPECT_FALSE(f.forecast(40.0, 1.0).valid);                         // before the last grid time
  EXPECT_FALSE(f.forecast(std::nan(""), 1.0).valid);
  EXPECT_FALSE(f.forecast(80.0, 1.0).valid);                         // far beyond the data
  const double before = f.forecast(50.0, 2.0).value;
  f.push(50.05, std::nan(""));                                       // ignored
  f.push(std::numeric_limits<double>::infinity(), 1.0);              // ignored
  EXPECT_EQ(f.forecast(50.0, 2.0).value, before);
}

TEST(ArForecasterParams, ValidateNamesTheKey) {
  const auto expect_key = [](ArForecasterParams p, const std::string& key) {
    try {
      p.validate("deck.forecast");
      ADD_FAILURE() << "no throw for " << key;
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.key(), key);
    }
  };
  EXPECT_NO_THROW(ArForecasterParams{}.validate("deck.forecast"));
  ArForecasterParams p;
  p.order = 0;
  expect_key(p, "deck.forecast.order");
  p = {};
  p.order = ArForecasterParams::kMaxOrder + 1;
  expect_key(p, "deck.forecast.order");
  p = {};
  p.window_s = 10.0;  // 20 samples < 3 (16 + 1)
  expect_key(p, "deck.forecast.window_s");
  p = {};
  p.sample_period_s = 0.0;
  expect_key(p, "deck.forecast.sample_period_s");
  p = {};
  p.refit_period_s = 0.1;
  expect_key(p, "deck.forecast.refit_period_s");
  p = {};
  p.horizon_s = 20.0;
  expect_key(p, "deck.forecast.horizon_s");
  p = {};
  p.ridge = -1.0;
  expect_key(p, "deck.forecast.ridge");
  p = {};
  p.variance_inflation = 0.0;
  expect_key(p, "deck.forecast.variance_inflation");
}

}  // namespace
}  // namespace ffibvs::estimation
