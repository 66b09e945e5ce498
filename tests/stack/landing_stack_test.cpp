#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

#include "sim/kinematic_loop.hpp"
#include "sim/sensors.hpp"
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
  p.mission.completion_threshold_px[0] = 30;
  p.mission.completion_threshold_px[1] = 25;
  p.mission.completion_threshold_px[2] = 30;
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

TEST(LandingStack, NonSquarePixelsGiveZeroSideErrorAndTheTrueDepthAtTheDesiredPose) {
  // fy = 1.02 fx, level camera at level 1's desired altitude above the pad, 1.4 m to the side: the
  // side error must be 0 (it read 2.6 px when the stack fitted raw pixels) and the camera fix must
  // be the pad (its depth read 6.93 m for 7.00 m, which moves the fix by 1 % of the offset).
  StackParams p = test_params();
  p.camera.fy_px = 1.02 * p.camera.fx_px;
  p.mount = CameraMount::GimbalLevel;
  p.p_B_cam_m = Vec3::Zero();
  LandingStack stack(p);
  sim::DeckState deck;
  deck.p_W_pad_m = Vec3(12, 3, 0.0);
  UavNavSample nav;
  nav.p_W_m = deck.p_W_pad_m + Vec3(1.2, -0.7, -p.levels[0].desired_altitude_m);
  stack.add(nav);
  sim::FeatureCameraParams cp;
  cp.pixel_noise_px = 0.0;
  cp.min_tag_px = 1.0;
  const sim::FeatureCamera cam(p.camera, R_body_cam_down(), p.p_B_cam_m, cp);
  std::mt19937_64 rng(1);
  pad::CameraFrame f;
  ASSERT_TRUE(cam.capture(0.0, p.pad, deck, nav.p_W_m, Mat3::Identity(), rng, f));
  stack.add(f);
  const StackStep st = stack.step(0.0);
  ASSERT_TRUE(st.level_visible[0]);
  EXPECT_NEAR(st.side_error_px[0], 0.0, 1e-6);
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

TEST(LandingStack, WhenEverySourceHasTimedOutItHoldsOnTheLastLiveVelocityNotOnThePrediction) {
  // Ship GPS for 5 s, then nothing (no camera either): after the GPS timeout the estimate is a
  // pure prediction. The stack must hold altitude on the last live ship velocity, with the
  // machine frozen, for as long as the silence lasts (here 120 s), and resume when GPS returns.
  StackParams p = test_params();
  LandingStack stack(p);
  UavNavSample nav;
  ShipNavSample ship;
  const Vec2 v_ship(5.14, -0.4);
  StackStep st;
  Vec2 v_live = Vec2::Zero();
  for (int k = 0; k <= 1300; ++k) {
    const double t = 0.1 * k;
    nav.t_s = t;
    nav.p_W_m = Vec3(-40 + 5.14 * t, -30, -16);
    stack.add(nav);
    const bool gps = t <= 5.0 || t >= 125.0;
    if (gps) {
      ship.t_s = t;
      ship.p_W_m = Vec3(v_ship.x() * t, v_ship.y() * t, 0);
      ship.v_W_mps = Vec3(v_ship.x(), v_ship.y(), 0);
      stack.add(ship);
    }
    st = stack.step(t);
    ASSERT_TRUE(st.command_W.allFinite()) << t;
    if (t <= 5.0) {
      ASSERT_TRUE(st.estimate_live) << t;
    }
    if (t < 125.0 && st.estimate_live) v_live = st.estimate.fused.v_NE_mps;  // the last live one
    if (t > 6.5 && t < 125.0) {  // GPS timeout is 1 s
      ASSERT_FALSE(st.estimate_live) << t;
      ASSERT_EQ(st.command_W, mission::hold_command(v_live)) << t;
      ASSERT_EQ(st.mission.state, mission::State::Rendezvous) << t;
    }
  }
  EXPECT_TRUE(st.estimate_live);  // GPS back: re-initialised, steering again
  EXPECT_NEAR(st.estimate.fused.v_NE_mps.x(), v_ship.x(), 0.2);
  EXPECT_NE(st.command_W, mission::hold_command(v_live));
}

TEST(LandingStack, NonFiniteNavigationSamplesAreRejectedAtTheInputAndNeverReachTheCommand) {
  // Rendezvous flies the ship's height (z of the last ship sample) and heading: a UAV sample with
  // any NaN field, or a ship sample with a NaN time or NE field, must be rejected whole; a ship
  // sample's NaN height or heading is "not available" and the last finite one stays (before the
  // gate, a NaN heading made a NaN yaw rate and a NaN height a NaN v_D).
  LandingStack stack(test_params());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ShipNavSample ship;
  ship.v_W_mps = Vec3(5.14, 0, 0);
  ship.heading_rad = 0.1;
  UavNavSample nav;
  for (int k = 0; k <= 70; ++k) {
    const double t = 0.1 * k;
    ship.t_s = nav.t_s = t;
    ship.p_W_m = Vec3(5.14 * t, 0, -1.0);
    nav.p_W_m = Vec3(-30 + 5.14 * t, -20, -18);
    ShipNavSample s = ship;
    UavNavSample n = nav;
    switch (k % 7) {
      case 1: s.heading_rad = nan; break;
      case 2: s.p_W_m.z() = nan; break;
      case 3: s.v_W_mps.y() = nan; break;
      case 4: s.p_W_m.setConstant(nan), s.v_W_mps.setConstant(nan), s.heading_rad = nan; break;
      case 5: n.attitude_rad.yaw = nan; break;
      case 6: n.p_W_m.z() = nan, n.v_W_mps.x() = nan; break;
      default: break;
    }
    stack.add(s);
    stack.add(n);
    const StackStep st = stack.step(t);
    ASSERT_TRUE(st.command_W.allFinite()) << "k = " << k << ": " << st.command_W.transpose();
    ASSERT_TRUE(st.nav_valid);
    ASSERT_TRUE(st.estimate.valid) << k;
    ASSERT_TRUE(st.estimate.fused.p_NE_m.allFinite()) << k;
    EXPECT_EQ(st.mission.state, mission::State::Rendezvous);
  }
}

namespace {
// A ship sailing north at 5.14 m/s seen by a UAV 30 m behind it, for 8 s at 10 Hz; `strip(k, s)`
// may blank fields of the k-th ship sample. Returns the steps.
template <class Strip>
std::vector<StackStep> fly_behind_ship(const StackParams& p, Strip strip) {
  LandingStack stack(p);
  std::vector<StackStep> steps;
  for (int k = 0; k <= 80; ++k) {
    const double t = 0.1 * k;
    ShipNavSample s;
    s.t_s = t;
    s.p_W_m = Vec3(5.14 * t, 2.0, -1.0);
    s.v_W_mps = Vec3(5.14, 0, 0.0);
    s.heading_rad = 0.1;
    strip(k, s);
    UavNavSample n;
    n.t_s = t;
    n.p_W_m = Vec3(-30 + 5.14 * t, -20, -18);
    n.v_W_mps = Vec3(5.14, 0, 0);
    stack.add(s);
    stack.add(n);
    steps.push_back(stack.step(t));
  }
  return steps;
}
}  // namespace

TEST(LandingStack, ShipSamplesWithoutHeightOrHeadingStillGiveTheNorthEastEstimate) {
  // An NMEA receiver without altitude or heading (empty d_m, heading_rad): every ship sample has a
  // NaN down position and heading. Both estimators must still track the ship's NE position and
  // velocity from them (before: every such sample was rejected, and the estimate never valid).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const EstimatorModel model : {EstimatorModel::Paper, EstimatorModel::Deck}) {
    SCOPED_TRACE(model == EstimatorModel::Paper ? "paper" : "deck");
    StackParams p = test_params();
    p.estimator_model = model;
    const auto steps = fly_behind_ship(p, [&](int, ShipNavSample& s) { s.p_W_m.z() = s.heading_rad = nan; });
    const StackStep& last = steps.back();
    ASSERT_TRUE(last.estimate.valid);
    EXPECT_TRUE(last.estimate.gps.live);
    EXPECT_NEAR(last.estimate.fused.p_NE_m.x(), 5.14 * 8.0, 1.0);
    EXPECT_NEAR(last.estimate.fused.p_NE_m.y(), 2.0, 1.0);
    EXPECT_NEAR(last.estimate.fused.v_NE_mps.x(), 5.14, 0.2);
    EXPECT_NEAR(last.estimate.fused.v_NE_mps.y(), 0.0, 0.2);
    for (const StackStep& st : steps) ASSERT_TRUE(st.command_W.allFinite()) << st.t_s;
  }
}

