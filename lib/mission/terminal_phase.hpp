#pragma once
/// \file terminal_phase.hpp
/// Ours: the deck-synchronised terminal phase (docs/terminal-phase.md). It replaces the paper's
/// constant-rate Landing when `stack.terminal.enabled`: the UAV waits at a hover height above the
/// *deck* (following its heave), commits to the final descent only when the deck's forecast says
/// that at the predicted contact the deck is slow, level enough and the UAV on the pad, descends
/// relative to the deck with a closing law that ends at a soft touchdown speed, and waves off
/// (climbs back to the hover height and tries again) if the window closes, the camera is lost or
/// the horizontal error grows. A pure component: time and every estimate are arguments.
///
/// States: Track (waiting at hover_height_m above the deck), Descend (committed), WaveOff
/// (climbing back to the hover height after an abort; then Track).
///
/// Vertical command (NED, down positive), with h the UAV's height above the pad and g = h -
/// contact_height_m the gap left to close:
///   v_down = vd_deck(t + lead_s) + v_close,
///   Track / WaveOff: v_close = height_gain_per_s (h - hover_height_m)   (climbs back when low)
///   Descend:         v_close = min(max_closing_speed_mps, touchdown_speed_mps + closing_gain_per_s g)
/// so the gap obeys g' = -v_close whatever the deck does (to the vehicle's tracking): contact at
/// touchdown_speed_mps relative to the deck.
/// Horizontal: v_NE = v_pad + lead a_pad + sat(horizontal_gain_per_s r, max_correction),
/// r = pad position relative to the UAV (camera-pinned), lead = max(camera_only_horizontal_lead_s,
/// horizontal_lead_s - pad_velocity_age_s): a_pad predicts the pad's sway only as far as its
/// measurement is fresh (ship GPS/INS late by its age, or lost: camera-only, too noisy to lead by).
///
/// Commit rule (evaluate_commit): from the present gap the closing law gives the contact time t_c;
/// the deck outlook (forecast at fixed horizons) must show, with the forecasts' uncertainty
/// (mean +- confidence_sigmas sigma):
///   |deck vertical speed at t_c| <= max_deck_speed_mps,
///   |deck vertical acceleration at t_c| <= max_deck_accel_mps2,
///   |deck roll|, |deck pitch| at t_c <= max_roll_rad, max_pitch_rad,
///   the UAV's down speed v_deck + v_close >= -max_uav_climb_mps on the whole descent and
///   <= max_uav_descent_mps over its last vehicle_check_s (the vehicle can follow the plan),
/// and now: horizontal error <= max_horizontal_error_m, the camera live, Track held >= min_track_s.
/// During Descend the same rule is re-evaluated every step with the limits widened by
/// abort_margin (hysteresis); a failure, the camera lost for more than camera_timeout_s or a
/// horizontal error above abort_horizontal_error_m waves off, unless the gap is already below
/// committed_gap_m (contact is then closer than any abort could help).

#include <array>
#include <limits>
#include <string_view>

#include "core/frames.hpp"

