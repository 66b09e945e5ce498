// Tests of ibvs/adaptive_gain.hpp: values at known points, the paper's form, and no overflow.
#include "ibvs/adaptive_gain.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ffibvs::ibvs {
namespace {

TEST(AdaptiveGain, KnownValues) {
  EXPECT_DOUBLE_EQ(adaptive_gain(0.0, 0.01, 0.0), 0.5);      // paper: 0.5 at the centre
  EXPECT_DOUBLE_EQ(adaptive_gain(120.0, 0.03, 120.0), 0.5);  // c = c0
  const double k = 0.02, c0 = 50.0;
  // k (c - c0) = ln 3  ->  1 / (1 + 3) = 0.25;  k (c - c0) = -ln 3  ->  0.75.
  EXPECT_NEAR(adaptive_gain(c0 + std::log(3.0) / k, k, c0), 0.25, 1e-15);
  EXPECT_NEAR(adaptive_gain(c0 - std::log(3.0) / k, k, c0), 0.75, 1e-15);
  EXPECT_DOUBLE_EQ(adaptive_gain(1e6, 0.0, 0.0), 0.5);  // k = 0: constant
}

TEST(AdaptiveGain, EqualsPaperFormulaWithZeroOffset) {
  for (double c = 0.0; c <= 800.0; c += 12.5) {
    const double k = 0.01;
    const double paper = 1.0 - 1.0 / (1.0 + std::exp(-k * c));
    EXPECT_NEAR(adaptive_gain(c, k, 0.0), paper, 1e-15) << c;
  }
}

TEST(AdaptiveGain, MonotoneSymmetricAndNoOverflow) {
  double prev = 1.0;
  for (double c = -2000.0; c <= 2000.0; c += 1.0) {
    const double g = adaptive_gain(c, 0.05, 100.0);
    ASSERT_TRUE(std::isfinite(g));
    ASSERT_GE(g, 0.0);
    ASSERT_LE(g, 1.0);
    ASSERT_LE(g, prev);
    prev = g;
    ASSERT_NEAR(g + adaptive_gain(200.0 - c, 0.05, 100.0), 1.0, 1e-15);  // g(x) + g(-x) = 1
  }
  // exp(1e5) would overflow to inf (and inf/inf = NaN in a naive e/(1+e)).
  EXPECT_EQ(adaptive_gain(1e7, 1.0, 0.0), 0.0);
  EXPECT_EQ(adaptive_gain(-1e7, 1.0, 0.0), 1.0);
  EXPECT_GT(adaptive_gain(700.0, 1.0, 0.0), 0.0);  // exp(-700) ~ 1e-304, still representable
  EXPECT_NEAR(adaptive_gain(700.0, 1.0, 0.0) / std::exp(-700.0), 1.0, 1e-12);
}

}  // namespace
}  // namespace ffibvs::ibvs
