// Tests of the rendezvous / hold / rising / landing velocity commands: signs (NED), feed-forward,
// saturation, and convergence in a kinematic loop following a moving ship.
#include <gtest/gtest.h>

#include <cmath>

#include "mission/guidance.hpp"
#include "mission/landing_state_machine.hpp"

namespace {

using namespace ffibvs;
using namespace ffibvs::mission;

const Vec2 kShipNE(5.14 * std::cos(deg2rad(30.0)), 5.14 * std::sin(deg2rad(30.0)));

TEST(RendezvousCommand, AtTheRendezvousPointFliesTheShipVelocity) {
  const MissionParams p;
  const Vec4 c = rendezvous_command(Vec3(0, 0, -15.0), kShipNE, p);
  EXPECT_DOUBLE_EQ(c(0), kShipNE.x());
  EXPECT_DOUBLE_EQ(c(1), kShipNE.y());
  EXPECT_DOUBLE_EQ(c(2), 0.0);
  EXPECT_DOUBLE_EQ(c(3), 0.0);
}

TEST(RendezvousCommand, SignsPointTowardTheRendezvousPointInNed) {
  const MissionParams p;
  const Vec2 still = Vec2::Zero();
  // North-east of the point -> fly south-west.
  Vec4 c = rendezvous_command(Vec3(3.0, 2.0, -15.0), still, p);
  EXPECT_LT(c(0), 0.0);
  EXPECT_LT(c(1), 0.0);
  // Too low (only 10 m above the pad, z = -10) -> climb, i.e. v_down < 0.
  c = rendezvous_command(Vec3(0.0, 0.0, -10.0), still, p);
  EXPECT_LT(c(2), 0.0);
  // Too high (20 m above the pad) -> descend.
  c = rendezvous_command(Vec3(0.0, 0.0, -20.0), still, p);
  EXPECT_GT(c(2), 0.0);
}

TEST(RendezvousCommand, UnsaturatedIsExactlyProportionalPlusFeedForward) {
  MissionParams p;
  p.guidance.kp_horizontal_per_s = 0.4;
  p.guidance.kp_vertical_per_s = 0.7;
  const Vec3 e(-3.0, 4.0, 1.5);  // |e_NE| = 5 -> 2 m/s < 12; 0.7 * 1.5 < 2
  const Vec4 c = rendezvous_command(Vec3(0, 0, -15.0) + e, kShipNE, p);
  EXPECT_NEAR(c(0), kShipNE.x() + 0.4 * 3.0, 1e-12);
  EXPECT_NEAR(c(1), kShipNE.y() - 0.4 * 4.0, 1e-12);
  EXPECT_NEAR(c(2), -0.7 * 1.5, 1e-12);
  EXPECT_EQ(c(3), 0.0);
}

TEST(RendezvousCommand, SaturatesRelativeHorizontalNormAndVerticalKeepingDirection) {
  const MissionParams p;  // kp 0.5, max 12 m/s horizontal, 2 m/s vertical
  const Vec3 p_uav(-60.0, 31.8, -15.0 + 16.2);  // 67.8 m away, 16.2 m too low
  const Vec4 c = rendezvous_command(p_uav, kShipNE, p);
  const Vec2 v_rel = c.head<2>() - kShipNE;
  EXPECT_NEAR(v_rel.norm(), 12.0, 1e-12);
  const Vec2 dir = -Vec2(-60.0, 31.8).normalized();
  EXPECT_NEAR(v_rel.normalized().dot(dir), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(c(2), -2.0);  // climb at the limit
  const Vec4 c_high = rendezvous_command(Vec3(0, 0, -40.0), kShipNE, p);
  EXPECT_DOUBLE_EQ(c_high(2), 2.0);
  // Just under the limit: not saturated.
  const Vec4 c_small = rendezvous_command(Vec3(23.9, 0, -15.0), Vec2::Zero(), p);
  EXPECT_NEAR(c_small(0), -0.5 * 23.9, 1e-12);
}

// Kinematic loop: the UAV flies the command exactly (p' = v), the ship moves at constant
// velocity.  Forward Euler with the feed-forward makes the unsaturated error contract by exactly
// (1 - kp dt) per step; the loop ends in the rendezvous zone with negligible error.
TEST(RendezvousCommand, ConvergesToTheRendezvousPointOfAMovingShip) {
  const MissionParams p;
  const double dt = 0.1, kp = p.guidance.kp_horizontal_per_s, kv = p.guidance.kp_vertical_per_s;
  Vec3 p_pad_W(100.0, -40.0, 0.0);
  Vec3 p_uav_W = p_pad_W + Vec3(-60.0, 31.8, -(15.0 + 16.2));  // paper's initial offset
  const Vec3 rdv = rendezvous_point_from_pad_W_m(p);
  bool saturated_seen = false;
  int checked_steps = 0;
  for (int k = 0; k < 900; ++k) {
    const Vec3 e_before = p_uav_W - p_pad_W - rdv;
    const Vec4 c = rendezvous_command(p_uav_W - p_pad_W, kShipNE, p);
    const bool sat_h = (c.head<2>() - kShipNE).norm() > 12.0 - 1e-9;
    const bool sat_v = std::abs(c(2)) > 2.0 - 1e-9;
    saturated_seen |= sat_h;
    p_uav_W += dt * c.head<3>();
    p_pad_W.head<2>() += dt * kShipNE;
    const Vec3 e_after = p_uav_W - p_pad_W - rdv;
    if (!sat_h && e_before.head<2>().norm() > 1e-6) {
      EXPECT_NEAR(e_after.x(), (1.0 - kp * dt) * e_before.x(), 1e-9);
      EXPECT_NEAR(e_after.y(), (1.0 - kp * dt) * e_before.y(), 1e-9);
      ++checked_steps;
    }
    if (!sat_v) {
      EXPECT_NEAR(e_after.z(), (1.0 - kv * dt) * e_before.z(), 1e-9);
    }
  }
  EXPECT_TRUE(saturated_seen);
  EXPECT_GT(checked_steps, 100);
  const Vec3 e = p_uav_W - p_pad_W - rdv;
  EXPECT_LT(e.norm(), 1e-6);
  EXPECT_TRUE(in_rendezvous_zone(p_uav_W - p_pad_W, p));
}

// Without the feed-forward (ship velocity passed as zero) the same P loop lags by v_ship / kp:
// the lag the feed-forward removes in the test above (a wrong feed-forward sign would leave a
// 2 v_ship / kp lag there).
TEST(RendezvousCommand, WithoutFeedForwardLagsByShipSpeedOverGain) {
  const MissionParams p;
  const double dt = 0.01, kp = p.guidance.kp_horizontal_per_s;
  Vec3 p_pad_W = Vec3::Zero();
  Vec3 p_uav_W(0.0, 0.0, -15.0);
  for (int k = 0; k < 6000; ++k) {
    const Vec4 c = rendezvous_command(p_uav_W - p_pad_W, Vec2::Zero(), p);
    p_uav_W += dt * c.head<3>();
    p_pad_W.head<2>() += dt * kShipNE;
  }
  const Vec2 e = (p_uav_W - p_pad_W).head<2>();
  // Discrete steady state: e = -v dt / (kp dt) = -v / kp (exact for forward Euler).
  EXPECT_NEAR(e.x(), -kShipNE.x() / kp, 1e-6);
  EXPECT_NEAR(e.y(), -kShipNE.y() / kp, 1e-6);
}

TEST(HoldRisingLandingCommand, HorizontalIsTheShipVelocityVerticalAsSpecified) {
  MissionParams p;
  p.rising_speed_mps = 1.0;
  p.landing_descent_rate_mps = 0.5;
  const Vec4 h = hold_command(kShipNE);
  const Vec4 r = rising_command(kShipNE, p);
  const Vec4 l = landing_command(kShipNE, p);
  for (const Vec4& c : {h, r, l}) {
    EXPECT_EQ(c(0), kShipNE.x());
    EXPECT_EQ(c(1), kShipNE.y());
    EXPECT_EQ(c(3), 0.0);
  }
  EXPECT_EQ(h(2), 0.0);
  EXPECT_EQ(r(2), -1.0);  // NED: climbing is negative v_down
  EXPECT_EQ(l(2), 0.5);   // descending is positive v_down
}

TEST(InRendezvousZone, CylinderBoundariesAndNedSign) {
  const MissionParams p;  // radius 5, height 2 centred 15 m above the pad
  EXPECT_TRUE(in_rendezvous_zone(Vec3(0, 0, -15.0), p));
  EXPECT_TRUE(in_rendezvous_zone(Vec3(3.0, 3.9, -15.0), p));   // r = 4.95
  EXPECT_FALSE(in_rendezvous_zone(Vec3(3.0, 4.05, -15.0), p)); // r = 5.04
  EXPECT_TRUE(in_rendezvous_zone(Vec3(0, 0, -15.99), p));
  EXPECT_FALSE(in_rendezvous_zone(Vec3(0, 0, -16.01), p));
  EXPECT_TRUE(in_rendezvous_zone(Vec3(0, 0, -14.01), p));
  EXPECT_FALSE(in_rendezvous_zone(Vec3(0, 0, -13.99), p));
  EXPECT_FALSE(in_rendezvous_zone(Vec3(0, 0, +15.0), p));  // 15 m BELOW the pad
  EXPECT_TRUE(in_rendezvous_zone(Vec3(4.9, 0, -15.9), p));  // corner region
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(in_rendezvous_zone(Vec3(nan, 0, -15.0), p));
  EXPECT_FALSE(in_rendezvous_zone(Vec3(0, 0, nan), p));
}

}  // namespace
