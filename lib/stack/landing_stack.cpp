#include "stack/landing_stack.hpp"

#include <cmath>
#include <limits>

#include "camera/virtual_image.hpp"

namespace ffibvs::stack {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

mission::MissionParams with_thresholds(mission::MissionParams m,
                                       const std::array<ibvs::LevelParams, 3>& levels) {
  for (std::size_t i = 0; i < 3; ++i) m.completion_threshold_px[i] = levels[i].completion_threshold_px;
  return m;
}

std::array<ibvs::LevelParams, 3> with_sides(std::array<ibvs::LevelParams, 3> levels,
                                            const pad::PadLayout& pad) {
  for (int l = 1; l <= 3; ++l) levels[static_cast<std::size_t>(l - 1)].side_m = pad.feature_side_m(l);
  return levels;
}
}  // namespace

std::array<ibvs::LevelParams, 3> StackParams::default_levels() {
  std::array<ibvs::LevelParams, 3> l{};
  // lambda [1/s], side (from the pad), target altitude [m], completion threshold [px].
  // Targets follow the paper's flight (a): IBVS 2 from ~7 m, IBVS 3 from ~4 m to ~1 m.
  l[0] = ibvs::LevelParams{0.5, 2.2, 7.0, 8.0};
  l[1] = ibvs::LevelParams{0.5, 0.68, 4.0, 6.0};
  l[2] = ibvs::LevelParams{0.5, 0.20, 1.0, 10.0};
  return l;
}

void StackParams::validate(std::string_view prefix) const {
  camera.validate(check::join_key(prefix, "camera"));
  check::finite(check::join_key(prefix, "camera"), "p_B_cam_m", p_B_cam_m.norm());
  ibvs.validate(check::join_key(prefix, "ibvs"));
  for (std::size_t i = 0; i < 3; ++i)
    levels[i].validate(check::join_key(prefix, "ibvs.level" + std::to_string(i + 1)));
  estimator.validate(check::join_key(prefix, "estimator"));
  with_thresholds(mission, levels).validate(check::join_key(prefix, "mission"));
  pad.validate(check::join_key(prefix, "pad"));
  check::positive(prefix, "frame_timeout_s", frame_timeout_s);
  check::non_negative(prefix, "rendezvous_yaw_gain_per_s", rendezvous_yaw_gain_per_s);
}

LandingStack::LandingStack(const StackParams& params)
    : p_([&] {
        StackParams q = params;
        q.levels = with_sides(q.levels, q.pad);
        q.mission = with_thresholds(q.mission, q.levels);
        q.validate("");
        return q;
      }()),
      cam_(p_.camera),
      R_B_C_(R_body_cam_down()),
      est_(p_.estimator),
      machine_(p_.mission) {
  for (std::size_t i = 0; i < 3; ++i)
    desired_side_px_[i] = ibvs::desired_side_px(p_.levels[i], cam_.fx());
}

namespace {
// The input gate: a navigation sample with any non-finite field is rejected whole. The stack
// keeps the last good sample, whose height (z_pad) and heading the commands use directly; the
// estimator's own gate sees only the NE position and velocity.
bool finite(const ShipNavSample& s) {
  return std::isfinite(s.t_s) && s.p_W_m.allFinite() && s.v_W_mps.allFinite() && std::isfinite(s.heading_rad);
}
bool finite(const UavNavSample& s) {
  return std::isfinite(s.t_s) && s.p_W_m.allFinite() && s.v_W_mps.allFinite() && std::isfinite(s.attitude_rad.roll) &&
         std::isfinite(s.attitude_rad.pitch) && std::isfinite(s.attitude_rad.yaw);
}
}  // namespace

void LandingStack::add(const ShipNavSample& s) {
  if (!finite(s)) return;
  ship_ = s;
  have_ship_ = true;
  est_.add(estimation::PositionVelocityMeasurement{s.t_s, s.p_W_m.head<2>(), s.v_W_mps.head<2>()});
}

void LandingStack::add(const UavNavSample& s) {
  if (!finite(s)) return;
  nav_ = s;
  have_nav_ = true;
}

void LandingStack::add(const CameraFrame& f) {
  if (!have_nav_) return;  // without attitude and position a frame can be used for nothing
  observe(f);
}

