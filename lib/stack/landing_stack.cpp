#include "stack/landing_stack.hpp"

#include <cmath>
#include <limits>

#include "camera/virtual_image.hpp"

namespace ffibvs::stack {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr auto kLevels = static_cast<std::size_t>(pad::kLevels);

std::array<ibvs::LevelParams, kLevels> with_sides(std::array<ibvs::LevelParams, kLevels> levels,
                                                  const pad::PadLayout& pad) {
  for (std::size_t i = 0; i < kLevels; ++i) levels[i].side_m = pad.feature_side_m(static_cast<int>(i) + 1);
  return levels;
}
}  // namespace

std::array<ibvs::LevelParams, kLevels> StackParams::default_levels() {
  // The square sides are the pad's (with_sides). Targets follow the paper's flight (a): IBVS 2
  // from ~7 m, IBVS 3 from ~4 m to ~1 m.
  return {ibvs::LevelParams{.lambda = 0.5, .side_m = 2.2, .desired_altitude_m = 7.0},
          ibvs::LevelParams{.lambda = 0.5, .side_m = 0.68, .desired_altitude_m = 4.0},
          ibvs::LevelParams{.lambda = 0.5, .side_m = 0.20, .desired_altitude_m = 1.0}};
}

void DeckStackParams::validate(std::string_view prefix) const {
  estimator.validate(check::join_key(prefix, "deck"));
  pose.validate(check::join_key(prefix, "camera_pose"));
  check::non_negative(prefix, "uav_attitude_sigma_rad", uav_attitude_sigma_rad);
}

void StackParams::validate(std::string_view prefix) const {
  camera.validate(check::join_key(prefix, "camera"));
  check::finite(check::join_key(prefix, "camera"), "p_B_cam_m", p_B_cam_m.norm());
  ibvs.validate(check::join_key(prefix, "ibvs"));
  for (std::size_t i = 0; i < kLevels; ++i)
    levels[i].validate(check::join_key(prefix, "ibvs.level" + std::to_string(i + 1)));
  estimator.validate(check::join_key(prefix, "estimator"));
  mission.validate(check::join_key(prefix, "mission"));
  pad.validate(check::join_key(prefix, "pad"));
  check::positive(prefix, "frame_timeout_s", frame_timeout_s);
  check::non_negative(prefix, "rendezvous_yaw_gain_per_s", rendezvous_yaw_gain_per_s);
  deck.validate(check::join_key(prefix, "estimator"));
  terminal.validate(check::join_key(prefix, "stack.terminal"));
  if (terminal_enabled && estimator_model != EstimatorModel::Deck)
    throw InvalidParameter(check::join_key(prefix, "stack.terminal.enabled"), "true",
                           "false unless estimator.model = \"deck\" (the terminal phase flies by its forecast)");
}

LandingStack::LandingStack(const StackParams& params)
    : p_([&] {
        StackParams q = params;
        q.levels = with_sides(q.levels, q.pad);
        q.validate("");
        return q;
      }()),
      cam_(p_.camera),
      R_B_C_(R_body_cam_down()),
      est_(p_.estimator),
      machine_(p_.mission),
      deck_(p_.deck.estimator),
      terminal_(p_.terminal) {
  for (std::size_t i = 0; i < kLevels; ++i)
    desired_side_px_[i] = ibvs::desired_side_px(p_.levels[i], cam_.fx());
}

namespace {
// The input gates. A ship sample needs its time and north/east position and velocity (all the
// paper's estimator uses); its down position, down velocity and heading may be NaN (not
// available, e.g. an NMEA receiver without altitude or heading). A UAV sample with any non-finite
// field is rejected whole.
bool finite(const ShipNavSample& s) {
  return std::isfinite(s.t_s) && s.p_W_m.head<2>().allFinite() && s.v_W_mps.head<2>().allFinite();
}
bool finite(const UavNavSample& s) {
  return std::isfinite(s.t_s) && s.p_W_m.allFinite() && s.v_W_mps.allFinite() && std::isfinite(s.attitude_rad.roll) &&
         std::isfinite(s.attitude_rad.pitch) && std::isfinite(s.attitude_rad.yaw);
}
}  // namespace

