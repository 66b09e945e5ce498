#pragma once
/// \file mission_params.hpp
/// Parameters of the landing mission: the paper's state machine (Rendezvous, IBVS 1-3, Hold,
/// Rising, Landing) and the GPS rendezvous guidance.  Every number is a field; the paper's value
/// is the default where the paper gives one, otherwise the choice is commented.

#include <array>
#include <string_view>

namespace ffibvs::mission {

/// Gains and limits of the GPS rendezvous guidance (rendezvous_command).  Not given by the paper.
struct GuidanceParams {
  /// Proportional gain from horizontal position error to relative horizontal velocity [1/s].
  double kp_horizontal_per_s = 0.5;
  /// Proportional gain from vertical position error to vertical velocity [1/s].
  double kp_vertical_per_s = 0.5;
  /// Saturation of the horizontal velocity relative to the ship (norm of the P term) [m/s].
  double max_horizontal_speed_mps = 12.0;
  /// Saturation of the vertical velocity |v_down| [m/s].
  double max_vertical_speed_mps = 2.0;

  /// Throws InvalidParameter naming prefix + "." + field for any non-positive or non-finite value.
  void validate(std::string_view prefix) const;
};

/// Parameters of the landing state machine (paper, "Landing System" section).
/// Times are durations [s]; "more than X s" in the paper is implemented as elapsed > X (strict).
struct MissionParams {
  /// Rendezvous point: this height above the pad centre (world up, i.e. -z in NED) [m]. Paper: 15.
  double rendezvous_height_m = 15.0;
  /// Radius of the rendezvous-zone cylinder (vertical axis through the rendezvous point) [m].
  /// Paper: 5.
  double rendezvous_radius_m = 5.0;
  /// Full height of the rendezvous-zone cylinder, centred on the rendezvous point, so the zone is
  /// rendezvous point +- rendezvous_zone_height_m / 2 vertically [m].  Paper: 2.
  double rendezvous_zone_height_m = 2.0;
  /// Dwell in the zone, with the level-1 tags seen on every step, before IBVS 1 starts [s].
  /// Paper: "more than 3 s".
  double rendezvous_dwell_s = 3.0;
  /// Markers lost for more than this (since the loss) -> Hold becomes Rising [s].  Paper: 3.
  double hold_to_rising_s = 3.0;
  /// Markers lost for more than this (since the loss) -> reset everything, back to Rendezvous
  /// [s].  Paper: 5.  Must exceed hold_to_rising_s.
  double lost_reset_s = 5.0;
  /// Side error below the level's threshold for more than this -> level complete [s].  Paper: 3.
  double level_complete_s = 3.0;
  /// Climb speed in Rising [m/s].  Paper: 1.
  double rising_speed_mps = 1.0;
  /// Descent rate in Landing [m/s].  The paper says "constant speed" without a number; 0.5 m/s
  /// takes ~2 s from the ~1 m where IBVS 3 ends in flight (a), slow enough for the deck heave
  /// of sea state 4 to be met without a hard impact.
  double landing_descent_rate_mps = 0.5;
  /// Per level (index i is IBVS level i+1): the level is complete when |side - desired side| of
  /// the fitted square (virtual image, isotropic pixels) stays below this [px].  The one home of
  /// this rule (config keys ibvs.level1..3.completion_threshold_px).  Not given by the paper
  /// (ours): 30, 25, 30 px are 12 %, 18 % and 28 % of the paper scenario's desired sides (258,
  /// 139 and 109 px at 2048 x 1536, HFOV 1.79 rad); tighter thresholds are rarely held for 3 s at
  /// sea state 4, so IBVS 3 would seldom complete.
  std::array<double, 3> completion_threshold_px{30.0, 25.0, 30.0};
  /// The machine enters Landing when this IBVS level completes (1..3). Paper: 3 (IBVS 1, 2, 3,
  /// then Landing). Ours, with the deck-synchronised terminal phase, hands over after IBVS 2.
  int final_ibvs_level = 3;
  /// Rendezvous guidance gains and limits.
  GuidanceParams guidance{};

  /// Throws InvalidParameter naming the full key (e.g. "mission.rendezvous_radius_m",
  /// "mission.completion_threshold_px[2]", "mission.guidance.kp_horizontal_per_s").
  /// Rules: heights, radius, speeds, thresholds > 0 and finite; durations >= 0 and finite;
  /// lost_reset_s > hold_to_rising_s.
  void validate(std::string_view prefix) const;
};

}  // namespace ffibvs::mission
