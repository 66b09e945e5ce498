// Tests of lib/tune/tunable: key -> field map, bounds validation, Ceres coordinates.
#include "tune/tunable.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ffibvs::tune {
namespace {

TEST(StackValue, EveryKeyNamesItsOwnField) {
  // Setting each key to a distinct sentinel changes exactly that key's value (no two keys alias).
  const stack::StackParams base;
  for (const TunableKey& k : tunable_keys()) {
    stack::StackParams p = base;
    stack_value(p, k.key) = 12345.0;
    for (const TunableKey& other : tunable_keys()) {
      if (std::string(other.key) == k.key)
        EXPECT_EQ(stack_value(p, other.key), 12345.0) << k.key;
      else
        EXPECT_EQ(stack_value(p, other.key), stack_value(base, other.key)) << k.key << " changed " << other.key;
    }
  }
  stack::StackParams p;
  stack_value(p, "ibvs.k_per_px") = 0.02;
  stack_value(p, "ibvs.level3.lambda") = 0.9;
  stack_value(p, "estimator.camera.r_pos_m2") = 0.5;
  EXPECT_EQ(p.ibvs.k_per_px, 0.02);
  EXPECT_EQ(p.levels[2].lambda, 0.9);
  EXPECT_EQ(p.estimator.camera.r_pos_m2, 0.5);
}

TEST(StackValue, UnknownKeyThrowsNamingIt) {
  stack::StackParams p;
  try {
    stack_value(p, "ibvs.k_per_pixel");
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "ibvs.k_per_pixel");
    EXPECT_NE(e.allowed().find("ibvs.k_per_px"), std::string::npos);
  }
}