namespace ffibvs::mission {

/// The deck's forecast over the next seconds at horizons k * step_s, k = 0..kSteps-1 (k = 0: now).
struct DeckOutlook {
  static constexpr int kSteps = 21;
  double step_s = 0.25;             ///< horizon spacing [s]
  bool valid = false;               ///< the forecast exists (forecaster ready)
  bool attitude_valid = false;      ///< roll and pitch forecasts exist
  std::array<double, kSteps> vd_mps{};         ///< deck (pad) down velocity [m/s]
  std::array<double, kSteps> sigma_vd_mps{};
  std::array<double, kSteps> roll_rad{}, pitch_rad{}, sigma_attitude_rad{};
  /// Horizon of the last entry [s].
  double horizon_s() const { return step_s * (kSteps - 1); }
};

/// What the terminal phase needs each step (all estimates from the deck estimator).
struct TerminalInput {
  double t_s = 0.0;
  double height_m = 0.0;          ///< UAV centre of mass above the pad [m]
  Vec2 pad_from_uav_NE_m = Vec2::Zero();  ///< pad relative to the UAV, north-east [m]
  Vec2 v_pad_NE_mps = Vec2::Zero();       ///< pad velocity over ground [m/s]
  Vec2 a_pad_NE_mps2 = Vec2::Zero();      ///< pad acceleration [m/s^2]
  double vd_pad_mps = 0.0;        ///< the pad's down velocity now (the feed-forward without a forecast) [m/s]
  bool camera_live = false;       ///< a camera fix of the pad within camera_timeout_s
  /// Age of the newest ship GPS/INS sample, the measurement of the pad's velocity
  /// (DeckEstimate::ship.age_s) [s]; +inf when the ship GPS/INS is not live (the estimate is then
  /// camera-only). It shortens the horizontal lead (TerminalParams::horizontal_lead_s).
  double pad_velocity_age_s = 0.0;
  DeckOutlook outlook{};
};

enum class TerminalState { Track, Descend, WaveOff };
const char* to_string(TerminalState s);

/// Why the rule refused a commit or waved off (bits of CommitCheck::violations).
enum CommitViolation : unsigned {
  kNoForecast = 1u << 0,
  kDeckSpeed = 1u << 1,
  kDeckAccel = 1u << 2,
  kRoll = 1u << 3,
  kPitch = 1u << 4,
  kVehicleLimit = 1u << 5,
  kHorizontalError = 1u << 6,
  kCameraLost = 1u << 7,
  kBeyondHorizon = 1u << 8,
};

/// Settings of the terminal phase.  Config keys stack.terminal.<field>; defaults and reasons in
/// docs/terminal-phase.md.
struct TerminalParams {
  double hover_height_m = 1.5;          ///< waiting height of the centre of mass above the pad [m] > contact
  double contact_height_m = 0.2;        ///< centre-of-mass height at leg contact on a level deck [m] > 0
  double height_gain_per_s = 1.0;       ///< Track: height hold gain [1/s] > 0
  double closing_gain_per_s = 0.8;      ///< Descend: closing-law gain [1/s] > 0
  double touchdown_speed_mps = 0.25;    ///< closing speed at contact [m/s] > 0
  double max_closing_speed_mps = 1.0;   ///< closing speed limit [m/s] >= touchdown_speed_mps
  double lead_s = 0.3;                  ///< vertical feed-forward lead (vehicle lag) [s] in [0, 2]
  double max_deck_speed_mps = 1.5;      ///< commit: |deck vertical speed| at contact [m/s] > 0
  double max_deck_accel_mps2 = 2.0;     ///< commit: |deck vertical acceleration| at contact [m/s^2] > 0
  double max_roll_rad = deg2rad(10.0);  ///< commit: |deck roll| at contact [rad] > 0
  double max_pitch_rad = deg2rad(5.0);  ///< commit: |deck pitch| at contact [rad] > 0
  double max_uav_descent_mps = 1.4;     ///< the vehicle's descent-speed limit, minus a margin [m/s] > 0
  double max_uav_climb_mps = 2.8;       ///< its climb-speed limit, minus a margin [m/s] > 0
  /// The descent-speed limit is checked over this last part of the descent only [s] >= 0.
  double vehicle_check_s = 1.0;
  double confidence_sigmas = 1.0;       ///< forecast bounds: mean +- this many sigma [-] >= 0
  double max_horizontal_error_m = 0.15; ///< commit: horizontal distance to the pad [m] > 0
  double min_track_s = 1.0;             ///< commit: Track held at least this long [s] >= 0
  double abort_margin = 1.3;            ///< Descend: limits x this before a wave-off [-] >= 1
  double abort_horizontal_error_m = 0.6;///< Descend: wave off above this horizontal error [m] > 0
  double camera_timeout_s = 0.5;        ///< Descend: wave off when the camera is lost this long [s] > 0
  double committed_gap_m = 0.3;         ///< no wave-off once the gap is below this [m] >= 0
  double horizontal_gain_per_s = 2.0;   ///< horizontal position gain [1/s] > 0
  double horizontal_lead_s = 0.6;       ///< pad-acceleration feed-forward lead [s] in [0, 2]
  /// The least lead, and the lead while the pad's velocity is not measured (ship GPS/INS lost:
  /// the estimate is camera-only) [s] in [0, 2].
  double camera_only_horizontal_lead_s = 0.0;
  double max_horizontal_correction_mps = 4.0;  ///< norm limit of the position correction [m/s] > 0
  /// When no step has applied a measurement of the pad's position (a camera fix or a ship GPS/INS
  /// sample) for longer than this, the stack gives the terminal phase the pad's constant-velocity
  /// extrapolation from the estimate of the last step that did (position, height, velocity;
  /// acceleration 0) instead of the deck estimator's free prediction, whose derivative chains run
  /// away within a second (the camera lost in the last half metre: the commanded velocity reached
  /// 14 m/s). Counted in step time, so a source's latency does not matter, only its gaps. The
  /// UAV's own motion still comes from its navigation (dead reckoning). +inf: never [s] > 0.
  double pad_hold_after_s = 0.15;

  void validate(std::string_view prefix) const;
};

/// Result of the commit rule.
struct CommitCheck {
  bool ok = false;
  unsigned violations = 0;    ///< CommitViolation bits
  double t_contact_s = std::numeric_limits<double>::quiet_NaN();  ///< from now [s]
  double deck_speed_mps = std::numeric_limits<double>::quiet_NaN();   ///< forecast at contact (down +)
  double deck_accel_mps2 = std::numeric_limits<double>::quiet_NaN();
  double roll_rad = std::numeric_limits<double>::quiet_NaN(), pitch_rad = std::numeric_limits<double>::quiet_NaN();
};

/// The commit rule (file comment) with the limits scaled by `margin` (1: commit; abort_margin:
/// the descent's re-check). `descending` skips the Track-time condition.
CommitCheck evaluate_commit(const TerminalParams& p, const TerminalInput& in, double margin, bool descending);

/// Closing speed of the descent at gap g [m] (the closing law), >= touchdown_speed_mps.
double closing_speed_mps(const TerminalParams& p, double gap_m);

/// One step's output.
struct TerminalOutput {
  TerminalState state = TerminalState::Track;
  Vec4 command_W = Vec4::Zero();   ///< (v_north, v_east, v_down) [m/s]; yaw rate 0 (the caller's)
  bool committed_now = false;      ///< Track -> Descend at this step
  bool waved_off_now = false;      ///< Descend -> WaveOff at this step
  unsigned wave_off_reason = 0;    ///< CommitViolation bits of the last wave-off
  int wave_offs = 0;               ///< since reset()
  CommitCheck check{};             ///< this step's evaluation
};

/// The terminal phase (see the file comment).
class TerminalPhase {
 public:
  /// Validates params (prefix "stack.terminal").
  explicit TerminalPhase(const TerminalParams& params);
  /// Starts in Track at t_s (entering the terminal phase).
  void reset(double t_s);
  TerminalOutput step(const TerminalInput& in);
  TerminalState state() const { return state_; }
  int wave_offs() const { return wave_offs_; }
  const TerminalParams& params() const { return p_; }

 private:
  TerminalParams p_;
  TerminalState state_ = TerminalState::Track;
  double t_state_s_ = 0.0;
  int wave_offs_ = 0;
  unsigned last_reason_ = 0;
};

}  // namespace ffibvs::mission
