// Scores checked by hand on a small hand-made replay (score_steps) and the chi-square bands.
#include <gtest/gtest.h>

#include <set>

#include "replay/replay.hpp"
#include "replay/replay_io.hpp"

namespace ffibvs::replay {
namespace {

using mission::State;

TEST(BatchDirNames, DistinctAndStableWhateverTheLogsAreCalled) {
  using V = std::vector<std::string>;
  EXPECT_EQ(batch_dir_names({"run", "run", "run_2"}), (V{"run", "run_3", "run_2"}));  // issue 17 item 8
  EXPECT_EQ(batch_dir_names({"a", "b"}), (V{"a", "b"}));
  EXPECT_EQ(batch_dir_names({"x", "x", "x"}), (V{"x", "x_2", "x_3"}));
  EXPECT_EQ(batch_dir_names({"", ""}), (V{"log", "log_2"}));
  EXPECT_EQ(batch_dir_names({"r_2", "r", "r"}), (V{"r_2", "r", "r_3"}));
  const V many = batch_dir_names({"a", "a_2", "a", "a_2", "a", "a_3"});
  EXPECT_EQ(std::set<std::string>(many.begin(), many.end()).size(), many.size());
}

TEST(ChiSquareBand, MatchesTables) {
  const auto b2 = chi_square_band(2, 0.95);
  EXPECT_NEAR(b2[0], 0.0506356, 1e-6);
  EXPECT_NEAR(b2[1], 7.3777589, 1e-6);
  const auto b4 = chi_square_band(4, 0.95);
  EXPECT_NEAR(b4[0], 0.4844186, 1e-6);
  EXPECT_NEAR(b4[1], 11.1432868, 1e-6);
  const auto b1 = chi_square_band(1, 0.9);
  EXPECT_NEAR(b1[0], 0.00393214, 1e-7);
  EXPECT_NEAR(b1[1], 3.8414588, 1e-6);
  EXPECT_THROW(chi_square_band(0, 0.95), std::invalid_argument);
}

// Six ticks at 0.1 s; every expected number below is worked out by hand in the comments.
std::vector<ReplayStep> hand_steps() {
  const State st[6] = {State::Rendezvous, State::Rendezvous, State::Ibvs1, State::Ibvs1, State::Hold, State::Landing};
  const bool vis[6] = {false, true, false, false, true, false};
  std::vector<ReplayStep> v(6);
  for (int k = 0; k < 6; ++k) {
    ReplayStep& r = v[static_cast<std::size_t>(k)];
    r.step.t_s = 0.1 * k;
    r.step.mission.state = st[k];
    r.step.level_visible[0] = vis[k];
    auto& e = r.step.estimate;
    e.valid = k >= 1;
    e.fused.P_p_m2 = Eigen::Matrix2d::Identity();
    e.fused.P_v_m2s2 = 0.25 * Eigen::Matrix2d::Identity();
    r.has_truth = true;
    r.p_true_NE_m = Vec2(5.0, 6.0);
    r.v_true_NE_mps = Vec2(1.0, 2.0);
    // Errors (1, -1) m and (0.5, 0) m/s: NEES = (1 + 0.5^2/0.25) + (1 + 0) = 3; tick 5: 10 m north.
    e.fused.p_NE_m = r.p_true_NE_m + Vec2(k == 5 ? 10.0 : 1.0, -1.0);
    e.fused.v_NE_mps = r.v_true_NE_mps + Vec2(0.5, 0.0);
    r.has_logged = true;
    r.logged_state = k == 4 ? State::Ibvs1 : st[k];
    r.step.command_W = Vec4(1.0, 2.0, 0.5, 0.0);
    r.logged_command_W = r.step.command_W;
    if (k == 2) r.logged_command_W += Vec4(-0.3, 0.0, 0.0, 0.1);
  }
  v[1].step.estimate.gps.nis = 4.0;
  v[1].step.estimate.gps.nis_dof = 4;
  v[3].step.estimate.gps.nis = 20.0;  // outside [0.48, 11.14]
  v[3].step.estimate.gps.nis_dof = 4;
  v[3].step.estimate.gps.gated = true;
  v[2].step.estimate.camera.nis = 1.0;
  v[2].step.estimate.camera.nis_dof = 2;
  return v;
}

TEST(ScoreSteps, HandComputedLog) {
  Dataset d;
  d.name = "hand";
  d.has_ship_nav = true;
  d.ship_nav.push_back({});
  d.uav_nav.push_back({});  // a UAV flew: the controller's scores count (else estimator only)
  io::TouchdownLog td;
  td.touchdown = true;
  td.t_s = 12.5;
  td.error_m = 0.25;
  d.touchdown = td;
  const Scores s = score_steps(hand_steps(), d);
  EXPECT_FALSE(s.camera_only);
  EXPECT_EQ(s.ticks, 6);
  EXPECT_DOUBLE_EQ(s.t_end_s, 0.5);
  // Time in state: the interval to the next tick, the last tick the one before.
  EXPECT_NEAR(s.time_in_state_s[static_cast<int>(State::Rendezvous)], 0.2, 1e-12);
  EXPECT_NEAR(s.time_in_state_s[static_cast<int>(State::Ibvs1)], 0.2, 1e-12);
  EXPECT_NEAR(s.time_in_state_s[static_cast<int>(State::Hold)], 0.1, 1e-12);
  EXPECT_NEAR(s.time_in_state_s[static_cast<int>(State::Landing)], 0.1, 1e-12);
  EXPECT_EQ(s.transitions, 3);
  EXPECT_NEAR(s.t_landing_state_s, 0.5, 1e-12);
  // Markers: first seen at 0.1; lost at 0.2 until 0.4 (gap 0.2); lost again at 0.5 (open, 0 s).
  EXPECT_EQ(s.marker_losses, 2);
  EXPECT_NEAR(s.longest_marker_gap_s, 0.2, 1e-12);
  // Truth: 5 valid ticks; north position errors 1, 1, 1, 1, 10.
  EXPECT_EQ(s.truth_ticks, 5);
  EXPECT_NEAR(s.pos_rmse_NE_m.x(), std::sqrt((4.0 + 100.0) / 5.0), 1e-12);
  EXPECT_NEAR(s.pos_rmse_NE_m.y(), 1.0, 1e-12);
  EXPECT_NEAR(s.vel_rmse_NE_mps.x(), 0.5, 1e-12);
  EXPECT_NEAR(s.vel_rmse_NE_mps.y(), 0.0, 1e-12);
  EXPECT_NEAR(s.nees_mean, (4 * 3.0 + (100.0 + 1.0 + 1.0)) / 5.0, 1e-12);
  EXPECT_NEAR(s.nees_in_band_fraction, 0.8, 1e-12);
  // NIS per source.
  EXPECT_EQ(s.gps.updates, 2);
  EXPECT_EQ(s.gps.gated, 1);
  EXPECT_EQ(s.gps.dof, 4);
  EXPECT_NEAR(s.gps.mean, 12.0, 1e-12);
  EXPECT_NEAR(s.gps.in_band_fraction, 0.5, 1e-12);
  EXPECT_EQ(s.camera.updates, 1);
  EXPECT_NEAR(s.camera.mean, 1.0, 1e-12);
  EXPECT_NEAR(s.camera.in_band_fraction, 1.0, 1e-12);
  // Commands: one tick differs by (0.3, 0, 0, -0.1); one state differs.
  EXPECT_EQ(s.commands_compared, 6);
  EXPECT_NEAR(s.command_max_abs_diff[0], 0.3, 1e-12);
  EXPECT_NEAR(s.command_max_abs_diff[3], 0.1, 1e-12);
  EXPECT_NEAR(s.command_rms_diff[0], std::sqrt(0.09 / 6.0), 1e-12);
  EXPECT_EQ(s.command_max_abs_diff[1], 0.0);
  EXPECT_EQ(s.state_mismatches, 1);
  EXPECT_DOUBLE_EQ(s.t_touchdown_s, 12.5);
  EXPECT_DOUBLE_EQ(s.touchdown_error_m, 0.25);
}

TEST(ScoreSteps, CameraOnlyAndNoTruth) {
  Dataset d;
  std::vector<ReplayStep> steps = hand_steps();
  for (auto& r : steps) r.has_truth = r.has_logged = false;
  const Scores s = score_steps(steps, d);
  EXPECT_TRUE(s.camera_only);
  EXPECT_FALSE(s.has_truth);
  EXPECT_TRUE(std::isnan(s.nees_mean));
  EXPECT_TRUE(std::isnan(s.pos_rmse_NE_m.x()));
  EXPECT_EQ(s.commands_compared, 0);
  EXPECT_TRUE(std::isnan(s.t_touchdown_s));
  const std::string j = scores_json({s});
  EXPECT_NE(j.find("\"mode\": \"camera_only\""), std::string::npos);
  EXPECT_NE(j.find("\"nees_mean\": null"), std::string::npos);
  const std::string b = batch_csv({s, s});
  EXPECT_EQ(std::count(b.begin(), b.end(), '\n'), 3);
}


// ---------------------------------------------------------------------------------------------
// Deck scores (issue 18 item 4) on a hand-made log whose answer is known by hand.

namespace deck_hand {
constexpr double kV = 0.5;            // the deck sinks at a constant 0.5 m/s (down +)
constexpr double kOffset_m = 3.0;     // the estimate's absolute down error (a GPS common error)
constexpr double kSigma_m = 0.1;      // the forecast's own displacement sigma
constexpr double kVarD_m2 = 4.0;      // the now-estimate's down variance
double d_true(double t) { return 2.0 + kV * t; }
double roll_true(double t) { return 0.1 - 0.02 * t; }
double pitch_true(double t) { return 0.01 * t; }

// Truth rows every 0.2 s from 0 to 8 s (beyond the last tick: t + h past 5 s must not be scored).
Dataset dataset() {
  Dataset d;
  d.name = "deck_hand";
  d.has_ship_nav = true;
  d.ship_nav.push_back({});
  d.uav_nav.push_back({});
  for (int k = 0; k <= 40; ++k) {
    io::TruthRow r;
    r.t_s = 0.2 * k;
    r.p_W_pad_m = Vec3(0.0, 0.0, d_true(r.t_s));
    r.v_W_pad_mps = Vec3(0.0, 0.0, kV);
    r.deck_attitude_rad.roll = roll_true(r.t_s);
    r.deck_attitude_rad.pitch = pitch_true(r.t_s);
    d.truth.push_back(r);
  }
  return d;
}

// 51 ticks at 0.1 s (0..5 s). Estimate: d + 3 m, vd exact; forecast displacement v h plus an error
// of +0.1 m at even ticks (inside 1.96 sigma = 0.196 m) and -0.3 m at odd ones (outside); tick 5
// has no valid forecast; attitude valid for k < 30 with errors +1 deg roll, -2 deg pitch, then
// +10 deg while not valid (not scored).
std::vector<ReplayStep> steps() {
  std::vector<ReplayStep> v(51);
  for (int k = 0; k <= 50; ++k) {
    ReplayStep& r = v[static_cast<std::size_t>(k)];
    const double t = 0.1 * k;
    r.step.t_s = t;
    r.step.deck_active = true;
    auto& e = r.step.deck;
    e.t_s = t;
    e.valid = true;
    e.d_pad_m = d_true(t) + kOffset_m;
    e.vd_pad_mps = kV;
    e.var_d_m2 = kVarD_m2;
    e.var_vd_m2s2 = 0.01;
    e.attitude_valid = k < 30;
    const double att_err = e.attitude_valid ? 1.0 : 10.0;
    e.roll_rad = roll_true(t) + deg2rad(att_err);
    e.pitch_rad = pitch_true(t) - deg2rad(2.0 * att_err);
    for (std::size_t i = 0; i < kDeckForecastHorizons_s.size(); ++i) {
      const double h = kDeckForecastHorizons_s[i];
      estimation::DeckForecast& f = r.deck_forecast[i];
      f.valid = k != 5;
      f.h_s = h;
      f.d_pad_m = e.d_pad_m + kV * h + (k % 2 == 0 ? 0.1 : -0.3);
      f.sigma_d_m = std::sqrt(kVarD_m2 + kSigma_m * kSigma_m);
    }
  }
  return v;
}
}  // namespace deck_hand

TEST(ScoreSteps, DeckForecastAndAttitudeOnAConstantSpeedDeck) {
  const Scores s = score_steps(deck_hand::steps(), deck_hand::dataset());
  EXPECT_TRUE(s.deck_active);
  EXPECT_TRUE(s.deck_has_truth);
  // Scored ticks k with t_k + h <= 5 s, k != 5: h = 1: k = 0..40 (21 even, 19 odd without k = 5);
  // h = 2: k = 0..30 (16 even, 14 odd); h = 3: k = 0..20 (11 even, 9 odd).
  const int even[3] = {21, 16, 11}, odd[3] = {19, 14, 9};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const DeckForecastScore& f = s.deck_forecast[static_cast<std::size_t>(i)];
    const double h = i + 1.0;
    const int n = even[i] + odd[i];
    EXPECT_DOUBLE_EQ(f.h_s, h);
    EXPECT_EQ(f.ticks, n);
    // The 3 m absolute offset cancels in the displacement: only the +0.1 / -0.3 errors remain.
    EXPECT_NEAR(f.rmse_m, std::sqrt((even[i] * 0.01 + odd[i] * 0.09) / n), 1e-9);
    EXPECT_NEAR(f.persistence_rmse_m, deck_hand::kV * h, 1e-9);  // displacement 0: error v h
    EXPECT_NEAR(f.const_velocity_rmse_m, 0.0, 1e-9);             // vd h is exact
    EXPECT_NEAR(f.coverage_95, static_cast<double>(even[i]) / n, 1e-12);
    EXPECT_NEAR(f.sigma_mean_m, deck_hand::kSigma_m, 1e-9);      // var_d taken out
  }
  EXPECT_EQ(s.deck_attitude_ticks, 30);
  EXPECT_NEAR(s.deck_roll_rmse_deg, 1.0, 1e-9);
  EXPECT_NEAR(s.deck_pitch_rmse_deg, 2.0, 1e-9);
  EXPECT_EQ(s.deck_vd_ticks, 51);
  EXPECT_NEAR(s.deck_vd_rmse_mps, 0.0, 1e-12);
  EXPECT_NEAR(s.deck_vd_nees_mean, 0.0, 1e-12);

