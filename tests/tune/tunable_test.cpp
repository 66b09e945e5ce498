// Tests of lib/tune/tunable: key -> field map, bounds validation, Ceres coordinates.
#include "tune/tunable.hpp"

#include <gtest/gtest.h>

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

TEST(Coordinates, MapsTheBoxOntoOneToTwoAndBack) {
  const Coordinates c({{"ibvs.k_per_px", 0.001, 0.1, true}, {"ibvs.c0_px", -200.0, 200.0, false}}, 0.05);
  EXPECT_DOUBLE_EQ(c.to_u(0, 0.001), 1.0);
  EXPECT_DOUBLE_EQ(c.to_u(0, 0.1), 2.0);
  EXPECT_DOUBLE_EQ(c.to_u(0, 0.01), 1.5);  // geometric midpoint in log space
  EXPECT_DOUBLE_EQ(c.to_u(1, 0.0), 1.5);
  for (double v : {0.002, 0.03, 0.07}) EXPECT_NEAR(c.to_value(0, c.to_u(0, v)), v, 1e-15);
  for (double v : {-150.0, 0.0, 33.0}) EXPECT_NEAR(c.to_value(1, c.to_u(1, v)), v, 1e-12);
  // One Ceres central-difference step from the Ceres bounds stays inside the value bounds.
  const double r = 0.05;
  EXPECT_GE(c.u_lower() - r * c.u_lower(), 1.0 - 1e-15);
  EXPECT_LE(c.u_upper() + r * c.u_upper(), 2.0 + 1e-15);
  EXPECT_GT(c.to_value(0, c.u_lower() * (1 - r)), 0.001 * (1 - 1e-12));
  // A start outside the bounds is clamped into the feasible box.
  EXPECT_DOUBLE_EQ(c.to_u_feasible(0, 1.0), c.u_upper());
  EXPECT_DOUBLE_EQ(c.to_u_feasible(1, -1e6), c.u_lower());
  stack::StackParams base;
  const double u[2] = {1.5, 1.75};
  const stack::StackParams p = c.apply(base, u);
  EXPECT_NEAR(p.ibvs.k_per_px, 0.01, 1e-15);
  EXPECT_NEAR(p.ibvs.c0_px, 100.0, 1e-12);
}

TEST(Coordinates, RejectsABadRelativeStep) {
  EXPECT_THROW(Coordinates({{"ibvs.k_per_px", 0.001, 0.1, true}}, 0.0), InvalidParameter);
  EXPECT_THROW(Coordinates({{"ibvs.k_per_px", 0.001, 0.1, true}}, 0.5), InvalidParameter);
}

}  // namespace
}  // namespace ffibvs::tune
