#include <gtest/gtest.h>

#include <random>

#include "sim/kinematic_loop.hpp"
#include "stack/landing_stack.hpp"

using namespace ffibvs;
using namespace ffibvs::stack;

namespace {
sim::KinematicScenario calm_scenario(std::uint64_t seed) {
  sim::KinematicScenario sc;
  for (auto& d : sc.ship.dof)
    for (auto& s : d) s.amplitude = 0.0;
  sc.p_S_pad_m = Vec3::Zero();
  sc.gps_common_mode_fraction = 0.95;
  sc.seed = seed;
  return sc;
}
StackParams test_params() {
  StackParams p;
  p.levels[0].completion_threshold_px = 30;
  p.levels[1].completion_threshold_px = 25;
  p.levels[2].completion_threshold_px = 30;
  p.levels[2].desired_altitude_m = 1.5;
  return p;
}
}  // namespace

TEST(LandingStack, CalmSeaKinematicLandingGoesThroughEveryStateAndLandsOnThePad) {
  const sim::LandingResult r = sim::run_kinematic_landing(test_params(), calm_scenario(3));
  ASSERT_TRUE(r.landed);
  EXPECT_TRUE(r.in_landing_state);
  EXPECT_LT(r.touchdown_error_m, 0.3);
  std::vector<mission::State> seq;
  for (const auto& t : r.transitions) seq.push_back(t.state);
  using S = mission::State;
  EXPECT_EQ(seq, (std::vector<S>{S::Rendezvous, S::Ibvs1, S::Ibvs2, S::Ibvs3, S::Landing}));
  // Constant-rate descent in Landing: vertical speed relative to a calm deck is the descent rate.
  EXPECT_NEAR(r.vz_rel_mps, test_params().mission.landing_descent_rate_mps, 0.05);
}

TEST(LandingStack, SameSeedSameRunDifferentSeedDifferentRun) {
  std::vector<sim::KinematicSample> a, b, c;
  sim::KinematicScenario sc = calm_scenario(7);
  for (auto& d : sc.ship.dof) d[0].amplitude = 0.5;  // some motion
  sim::run_kinematic_landing(test_params(), sc, &a);
  sim::run_kinematic_landing(test_params(), sc, &b);
  sc.seed = 8;
  sim::run_kinematic_landing(test_params(), sc, &c);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].step.command_W, b[i].step.command_W) << i;  // bit for bit
    ASSERT_EQ(a[i].p_W_uav_m, b[i].p_W_uav_m) << i;
  }
  bool differs = a.size() != c.size();
  for (std::size_t i = 0; !differs && i < a.size(); ++i) differs = a[i].step.command_W != c[i].step.command_W;
  EXPECT_TRUE(differs);
}

TEST(LandingStack, CameraFixOfThePadIsExactWithPerfectSensors) {
  // A tilted UAV above a tilted deck, perfect camera and navigation, no GPS: the camera filter
  // initialises on the first fix, which must be the true pad position.
  StackParams p = test_params();
  LandingStack stack(p);
  sim::DeckState deck;
  deck.p_W_pad_m = Vec3(30, -4, 0.5);
  deck.attitude_rad = Euler{0, 0, 0};
  deck.R_W_D = Mat3::Identity();
  const Euler att{0.08, -0.05, 0.02};
  UavNavSample nav;
  nav.p_W_m = deck.p_W_pad_m + Vec3(0.7, -0.4, -8.0);
  nav.attitude_rad = att;
  stack.add(nav);
  sim::FeatureCameraParams cp;
  cp.pixel_noise_px = 0.0;
  const sim::FeatureCamera cam(p.camera, R_body_cam_down(), p.p_B_cam_m, cp);
  std::mt19937_64 rng(1);
  pad::CameraFrame f;
  ASSERT_TRUE(cam.capture(0.0, p.pad, deck, nav.p_W_m, rotation_from_euler(att), rng, f));
  stack.add(f);
  const StackStep st = stack.step(0.0);
  ASSERT_TRUE(st.estimate.valid);
  EXPECT_TRUE(st.level_visible[0]);
  EXPECT_GT(st.camera_measurement_level, 0);
  EXPECT_LT((st.estimate.fused.p_NE_m - deck.p_W_pad_m.head<2>()).norm(), 1e-6);
}

TEST(LandingStack, WithoutNavigationItCommandsNothing) {
  LandingStack stack(test_params());
  ShipNavSample s;
  s.v_W_mps = Vec3(5, 0, 0);
  stack.add(s);
  const StackStep st = stack.step(0.0);
  EXPECT_FALSE(st.nav_valid);
  EXPECT_EQ(st.command_W, Vec4::Zero());
}

TEST(LandingStack, InvalidParametersNameTheirKey) {
  StackParams p = test_params();
  p.levels[1].lambda = -1;
  try {
    LandingStack s(p);
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "ibvs.level2.lambda");
  }
  p = test_params();
  p.frame_timeout_s = 0;
  EXPECT_THROW(LandingStack{p}, InvalidParameter);
  p = test_params();
  p.estimator.gps.r_vel_m2s2 = std::nan("");
  try {
    LandingStack s(p);
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "estimator.gps.r_vel_m2s2");
  }
}

TEST(LandingStack, HoldFliesTheGpsShipVelocityWhenMarkersAreLost) {
  // Start in IBVS 1 (as the paper's flights start mid-procedure) with the camera blind: Hold
  // must fly the GPS ship velocity at constant altitude, then Rising climbs at the set rate.
  StackParams p = test_params();
  LandingStack stack(p);
  UavNavSample nav;
  nav.p_W_m = Vec3(0, 0, -15);
  ShipNavSample ship;
  ship.p_W_m = Vec3::Zero();
  ship.v_W_mps = Vec3(5.14, 0.3, 0);
  stack.start_in(0.0, mission::State::Ibvs1);
  StackStep st;
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.1 * k;
    nav.t_s = ship.t_s = t;
    ship.p_W_m = Vec3(5.14 * t, 0.3 * t, 0);
    nav.p_W_m.head<2>() = ship.p_W_m.head<2>();
    stack.add(ship);
    stack.add(nav);
    st = stack.step(t);
    if (k == 5) {
      EXPECT_EQ(st.mission.state, mission::State::Hold);
      EXPECT_NEAR(st.command_W[0], 5.14, 0.05);
      EXPECT_NEAR(st.command_W[1], 0.3, 0.05);
      EXPECT_EQ(st.command_W[2], 0.0);
    }
  }
  EXPECT_EQ(st.mission.state, mission::State::Rising);
  EXPECT_DOUBLE_EQ(st.command_W[2], -p.mission.rising_speed_mps);
}