TEST(LandingStack, AShipSampleWithoutHeightOrHeadingKeepsTheLastFiniteOnes) {
  // The paper's stack flies the ship's height and heading from its own copy of the last sample:
  // samples whose d and heading are NaN after a first complete one must give exactly the commands
  // of samples that repeat the first one's d and heading (the estimator sees only NE).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto full = fly_behind_ship(test_params(), [](int, ShipNavSample&) {});
  const auto stripped = fly_behind_ship(test_params(), [&](int k, ShipNavSample& s) {
    if (k > 0) s.p_W_m.z() = s.heading_rad = nan;
  });
  ASSERT_EQ(full.size(), stripped.size());
  for (std::size_t i = 0; i < full.size(); ++i) ASSERT_EQ(full[i].command_W, stripped[i].command_W) << i;
  // A yaw rate toward heading 0.1 rad and a height rate toward the ship's d: both used.
  EXPECT_GT(full.back().command_W[3], 0.0);
}

// The estimator's covariance bound (estimator.valid_sigma_m) marks a long pure prediction
// invalid; the stack already holds on the last live velocity then, so the bound changes no
// command: a ship log that stops after 8 s, replayed for 300 s, gives the commands of a stack
// without the bound, while its estimate ends invalid.
TEST(LandingStack, TheEstimateBoundChangesNoCommandWhenTheShipLogStops) {
  const auto fly = [](double bound_m) {
    StackParams p = test_params();
    p.estimator.valid_sigma_m = bound_m;
    LandingStack stack(p);
    std::vector<StackStep> steps;
    for (int k = 0; k <= 3000; ++k) {
      const double t = 0.1 * k;
      if (t <= 8.0) {
        ShipNavSample s;
        s.t_s = t;
        s.p_W_m = Vec3(5.14 * t, 2.0, -1.0);
        s.v_W_mps = Vec3(5.14, 0, 0.0);
        stack.add(s);
      }
      UavNavSample n;
      n.t_s = t;
      n.p_W_m = Vec3(-30 + 5.14 * t, -20, -18);
      n.v_W_mps = Vec3(5.14, 0, 0);
      stack.add(n);
      steps.push_back(stack.step(t));
    }
    return steps;
  };
  const auto bounded = fly(100.0), unbounded = fly(1e300);
  ASSERT_EQ(bounded.size(), unbounded.size());
  for (std::size_t i = 0; i < bounded.size(); ++i) {
    ASSERT_EQ(bounded[i].command_W, unbounded[i].command_W) << i;
    ASSERT_EQ(bounded[i].mission.state, unbounded[i].mission.state) << i;
  }
  EXPECT_TRUE(unbounded.back().estimate.valid);  // 292 s of prediction, "valid" without the bound
  EXPECT_FALSE(bounded.back().estimate.valid);
  EXPECT_FALSE(bounded.back().estimate_live);
  EXPECT_TRUE(bounded[70].estimate.valid);
  std::size_t last_live = 0;
  for (std::size_t i = 0; i < bounded.size(); ++i)
    if (bounded[i].estimate_live) last_live = i;
  EXPECT_LT(last_live, 100u);  // GPS timeout 1 s after the last sample at 8 s
  EXPECT_EQ(bounded.back().command_W, mission::hold_command(bounded[last_live].estimate.fused.v_NE_mps));
}

