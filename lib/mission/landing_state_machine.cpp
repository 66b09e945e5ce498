#include "mission/landing_state_machine.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ffibvs::mission {

const char* to_string(State s) {
  switch (s) {
    case State::Rendezvous: return "Rendezvous";
    case State::Ibvs1: return "Ibvs1";
    case State::Ibvs2: return "Ibvs2";
    case State::Ibvs3: return "Ibvs3";
    case State::Hold: return "Hold";
    case State::Rising: return "Rising";
    case State::Landing: return "Landing";
  }
  return "?";
}

const char* to_string(Reason r) {
  switch (r) {
    case Reason::Start: return "Start";
    case Reason::DwellInZone: return "DwellInZone";
    case Reason::LevelComplete: return "LevelComplete";
    case Reason::MarkersLost: return "MarkersLost";
    case Reason::LostTooLongRising: return "LostTooLongRising";
    case Reason::LostTooLongReset: return "LostTooLongReset";
    case Reason::MarkersReacquired: return "MarkersReacquired";
  }
  return "?";
}

const char* to_string(VelocitySource v) {
  switch (v) {
    case VelocitySource::GpsGuidance: return "GpsGuidance";
    case VelocitySource::IbvsFeedForward: return "IbvsFeedForward";
    case VelocitySource::HoldFeedForward: return "HoldFeedForward";
    case VelocitySource::RisingFeedForward: return "RisingFeedForward";
    case VelocitySource::LandingFeedForward: return "LandingFeedForward";
  }
  return "?";
}

namespace {

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

template <class E, std::size_t N>
std::optional<E> parse_enum(std::string_view name, const std::array<E, N>& all) {
  for (E e : all)
    if (iequals(name, to_string(e))) return e;
  return std::nullopt;
}

// "More than duration", strictly, with a tolerance against the rounding of step times.
bool longer_than(double elapsed_s, double duration_s) {
  return elapsed_s > duration_s + kTimeTolerance_s;
}

State ibvs_state(int level) {
  return level == 1 ? State::Ibvs1 : level == 2 ? State::Ibvs2 : State::Ibvs3;
}

}  // namespace

std::optional<State> parse_state(std::string_view name) { return parse_enum(name, kAllStates); }
std::optional<Reason> parse_reason(std::string_view name) {
  return parse_enum(name, kAllReasons);
}
std::optional<VelocitySource> parse_velocity_source(std::string_view name) {
  return parse_enum(name, kAllVelocitySources);
}

int ibvs_level_of(State s) {
  switch (s) {
    case State::Ibvs1: return 1;
    case State::Ibvs2: return 2;
    case State::Ibvs3: return 3;
    default: return 0;
  }
}

VelocitySource velocity_source_of(State s) {
  switch (s) {
    case State::Rendezvous: return VelocitySource::GpsGuidance;
    case State::Ibvs1:
    case State::Ibvs2:
    case State::Ibvs3: return VelocitySource::IbvsFeedForward;
    case State::Hold: return VelocitySource::HoldFeedForward;
    case State::Rising: return VelocitySource::RisingFeedForward;
    case State::Landing: return VelocitySource::LandingFeedForward;
  }
  return VelocitySource::GpsGuidance;
}

Vec3 rendezvous_point_from_pad_W_m(const MissionParams& params) {
  return Vec3(0.0, 0.0, -params.rendezvous_height_m);  // NED: up is -z
}

bool in_rendezvous_zone(const Vec3& p_uav_from_pad_W_m, const MissionParams& params) {
  const Vec3 e = p_uav_from_pad_W_m - rendezvous_point_from_pad_W_m(params);
  // Written so that NaN compares false (outside).
  return e.head<2>().norm() <= params.rendezvous_radius_m &&
         std::abs(e.z()) <= 0.5 * params.rendezvous_zone_height_m;
}

LandingStateMachine::LandingStateMachine(const MissionParams& params) : params_(params) {
  params_.validate("mission");
  fill_output(false);
}

void LandingStateMachine::reset(double t_s, State initial) {
  if (!std::isfinite(t_s))
    throw std::invalid_argument("LandingStateMachine::reset: t_s must be finite");
  if (initial == State::Hold || initial == State::Rising)
    throw std::invalid_argument(std::string("LandingStateMachine::reset: cannot start in ") +
                                to_string(initial));
  started_ = true;
  t_prev_s_ = t_s;
  enter(initial, Reason::Start, t_s);
  t_lost_s_ = kNaN;
  fill_output(false);
}

