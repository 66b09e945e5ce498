#include "mission/guidance.hpp"

#include <algorithm>

namespace ffibvs::mission {

Vec4 rendezvous_command(const Vec3& p_uav_from_pad_W_m, const Vec2& v_ship_NE_mps,
                        const MissionParams& params) {
  const GuidanceParams& g = params.guidance;
  const Vec3 e_W = p_uav_from_pad_W_m - Vec3(0.0, 0.0, -params.rendezvous_height_m);
  Vec2 v_rel_NE = -g.kp_horizontal_per_s * e_W.head<2>();
  const double speed = v_rel_NE.norm();
  if (speed > g.max_horizontal_speed_mps) v_rel_NE *= g.max_horizontal_speed_mps / speed;
  const double v_D = std::clamp(-g.kp_vertical_per_s * e_W.z(), -g.max_vertical_speed_mps,
                                g.max_vertical_speed_mps);
  const Vec2 v_NE = v_ship_NE_mps + v_rel_NE;
  return Vec4(v_NE.x(), v_NE.y(), v_D, 0.0);
}

Vec4 hold_command(const Vec2& v_ship_NE_mps) {
  return Vec4(v_ship_NE_mps.x(), v_ship_NE_mps.y(), 0.0, 0.0);
}

Vec4 rising_command(const Vec2& v_ship_NE_mps, const MissionParams& params) {
  return Vec4(v_ship_NE_mps.x(), v_ship_NE_mps.y(), -params.rising_speed_mps, 0.0);
}

Vec4 landing_command(const Vec2& v_ship_NE_mps, const MissionParams& params) {
  return Vec4(v_ship_NE_mps.x(), v_ship_NE_mps.y(), params.landing_descent_rate_mps, 0.0);
}

}  // namespace ffibvs::mission