TEST(LandingStack, ANanCornerMakesItsLevelInvisibleForThatFrameAndNeverANanCommand) {
  // IBVS 1 over a still pad with a perfect camera: a frame whose first detection (a level-1 tag)
  // has a NaN corner hides level 1 (Hold, finite command); the next clean frame brings IBVS 1 back.
  StackParams p = test_params();
  LandingStack stack(p);
  sim::DeckState deck;
  deck.R_W_D = Mat3::Identity();
  UavNavSample nav;
  nav.p_W_m = Vec3(0.3, -0.2, -7.0);
  ShipNavSample ship;
  sim::FeatureCameraParams cp;
  cp.pixel_noise_px = 0.0;
  const sim::FeatureCamera cam(p.camera, R_body_cam_down(), p.p_B_cam_m, cp);
  std::mt19937_64 rng(1);
  stack.start_in(0.0, mission::State::Ibvs1);
  std::vector<mission::State> states;
  for (int k = 0; k <= 4; ++k) {
    const double t = 0.1 * k;
    nav.t_s = ship.t_s = t;
    stack.add(ship);
    stack.add(nav);
    pad::CameraFrame f;
    ASSERT_TRUE(cam.capture(t, p.pad, deck, nav.p_W_m, Mat3::Identity(), rng, f));
    ASSERT_GT(f.count, 4);
    if (k == 2) {
      sim::poison_first_corner(f);
      ASSERT_EQ(p.pad.tags[static_cast<std::size_t>(p.pad.find(f.detections[0].id))].level, 1);
    }
    stack.add(f);
    const StackStep st = stack.step(t);
    ASSERT_TRUE(st.command_W.allFinite()) << k;
    EXPECT_EQ(st.level_visible[0], k != 2) << k;
    EXPECT_TRUE(st.level_visible[1]) << k;  // the other levels are untouched
    states.push_back(st.mission.state);
  }
  using S = mission::State;
  EXPECT_EQ(states, (std::vector<S>{S::Ibvs1, S::Ibvs1, S::Hold, S::Ibvs1, S::Ibvs1}));
}

