#pragma once
/// \file landing_state_machine.hpp
/// The paper's landing state machine (Fig. 8): Rendezvous -> IBVS 1 -> IBVS 2 -> IBVS 3 ->
/// Landing, with Hold and Rising when the markers are lost.  A pure component: no clock, the
/// time of each step is an argument.  Full description: docs/state-machine.md.
///
/// Step semantics (the rules every transition obeys):
///  - A step evaluates the rules of the state the machine is in when the step starts and makes
///    at most one transition.
///  - A timer starts at the t of the first step at whose end the machine is in the timer's state
///    and the timer's condition holds, including the step that entered the state (the input of a
///    transition step also starts the new state's timers; it never makes a second transition).
///  - A timed transition fires at the first step where (t - timer start) > duration, strictly
///    (the paper's "more than 3 s"), with a tolerance kTimeTolerance_s: a step nominally at
///    exactly the duration (10 Hz stamps like 0.7 + 3.0, off by rounding) never fires.  Elapsed
///    time is t - start, never a sum of step sizes, so irregular step times give the same
///    decisions.
///  - A condition that stops holding for one step stops its timer; it restarts from scratch.

#include <array>
#include <limits>
#include <optional>
#include <string_view>

#include "core/frames.hpp"
#include "mission/mission_params.hpp"

namespace ffibvs::mission {

/// Timed transitions need elapsed > duration + kTimeTolerance_s [s] (rounding of step stamps).
inline constexpr double kTimeTolerance_s = 1e-9;

/// The seven states of the paper's landing procedure.
enum class State { Rendezvous, Ibvs1, Ibvs2, Ibvs3, Hold, Rising, Landing };

/// Why the last transition happened.
enum class Reason {
  Start,              ///< constructed or reset() by the caller (no transition yet)
  DwellInZone,        ///< Rendezvous -> Ibvs1: in the zone with level-1 tags for > dwell
  LevelComplete,      ///< IbvsN -> Ibvs(N+1) or Ibvs3 -> Landing: side error < threshold long enough
  MarkersLost,        ///< IbvsN -> Hold: the level's 4 features not complete in this frame
  LostTooLongRising,  ///< Hold -> Rising: lost for > hold_to_rising_s since the loss
  LostTooLongReset,   ///< Hold/Rising -> Rendezvous: lost for > lost_reset_s, everything reset
  MarkersReacquired,  ///< Hold/Rising -> IbvsN: the resumed level's features seen again
};

/// Which velocity command the caller should fly in the current state.
enum class VelocitySource {
  GpsGuidance,         ///< Rendezvous: rendezvous_command()
  IbvsFeedForward,     ///< IbvsN: FF-IBVS of the level (IBVS + ship velocity feed-forward)
  HoldFeedForward,     ///< Hold: hold_command() with the GPS-based ship velocity
  RisingFeedForward,   ///< Rising: rising_command() with the GPS-based ship velocity
  LandingFeedForward,  ///< Landing: landing_command() with the feed-forward ship velocity
};

inline constexpr std::array<State, 7> kAllStates{State::Rendezvous, State::Ibvs1, State::Ibvs2,
                                                 State::Ibvs3,      State::Hold,  State::Rising,
                                                 State::Landing};
inline constexpr std::array<Reason, 7> kAllReasons{
    Reason::Start,          Reason::DwellInZone,       Reason::LevelComplete,
    Reason::MarkersLost,    Reason::LostTooLongRising, Reason::LostTooLongReset,
    Reason::MarkersReacquired};
inline constexpr std::array<VelocitySource, 5> kAllVelocitySources{
    VelocitySource::GpsGuidance, VelocitySource::IbvsFeedForward, VelocitySource::HoldFeedForward,
    VelocitySource::RisingFeedForward, VelocitySource::LandingFeedForward};

/// Names as they appear in logs and configs: "Rendezvous", "Ibvs1", ..., "Landing".
const char* to_string(State s);
/// "Start", "DwellInZone", "LevelComplete", ...
const char* to_string(Reason r);
/// "GpsGuidance", "IbvsFeedForward", ...
const char* to_string(VelocitySource v);

/// Inverse of to_string, case-insensitive ("ibvs2" and "IBVS2" give Ibvs2); nullopt otherwise.
std::optional<State> parse_state(std::string_view name);
std::optional<Reason> parse_reason(std::string_view name);
std::optional<VelocitySource> parse_velocity_source(std::string_view name);

/// The IBVS level (1..3) of an Ibvs state, 0 for every other state.
int ibvs_level_of(State s);
/// The velocity command the caller flies in state s.
VelocitySource velocity_source_of(State s);

/// A state change of the landing state machine, as a run records it (the simulator's runs, a
/// dataset's events.csv): the first record of a run is its start (Reason::Start).
struct TransitionRecord {
  double t_s;     ///< Time of the step that made the transition [s].
  State state;    ///< State entered.
  Reason reason;  ///< Why (Reason::Start: the state the run started in).
};

/// One step's input (10 Hz in the paper).
struct MissionInput {
  /// Time of this step [s]; non-decreasing from step to step.
  double t_s = 0.0;
  /// UAV position minus pad-centre position, world NED, from GPS [m]: decides the rendezvous
  /// zone only.  NaN components mean "unknown" and count as outside the zone.
  Vec3 p_uav_from_pad_W_m = Vec3::Zero();
  /// Per level (index i = level i+1): the level's 4 features all detected in this frame.
  std::array<bool, 3> level_visible{false, false, false};
  /// Per level: |fitted square side - desired side| [px]; NaN when the level is not visible
  /// (NaN never counts as below the threshold).
  std::array<double, 3> side_error_px{std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::quiet_NaN()};
};

/// One step's output: the state after the step and what to fly.
struct MissionOutput {
  State state = State::Rendezvous;
  /// Reason of the last transition (Start if none since construction / reset()).
  Reason reason = Reason::Start;
  /// Time of the last transition (or of the start: the first step or reset()) [s]; NaN in
  /// last_output() before the first step.
  double t_last_transition_s = 0.0;
  VelocitySource velocity_source = VelocitySource::GpsGuidance;
  /// 1..3: the level being servoed (IbvsN) or to be resumed (Hold, Rising); 0 in Rendezvous
  /// and Landing.
  int ibvs_level = 0;
  /// True only on the step where the machine reset everything (LostTooLongReset).
  bool reset = false;
};

/// True when the UAV is inside the rendezvous zone: the vertical cylinder of radius
/// rendezvous_radius_m and height rendezvous_zone_height_m centred rendezvous_height_m above the
/// pad.  Boundaries count as inside (<=).  NaN position -> false.
bool in_rendezvous_zone(const Vec3& p_uav_from_pad_W_m, const MissionParams& params);

/// The rendezvous point relative to the pad, world NED: (0, 0, -rendezvous_height_m) [m].
Vec3 rendezvous_point_from_pad_W_m(const MissionParams& params);

/// The landing state machine.  Rules (durations from MissionParams, all strict ">"):
///  - Rendezvous -> Ibvs1 (DwellInZone): in the zone with level 1 visible on every step for
///    more than rendezvous_dwell_s.  Leaving the zone or losing level 1 restarts the dwell.
///  - IbvsN -> Hold (MarkersLost): level N not visible in this step; the loss time is this
///    step's t (or the entry step's t if level N was already missing when IbvsN was entered).
///  - IbvsN -> Ibvs(N+1), Ibvs(final_ibvs_level) -> Landing (LevelComplete): side_error_px[N-1] <
///    completion_threshold_px[N-1] on every step for more than level_complete_s.
///  - Hold -> IbvsN (MarkersReacquired): level N visible again; the level's timers restart.
///  - Hold -> Rising (LostTooLongRising): lost for more than hold_to_rising_s since the loss.
///  - Hold/Rising -> Rendezvous (LostTooLongReset, reset = true): lost for more than
///    lost_reset_s since the loss (from Hold directly only if a step gap skips Rising).
///  - Rising -> IbvsN (MarkersReacquired): level N visible again.
///  - Landing: terminal; ignores marker loss (the paper's Landing uses feed-forward only).
/// step() allocates nothing.
class LandingStateMachine {
 public:
  /// Validates params (prefix "mission"); starts in Rendezvous, reason Start, and takes the
  /// time of the first step as the start time.
  explicit LandingStateMachine(const MissionParams& params);

