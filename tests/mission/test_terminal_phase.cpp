// The terminal phase: the commit rule on constructed forecasts (a window that opens, one that
// closes during the descent, none at all), the wave-off rules, and the closing law on a kinematic
// deck with a known heave (the contact speed relative to the deck is the law's touchdown speed).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "mission/terminal_phase.hpp"

namespace ffibvs::mission {
namespace {

/// An outlook of a deck whose down velocity is vd(t + tau), known exactly (sigma 0), level.
template <class F>
DeckOutlook outlook_of(F&& vd, double t, double sigma = 0.0) {
  DeckOutlook o;
  o.valid = o.attitude_valid = true;
  for (int k = 0; k < DeckOutlook::kSteps; ++k) {
    const auto i = static_cast<std::size_t>(k);
    o.vd_mps[i] = vd(t + k * o.step_s);
    o.sigma_vd_mps[i] = sigma;
    o.roll_rad[i] = o.pitch_rad[i] = o.sigma_attitude_rad[i] = 0.0;
  }
  return o;
}

TerminalInput at_hover(const TerminalParams& p, double t) {
  TerminalInput in;
  in.t_s = t;
  in.height_m = p.hover_height_m;
  in.camera_live = true;
  return in;
}

TEST(EvaluateCommit, ContactTimeFollowsTheClosingLaw) {
  // Calm deck: g' = -min(vmax, v0 + k g) from g0 = hover - contact; closed form while unsaturated.
  TerminalParams p;
  p.max_closing_speed_mps = 10.0;  // never saturates here
  p.max_uav_descent_mps = 10.0;
  TerminalInput in = at_hover(p, 0.0);
  in.outlook = outlook_of([](double) { return 0.0; }, 0.0);
  const CommitCheck c = evaluate_commit(p, in, 1.0, false);
  ASSERT_TRUE(c.ok);
  const double g0 = p.hover_height_m - p.contact_height_m, a = p.touchdown_speed_mps / p.closing_gain_per_s;
  const double t_exact = std::log((g0 + a) / a) / p.closing_gain_per_s;
  EXPECT_NEAR(c.t_contact_s, t_exact, 0.06);  // the rule integrates at 50 ms
}

TEST(EvaluateCommit, AWindowThatOpensIsTakenOnlyWhenTheContactFallsInIt) {
  // Deck down speed 2 m/s except a quiet spell in [10, 13] s: from t, the contact comes ~2.3 s later.
  const auto vd = [](double t) { return (t >= 10.0 && t <= 13.0) ? 0.1 : 2.0; };
  TerminalParams p;
  int first_ok = -1;
  for (int k = 0; k <= 150; ++k) {
    const double t = 0.1 * k;
    TerminalInput in = at_hover(p, t);
    in.outlook = outlook_of(vd, t);
    const CommitCheck c = evaluate_commit(p, in, 1.0, false);
    if (c.ok && first_ok < 0) first_ok = k;
    if (c.ok) {
      EXPECT_GE(t + c.t_contact_s, 10.0 - 1e-9);
      EXPECT_LE(t + c.t_contact_s, 13.0 + 1e-9);
    }
  }
  ASSERT_GE(first_ok, 0);  // the window is found
}

TEST(EvaluateCommit, NoWindowAtAllNeverCommits) {
  // A deck heaving at +-2.5 m/s (never slow for long enough): every horizon fails speed or vehicle limits.
  const auto vd = [](double t) { return 2.5 * std::cos(1.2 * t) > 0 ? 2.5 : -2.5; };
  TerminalParams p;
  TerminalPhase ph(p);
  ph.reset(0.0);
  for (int k = 0; k < 600; ++k) {
    TerminalInput in = at_hover(p, 0.1 * k);
    in.outlook = outlook_of(vd, in.t_s);
    const TerminalOutput out = ph.step(in);
    ASSERT_EQ(out.state, TerminalState::Track) << k;
    EXPECT_FALSE(out.committed_now);
  }
}

TEST(EvaluateCommit, EachLimitRefusesACommit) {
  TerminalParams p;
  TerminalInput in = at_hover(p, 0.0);
  in.outlook = outlook_of([](double) { return 0.0; }, 0.0);
  ASSERT_TRUE(evaluate_commit(p, in, 1.0, false).ok);
  TerminalInput e = in;
  e.pad_from_uav_NE_m = Vec2(0.2, 0.0);
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kHorizontalError);
  e = in;
  e.camera_live = false;
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kCameraLost);
  e = in;
  e.outlook.valid = false;
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kNoForecast);
  e = in;
  e.outlook.roll_rad.fill(p.max_roll_rad + deg2rad(1.0));
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kRoll);
  e = in;
  e.outlook.pitch_rad.fill(-(p.max_pitch_rad + deg2rad(1.0)));
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kPitch);
  e = in;
  // uncertain: 0 + confidence_sigmas x sigma > the limit
  const double sigma = 1.1 * p.max_deck_speed_mps / p.confidence_sigmas;
  e.outlook = outlook_of([](double) { return 0.0; }, 0.0, sigma);
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kDeckSpeed);
  e = in;
  const double T = evaluate_commit(p, in, 1.0, false).t_contact_s;
  e.outlook = outlook_of([T](double t) { return 3.0 * (t - T); }, 0.0);  // 3 m/s^2, at rest at the contact
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kDeckAccel);
  e = in;
  // the deck falls fast just before the contact: deck speed + closing > the descent limit there
  // (the deck is slow again exactly at the contact, so only the vehicle limit refuses)
  const double fast = p.max_uav_descent_mps;
  e.outlook = outlook_of([T, fast](double t) { return (t > T - 0.6 && t < T - 0.1) ? fast : 0.0; }, 0.0);
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kVehicleLimit);
  // The same fall earlier in the descent (before its last vehicle_check_s) only opens the gap: no
  // refusal; a deck rising faster than the vehicle climbs refuses at any time.
  // (0.4 s clear of the window: the outlook interpolates between its 0.25 s samples)
  ASSERT_GT(T - p.vehicle_check_s, 0.6);
  e.outlook = outlook_of([T, fast, &p](double t) { return t < T - p.vehicle_check_s - 0.4 ? fast : 0.0; }, 0.0);
  EXPECT_FALSE(evaluate_commit(p, e, 1.0, false).violations & kVehicleLimit);
  const double rise = -(p.max_uav_climb_mps + p.max_closing_speed_mps + 0.2);  // beyond climb + closing
  e.outlook = outlook_of([rise](double t) { return t < 0.3 ? rise : 0.0; }, 0.0);
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kVehicleLimit);
  e = in;
  e.height_m = 30.0;  // contact beyond the 5 s outlook
  EXPECT_TRUE(evaluate_commit(p, e, 1.0, false).violations & kBeyondHorizon);
}

