#pragma once
/// \file guidance.hpp
/// Velocity commands of the non-IBVS states: GPS rendezvous guidance, Hold, Rising, Landing.
/// Every command is a world-frame velocity reference (v_north, v_east, v_down) [m/s] plus a yaw
/// rate about down [rad/s] (core/frames.hpp), packed as a Vec4.  Pure functions.

#include "core/frames.hpp"
#include "mission/mission_params.hpp"

namespace ffibvs::mission {

/// Rendezvous guidance: P control on the position error to the rendezvous point
/// (rendezvous_height_m above the pad, i.e. p_rdv_from_pad_W = (0, 0, -h) in NED), plus the ship
/// velocity feed-forward:
///   e = p_uav_from_pad_W_m - (0, 0, -h)
///   v_NE = v_ship_NE_mps + sat_norm(-kp_h * e_NE, max_horizontal_speed_mps)
///   v_D  = clamp(-kp_v * e_D, +-max_vertical_speed_mps)
///   yaw rate = 0.
/// The horizontal saturation keeps the direction of the P term (norm saturation); it limits the
/// speed relative to the ship, the ground speed adds the ship velocity.  With a ship moving at
/// constant velocity the unsaturated error obeys e' = -kp e (exponential convergence).
/// p_uav_from_pad_W_m [m], v_ship_NE_mps [m/s] (ship velocity over ground, north-east).
Vec4 rendezvous_command(const Vec3& p_uav_from_pad_W_m, const Vec2& v_ship_NE_mps,
                        const MissionParams& params);

/// Hold: keep altitude, fly the ship's horizontal velocity (the caller passes the GPS-based
/// estimate): (vN, vE, 0, 0).
Vec4 hold_command(const Vec2& v_ship_NE_mps);

/// Rising: as Hold, climbing at rising_speed_mps: (vN, vE, -rising_speed_mps, 0) (NED: up is -z).
Vec4 rising_command(const Vec2& v_ship_NE_mps, const MissionParams& params);

/// Landing: the ship's horizontal velocity (the caller passes the feed-forward estimate),
/// descending at landing_descent_rate_mps: (vN, vE, +landing_descent_rate_mps, 0).
Vec4 landing_command(const Vec2& v_ship_NE_mps, const MissionParams& params);

}  // namespace ffibvs::mission