  /// Advances the machine with one input.  Throws std::invalid_argument if t_s is not finite or
  /// is earlier than the previous step's (or reset()'s) time.
  MissionOutput step(const MissionInput& in);

  /// Resets everything at time t_s [s]: state `initial` (default Rendezvous; Ibvs1..3 or
  /// Landing start there, e.g. the paper's flight (a) starts at IBVS 2), reason Start, no timer
  /// running.  Throws std::invalid_argument for Hold or Rising (they need a loss) or a
  /// non-finite t_s.
  void reset(double t_s, State initial = State::Rendezvous);

  State state() const { return state_; }
  /// The output of the last step (or of the construction / reset()).
  const MissionOutput& last_output() const { return out_; }
  const MissionParams& params() const { return params_; }

 private:
  void enter(State s, Reason r, double t_s);
  void start_timers(const MissionInput& in);
  void fill_output(bool reset_now);

  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  MissionParams params_;
  State state_ = State::Rendezvous;
  Reason reason_ = Reason::Start;
  int level_ = 0;                       ///< servoed or resumed level, 0 if none
  bool started_ = false;                ///< a start time is known (first step or reset())
  double t_prev_s_ = kNaN;              ///< time of the last step / reset()
  double t_last_transition_s_ = kNaN;
  double t_dwell_start_s_ = kNaN;       ///< Rendezvous: in zone with level 1 since (NaN: not)
  double t_complete_start_s_ = kNaN;    ///< IbvsN: side error below threshold since
  double t_lost_s_ = kNaN;              ///< IbvsN (entered without markers), Hold, Rising: lost since
  MissionOutput out_{};
};

}  // namespace ffibvs::mission