void LandingStack::add(const ShipNavSample& s) {
  if (!finite(s)) return;
  // The stack's own copy, whose height (z_pad) and heading the commands use directly, keeps the
  // last finite height and heading.
  const double z_m = ship_.p_W_m.z(), heading_rad = ship_.heading_rad;
  ship_ = s;
  if (std::isfinite(s.p_W_m.z())) have_ship_height_ = true;
  else ship_.p_W_m.z() = z_m;
  if (std::isfinite(s.heading_rad)) have_ship_heading_ = true;
  else ship_.heading_rad = heading_rad;
  if (p_.estimator_model == EstimatorModel::Deck)
    deck_.add(estimation::DeckShipSample{s.t_s, s.p_W_m, s.v_W_mps, s.roll_rad, s.pitch_rad});
  else
    est_.add(estimation::PositionVelocityMeasurement{s.t_s, s.p_W_m.head<2>(), s.v_W_mps.head<2>()});
}

void LandingStack::add(const UavNavSample& s) {
  if (!finite(s)) return;
  nav_ = s;
  have_nav_ = true;
  if (p_.estimator_model == EstimatorModel::Deck) deck_.add(estimation::DeckUavSample{s.t_s, s.p_W_m, s.v_W_mps});
}

void LandingStack::observe_pose(const CameraFrame& f, const Mat3& R_W_C) {
  // The deck normal in C for a level deck decides between two ambiguous planar solutions; the
  // tracker warm-starts from the previous frame's pose (pad_pose.hpp, PadPoseTracker).
  const pad::PadPose pose = pose_tracker_.estimate(p_.pad, cam_, f, p_.deck.pose, Vec3(R_W_C.row(2).transpose()));
  pose_valid_ = pose.valid;
  if (!pose.valid) return;
  t_pose_s_ = f.t_s;
  const Mat3 R_W_B = rotation_from_euler(nav_.attitude_rad);
  const Vec3 r_cam_W = R_W_C * pose.p_C_pad_m;  // pad from the camera
  estimation::DeckCameraFix fix;
  fix.t_s = f.t_s;
  fix.p_W_pad_from_uav_m = R_W_B * p_.p_B_cam_m + r_cam_W;
  // Covariance in W: the pose's translation, and the navigation attitude's error turning the
  // camera ray (var(dr) = s^2 (|r|^2 I - r r^T) for an isotropic small rotation error).
  const double s2 = p_.deck.uav_attitude_sigma_rad * p_.deck.uav_attitude_sigma_rad;
  const Mat3 C = R_W_C * pose.cov_w_p.bottomRightCorner<3, 3>() * R_W_C.transpose() +
                 s2 * (r_cam_W.squaredNorm() * Mat3::Identity() - r_cam_W * r_cam_W.transpose());
  fix.var_W_m2 = C.diagonal().cwiseMax(1e-8);
  const Euler deck_att = euler_from_rotation(R_W_C * pose.R_C_D);
  fix.has_attitude = true;
  fix.roll_rad = deck_att.roll;
  fix.pitch_rad = deck_att.pitch;
  fix.var_attitude_rad2 = 0.5 * (pose.cov_w_p(0, 0) + pose.cov_w_p(1, 1)) + s2;
  deck_.add(fix);
}

void extrapolate_measured_pad(mission::TerminalInput& in, const estimation::DeckEstimate& now,
                              const estimation::DeckEstimate& measured) {
  // The pad moves on at its last measured velocity; the UAV's position relative to its dead
  // reckoning (U_dr - e_dr = p_pad - pad_from_uav, e_dr constant in a free prediction) is what
  // its navigation measured.
  const double dt = now.t_s - measured.t_s;
  const Vec2 uav_NE = now.p_pad_NE_m - now.pad_from_uav_NE_m;
  const double uav_d = now.d_pad_m - now.height_m;
  in.pad_from_uav_NE_m = measured.p_pad_NE_m + dt * measured.v_pad_NE_mps - uav_NE;
  in.height_m = measured.d_pad_m + dt * measured.vd_pad_mps - uav_d;
  in.v_pad_NE_mps = measured.v_pad_NE_mps;
  in.a_pad_NE_mps2 = Vec2::Zero();
  in.vd_pad_mps = measured.vd_pad_mps;
}

