#include "mission/terminal_phase.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"

namespace ffibvs::mission {

const char* to_string(TerminalState s) {
  switch (s) {
    case TerminalState::Track: return "Track";
    case TerminalState::Descend: return "Descend";
    case TerminalState::WaveOff: return "WaveOff";
  }
  return "?";
}

void TerminalParams::validate(std::string_view prefix) const {
  check::positive(prefix, "contact_height_m", contact_height_m);
  if (!(hover_height_m > contact_height_m && std::isfinite(hover_height_m)))
    throw InvalidParameter(check::join_key(prefix, "hover_height_m"), check::fmt(hover_height_m),
                           "(contact_height_m, inf)");
  check::positive(prefix, "height_gain_per_s", height_gain_per_s);
  check::positive(prefix, "closing_gain_per_s", closing_gain_per_s);
  check::positive(prefix, "touchdown_speed_mps", touchdown_speed_mps);
  if (!(max_closing_speed_mps >= touchdown_speed_mps && std::isfinite(max_closing_speed_mps)))
    throw InvalidParameter(check::join_key(prefix, "max_closing_speed_mps"), check::fmt(max_closing_speed_mps),
                           "[touchdown_speed_mps, inf)");
  check::closed(prefix, "lead_s", lead_s, 0.0, 2.0);
  check::positive(prefix, "max_deck_speed_mps", max_deck_speed_mps);
  check::positive(prefix, "max_deck_accel_mps2", max_deck_accel_mps2);
  check::positive(prefix, "max_roll_rad", max_roll_rad);
  check::positive(prefix, "max_pitch_rad", max_pitch_rad);
  check::positive(prefix, "max_uav_descent_mps", max_uav_descent_mps);
  check::positive(prefix, "max_uav_climb_mps", max_uav_climb_mps);
  check::non_negative(prefix, "vehicle_check_s", vehicle_check_s);
  check::non_negative(prefix, "confidence_sigmas", confidence_sigmas);
  check::positive(prefix, "max_horizontal_error_m", max_horizontal_error_m);
  check::non_negative(prefix, "min_track_s", min_track_s);
  if (!(abort_margin >= 1.0 && std::isfinite(abort_margin)))
    throw InvalidParameter(check::join_key(prefix, "abort_margin"), check::fmt(abort_margin), "[1, inf)");
  check::positive(prefix, "abort_horizontal_error_m", abort_horizontal_error_m);
  check::positive(prefix, "camera_timeout_s", camera_timeout_s);
  check::non_negative(prefix, "committed_gap_m", committed_gap_m);
  check::positive(prefix, "horizontal_gain_per_s", horizontal_gain_per_s);
  check::closed(prefix, "horizontal_lead_s", horizontal_lead_s, 0.0, 2.0);
  check::closed(prefix, "camera_only_horizontal_lead_s", camera_only_horizontal_lead_s, 0.0, 2.0);
  if (!(pad_hold_after_s > 0.0))
    throw InvalidParameter(check::join_key(prefix, "pad_hold_after_s"), check::fmt(pad_hold_after_s), "(0, inf]");
  check::positive(prefix, "max_horizontal_correction_mps", max_horizontal_correction_mps);
}

double closing_speed_mps(const TerminalParams& p, double gap_m) {
  return std::min(p.max_closing_speed_mps, p.touchdown_speed_mps + p.closing_gain_per_s * std::max(gap_m, 0.0));
}

namespace {

/// Linear interpolation of an outlook series at horizon tau [s] (tau within the outlook).
double at(const DeckOutlook& o, const std::array<double, DeckOutlook::kSteps>& v, double tau) {
  const double u = std::clamp(tau / o.step_s, 0.0, static_cast<double>(DeckOutlook::kSteps - 1));
  const int k = std::min(static_cast<int>(u), DeckOutlook::kSteps - 2);
  const double s = u - k;
  return (1.0 - s) * v[static_cast<std::size_t>(k)] + s * v[static_cast<std::size_t>(k + 1)];
}

/// The deck's vertical acceleration at tau by central differences of the velocity forecast.
double accel_at(const DeckOutlook& o, double tau) {
  const double d = o.step_s;
  const double a = std::max(tau - d, 0.0), b = std::min(tau + d, o.horizon_s());
  return b > a ? (at(o, o.vd_mps, b) - at(o, o.vd_mps, a)) / (b - a) : 0.0;
}

}  // namespace

CommitCheck evaluate_commit(const TerminalParams& p, const TerminalInput& in, double margin, bool descending) {
  CommitCheck c;
  const DeckOutlook& o = in.outlook;
  if (!o.valid) c.violations |= kNoForecast;
  if (!in.camera_live) c.violations |= kCameraLost;
  const double max_err = descending ? p.abort_horizontal_error_m : p.max_horizontal_error_m;
  if (!(in.pad_from_uav_NE_m.norm() <= max_err)) c.violations |= kHorizontalError;
  if (c.violations & kNoForecast) return c;
  // Contact time from the closing law, and the vehicle's limits along the way.
  const double k = p.confidence_sigmas;
  double g = in.height_m - p.contact_height_m, tau = 0.0;
  constexpr double kDt = 0.05;
  // The vehicle must be able to fly the plan vd + v_close (down +): a deck rising faster than it
  // can climb closes the gap faster than planned, at any time; a deck falling faster than it can
  // descend only opens the gap (the safe side: the closing law catches up), which matters in the
  // last vehicle_check_s before the contact, where the plan must hold. The plan's descent speeds
  // are kept at 50 ms steps until the contact time is known.
  std::array<double, 128> need_down{};
  int n = 0;
  while (g > 0.0 && tau <= o.horizon_s() && n < static_cast<int>(need_down.size())) {
    const double v_close = closing_speed_mps(p, g);
    const double vd = at(o, o.vd_mps, tau), s = at(o, o.sigma_vd_mps, tau);
    need_down[static_cast<std::size_t>(n++)] = vd + k * s + v_close;
    if (vd - k * s + v_close < -margin * p.max_uav_climb_mps) c.violations |= kVehicleLimit;
    g -= v_close * kDt;
    tau += kDt;
  }
  if (g > 0.0) {
    c.violations |= kBeyondHorizon;
    return c;
  }
  c.t_contact_s = tau;
  for (int i = 0; i < n; ++i)
    if (i * kDt >= tau - p.vehicle_check_s && need_down[static_cast<std::size_t>(i)] > margin * p.max_uav_descent_mps)
      c.violations |= kVehicleLimit;
  c.deck_speed_mps = at(o, o.vd_mps, tau);
  const double s_vd = at(o, o.sigma_vd_mps, tau);
  if (std::abs(c.deck_speed_mps) + k * s_vd > margin * p.max_deck_speed_mps) c.violations |= kDeckSpeed;
  c.deck_accel_mps2 = accel_at(o, tau);
  if (std::abs(c.deck_accel_mps2) > margin * p.max_deck_accel_mps2) c.violations |= kDeckAccel;
  if (o.attitude_valid) {
    c.roll_rad = at(o, o.roll_rad, tau);
    c.pitch_rad = at(o, o.pitch_rad, tau);
    const double sa = at(o, o.sigma_attitude_rad, tau);
    if (std::abs(c.roll_rad) + k * sa > margin * p.max_roll_rad) c.violations |= kRoll;
    if (std::abs(c.pitch_rad) + k * sa > margin * p.max_pitch_rad) c.violations |= kPitch;
  }
  c.ok = c.violations == 0;
  return c;
}

TerminalPhase::TerminalPhase(const TerminalParams& params) : p_(params) { p_.validate("stack.terminal"); }

void TerminalPhase::reset(double t_s) {
  state_ = TerminalState::Track;
  t_state_s_ = t_s;
  wave_offs_ = 0;
  last_reason_ = 0;
}

TerminalOutput TerminalPhase::step(const TerminalInput& in) {
  TerminalOutput out;
  const double gap = in.height_m - p_.contact_height_m;
  switch (state_) {
    case TerminalState::Track: {
      out.check = evaluate_commit(p_, in, 1.0, false);
      if (out.check.ok && in.t_s - t_state_s_ >= p_.min_track_s) {
        state_ = TerminalState::Descend;
        t_state_s_ = in.t_s;
        out.committed_now = true;
      }
      break;
    }
    case TerminalState::Descend: {
      out.check = evaluate_commit(p_, in, p_.abort_margin, true);
      // The camera may blink for a frame: only a loss longer than camera_timeout_s counts (the
      // caller's camera_live uses that timeout); the window and the error count at once.
      if (!out.check.ok && gap > p_.committed_gap_m) {
        state_ = TerminalState::WaveOff;
        t_state_s_ = in.t_s;
        ++wave_offs_;
        last_reason_ = out.check.violations;
        out.waved_off_now = true;
      }
      break;
    }
    case TerminalState::WaveOff:
      out.check = evaluate_commit(p_, in, 1.0, false);
      if (in.height_m >= p_.hover_height_m - 0.2) {
        state_ = TerminalState::Track;
        t_state_s_ = in.t_s;
      }
      break;
  }
  // Vertical: follow the deck (led by lead_s) plus the closing term of the state.
  const DeckOutlook& o = in.outlook;
  const double vd_deck = o.valid ? at(o, o.vd_mps, p_.lead_s) : in.vd_pad_mps;
  // Descend: the closing speed of the gap lead_s ahead (the vehicle's lag), so the vehicle is
  // already decelerating when the law asks for it and meets the deck at the touchdown speed.
  const double v_close = state_ == TerminalState::Descend
                             ? closing_speed_mps(p_, std::max(0.0, gap - p_.lead_s * closing_speed_mps(p_, gap)))
                             : p_.height_gain_per_s * (in.height_m - p_.hover_height_m);
  const double v_down = std::clamp(vd_deck + v_close, -p_.max_uav_climb_mps, p_.max_uav_descent_mps);
  // Horizontal: the pad's velocity, led by its acceleration, plus the camera-pinned correction.
  Vec2 corr = p_.horizontal_gain_per_s * in.pad_from_uav_NE_m;
  const double n = corr.norm();
  if (n > p_.max_horizontal_correction_mps) corr *= p_.max_horizontal_correction_mps / n;
  const double lead = std::max(p_.camera_only_horizontal_lead_s, p_.horizontal_lead_s - in.pad_velocity_age_s);
  const Vec2 v_ne = in.v_pad_NE_mps + lead * in.a_pad_NE_mps2 + corr;
  out.command_W = Vec4(v_ne.x(), v_ne.y(), v_down, 0.0);
  out.state = state_;
  out.wave_offs = wave_offs_;
  out.wave_off_reason = last_reason_;
  return out;
}

}  // namespace ffibvs::mission