TEST(TerminalPhase, AWindowThatClosesDuringTheDescentWavesOffAndTheNextIsTaken) {
  // Quiet deck; at t = 2 s (during the descent) the forecast changes: the deck will be fast at the
  // contact; quiet again from 12 s.
  TerminalParams p;
  TerminalPhase ph(p);
  ph.reset(0.0);
  double h = p.hover_height_m;
  bool committed = false, waved = false;
  int wave_offs = 0;
  double t_commit_again = -1.0;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.1 * k;
    TerminalInput in = at_hover(p, t);
    in.height_m = h;
    const bool closed = t >= 2.0 && t < 12.0;
    in.outlook = outlook_of([&](double) { return closed ? 1.5 : 0.0; }, t);
    const TerminalOutput out = ph.step(in);
    if (out.committed_now) {
      if (!committed) committed = true;
      else if (waved && t_commit_again < 0) t_commit_again = t;
    }
    if (out.waved_off_now) waved = true;
    wave_offs = out.wave_offs;
    h -= 0.1 * (out.command_W.z() - (closed ? 1.5 : 0.0));  // ideal vehicle over the (forecast) deck
    if (h <= p.contact_height_m) break;
  }
  EXPECT_TRUE(committed);
  EXPECT_TRUE(waved);
  EXPECT_EQ(wave_offs, 1);
  EXPECT_GE(t_commit_again, 12.0 - 1e-9);  // the next window, after the climb back
}