void LandingStack::observe(const CameraFrame& f) {
  const auto features = pad::extract_features(p_.pad, f);
  const Euler& att = nav_.attitude_rad;
  const Mat3 R_VC_C = p_.mount == CameraMount::BodyDown
                          ? R_virtual_from_cam(att.roll, att.pitch, R_B_C_)
                          : Mat3::Identity();
  const Vec2 c(cam_.cx(), cam_.cy());
  frame_measurement_level_ = 0;
  for (std::size_t l = 0; l < 3; ++l) {
    LevelObservation& o = obs_[l];
    o.complete = features[l].complete;
    if (!o.complete) continue;
    for (std::size_t k = 0; k < 4; ++k) {
      o.s_VC_px[k] = camera::to_virtual(cam_, features[l].points_px[k], R_VC_C) - c;
      if (!o.s_VC_px[k].allFinite()) o.complete = false;
    }
    if (o.complete) o.fit = ibvs::fit_square(o.s_VC_px);
  }
  // Camera fix of the pad centre from the finest complete level: depth from the square's size.
  for (int l = 3; l >= 1; --l) {
    const LevelObservation& o = obs_[static_cast<std::size_t>(l - 1)];
    if (!o.complete || !(o.fit.side_px > 1.0)) continue;
    const double Z = cam_.fx() * p_.levels[static_cast<std::size_t>(l - 1)].side_m / o.fit.side_px;
    const Vec3 p_VC(o.fit.centre_px.x() * Z / cam_.fx(), o.fit.centre_px.y() * Z / cam_.fy(), Z);
    const Mat3 R_W_B = rotation_from_euler(att);
    const Mat3 R_W_VC = rot_z(att.yaw) * R_B_C_;
    const Vec3 p_W_pad = nav_.p_W_m + R_W_B * p_.p_B_cam_m + R_W_VC * p_VC;
    est_.add(estimation::PositionMeasurement{f.t_s, p_W_pad.head<2>()});
    frame_measurement_level_ = l;
    break;
  }
  t_frame_s_ = f.t_s;
  have_frame_ = true;
}

StackStep LandingStack::step(double t_s) {
  StackStep out;
  out.t_s = t_s;
  out.nav_valid = have_nav_;
  out.estimate = est_.step(t_s);

  const bool fresh = have_frame_ && t_s - t_frame_s_ <= p_.frame_timeout_s;
  for (std::size_t l = 0; l < 3; ++l) {
    out.level_visible[l] = fresh && obs_[l].complete;
    out.side_error_px[l] = out.level_visible[l] ? std::abs(obs_[l].fit.side_px - desired_side_px_[l]) : kNaN;
  }
  if (fresh) out.camera_measurement_level = frame_measurement_level_;

  if (!have_nav_ || !out.estimate.valid) {
    // Nothing to steer by yet: hover in place, keep the machine where it is.
    out.mission = machine_.last_output();
    return out;
  }

  out.estimate_live = out.estimate.gps.live || out.estimate.camera.live;
  if (out.estimate_live) {
    v_live_NE_ = out.estimate.fused.v_NE_mps;
  } else {
    // Every source has timed out: the estimate is a pure prediction of the derivative chain,
    // which diverges within seconds (thousands of km after 100 s). Do not steer by it: hold
    // altitude on the last live ship velocity, and keep the machine where it is, until a
    // source is live again (then its filter re-initialises on the new measurement).
    out.mission = machine_.last_output();
    out.command_W = mission::hold_command(v_live_NE_);
    return out;
  }

  const Vec2 p_pad_NE = out.estimate.fused.p_NE_m;
  const double z_pad = have_ship_ ? ship_.p_W_m.z() : nav_.p_W_m.z();
  const Vec3 p_uav_from_pad(nav_.p_W_m.x() - p_pad_NE.x(), nav_.p_W_m.y() - p_pad_NE.y(),
                            nav_.p_W_m.z() - z_pad);

  mission::MissionInput min;
  min.t_s = t_s;
  min.p_uav_from_pad_W_m = p_uav_from_pad;
  min.level_visible = out.level_visible;
  min.side_error_px = out.side_error_px;
  out.mission = machine_.step(min);

  const auto velocity = [&](ShipVelocitySource s) -> Vec2 {
    if (s == ShipVelocitySource::Gps && out.estimate.gps.live) return out.estimate.gps.estimate.v_NE_mps;
    return out.estimate.fused.v_NE_mps;
  };
  const Vec2 v_ff = out.estimate.fused.v_NE_mps;
  const double yaw = nav_.attitude_rad.yaw;

  using mission::VelocitySource;
  switch (out.mission.velocity_source) {
    case VelocitySource::GpsGuidance: {
      out.command_W = mission::rendezvous_command(p_uav_from_pad, v_ff, p_.mission);
      const double heading_error = have_ship_ ? wrap_pi(ship_.heading_rad - yaw) : 0.0;
      out.command_W[3] = std::clamp(p_.rendezvous_yaw_gain_per_s * heading_error,
                                    -p_.ibvs.max_yaw_rate_radps, p_.ibvs.max_yaw_rate_radps);
      break;
    }
    case VelocitySource::IbvsFeedForward: {
      const auto l = static_cast<std::size_t>(out.mission.ibvs_level - 1);
      const double altitude = -p_uav_from_pad.z();
      out.ibvs = ibvs::ibvs_step(p_.ibvs, p_.levels[l], cam_.fx(), cam_.fy(), obs_[l].s_VC_px, altitude);
      out.ibvs_active = true;
      out.command_W = ibvs::world_command(out.ibvs.v_VC, yaw, R_B_C_, v_ff);
      break;
    }
    case VelocitySource::HoldFeedForward:
      out.command_W = mission::hold_command(velocity(p_.hold_velocity));
      break;
    case VelocitySource::RisingFeedForward:
      out.command_W = mission::rising_command(velocity(p_.hold_velocity), p_.mission);
      break;
    case VelocitySource::LandingFeedForward:
      out.command_W = mission::landing_command(velocity(p_.landing_velocity), p_.mission);
      break;
  }
  return out;
}

}  // namespace ffibvs::stack