mission::DeckOutlook LandingStack::outlook() const {
  mission::DeckOutlook o;
  o.valid = o.attitude_valid = true;
  for (int k = 0; k < mission::DeckOutlook::kSteps; ++k) {
    const estimation::DeckForecast f = deck_.forecast(k * o.step_s);
    const auto i = static_cast<std::size_t>(k);
    if (!f.valid) {
      o.valid = o.attitude_valid = false;
      return o;
    }
    o.vd_mps[i] = f.vd_pad_mps;
    o.sigma_vd_mps[i] = f.sigma_vd_mps;
    o.attitude_valid = o.attitude_valid && f.attitude_valid;
    o.roll_rad[i] = f.roll_rad;
    o.pitch_rad[i] = f.pitch_rad;
    o.sigma_attitude_rad[i] = f.sigma_attitude_rad;
  }
  return o;
}

void LandingStack::step_deck(StackStep& out, double t_s) {
  out.deck_active = true;
  out.deck = deck_.step(t_s);
  if (out.deck.ship.updated || out.deck.camera.updated) {  // a measurement of the pad's position applied
    deck_measured_ = out.deck;
    have_deck_measured_ = true;
  }
  out.pose_valid = pose_valid_;
  const estimation::DeckEstimate& d = out.deck;
  // The paper's fields carry the deck estimate's horizontal part (logs, scores, plots).
  estimation::EstimatorOutput& e = out.estimate;
  e.t_s = t_s;
  e.valid = d.valid;
  e.fused.p_NE_m = d.p_pad_NE_m;
  e.fused.v_NE_mps = d.v_pad_NE_mps;
  e.fused.P_p_m2 = d.var_p_NE_m2 * Eigen::Matrix2d::Identity();
  e.fused.P_v_m2s2 = d.var_v_NE_m2s2 * Eigen::Matrix2d::Identity();
  e.fused.P_pv_m2s = d.cov_pv_NE_m2s * Eigen::Matrix2d::Identity();
  e.gps.initialised = e.camera.initialised = d.valid;
  e.gps.live = d.ship.live;
  e.gps.updated = d.ship.updated;
  e.gps.nis = d.ship.nis;
  e.gps.nis_dof = d.ship.nis_dof;
  e.gps.estimate = e.fused;
  e.camera.live = d.camera.live;
  e.camera.updated = d.camera.updated;
  e.camera.nis = d.camera.nis;
  e.camera.nis_dof = d.camera.nis_dof;
  e.camera.estimate = e.fused;
  e.fused_sources = int(d.ship.live) + int(d.camera.live);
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
  for (std::size_t l = 0; l < kLevels; ++l) {
    LevelObservation& o = obs_[l];
    o.complete = features[l].complete;
    if (!o.complete) continue;
    for (std::size_t k = 0; k < 4; ++k) {
      o.s_VC_px[k] = camera::to_virtual(cam_, features[l].points_px[k], R_VC_C) - c;
      if (!o.s_VC_px[k].allFinite()) o.complete = false;
    }
    if (!o.complete) continue;
    o.fit = ibvs::fit_square_isotropic(o.s_VC_px, cam_.fx(), cam_.fy());
    o.complete = ibvs::square_fit_plausible(o.fit, p_.ibvs.max_fit_residual_ratio);
  }
  const Mat3 R_W_B = rotation_from_euler(att);
  if (p_.estimator_model == EstimatorModel::Deck) {
    // Ours: the pad's pose from every visible corner feeds the deck estimator.
    observe_pose(f, p_.mount == CameraMount::BodyDown ? Mat3(R_W_B * R_B_C_) : Mat3(rot_z(att.yaw) * R_B_C_));
  } else {
    // Camera fix of the pad centre from the finest complete level: depth from the square's size
    // (isotropic pixels: x and y offsets both scale with fx).
    for (std::size_t l = kLevels; l-- > 0;) {
      const LevelObservation& o = obs_[l];
      if (!o.complete || !(o.fit.side_px > 1.0)) continue;
      const double Z = cam_.fx() * p_.levels[l].side_m / o.fit.side_px;
      const Vec3 p_VC(o.fit.centre_px.x() * Z / cam_.fx(), o.fit.centre_px.y() * Z / cam_.fx(), Z);
      const Mat3 R_W_VC = rot_z(att.yaw) * R_B_C_;
      const Vec3 p_W_pad = nav_.p_W_m + R_W_B * p_.p_B_cam_m + R_W_VC * p_VC;
      est_.add(estimation::PositionMeasurement{f.t_s, p_W_pad.head<2>()});
      frame_measurement_level_ = static_cast<int>(l) + 1;
      break;
    }
  }
  t_frame_s_ = f.t_s;
  have_frame_ = true;
}