TEST(TerminalPhase, NoWaveOffOnceContactIsCloserThanTheCommittedGap) {
  TerminalParams p;
  TerminalPhase ph(p);
  ph.reset(0.0);
  TerminalInput in = at_hover(p, 0.0);
  in.outlook = outlook_of([](double) { return 0.0; }, 0.0);
  for (int k = 0; k <= 15; ++k) {  // commit after min_track_s
    in.t_s = 0.1 * k;
    ph.step(in);
  }
  ASSERT_EQ(ph.state(), TerminalState::Descend);
  in.t_s = 2.0;
  in.height_m = p.contact_height_m + 0.5 * p.committed_gap_m;
  in.camera_live = false;  // lost, but contact is imminent
  EXPECT_EQ(ph.step(in).state, TerminalState::Descend);
  in.t_s = 2.1;
  in.height_m = p.contact_height_m + 2.0 * p.committed_gap_m;  // higher: the loss now waves off
  const TerminalOutput out = ph.step(in);
  EXPECT_EQ(out.state, TerminalState::WaveOff);
  EXPECT_TRUE(out.wave_off_reason & kCameraLost);
}

TEST(TerminalPhase, ClosingLawOnAKinematicHeavingDeckTouchesDownAtTheTouchdownSpeed) {
  // Deck heave 1.5 sin(0.9 t) (down), an ideal vehicle that flies the command (velocity tracking
  // with the lead the law assumes): the closing speed at contact must be the law's.
  TerminalParams p;
  p.lead_s = 0.0;  // an ideal vehicle has no lag to lead
  p.max_deck_speed_mps = 0.5;
  p.max_uav_descent_mps = 3.0;
  TerminalPhase ph(p);
  const auto d = [](double t) { return 1.5 * std::sin(0.9 * t); };
  const auto vd = [](double t) { return 1.35 * std::cos(0.9 * t); };
  ph.reset(0.0);
  double z_uav = d(0.0) - p.hover_height_m;  // NED down: above the pad
  const double dt = 0.01;
  double t = 0.0, closing = NAN;
  for (int k = 0; k < 6000; ++k) {
    t = k * dt;
    TerminalInput in = at_hover(p, t);
    in.height_m = d(t) - z_uav;
    in.outlook = outlook_of(vd, t);
    const TerminalOutput out = ph.step(in);
    z_uav += dt * out.command_W.z();
    if (d(t + dt) - z_uav <= p.contact_height_m) {
      closing = out.command_W.z() - vd(t);
      break;
    }
  }
  ASSERT_TRUE(std::isfinite(closing));
  EXPECT_NEAR(closing, p.touchdown_speed_mps, 0.02);
  EXPECT_LT(std::abs(vd(t)), p.max_deck_speed_mps + 0.05);  // it landed in a window
}