void LandingStateMachine::enter(State s, Reason r, double t_s) {
  state_ = s;
  reason_ = r;
  t_last_transition_s_ = t_s;
  t_dwell_start_s_ = kNaN;
  t_complete_start_s_ = kNaN;
  const int lvl = ibvs_level_of(s);
  if (lvl != 0) {
    level_ = lvl;
    t_lost_s_ = kNaN;  // the level's timers restart
  } else if (s == State::Rendezvous || s == State::Landing) {
    level_ = 0;
    t_lost_s_ = kNaN;
  }
  // Hold / Rising keep level_ and t_lost_s_ (the resumed level and the time of the loss).
}

void LandingStateMachine::start_timers(const MissionInput& in) {
  // Starts the timers of the current state whose condition holds at this step, if not running.
  switch (state_) {
    case State::Rendezvous:
      if (std::isnan(t_dwell_start_s_) && in.level_visible[0] &&
          in_rendezvous_zone(in.p_uav_from_pad_W_m, params_))
        t_dwell_start_s_ = in.t_s;
      break;
    case State::Ibvs1:
    case State::Ibvs2:
    case State::Ibvs3: {
      const std::size_t i = static_cast<std::size_t>(level_ - 1);
      if (!in.level_visible[i]) {
        if (std::isnan(t_lost_s_)) t_lost_s_ = in.t_s;
      } else if (std::isnan(t_complete_start_s_) &&
                 in.side_error_px[i] < params_.completion_threshold_px[i]) {
        t_complete_start_s_ = in.t_s;
      }
      break;
    }
    default: break;  // Hold, Rising: the loss time is inherited; Landing: no timer
  }
}

MissionOutput LandingStateMachine::step(const MissionInput& in) {
  const double t = in.t_s;
  if (!std::isfinite(t))
    throw std::invalid_argument("LandingStateMachine::step: t_s must be finite");
  if (!started_) {
    started_ = true;
    t_last_transition_s_ = t;
  } else if (t < t_prev_s_) {
    throw std::invalid_argument("LandingStateMachine::step: t_s went backwards");
  }
  t_prev_s_ = t;

  const State before = state_;
  bool reset_now = false;
  switch (state_) {
    case State::Rendezvous: {
      const bool cond =
          in.level_visible[0] && in_rendezvous_zone(in.p_uav_from_pad_W_m, params_);
      if (!cond) {
        t_dwell_start_s_ = kNaN;  // leaving the zone or losing level 1 restarts the dwell
      } else {
        if (std::isnan(t_dwell_start_s_)) t_dwell_start_s_ = t;
        if (longer_than(t - t_dwell_start_s_, params_.rendezvous_dwell_s))
          enter(State::Ibvs1, Reason::DwellInZone, t);
      }
      break;
    }
    case State::Ibvs1:
    case State::Ibvs2:
    case State::Ibvs3: {
      const std::size_t i = static_cast<std::size_t>(level_ - 1);
      if (!in.level_visible[i]) {
        if (std::isnan(t_lost_s_)) t_lost_s_ = t;  // else: missing since the entry step
        enter(State::Hold, Reason::MarkersLost, t);
      } else {
        t_lost_s_ = kNaN;
        if (!(in.side_error_px[i] < params_.completion_threshold_px[i])) {
          t_complete_start_s_ = kNaN;
        } else {
          if (std::isnan(t_complete_start_s_)) t_complete_start_s_ = t;
          if (longer_than(t - t_complete_start_s_, params_.level_complete_s))
            enter(level_ >= params_.final_ibvs_level ? State::Landing : ibvs_state(level_ + 1),
                  Reason::LevelComplete, t);
        }
      }
      break;
    }
    case State::Hold:
    case State::Rising: {
      const std::size_t i = static_cast<std::size_t>(level_ - 1);
      if (in.level_visible[i]) {
        enter(ibvs_state(level_), Reason::MarkersReacquired, t);
      } else {
        const double lost_s = t - t_lost_s_;
        if (longer_than(lost_s, params_.lost_reset_s)) {
          enter(State::Rendezvous, Reason::LostTooLongReset, t);
          reset_now = true;
        } else if (state_ == State::Hold && longer_than(lost_s, params_.hold_to_rising_s)) {
          enter(State::Rising, Reason::LostTooLongRising, t);
        }
      }
      break;
    }
    case State::Landing: break;  // terminal: marker loss ignored (feed-forward descent only)
  }
  if (state_ != before) start_timers(in);
  fill_output(reset_now);
  return out_;
}

void LandingStateMachine::fill_output(bool reset_now) {
  out_.state = state_;
  out_.reason = reason_;
  out_.t_last_transition_s = t_last_transition_s_;
  out_.velocity_source = velocity_source_of(state_);
  out_.ibvs_level = (state_ == State::Rendezvous || state_ == State::Landing) ? 0 : level_;
  out_.reset = reset_now;
}

}  // namespace ffibvs::mission