TEST(ParamSpec, ValidateNamesTheKey) {
  const auto key_of = [](const ParamSpec& s) {
    try {
      s.validate("tune.params[0]");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("(none)");
  };
  EXPECT_EQ(key_of({"ibvs.k_per_px", 0.001, 0.1, true}), "(none)");
  EXPECT_EQ(key_of({"ibvs.c0_px", -100.0, 100.0, false}), "(none)");
  EXPECT_EQ(key_of({"ibvs.kk", 0.001, 0.1, true}), "tune.params[0].key");
  EXPECT_EQ(key_of({"ibvs.k_per_px", 0.0, 0.1, false}), "tune.params[0].lower");  // k > 0 strictly
  EXPECT_EQ(key_of({"ibvs.c0_px", -1.0, 1.0, true}), "tune.params[0].lower");     // log needs > 0
  EXPECT_EQ(key_of({"ibvs.k_per_px", 0.1, 0.1, true}), "tune.params[0].upper");
  EXPECT_EQ(key_of({"ibvs.k_per_px", 0.1, NAN, true}), "tune.params[0].upper");
  EXPECT_EQ(key_of({"ibvs.level1.lambda", -INFINITY, 1.0, false}), "tune.params[0].lower");
}

Coordinates two_params(double k0 = 0.01, double c00 = 0.0) {
  return Coordinates({{"ibvs.k_per_px", 0.001, 0.1, true}, {"ibvs.c0_px", -200.0, 200.0, false}}, 0.05, {k0, c00});
}

TEST(Coordinates, StartIsExactAndTheRoundTripHolds) {
  const Coordinates c = two_params(0.01, 0.0);
  // The start maps to kStartU and back bit for bit (no round-off in untouched parameters).
  EXPECT_EQ(c.to_u(0, 0.01), Coordinates::kStartU);
  EXPECT_EQ(c.to_value(0, Coordinates::kStartU), 0.01);
  EXPECT_EQ(c.to_value(1, Coordinates::kStartU), 0.0);
  EXPECT_TRUE(c.start_kept(0));
  EXPECT_TRUE(c.start_kept(1));
  EXPECT_DOUBLE_EQ(c.box_fraction(0, 0.01), 0.5);  // geometric midpoint in log space
  EXPECT_DOUBLE_EQ(c.box_fraction(1, 100.0), 0.75);
  for (double v : {0.0011, 0.002, 0.03, 0.07, 0.099}) EXPECT_NEAR(c.to_value(0, c.to_u(0, v)) / v, 1.0, 1e-12) << v;
  for (double v : {-199.0, -150.0, 1e-3, 33.0, 199.0}) EXPECT_NEAR(c.to_value(1, c.to_u(1, v)), v, 1e-10) << v;
  // Continuous at the start: the exact start value is the limit of its neighbours.
  EXPECT_NEAR(c.to_value(1, Coordinates::kStartU + 1e-9), 0.0, 1e-6);
  EXPECT_NEAR(c.to_value(0, Coordinates::kStartU - 1e-9) / 0.01, 1.0, 1e-8);
  // The bounds themselves are the ends of the u axis.
  EXPECT_EQ(c.to_u(0, 0.001), -INFINITY);
  EXPECT_EQ(c.to_u(1, 500.0), INFINITY);
}

TEST(Coordinates, EveryUIsAValueInsideTheBoundsMonotonically) {
  const Coordinates c = two_params(0.003, -120.0);
  double last0 = -INFINITY, last1 = -INFINITY;
  for (double u = -200.0; u <= 200.0; u += 0.01) {
    const double v0 = c.to_value(0, u), v1 = c.to_value(1, u);
    ASSERT_GE(v0, 0.001) << u;
    ASSERT_LE(v0, 0.1) << u;
    ASSERT_GE(v1, -200.0) << u;
    ASSERT_LE(v1, 200.0) << u;
    ASSERT_GE(v0, last0) << u;
    ASSERT_GE(v1, last1) << u;
    last0 = v0;
    last1 = v1;
  }
  EXPECT_EQ(c.to_value(0, 1e6), 0.1);
  EXPECT_EQ(c.to_value(0, -1e6), 0.001);
  EXPECT_EQ(c.to_value(1, 1e6), 200.0);
  EXPECT_EQ(c.to_value(1, -1e6), -200.0);
  EXPECT_EQ(c.to_value(1, INFINITY), 200.0);
}

TEST(Coordinates, SlopeMatchesTheSigmoidAndFiniteDifferences) {
  // value = lo + (hi - lo) y(u) with y' = y (1 - y) / kWidth (linear parameter); in log space
  // d ln(value) / du = ln(hi / lo) y (1 - y) / kWidth.
  const Coordinates c = two_params(0.004, 60.0);
  const double h = 1e-6;
  for (double u : {-1.0, 0.5, 1.2, Coordinates::kStartU + 0.3, 2.5, 4.0}) {
    const double y1 = c.box_fraction(1, c.to_value(1, u));
    const double d1 = (c.to_value(1, u + h) - c.to_value(1, u - h)) / (2 * h);
    EXPECT_NEAR(d1, 400.0 * y1 * (1 - y1) / Coordinates::kWidth, 1e-5 * std::max(1.0, std::abs(d1))) << u;
    const double y0 = c.box_fraction(0, c.to_value(0, u));
    const double d0 = (std::log(c.to_value(0, u + h)) - std::log(c.to_value(0, u - h))) / (2 * h);
    EXPECT_NEAR(d0, std::log(100.0) * y0 * (1 - y0) / Coordinates::kWidth, 1e-5 * std::max(1.0, std::abs(d0))) << u;
  }
}

TEST(Coordinates, CentralDifferenceStepIsFiveToTenPercentOfTheBoxAtTheStart) {
  // Ceres' step at u = kStartU is 0.05 * 1.5 = 0.075 in u; in box fraction ~0.075 * 4 y0 (1 - y0).
  for (double c00 : {-120.0, -50.0, 0.0, 50.0, 120.0}) {  // y0 = 0.2 ... 0.8
    const Coordinates c = two_params(0.01, c00);
    const double y0 = c.box_fraction(1, c00);
    const double f = c.step_box_fraction(1, Coordinates::kStartU);
    EXPECT_NEAR(f, 0.075 * 4 * y0 * (1 - y0), 0.002) << c00;
    EXPECT_GE(f, 0.045) << c00;
    EXPECT_LE(f, 0.076) << c00;
    // and it is what the map gives for u +- h
    const double h = 0.05 * Coordinates::kStartU;
    EXPECT_NEAR(f * 400.0, 0.5 * (c.to_value(1, 1.5 + h) - c.to_value(1, 1.5 - h)), 1e-9) << c00;
  }
}

TEST(Coordinates, StartOutsideTheMarginIsMovedInside) {
  const Coordinates c = two_params(1.0, -1e6);  // k above the box, c0 below
  EXPECT_FALSE(c.start_kept(0));
  EXPECT_FALSE(c.start_kept(1));
  EXPECT_NEAR(c.box_fraction(0, c.start_value(0)), 1.0 - Coordinates::kStartMargin, 1e-12);
  EXPECT_NEAR(c.box_fraction(1, c.start_value(1)), Coordinates::kStartMargin, 1e-12);
  EXPECT_EQ(c.to_value(0, Coordinates::kStartU), c.start_value(0));
  EXPECT_NEAR(c.start_value(1), -200.0 + 0.05 * 400.0, 1e-9);
  const Coordinates d({{"ibvs.k_per_px", 0.001, 0.1, true}}, 0.05, {-1.0});  // no log of -1
  EXPECT_FALSE(d.start_kept(0));
  EXPECT_NEAR(d.box_fraction(0, d.start_value(0)), Coordinates::kStartMargin, 1e-12);
  stack::StackParams base;
  const Coordinates e = two_params(0.01, 0.0);
  const double u[2] = {Coordinates::kStartU, Coordinates::kStartU + 1.0};
  const stack::StackParams p = e.apply(base, u);
  EXPECT_EQ(p.ibvs.k_per_px, 0.01);
  EXPECT_EQ(p.ibvs.c0_px, e.to_value(1, Coordinates::kStartU + 1.0));
  EXPECT_GT(p.ibvs.c0_px, 100.0);  // y = sigmoid(4) = 0.982
}

TEST(Coordinates, RejectsABadRelativeStepOrStartCount) {
  EXPECT_THROW(Coordinates({{"ibvs.k_per_px", 0.001, 0.1, true}}, 0.0, {0.01}), InvalidParameter);
  EXPECT_THROW(Coordinates({{"ibvs.k_per_px", 0.001, 0.1, true}}, 0.5, {0.01}), InvalidParameter);
  EXPECT_THROW(Coordinates({{"ibvs.k_per_px", 0.001, 0.1, true}}, 0.05, {}), InvalidParameter);
}

}  // namespace
}  // namespace ffibvs::tune