// The horizontal law, closed form: v_NE = v_pad + lead a_pad + sat(gain r), lead =
// max(camera_only_horizontal_lead_s, horizontal_lead_s - age of the ship GPS/INS sample): the full
// lead on a fresh sample, shortened by a late one, the least one camera-only (age +inf); the
// correction saturates at its norm limit.
TEST(TerminalPhase, HorizontalLawLeadsByTheMeasuredPadAccelerationOnly) {
  TerminalParams p;
  p.horizontal_lead_s = 0.6;
  p.camera_only_horizontal_lead_s = 0.1;
  TerminalPhase tp(p);
  tp.reset(0.0);
  TerminalInput in = at_hover(p, 0.0);
  in.outlook = outlook_of([](double) { return 0.0; }, 0.0);
  in.v_pad_NE_mps = Vec2(5.0, -0.5);
  in.a_pad_NE_mps2 = Vec2(0.4, 2.0);
  in.pad_from_uav_NE_m = Vec2(0.1, -0.2);
  const Vec2 corr = p.horizontal_gain_per_s * in.pad_from_uav_NE_m;  // 0.45 m/s: below the limit
  ASSERT_LT(corr.norm(), p.max_horizontal_correction_mps);
  in.pad_velocity_age_s = 0.0;
  Vec4 c = tp.step(in).command_W;
  EXPECT_NEAR(c[0], 5.0 + 0.6 * 0.4 + corr.x(), 1e-12);
  EXPECT_NEAR(c[1], -0.5 + 0.6 * 2.0 + corr.y(), 1e-12);
  in.pad_velocity_age_s = 0.3;  // a sample 0.3 s old: lead 0.3 s
  c = tp.step(in).command_W;
  EXPECT_NEAR(c[0], 5.0 + 0.3 * 0.4 + corr.x(), 1e-12);
  EXPECT_NEAR(c[1], -0.5 + 0.3 * 2.0 + corr.y(), 1e-12);
  in.pad_velocity_age_s = 0.55;  // 0.05 s of lead left, below the least lead
  c = tp.step(in).command_W;
  EXPECT_NEAR(c[1], -0.5 + 0.1 * 2.0 + corr.y(), 1e-12);
  in.pad_velocity_age_s = std::numeric_limits<double>::infinity();  // camera-only: the least lead
  c = tp.step(in).command_W;
  EXPECT_NEAR(c[0], 5.0 + 0.1 * 0.4 + corr.x(), 1e-12);
  EXPECT_NEAR(c[1], -0.5 + 0.1 * 2.0 + corr.y(), 1e-12);
  in.pad_from_uav_NE_m = Vec2(30.0, 40.0);  // correction 100 m/s: limited to its norm, along r
  c = tp.step(in).command_W;
  EXPECT_NEAR(c[0], 5.0 + 0.1 * 0.4 + p.max_horizontal_correction_mps * 0.6, 1e-12);
  EXPECT_NEAR(c[1], -0.5 + 0.1 * 2.0 + p.max_horizontal_correction_mps * 0.8, 1e-12);
}

TEST(TerminalParams, ValidateNamesTheKey) {
  EXPECT_NO_THROW(TerminalParams{}.validate("stack.terminal"));
  const auto bad = [](auto mutate, const std::string& key) {
    TerminalParams p;
    mutate(p);
    try {
      p.validate("stack.terminal");
      ADD_FAILURE() << key;
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.key(), key);
    }
  };
  bad([](TerminalParams& p) { p.hover_height_m = 0.1; }, "stack.terminal.hover_height_m");
  bad([](TerminalParams& p) { p.touchdown_speed_mps = 0.0; }, "stack.terminal.touchdown_speed_mps");
  bad([](TerminalParams& p) { p.max_closing_speed_mps = 0.1; }, "stack.terminal.max_closing_speed_mps");
  bad([](TerminalParams& p) { p.abort_margin = 0.5; }, "stack.terminal.abort_margin");
  bad([](TerminalParams& p) { p.lead_s = 3.0; }, "stack.terminal.lead_s");
  bad([](TerminalParams& p) { p.camera_only_horizontal_lead_s = -0.1; }, "stack.terminal.camera_only_horizontal_lead_s");
  bad([](TerminalParams& p) { p.max_roll_rad = std::nan(""); }, "stack.terminal.max_roll_rad");
  bad([](TerminalParams& p) { p.confidence_sigmas = -1.0; }, "stack.terminal.confidence_sigmas");
}

}  // namespace
}  // namespace ffibvs::mission