StackStep LandingStack::step(double t_s) {
  StackStep out;
  out.t_s = t_s;
  out.nav_valid = have_nav_;
  const bool deck = p_.estimator_model == EstimatorModel::Deck;
  if (deck)
    step_deck(out, t_s);
  else
    out.estimate = est_.step(t_s);

  const bool fresh = have_frame_ && t_s - t_frame_s_ <= p_.frame_timeout_s;
  for (std::size_t l = 0; l < kLevels; ++l) {
    out.level_visible[l] = fresh && obs_[l].complete;
    out.side_error_px[l] = out.level_visible[l] ? std::abs(obs_[l].fit.side_px - desired_side_px_[l]) : kNaN;
  }
  if (fresh) out.camera_measurement_level = frame_measurement_level_;

  // Initialised: as `valid`, without the estimator's covariance bound (an estimate beyond it is
  // a pure prediction, handled below as one).
  if (!have_nav_ || !(out.estimate.gps.initialised || out.estimate.camera.initialised)) {
    // Nothing to steer by yet: hover in place, keep the machine where it is.
    out.mission = machine_.last_output();
    return out;
  }

  out.estimate_live = out.estimate.valid && (out.estimate.gps.live || out.estimate.camera.live);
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

  Vec3 p_uav_from_pad;
  if (deck) {  // ours: relative, camera-pinned, not a difference of two GPS positions
    p_uav_from_pad = Vec3(-out.deck.pad_from_uav_NE_m.x(), -out.deck.pad_from_uav_NE_m.y(), -out.deck.height_m);
  } else {
    const Vec2 p_pad_NE = out.estimate.fused.p_NE_m;
    const double z_pad = have_ship_height_ ? ship_.p_W_m.z() : nav_.p_W_m.z();
    p_uav_from_pad = Vec3(nav_.p_W_m.x() - p_pad_NE.x(), nav_.p_W_m.y() - p_pad_NE.y(), nav_.p_W_m.z() - z_pad);
  }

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
  const auto heading_rate = [&] {
    const double heading_error = have_ship_heading_ ? wrap_pi(ship_.heading_rad - yaw) : 0.0;
    return std::clamp(p_.rendezvous_yaw_gain_per_s * heading_error, -p_.ibvs.max_yaw_rate_radps,
                      p_.ibvs.max_yaw_rate_radps);
  };
  if (out.mission.state != mission::State::Landing) in_terminal_ = false;

  using mission::VelocitySource;
  switch (out.mission.velocity_source) {
    case VelocitySource::GpsGuidance: {
      out.command_W = mission::rendezvous_command(p_uav_from_pad, v_ff, p_.mission);
      out.command_W[3] = heading_rate();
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
      if (p_.terminal_enabled) {  // ours: the deck-synchronised terminal phase
        if (!in_terminal_) terminal_.reset(t_s);
        in_terminal_ = true;
        mission::TerminalInput& in = out.terminal_input;
        in.t_s = t_s;
        in.height_m = out.deck.height_m;
        in.pad_from_uav_NE_m = out.deck.pad_from_uav_NE_m;
        in.v_pad_NE_mps = out.deck.v_pad_NE_mps;
        in.a_pad_NE_mps2 = out.deck.a_pad_NE_mps2;
        in.vd_pad_mps = out.deck.vd_pad_mps;
        in.camera_live = have_frame_ && t_s - t_pose_s_ <= p_.terminal.camera_timeout_s;
        in.pad_velocity_age_s = out.deck.ship.live ? out.deck.ship.age_s : std::numeric_limits<double>::infinity();
        if (have_deck_measured_ && t_s - deck_measured_.t_s > p_.terminal.pad_hold_after_s)
          extrapolate_measured_pad(in, out.deck, deck_measured_);
        in.outlook = outlook();
        out.terminal = terminal_.step(in);
        out.terminal_active = true;
        out.command_W = out.terminal.command_W;
        out.command_W[3] = heading_rate();
      } else {
        out.command_W = mission::landing_command(velocity(p_.landing_velocity), p_.mission);
      }
      break;
  }
  return out;
}

}  // namespace ffibvs::stack
