#include "mission/mission_params.hpp"

#include <limits>
#include <string>

#include "core/error.hpp"

namespace ffibvs::mission {

void GuidanceParams::validate(std::string_view prefix) const {
  check::positive(prefix, "kp_horizontal_per_s", kp_horizontal_per_s);
  check::positive(prefix, "kp_vertical_per_s", kp_vertical_per_s);
  check::positive(prefix, "max_horizontal_speed_mps", max_horizontal_speed_mps);
  check::positive(prefix, "max_vertical_speed_mps", max_vertical_speed_mps);
}

void MissionParams::validate(std::string_view prefix) const {
  check::positive(prefix, "rendezvous_height_m", rendezvous_height_m);
  check::positive(prefix, "rendezvous_radius_m", rendezvous_radius_m);
  check::positive(prefix, "rendezvous_zone_height_m", rendezvous_zone_height_m);
  check::non_negative(prefix, "rendezvous_dwell_s", rendezvous_dwell_s);
  check::non_negative(prefix, "hold_to_rising_s", hold_to_rising_s);
  check::non_negative(prefix, "lost_reset_s", lost_reset_s);
  // Hold -> Rising must happen before the reset, otherwise Rising would never be flown.
  check::open(prefix, "lost_reset_s", lost_reset_s, hold_to_rising_s,
              std::numeric_limits<double>::infinity());
  check::non_negative(prefix, "level_complete_s", level_complete_s);
  check::positive(prefix, "rising_speed_mps", rising_speed_mps);
  check::positive(prefix, "landing_descent_rate_mps", landing_descent_rate_mps);
  for (std::size_t i = 0; i < completion_threshold_px.size(); ++i)
    check::positive(prefix, "completion_threshold_px[" + std::to_string(i) + "]",
                    completion_threshold_px[i]);
  if (final_ibvs_level < 1 || final_ibvs_level > 3)
    throw InvalidParameter(check::join_key(prefix, "final_ibvs_level"), std::to_string(final_ibvs_level), "1, 2 or 3");
  guidance.validate(check::join_key(prefix, "guidance"));
}

}  // namespace ffibvs::mission