  const std::string j = scores_json({s});
  EXPECT_NE(j.find("\"deck_forecast\": {"), std::string::npos) << j;
  EXPECT_NE(j.find("\"h2\": {"), std::string::npos);
  EXPECT_NE(j.find("\"const_velocity_rmse_m\": "), std::string::npos);
  EXPECT_NE(j.find("\"deck_attitude_rmse_deg\": {"), std::string::npos);
}

TEST(ScoreSteps, DeckKeysAbsentForThePaperStackAndNullWithoutTruth) {
  // The paper's stack (deck_active false): no deck key at all (its scores.json is unchanged).
  std::vector<ReplayStep> paper = deck_hand::steps();
  for (auto& r : paper) r.step.deck_active = false;
  const Scores p = score_steps(paper, deck_hand::dataset());
  EXPECT_FALSE(p.deck_active);
  EXPECT_EQ(p.deck_forecast[1].ticks, 0);
  EXPECT_TRUE(std::isnan(p.deck_forecast[1].rmse_m));
  for (const char* k : {"\"deck_forecast\"", "\"deck_attitude_rmse_deg\"", "\"deck_vd\""})
    EXPECT_EQ(scores_json({p}).find(k), std::string::npos) << k;
  // The deck estimator without truth: the keys are there and null.
  Dataset no_truth = deck_hand::dataset();
  no_truth.truth.clear();
  const Scores n = score_steps(deck_hand::steps(), no_truth);
  EXPECT_TRUE(n.deck_active);
  EXPECT_FALSE(n.deck_has_truth);
  EXPECT_TRUE(std::isnan(n.deck_roll_rmse_deg));
  const std::string j = scores_json({n});
  EXPECT_NE(j.find("\"deck_forecast\": null"), std::string::npos) << j;
  EXPECT_NE(j.find("\"deck_attitude_rmse_deg\": null"), std::string::npos);
}

}  // namespace
}  // namespace ffibvs::replay