// Ours (stack.terminal.pad_hold_after_s): the pad's constant-velocity extrapolation from its last
// measured estimate, with the UAV's own motion from its navigation. Closed form: the pad measured
// at t = 10 s at (3, -1, 2) m moving (5, 0.5, -0.4) m/s; 0.4 s later the filter's free prediction
// has the pad elsewhere, but its UAV position (p - pad_from_uav) is the navigation's.
TEST(ExtrapolateMeasuredPad, ConstantVelocityFromTheLastMeasuredEstimate) {
  estimation::DeckEstimate m;
  m.t_s = 10.0;
  m.p_pad_NE_m = Vec2(3.0, -1.0);
  m.v_pad_NE_mps = Vec2(5.0, 0.5);
  m.a_pad_NE_mps2 = Vec2(1.0, -2.0);
  m.d_pad_m = 2.0;
  m.vd_pad_mps = -0.4;
  estimation::DeckEstimate now = m;
  now.t_s = 10.4;
  now.p_pad_NE_m = Vec2(9.0, 4.0);        // runaway free prediction of the pad ...
  now.pad_from_uav_NE_m = Vec2(4.0, 2.5);  // ... so the UAV (p - pad_from_uav) is at (5, 1.5)
  now.v_pad_NE_mps = Vec2(-7.0, 9.0);
  now.d_pad_m = 5.0;
  now.height_m = 4.5;                      // the UAV at down 0.5
  now.vd_pad_mps = 3.0;
  mission::TerminalInput in;
  in.camera_live = true;
  in.pad_velocity_age_s = 0.7;
  extrapolate_measured_pad(in, now, m);
  // Pad at 10.4 s: (3 + 2, -1 + 0.2, 2 - 0.16); relative to the UAV at (5, 1.5, 0.5).
  EXPECT_NEAR(in.pad_from_uav_NE_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(in.pad_from_uav_NE_m.y(), -2.3, 1e-12);
  EXPECT_NEAR(in.height_m, 1.34, 1e-12);
  EXPECT_EQ(in.v_pad_NE_mps, m.v_pad_NE_mps);
  EXPECT_EQ(in.a_pad_NE_mps2, Vec2::Zero());
  EXPECT_EQ(in.vd_pad_mps, -0.4);
  EXPECT_TRUE(in.camera_live);            // the rest is left alone
  EXPECT_EQ(in.pad_velocity_age_s, 0.7);
  // At the measured step itself the extrapolation is the estimate.
  mission::TerminalInput same;
  m.pad_from_uav_NE_m = Vec2(0.3, -0.2);
  m.height_m = 1.1;
  extrapolate_measured_pad(same, m, m);
  EXPECT_NEAR((same.pad_from_uav_NE_m - m.pad_from_uav_NE_m).norm(), 0.0, 1e-15);
  EXPECT_NEAR(same.height_m, 1.1, 1e-15);
}
