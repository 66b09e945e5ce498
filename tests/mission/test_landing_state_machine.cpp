// Tests of LandingStateMachine: a table of every transition, every timing boundary just under
// and just over (10 Hz, exact 8 Hz and irregular steps), timer restarts, reacquisition, reset,
// the terminal Landing state, input checks, strings, and a seeded random run that checks every
// transition against the rules.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "core/error.hpp"
#include <vector>

#include "mission/landing_state_machine.hpp"

namespace {

using namespace ffibvs;
using namespace ffibvs::mission;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBig = 100.0;   // side error far above every default threshold [px]
constexpr double kSmall = 1.0;   // side error below every default threshold [px]
constexpr double kDt8 = 0.125;   // exact binary step (8 Hz): times are exact in double
const Vec3 kZone(0.5, -0.3, -15.2);   // inside the default rendezvous zone
const Vec3 kFar(-60.0, 31.8, -31.2);  // paper's initial offset: outside the zone
const Vec3 kLow(0.2, 0.1, -6.0);      // over the pad during IBVS (outside the zone)

MissionInput make(double t, const Vec3& p, std::array<bool, 3> vis, std::array<double, 3> err) {
  MissionInput in;
  in.t_s = t;
  in.p_uav_from_pad_W_m = p;
  in.level_visible = vis;
  for (int i = 0; i < 3; ++i) in.side_error_px[i] = vis[i] ? err[i] : kNaN;
  return in;
}
// In the rendezvous zone with the level-1 tags seen (level-1 error large: not complete).
MissionInput rdv(double t) { return make(t, kZone, {true, false, false}, {kBig, kNaN, kNaN}); }
// Level 1 seen, but outside the zone.
MissionInput far_seen(double t) { return make(t, kFar, {true, false, false}, {kBig, kNaN, kNaN}); }
// Servoing `level` (1..3) with side error err; the next level is also seen (error large).
MissionInput servo(double t, int level, double err) {
  std::array<bool, 3> vis{false, false, false};
  std::array<double, 3> e{kNaN, kNaN, kNaN};
  vis[level - 1] = true;
  e[level - 1] = err;
  if (level < 3) {
    vis[level] = true;
    e[level] = kBig;
  }
  return make(t, kLow, vis, e);
}
// No marker seen at all.
MissionInput lost(double t) { return make(t, kLow, {false, false, false}, {kNaN, kNaN, kNaN}); }

State ibvs(int level) { return level == 1 ? State::Ibvs1 : level == 2 ? State::Ibvs2 : State::Ibvs3; }
State next_after(int level) { return level == 3 ? State::Landing : ibvs(level + 1); }

// A machine and the time of its last step.
struct Sim {
  LandingStateMachine sm{MissionParams{}};
  double t = -1.0;
  MissionOutput out{};
  MissionOutput step(const MissionInput& in) {
    t = in.t_s;
    out = sm.step(in);
    return out;
  }
  // Steps f(t) at t = t0 + k dt (k = 0, 1, ...) until the state is `target`; fails after max_s.
  void until(State target, double t0, double dt, const std::function<MissionInput(double)>& f,
             double max_s = 20.0) {
    for (int k = 0; k * dt <= max_s; ++k) {
      if (step(f(t0 + k * dt)).state == target) return;
    }
    ADD_FAILURE() << "never reached " << to_string(target);
  }
};

// Scripted histories (exact 8 Hz steps).  Each ends with the machine in the named state; the
// level's completion timer is not running and no loss is pending.
void to_ibvs(Sim& s, int level) {
  s.until(State::Ibvs1, 0.0, kDt8, rdv);
  for (int l = 1; l < level; ++l)
    s.until(ibvs(l + 1), s.t + kDt8, kDt8, [l](double t) { return servo(t, l, kSmall); });
  ASSERT_EQ(s.sm.state(), ibvs(level));
}
// Returns the loss time (the step at which the level's markers were first missing).
double to_hold(Sim& s, int level) {
  to_ibvs(s, level);
  s.step(lost(s.t + kDt8));
  EXPECT_EQ(s.out.state, State::Hold);
  return s.t;
}
// Returns the loss time; the machine has just entered Rising.
double to_rising(Sim& s, int level) {
  const double t_lost = to_hold(s, level);
  s.until(State::Rising, s.t + kDt8, kDt8, lost);
  EXPECT_NEAR(s.t - t_lost, 3.125, 1e-12);
  return t_lost;
}
void to_landing(Sim& s) {
  to_ibvs(s, 3);
  s.until(State::Landing, s.t + kDt8, kDt8, [](double t) { return servo(t, 3, kSmall); });
}

// ---------------------------------------------------------------------------------------------
// Table of transitions: each row scripts a history, applies one input, checks the output.
struct Row {
  std::string name;
  std::function<double(Sim&)> setup;  // returns a reference time for the input
  std::function<MissionInput(double)> input;
  State state;
  Reason reason;
  int level;
  bool reset;
  bool transition;  // this step makes a transition (t_last_transition_s == input t)
};

std::vector<Row> transition_table() {
  std::vector<Row> rows;
  const auto last_t = [](Sim& s) { return s.t; };
  // Rendezvous.
  rows.push_back({"Rendezvous dwell 2.95 s stays",
                  [](Sim& s) { s.step(rdv(0.0)); return 0.0; },
                  [](double t0) { return rdv(t0 + 2.95); }, State::Rendezvous, Reason::Start, 0,
                  false, false});
  rows.push_back({"Rendezvous dwell 3.05 s -> Ibvs1",
                  [](Sim& s) { s.step(rdv(0.0)); s.step(rdv(1.5)); return 0.0; },
                  [](double t0) { return rdv(t0 + 3.05); }, State::Ibvs1, Reason::DwellInZone, 1,
                  false, true});
  rows.push_back({"Rendezvous level 1 seen outside the zone stays",
                  [](Sim& s) { for (int k = 0; k <= 80; ++k) s.step(far_seen(0.125 * k)); return s.t; },
                  [](double t) { return far_seen(t + 0.125); }, State::Rendezvous, Reason::Start,
                  0, false, false});
  rows.push_back({"Rendezvous in zone with only level 2 seen stays",
                  [](Sim& s) {
                    for (int k = 0; k <= 80; ++k)
                      s.step(make(0.125 * k, kZone, {false, true, false}, {kNaN, kBig, kNaN}));
                    return s.t;
                  },
                  [](double t) { return make(t + 0.125, kZone, {false, true, false}, {kNaN, kBig, kNaN}); },
                  State::Rendezvous, Reason::Start, 0, false, false});
  for (int l = 1; l <= 3; ++l) {
    const std::string L = std::to_string(l);
    // IbvsN -> Hold.
    rows.push_back({"Ibvs" + L + " markers lost -> Hold",
                    [l, last_t](Sim& s) { to_ibvs(s, l); return last_t(s); },
                    [](double t) { return lost(t + 0.1); }, State::Hold, Reason::MarkersLost, l,
                    false, true});
    // IbvsN level complete (timer started at t0) -> next.
    rows.push_back({"Ibvs" + L + " complete 3.05 s -> " + to_string(next_after(l)),
                    [l](Sim& s) { to_ibvs(s, l); s.step(servo(s.t + 0.1, l, kSmall)); return s.t; },
                    [l](double t0) { return servo(t0 + 3.05, l, kSmall); }, next_after(l),
                    Reason::LevelComplete, l == 3 ? 0 : l + 1, false, true});
    rows.push_back({"Ibvs" + L + " complete 2.95 s stays",
                    [l](Sim& s) { to_ibvs(s, l); s.step(servo(s.t + 0.1, l, kSmall)); return s.t; },
                    [l](double t0) { return servo(t0 + 2.95, l, kSmall); }, ibvs(l),
                    l == 1 ? Reason::DwellInZone : Reason::LevelComplete, l, false, false});
    // Hold -> IbvsN on reacquisition of the resumed level.
    rows.push_back({"Hold level " + L + " seen again -> Ibvs" + L,
                    [l](Sim& s) { return to_hold(s, l); },
                    [l](double t) { return servo(t + 1.0, l, kBig); }, ibvs(l),
                    Reason::MarkersReacquired, l, false, true});
    // Hold -> Rising.
    rows.push_back({"Hold lost 3.05 s -> Rising (level " + L + ")",
                    [l](Sim& s) { return to_hold(s, l); },
                    [](double t_lost) { return lost(t_lost + 3.05); }, State::Rising,
                    Reason::LostTooLongRising, l, false, true});
    rows.push_back({"Hold lost 2.95 s stays (level " + L + ")",
                    [l](Sim& s) { return to_hold(s, l); },
                    [](double t_lost) { return lost(t_lost + 2.95); }, State::Hold,
                    Reason::MarkersLost, l, false, false});
    // Rising -> IbvsN on reacquisition.
    rows.push_back({"Rising level " + L + " seen again -> Ibvs" + L,
                    [l](Sim& s) { to_rising(s, l); return s.t; },
                    [l](double t) { return servo(t + 0.5, l, kBig); }, ibvs(l),
                    Reason::MarkersReacquired, l, false, true});
    // Rising -> reset -> Rendezvous.
    rows.push_back({"Rising lost 5.05 s -> reset, Rendezvous (level " + L + ")",
                    [l](Sim& s) { return to_rising(s, l); },
                    [](double t_lost) { return lost(t_lost + 5.05); }, State::Rendezvous,
                    Reason::LostTooLongReset, 0, true, true});
    rows.push_back({"Rising lost 4.95 s stays (level " + L + ")",
                    [l](Sim& s) { return to_rising(s, l); },
                    [](double t_lost) { return lost(t_lost + 4.95); }, State::Rising,
                    Reason::LostTooLongRising, l, false, false});
    // A step gap longer than lost_reset_s in Hold resets directly.
    rows.push_back({"Hold lost 5.05 s in one gap -> reset (level " + L + ")",
                    [l](Sim& s) { return to_hold(s, l); },
                    [](double t_lost) { return lost(t_lost + 5.05); }, State::Rendezvous,
                    Reason::LostTooLongReset, 0, true, true});
  }
  // Only the servoed / resumed level counts.
  rows.push_back({"Ibvs2 with level 1 lost but level 2 seen stays",
                  [last_t](Sim& s) { to_ibvs(s, 2); return last_t(s); },
                  [](double t) { return make(t + 0.1, kLow, {false, true, false}, {kNaN, kBig, kNaN}); },
                  State::Ibvs2, Reason::LevelComplete, 2, false, false});
  rows.push_back({"Ibvs2 with levels 1 and 3 seen but level 2 lost -> Hold",
                  [last_t](Sim& s) { to_ibvs(s, 2); return last_t(s); },
                  [](double t) { return make(t + 0.1, kLow, {true, false, true}, {kSmall, kNaN, kSmall}); },
                  State::Hold, Reason::MarkersLost, 2, false, true});
  rows.push_back({"Hold (level 2) with levels 1 and 3 seen stays",
                  [](Sim& s) { return to_hold(s, 2); },
                  [](double t) { return make(t + 0.5, kLow, {true, false, true}, {kSmall, kNaN, kSmall}); },
                  State::Hold, Reason::MarkersLost, 2, false, false});
  rows.push_back({"Rising (level 3) with level 2 seen stays",
                  [](Sim& s) { to_rising(s, 3); return s.t; },
                  [](double t) { return make(t + 0.5, kLow, {false, true, false}, {kNaN, kSmall, kNaN}); },
                  State::Rising, Reason::LostTooLongRising, 3, false, false});
  // Landing is terminal.
  rows.push_back({"Landing markers lost stays",
                  [](Sim& s) { to_landing(s); return s.t; },
                  [](double t) { return lost(t + 10.0); }, State::Landing, Reason::LevelComplete,
                  0, false, false});
  rows.push_back({"Landing far from the pad stays",
                  [](Sim& s) { to_landing(s); return s.t; },
                  [](double t) { return make(t + 0.1, kFar, {false, false, false}, {kNaN, kNaN, kNaN}); },
                  State::Landing, Reason::LevelComplete, 0, false, false});
  return rows;
}

TEST(LandingStateMachine, TransitionTable) {
  const auto rows = transition_table();
  EXPECT_GE(rows.size(), 40u);
  for (const Row& r : rows) {
    SCOPED_TRACE(r.name);
    Sim s;
    const double t_ref = r.setup(s);
    if (::testing::Test::HasFatalFailure()) return;
    const double t_last_before = s.out.t_last_transition_s;
    const MissionInput in = r.input(t_ref);
    ASSERT_GE(in.t_s, s.t);
    const MissionOutput o = s.step(in);
    EXPECT_EQ(o.state, r.state) << to_string(o.state);
    EXPECT_EQ(o.reason, r.reason) << to_string(o.reason);
    EXPECT_EQ(o.ibvs_level, r.level);
    EXPECT_EQ(o.reset, r.reset);
    EXPECT_EQ(o.velocity_source, velocity_source_of(r.state));
    EXPECT_EQ(s.sm.state(), r.state);
    if (r.transition) {
      EXPECT_EQ(o.t_last_transition_s, in.t_s);
    } else {
      EXPECT_EQ(o.t_last_transition_s, t_last_before);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Timing boundaries: each timed condition starts at t0 (the first step where it holds); the
// machine must be in `before` at every step with elapsed <= duration, and in `after` at the
// first step with elapsed > duration.
struct TimerCase {
  std::string name;
  std::function<double(Sim&)> setup;  // returns t0; already stepped at t0 (or later)
  std::function<MissionInput(double)> cond;
  double duration;
  State before, after;
  Reason reason;
  bool reset;
};

std::vector<TimerCase> timer_cases() {
  std::vector<TimerCase> c;
  c.push_back({"dwell",
               [](Sim& s) {
                 for (int k = 0; k < 8; ++k) s.step(far_seen(kDt8 * k));
                 s.step(rdv(1.0));
                 return 1.0;
               },
               rdv, 3.0, State::Rendezvous, State::Ibvs1, Reason::DwellInZone, false});
  for (int l = 1; l <= 3; ++l) {
    const std::string L = std::to_string(l);
    c.push_back({"level " + L + " completion",
                 [l](Sim& s) {
                   to_ibvs(s, l);
                   s.step(servo(s.t + kDt8, l, kBig));
                   s.step(servo(s.t + kDt8, l, kSmall));
                   return s.t;
                 },
                 [l](double t) { return servo(t, l, kSmall); }, 3.0, ibvs(l), next_after(l),
                 Reason::LevelComplete, false});
    c.push_back({"hold_to_rising level " + L, [l](Sim& s) { return to_hold(s, l); }, lost, 3.0,
                 State::Hold, State::Rising, Reason::LostTooLongRising, false});
    c.push_back({"lost_reset level " + L, [l](Sim& s) { return to_rising(s, l); }, lost, 5.0,
                 State::Rising, State::Rendezvous, Reason::LostTooLongReset, true});
  }
  return c;
}

enum class Pattern { TenHz, TenHzAccumulated, EightHzExact, Irregular };

// Offsets from t0 to step at; the last one is the first past the duration.
std::vector<double> offsets(Pattern p, double duration, std::mt19937_64& rng) {
  std::vector<double> o;
  switch (p) {
    case Pattern::TenHz:  // ..., D - 0.1, D nominally (inexact in binary), D + 0.1
      for (int k = 1; k * 0.1 < duration + 0.05; ++k) o.push_back(k * 0.1);
      o.push_back(duration + 0.1);
      break;
    case Pattern::TenHzAccumulated: {  // t += 0.1 as a naive loop does: rounding drifts
      double x = 0.0;
      for (int k = 1; k <= static_cast<int>(std::lround(duration * 10.0)); ++k) o.push_back(x += 0.1);
      o.push_back(x += 0.1);
      break;
    }
    case Pattern::EightHzExact:  // ..., D exactly (strict: no transition), D + 0.125
      for (int k = 1; k * kDt8 <= duration; ++k) o.push_back(k * kDt8);
      o.push_back(duration + kDt8);
      break;
    case Pattern::Irregular: {  // random steps, then D - 0.05 and D + 0.05
      std::uniform_real_distribution<double> dt(0.01, 0.3);
      for (double x = dt(rng); x < duration - 0.05; x += dt(rng)) o.push_back(x);
      o.push_back(duration - 0.05);
      o.push_back(duration + 0.05);
      break;
    }
  }
  return o;
}

TEST(LandingStateMachine, EveryTimingBoundaryJustUnderAndJustOver) {
  std::mt19937_64 rng(20240611);
  for (const TimerCase& c : timer_cases()) {
    for (Pattern p : {Pattern::TenHz, Pattern::TenHzAccumulated, Pattern::EightHzExact,
                      Pattern::Irregular}) {
      for (int rep = 0; rep < (p == Pattern::Irregular ? 20 : 1); ++rep) {
        SCOPED_TRACE(c.name + " pattern " + std::to_string(static_cast<int>(p)) + " rep " +
                     std::to_string(rep));
        Sim s;
        const double t0 = c.setup(s);
        ASSERT_EQ(s.sm.state(), c.before);
        const auto off = offsets(p, c.duration, rng);
        for (std::size_t i = 0; i < off.size(); ++i) {
          const double t = t0 + off[i];
          if (t <= s.t) continue;  // the setup already stepped past it (lost_reset: Rising)
          const MissionOutput o = s.step(c.cond(t));
          if (i + 1 < off.size()) {
            ASSERT_EQ(o.state, c.before) << "at elapsed " << off[i];
          } else {
            EXPECT_EQ(o.state, c.after) << "at elapsed " << off[i];
            EXPECT_EQ(o.reason, c.reason);
            EXPECT_EQ(o.reset, c.reset);
            EXPECT_EQ(o.t_last_transition_s, t);
          }
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The dwell restarts when the condition fails for one step.
void expect_dwell_restart(const std::function<MissionInput(double)>& breaker) {
  Sim s, control;
  for (int k = 0; k <= 20; ++k) {  // 0 .. 2.0 s in the zone with level 1
    s.step(rdv(0.1 * k));
    control.step(rdv(0.1 * k));
  }
  EXPECT_EQ(s.step(breaker(2.1)).state, State::Rendezvous);
  EXPECT_EQ(control.step(rdv(2.1)).state, State::Rendezvous);
  // Without the break the machine enters Ibvs1 past 3 s.
  control.step(rdv(2.9));
  EXPECT_EQ(control.step(rdv(3.05)).state, State::Ibvs1);
  // With the break, the dwell counts from 2.2 s.
  for (int k = 0; k <= 29; ++k) ASSERT_EQ(s.step(rdv(2.2 + 0.1 * k)).state, State::Rendezvous);
  EXPECT_EQ(s.step(rdv(2.2 + 2.95)).state, State::Rendezvous);
  const MissionOutput o = s.step(rdv(2.2 + 3.05));
  EXPECT_EQ(o.state, State::Ibvs1);
  EXPECT_EQ(o.reason, Reason::DwellInZone);
}

TEST(LandingStateMachine, DwellRestartsWhenLeavingTheZoneHorizontally) {
  expect_dwell_restart([](double t) {
    return make(t, Vec3(5.1, 0.0, -15.0), {true, false, false}, {kBig, kNaN, kNaN});
  });
}
TEST(LandingStateMachine, DwellRestartsWhenLeavingTheZoneVertically) {
  expect_dwell_restart([](double t) {
    return make(t, Vec3(0.0, 0.0, -16.1), {true, false, false}, {kBig, kNaN, kNaN});
  });
}
TEST(LandingStateMachine, DwellRestartsWhenLevelOneTagsAreLost) {
  expect_dwell_restart([](double t) {
    return make(t, kZone, {false, true, true}, {kNaN, kBig, kBig});
  });
}
TEST(LandingStateMachine, DwellRestartsWhenThePositionIsUnknown) {
  expect_dwell_restart([](double t) {
    return make(t, Vec3(kNaN, kNaN, kNaN), {true, false, false}, {kBig, kNaN, kNaN});
  });
}

// Level completion restarts when the error is above the threshold, or NaN, for one step.
TEST(LandingStateMachine, CompletionRestartsWhenTheErrorIsNotBelowThresholdOnce) {
  const MissionParams p;
  for (int l = 1; l <= 3; ++l) {
    for (double bad : {p.completion_threshold_px[l - 1], kBig, kNaN}) {  // == threshold: not <
      SCOPED_TRACE("level " + std::to_string(l) + " bad " + std::to_string(bad));
      Sim s;
      to_ibvs(s, l);
      const double t0 = s.t + 0.1;
      for (int k = 0; k <= 20; ++k) s.step(servo(t0 + 0.1 * k, l, kSmall));
      MissionInput b = servo(t0 + 2.1, l, bad);
      ASSERT_EQ(s.step(b).state, ibvs(l));
      const double t1 = t0 + 2.2;  // restart
      for (int k = 0; k <= 29; ++k) ASSERT_EQ(s.step(servo(t1 + 0.1 * k, l, kSmall)).state, ibvs(l));
      EXPECT_EQ(s.step(servo(t1 + 2.95, l, kSmall)).state, ibvs(l));
      EXPECT_EQ(s.step(servo(t1 + 3.05, l, kSmall)).state, next_after(l));
    }
  }
}

// Reacquisition in Hold resumes the same level, and that level's completion timer restarts: the
// 2.5 s of small error before the loss do not count.  The entry step starts the timer.
TEST(LandingStateMachine, ReacquisitionInHoldResumesTheLevelAndRestartsItsTimer) {
  for (int l = 1; l <= 3; ++l) {
    SCOPED_TRACE(l);
    Sim s;
    to_ibvs(s, l);
    const double t0 = s.t + 0.1;
    for (int k = 0; k <= 25; ++k) s.step(servo(t0 + 0.1 * k, l, kSmall));
    ASSERT_EQ(s.step(lost(t0 + 2.6)).state, State::Hold);
    const double t_r = t0 + 3.1;  // would have completed here without the loss
    MissionOutput o = s.step(servo(t_r, l, kSmall));
    EXPECT_EQ(o.state, ibvs(l));
    EXPECT_EQ(o.reason, Reason::MarkersReacquired);
    EXPECT_EQ(o.ibvs_level, l);
    EXPECT_EQ(o.velocity_source, VelocitySource::IbvsFeedForward);
    for (int k = 1; k <= 29; ++k) ASSERT_EQ(s.step(servo(t_r + 0.1 * k, l, kSmall)).state, ibvs(l));
    EXPECT_EQ(s.step(servo(t_r + 2.95, l, kSmall)).state, ibvs(l));
    o = s.step(servo(t_r + 3.05, l, kSmall));  // timer started at the reacquisition step
    EXPECT_EQ(o.state, next_after(l));
    EXPECT_EQ(o.reason, Reason::LevelComplete);
  }
}

TEST(LandingStateMachine, ReacquisitionInRisingResumesTheLevel) {
  for (int l = 1; l <= 3; ++l) {
    SCOPED_TRACE(l);
    Sim s;
    const double t_lost = to_rising(s, l);
    // Other levels seen do not count; the resumed one does.
    std::array<bool, 3> others{true, true, true};
    others[l - 1] = false;
    ASSERT_EQ(s.step(make(t_lost + 4.0, kLow, others, {kSmall, kSmall, kSmall})).state,
              State::Rising);
    const MissionOutput o = s.step(servo(t_lost + 4.9, l, kBig));
    EXPECT_EQ(o.state, ibvs(l));
    EXPECT_EQ(o.reason, Reason::MarkersReacquired);
    EXPECT_EQ(o.ibvs_level, l);
    EXPECT_FALSE(o.reset);
    // The loss timer stopped: a new loss counts from the new loss step.
    ASSERT_EQ(s.step(lost(t_lost + 6.0)).state, State::Hold);
    EXPECT_EQ(s.step(lost(t_lost + 6.0 + 2.95)).state, State::Hold);
    EXPECT_EQ(s.step(lost(t_lost + 6.0 + 3.05)).state, State::Rising);
  }
}

// A level entered without its markers: the loss counts from the entry step.
TEST(LandingStateMachine, LevelEnteredWithoutItsMarkersCountsTheLossFromEntry) {
  Sim s;
  to_ibvs(s, 1);
  const double t0 = s.t + kDt8;
  // Level 1 complete, level 2 never seen.
  const auto only1 = [](double t) { return make(t, kLow, {true, false, false}, {kSmall, kNaN, kNaN}); };
  s.until(State::Ibvs2, t0, kDt8, only1);
  const double t_entry = s.t;
  EXPECT_NEAR(t_entry - t0, 3.125, 1e-12);
  MissionOutput o = s.step(lost(t_entry + kDt8));
  EXPECT_EQ(o.state, State::Hold);
  EXPECT_EQ(o.ibvs_level, 2);
  // From the entry: 3.0 exact -> Hold, 3.125 -> Rising (from the Hold step it would be 3.0).
  EXPECT_EQ(s.step(lost(t_entry + 3.0)).state, State::Hold);
  EXPECT_EQ(s.step(lost(t_entry + 3.125)).state, State::Rising);
}

// ... but once the level is seen in the new state, a later loss counts from that later loss.
TEST(LandingStateMachine, LevelEnteredWithoutItsMarkersThenSeenForgetsTheEntryLoss) {
  Sim s;
  to_ibvs(s, 1);
  const auto only1 = [](double t) { return make(t, kLow, {true, false, false}, {kSmall, kNaN, kNaN}); };
  s.until(State::Ibvs2, s.t + kDt8, kDt8, only1);
  const double t_entry = s.t;
  for (int k = 1; k <= 8; ++k) ASSERT_EQ(s.step(servo(t_entry + kDt8 * k, 2, kBig)).state, State::Ibvs2);
  const double t_loss = t_entry + 2.0;
  ASSERT_EQ(s.step(lost(t_loss)).state, State::Hold);
  EXPECT_EQ(s.step(lost(t_loss + 2.95)).state, State::Hold);  // 4.95 s after the entry
  EXPECT_EQ(s.step(lost(t_loss + 3.05)).state, State::Rising);
}

// Reset: back to Rendezvous with reset = true on that step only; everything starts over.
TEST(LandingStateMachine, ResetGoesBackToRendezvousAndStartsOver) {
  Sim s;
  const double t_lost = to_rising(s, 2);
  MissionOutput o = s.step(lost(t_lost + 5.05));
  EXPECT_EQ(o.state, State::Rendezvous);
  EXPECT_EQ(o.reason, Reason::LostTooLongReset);
  EXPECT_TRUE(o.reset);
  EXPECT_EQ(o.ibvs_level, 0);
  EXPECT_EQ(o.velocity_source, VelocitySource::GpsGuidance);
  const double t_reset = s.t;
  // Level-2 markers seen again after the reset do not bring back Ibvs2.
  o = s.step(servo(t_reset + 0.1, 2, kSmall));
  EXPECT_EQ(o.state, State::Rendezvous);
  EXPECT_FALSE(o.reset);
  EXPECT_EQ(o.reason, Reason::LostTooLongReset);
  EXPECT_EQ(o.t_last_transition_s, t_reset);
  // The full dwell is needed again, then Ibvs1 (not Ibvs2), whose completion starts afresh.
  const double t1 = t_reset + 0.2;
  for (int k = 0; k <= 29; ++k) ASSERT_EQ(s.step(rdv(t1 + 0.1 * k)).state, State::Rendezvous) << k;
  EXPECT_EQ(s.step(rdv(t1 + 2.95)).state, State::Rendezvous);
  o = s.step(rdv(t1 + 3.1));
  EXPECT_EQ(o.state, State::Ibvs1);
  EXPECT_EQ(o.ibvs_level, 1);
  const double t2 = s.t + 0.1;
  for (int k = 0; k <= 29; ++k) ASSERT_EQ(s.step(servo(t2 + 0.1 * k, 1, kSmall)).state, State::Ibvs1);
  EXPECT_EQ(s.step(servo(t2 + 3.1, 1, kSmall)).state, State::Ibvs2);
}

TEST(LandingStateMachine, LandingIsTerminal) {
  Sim s;
  to_landing(s);
  const double t_land = s.t;
  EXPECT_EQ(s.out.ibvs_level, 0);
  EXPECT_EQ(s.out.velocity_source, VelocitySource::LandingFeedForward);
  std::mt19937_64 rng(7);
  std::bernoulli_distribution coin(0.5);
  std::uniform_real_distribution<double> u(-50.0, 50.0), dt(0.0, 2.0);
  for (int k = 0; k < 500; ++k) {
    const MissionInput in = make(s.t + dt(rng), Vec3(u(rng), u(rng), u(rng)),
                                 {coin(rng), coin(rng), coin(rng)}, {u(rng), u(rng), u(rng)});
    const MissionOutput o = s.step(in);
    ASSERT_EQ(o.state, State::Landing);
    ASSERT_EQ(o.reason, Reason::LevelComplete);
    ASSERT_EQ(o.t_last_transition_s, t_land);
    ASSERT_FALSE(o.reset);
  }
}

TEST(LandingStateMachine, TimeMustBeFiniteAndNonDecreasing) {
  LandingStateMachine sm{MissionParams{}};
  EXPECT_TRUE(std::isnan(sm.last_output().t_last_transition_s));
  EXPECT_THROW(sm.step(rdv(kNaN)), std::invalid_argument);
  EXPECT_THROW(sm.step(rdv(std::numeric_limits<double>::infinity())), std::invalid_argument);
  const MissionOutput o = sm.step(rdv(12.5));
  EXPECT_EQ(o.t_last_transition_s, 12.5);  // the first step is the start
  EXPECT_EQ(o.reason, Reason::Start);
  EXPECT_NO_THROW(sm.step(rdv(12.5)));  // equal times allowed
  EXPECT_THROW(sm.step(rdv(12.4)), std::invalid_argument);
  sm.reset(20.0);
  EXPECT_THROW(sm.step(rdv(19.0)), std::invalid_argument);
  EXPECT_THROW(sm.reset(kNaN), std::invalid_argument);
}

TEST(LandingStateMachine, ResetToAGivenInitialState) {
  LandingStateMachine sm{MissionParams{}};
  sm.reset(10.0, State::Ibvs2);  // the paper's flight (a) starts at IBVS 2
  EXPECT_EQ(sm.state(), State::Ibvs2);
  EXPECT_EQ(sm.last_output().ibvs_level, 2);
  EXPECT_EQ(sm.last_output().reason, Reason::Start);
  EXPECT_EQ(sm.last_output().t_last_transition_s, 10.0);
  // No timer runs after reset(): completion counts from the first step with small error.
  for (int k = 1; k <= 30; ++k) ASSERT_EQ(sm.step(servo(10.0 + 0.1 * k, 2, kSmall)).state, State::Ibvs2);
  EXPECT_EQ(sm.step(servo(13.0 + 0.05, 2, kSmall)).state, State::Ibvs2);  // 2.95 s since 10.1
  EXPECT_EQ(sm.step(servo(13.2, 2, kSmall)).state, State::Ibvs3);
  sm.reset(20.0);
  EXPECT_EQ(sm.state(), State::Rendezvous);
  EXPECT_EQ(sm.last_output().ibvs_level, 0);
  EXPECT_THROW(sm.reset(30.0, State::Hold), std::invalid_argument);
  EXPECT_THROW(sm.reset(30.0, State::Rising), std::invalid_argument);
  sm.reset(30.0, State::Landing);
  EXPECT_EQ(sm.step(lost(31.0)).state, State::Landing);
}

TEST(LandingStateMachine, ZeroDurationsTransitionAtTheNextLaterStep) {
  MissionParams p;
  p.rendezvous_dwell_s = 0.0;
  p.level_complete_s = 0.0;
  LandingStateMachine sm(p);
  EXPECT_EQ(sm.step(rdv(0.0)).state, State::Rendezvous);  // elapsed 0 is not > 0
  EXPECT_EQ(sm.step(rdv(0.0)).state, State::Rendezvous);  // same time: still 0
  EXPECT_EQ(sm.step(rdv(0.1)).state, State::Ibvs1);
  EXPECT_EQ(sm.step(servo(0.2, 1, kSmall)).state, State::Ibvs1);
  EXPECT_EQ(sm.step(servo(0.3, 1, kSmall)).state, State::Ibvs2);
}

// ---------------------------------------------------------------------------------------------
TEST(LandingStateMachineStrings, RoundTripAndCaseInsensitiveParse) {
  std::set<std::string> names;
  for (State s : kAllStates) {
    names.insert(to_string(s));
    EXPECT_EQ(parse_state(to_string(s)), s);
  }
  EXPECT_EQ(names.size(), kAllStates.size());
  for (Reason r : kAllReasons) EXPECT_EQ(parse_reason(to_string(r)), r);
  for (VelocitySource v : kAllVelocitySources) EXPECT_EQ(parse_velocity_source(to_string(v)), v);
  EXPECT_EQ(parse_state("IBVS2"), State::Ibvs2);
  EXPECT_EQ(parse_state("rendezvous"), State::Rendezvous);
  EXPECT_EQ(parse_state("Ibvs4"), std::nullopt);
  EXPECT_EQ(parse_state(""), std::nullopt);
  EXPECT_EQ(parse_state("Hold "), std::nullopt);
  EXPECT_EQ(parse_reason("markerslost"), Reason::MarkersLost);
  EXPECT_EQ(parse_velocity_source("nope"), std::nullopt);
  EXPECT_STREQ(to_string(State::Ibvs3), "Ibvs3");
  EXPECT_STREQ(to_string(Reason::LostTooLongReset), "LostTooLongReset");
}

TEST(LandingStateMachineStrings, VelocitySourceAndLevelOfEachState) {
  EXPECT_EQ(velocity_source_of(State::Rendezvous), VelocitySource::GpsGuidance);
  EXPECT_EQ(velocity_source_of(State::Ibvs1), VelocitySource::IbvsFeedForward);
  EXPECT_EQ(velocity_source_of(State::Ibvs2), VelocitySource::IbvsFeedForward);
  EXPECT_EQ(velocity_source_of(State::Ibvs3), VelocitySource::IbvsFeedForward);
  EXPECT_EQ(velocity_source_of(State::Hold), VelocitySource::HoldFeedForward);
  EXPECT_EQ(velocity_source_of(State::Rising), VelocitySource::RisingFeedForward);
  EXPECT_EQ(velocity_source_of(State::Landing), VelocitySource::LandingFeedForward);
  EXPECT_EQ(ibvs_level_of(State::Ibvs1), 1);
  EXPECT_EQ(ibvs_level_of(State::Ibvs2), 2);
  EXPECT_EQ(ibvs_level_of(State::Ibvs3), 3);
  for (State s : {State::Rendezvous, State::Hold, State::Rising, State::Landing})
    EXPECT_EQ(ibvs_level_of(s), 0);
}

// ---------------------------------------------------------------------------------------------
// Seeded random run: piecewise-constant random situations with irregular steps.  Every
// transition must be an edge of the diagram with its reason, and every timed transition must
// have its condition true at every step of the preceding `duration` seconds (necessary
// condition for "continuously for more than duration").  Every edge must occur.
TEST(LandingStateMachine, RandomRunObeysTheDiagram) {
  const MissionParams p;
  LandingStateMachine sm(p);
  std::mt19937_64 rng(123456789);
  std::uniform_real_distribution<double> dt(0.05, 0.15), regime_len(0.3, 6.5);
  std::uniform_int_distribution<int> regime_pick(0, 6), level_pick(1, 3);
  std::bernoulli_distribution coin(0.7);
  using Edge = std::tuple<State, State, Reason>;
  const std::set<Edge> allowed = [] {
    std::set<Edge> e{{State::Rendezvous, State::Ibvs1, Reason::DwellInZone},
                     {State::Ibvs1, State::Ibvs2, Reason::LevelComplete},
                     {State::Ibvs2, State::Ibvs3, Reason::LevelComplete},
                     {State::Ibvs3, State::Landing, Reason::LevelComplete},
                     {State::Hold, State::Rising, Reason::LostTooLongRising},
                     {State::Hold, State::Rendezvous, Reason::LostTooLongReset},
                     {State::Rising, State::Rendezvous, Reason::LostTooLongReset}};
    for (State s : {State::Ibvs1, State::Ibvs2, State::Ibvs3}) {
      e.insert({s, State::Hold, Reason::MarkersLost});
      e.insert({State::Hold, s, Reason::MarkersReacquired});
      e.insert({State::Rising, s, Reason::MarkersReacquired});
    }
    return e;
  }();
  std::map<Edge, int> seen;
  struct Past { double t; MissionInput in; State after; };
  std::vector<Past> hist;
  double t = 0.0;
  int landings = 0;
  while (landings < 60 && t < 1e6) {
    // The level of the situation: mostly the one the machine is on (so that landings happen).
    const int current = sm.last_output().ibvs_level;
    const int regime = regime_pick(rng);
    const int lvl = (current != 0 && coin(rng)) ? current : level_pick(rng);
    const double t_end = t + regime_len(rng);
    for (; t < t_end; t += dt(rng)) {
      MissionInput in;
      switch (regime) {
        case 0: in = make(t, kFar, {true, false, false}, {kBig, kNaN, kNaN}); break;
        case 1: case 2: in = rdv(t); break;
        case 3: case 4: in = servo(t, lvl, kSmall); break;
        case 5: in = servo(t, lvl, kBig); break;
        default: in = lost(t); break;
      }
      const State before = sm.state();
      const MissionOutput o = sm.step(in);
      hist.push_back({t, in, o.state});
      if (o.state == before) continue;
      const Edge e{before, o.state, o.reason};
      ASSERT_TRUE(allowed.count(e)) << to_string(before) << " -> " << to_string(o.state) << " "
                                    << to_string(o.reason);
      ++seen[e];
      EXPECT_EQ(o.reset, o.reason == Reason::LostTooLongReset);
      // Timed transitions: the condition held at every step in [t - duration, t].
      std::function<bool(const MissionInput&)> cond;
      double dur = -1.0;
      const int n = ibvs_level_of(before);
      if (o.reason == Reason::DwellInZone) {
        dur = p.rendezvous_dwell_s;
        cond = [&](const MissionInput& x) { return x.level_visible[0] && in_rendezvous_zone(x.p_uav_from_pad_W_m, p); };
      } else if (o.reason == Reason::LevelComplete) {
        dur = p.level_complete_s;
        cond = [&, n](const MissionInput& x) { return x.side_error_px[n - 1] < p.completion_threshold_px[n - 1]; };
      } else if (o.reason == Reason::LostTooLongRising || o.reason == Reason::LostTooLongReset) {
        dur = o.reason == Reason::LostTooLongRising ? p.hold_to_rising_s : p.lost_reset_s;
        // The resumed level: the level of the last Ibvs state before this Hold/Rising period.
        int lv = 0;
        for (auto it = hist.rbegin(); it != hist.rend(); ++it)
          if (ibvs_level_of(it->after) != 0) { lv = ibvs_level_of(it->after); break; }
        cond = [lv](const MissionInput& x) { return !x.level_visible[lv - 1]; };
      }
      if (dur >= 0.0) {
        // Every step in [t - dur, t], and the last step before t - dur (the timer started at
        // or before it, strictly more than dur ago), had the condition true.
        auto it = hist.rbegin();
        for (; it != hist.rend() && it->t >= t - dur; ++it)
          ASSERT_TRUE(cond(it->in)) << to_string(o.reason) << " at " << t << ", step " << it->t;
        ASSERT_TRUE(it != hist.rend());
        ASSERT_TRUE(cond(it->in)) << to_string(o.reason) << " at " << t << ", start " << it->t;
      }
      if (o.state == State::Landing) {
        ++landings;
        sm.reset(t);
      }
    }
  }
  EXPECT_EQ(landings, 60);
  RecordProperty("simulated_s", std::to_string(t));
  RecordProperty("steps", std::to_string(hist.size()));
  // Hold -> Rendezvous directly needs a step gap > lost_reset_s - hold_to_rising_s: not here.
  for (const Edge& e : allowed)
    if (std::get<0>(e) != State::Hold || std::get<1>(e) != State::Rendezvous) {
      EXPECT_GT(seen[e], 0) << "edge never seen: " << to_string(std::get<0>(e)) << " -> "
                            << to_string(std::get<1>(e));
    }
}

TEST(LandingStateMachine, FinalIbvsLevelHandsOverToLandingAfterThatLevel) {
  // Ours (terminal phase): Landing right after IBVS 2 completes; IBVS 3 is never entered.
  MissionParams p;
  p.final_ibvs_level = 2;
  Sim s;
  s.sm = LandingStateMachine(p);
  to_ibvs(s, 2);
  s.until(State::Landing, s.t + kDt8, kDt8, [](double t) { return servo(t, 2, kSmall); });
  EXPECT_EQ(s.out.reason, Reason::LevelComplete);
  MissionParams bad;
  bad.final_ibvs_level = 4;
  try {
    bad.validate("mission");
    ADD_FAILURE();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "mission.final_ibvs_level");
  }
}

}  // namespace
