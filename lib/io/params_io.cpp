#include "io/params_io.hpp"

#include <string>

#include "io/internal/config_read.hpp"

namespace ffibvs::io {

namespace {

using internal::k;
using internal::read;

Vec3 read_vec3(const Config& c, std::string_view key, Vec3 v) {
  internal::read_vec<3>(c, key, v);
  return v;
}

Vec2 read_vec2(const Config& c, std::string_view key, Vec2 v) {
  internal::read_vec<2>(c, key, v);
  return v;
}

camera::PinholeParams read_camera(const Config& c, const camera::PinholeParams& def) {
  camera::PinholeParams p = def;
  const bool by_hfov = c.has("camera.hfov_rad");
  const bool by_f = c.has("camera.fx_px");
  if (by_hfov && by_f) c.fail("camera.fx_px", "given together with camera.hfov_rad: give one");
  read(c, "camera.width_px", p.width_px);
  read(c, "camera.height_px", p.height_px);
  if (by_hfov) {
    const double hfov = c.number("camera.hfov_rad", 0);
    c.validated([&] { p = camera::pinhole_from_hfov(hfov, p.width_px, p.height_px); });
  } else {
    p.cx_px = 0.5 * p.width_px;
    p.cy_px = 0.5 * p.height_px;
  }
  read(c, "camera.fx_px", p.fx_px);
  p.fy_px = by_f ? p.fx_px : p.fy_px;
  read(c, "camera.fy_px", p.fy_px);
  read(c, "camera.cx_px", p.cx_px);
  read(c, "camera.cy_px", p.cy_px);
  read(c, "camera.distortion.k1", p.distortion.k1);
  read(c, "camera.distortion.k2", p.distortion.k2);
  read(c, "camera.distortion.p1", p.distortion.p1);
  read(c, "camera.distortion.p2", p.distortion.p2);
  read(c, "camera.distortion.k3", p.distortion.k3);
  c.validated([&] { p.validate("camera"); });
  return p;
}

void read_ibvs(const Config& c, stack::StackParams& s) {
  ibvs::IbvsParams& p = s.ibvs;
  read(c, "ibvs.k_per_px", p.k_per_px);
  read(c, "ibvs.c0_px", p.c0_px);
  read(c, "ibvs.adaptive_gain", p.adaptive_gain);
  read(c, "ibvs.square_compensation", p.square_compensation);
  p.depth = c.choice("ibvs.depth", p.depth,
                     {{"marker_geometry", ibvs::DepthSource::MarkerGeometry},
                      {"altitude", ibvs::DepthSource::Altitude}});
  read(c, "ibvs.max_vxy_mps", p.max_vxy_mps);
  read(c, "ibvs.max_vz_mps", p.max_vz_mps);
  read(c, "ibvs.max_yaw_rate_radps", p.max_yaw_rate_radps);
  read(c, "ibvs.min_singular_ratio", p.min_singular_ratio);
  read(c, "ibvs.max_fit_residual_ratio", p.max_fit_residual_ratio);
  c.validated([&] { p.validate("ibvs"); });
  for (int l = 1; l <= 3; ++l) {
    const std::string pre = "ibvs.level" + std::to_string(l);
    ibvs::LevelParams& lp = s.levels[static_cast<std::size_t>(l - 1)];
    read(c, k(pre, "lambda"), lp.lambda);
    read(c, k(pre, "desired_altitude_m"), lp.desired_altitude_m);
    // The state machine's rule, kept in the level's table where users look for it.
    double& threshold = s.mission.completion_threshold_px[static_cast<std::size_t>(l - 1)];
    read(c, k(pre, "completion_threshold_px"), threshold);
    c.validated([&] { check::positive(pre, "completion_threshold_px", threshold); });
    lp.side_m = s.pad.feature_side_m(l);  // one home: the pad layout
    c.validated([&] { lp.validate(pre); });
  }
}

void read_mission(const Config& c, mission::MissionParams& m) {
  read(c, "mission.rendezvous_height_m", m.rendezvous_height_m);
  read(c, "mission.rendezvous_radius_m", m.rendezvous_radius_m);
  read(c, "mission.rendezvous_zone_height_m", m.rendezvous_zone_height_m);
  read(c, "mission.rendezvous_dwell_s", m.rendezvous_dwell_s);
  read(c, "mission.hold_to_rising_s", m.hold_to_rising_s);
  read(c, "mission.lost_reset_s", m.lost_reset_s);
  read(c, "mission.level_complete_s", m.level_complete_s);
  read(c, "mission.rising_speed_mps", m.rising_speed_mps);
  read(c, "mission.landing_descent_rate_mps", m.landing_descent_rate_mps);
  read(c, "mission.final_ibvs_level", m.final_ibvs_level);
  read(c, "mission.guidance.kp_horizontal_per_s", m.guidance.kp_horizontal_per_s);
  read(c, "mission.guidance.kp_vertical_per_s", m.guidance.kp_vertical_per_s);
  read(c, "mission.guidance.max_horizontal_speed_mps", m.guidance.max_horizontal_speed_mps);
  read(c, "mission.guidance.max_vertical_speed_mps", m.guidance.max_vertical_speed_mps);
  c.validated([&] { m.validate("mission"); });
}

pad::PadLayout read_pad(const Config& c) {
  pad::PadLayout p = pad::PadLayout::paper_default();
  p.dictionary = c.string("pad.dictionary", p.dictionary);
  const std::size_t n = c.array_size("pad.tags");
  if (n > 0) {
    p.tags.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const std::string pre = "pad.tags[" + std::to_string(i) + "]";
      pad::Tag t;
      t.id = c.integer(k(pre, "id"), -1);
      t.level = c.integer(k(pre, "level"), 0);
      t.slot = c.integer(k(pre, "slot"), 0);
      t.centre_D_m = read_vec2(c, k(pre, "centre_D_m"), Vec2::Zero());
      t.size_m = c.number(k(pre, "size_m"), 0.0);
      p.tags.push_back(t);
    }
  }
  c.validated([&] { p.validate("pad"); });
  return p;
}

void read_source(const Config& c, const std::string& pre, estimation::SourceParams& p) {
  read(c, k(pre, "q_psd"), p.q_psd);
  read(c, k(pre, "r_pos_m2"), p.r_pos_m2);
  read(c, k(pre, "r_vel_m2s2"), p.r_vel_m2s2);
  read(c, k(pre, "r_pseudo"), p.r_pseudo);
  read(c, k(pre, "timeout_s"), p.timeout_s);
  read(c, k(pre, "gate_nis"), p.gate_nis);
  read(c, k(pre, "init_pos_var_m2"), p.init_pos_var_m2);
  read(c, k(pre, "init_vel_var"), p.init_vel_var);
  read(c, k(pre, "init_higher_var"), p.init_higher_var);
  c.validated([&] { p.validate(pre); });
}

void read_estimator(const Config& c, estimation::EstimatorParams& e) {
  e.fusion = c.choice("estimator.fusion", e.fusion,
                      {{"paper", estimation::FusionRule::Paper},
                       {"bar_shalom_campo", estimation::FusionRule::BarShalomCampo},
                       {"covariance_intersection", estimation::FusionRule::CovarianceIntersection}});
  read_source(c, "estimator.gps", e.gps);
  read_source(c, "estimator.camera", e.camera);
  read(c, "estimator.valid_sigma_m", e.valid_sigma_m);
  c.validated([&] { e.validate("estimator"); });
}

void read_track(const Config& c, const std::string& pre, estimation::RelativeTrackParams& p) {
  read(c, k(pre, "q_psd"), p.q_psd);
  read(c, k(pre, "init_pos_var_m2"), p.init_pos_var_m2);
  read(c, k(pre, "init_vel_var"), p.init_vel_var);
  read(c, k(pre, "init_higher_var"), p.init_higher_var);
  read(c, k(pre, "gps.sigma_m"), p.gps.sigma_m);
  read(c, k(pre, "gps.tau_s"), p.gps.tau_s);
  read(c, k(pre, "gps.common_fraction"), p.gps.common_fraction);
  read(c, k(pre, "r_ship_pos_m2"), p.r_ship_pos_m2);
  read(c, k(pre, "r_ship_vel_m2s2"), p.r_ship_vel_m2s2);
  read(c, k(pre, "r_uav_pos_m2"), p.r_uav_pos_m2);
  read(c, k(pre, "q_dead_reckoning_m2_per_s"), p.q_dead_reckoning_m2_per_s);
  read(c, k(pre, "gate_nis"), p.gate_nis);
  c.validated([&] { p.validate(pre); });
}

void read_forecast(const Config& c, const std::string& pre, estimation::ArForecasterParams& p) {
  read(c, k(pre, "order"), p.order);
  read(c, k(pre, "sample_period_s"), p.sample_period_s);
  read(c, k(pre, "window_s"), p.window_s);
  read(c, k(pre, "refit_period_s"), p.refit_period_s);
  read(c, k(pre, "horizon_s"), p.horizon_s);
  read(c, k(pre, "ridge"), p.ridge);
  read(c, k(pre, "variance_inflation"), p.variance_inflation);
  c.validated([&] { p.validate(pre); });
}

// Ours: [estimator] model = "deck" and its tables (docs/deck-motion.md).
void read_deck(const Config& c, stack::StackParams& s) {
  s.estimator_model = c.choice("estimator.model", s.estimator_model,
                               {{"paper", stack::EstimatorModel::Paper}, {"deck", stack::EstimatorModel::Deck}});
  stack::DeckStackParams& d = s.deck;
  estimation::DeckEstimatorParams& e = d.estimator;
  read_track(c, "estimator.deck.horizontal", e.horizontal);
  read_track(c, "estimator.deck.vertical", e.vertical);
  read(c, "estimator.deck.attitude.q_psd", e.attitude.q_psd);
  read(c, "estimator.deck.attitude.r_ins_rad2", e.attitude.r_ins_rad2);
  read(c, "estimator.deck.attitude.init_var_rad2", e.attitude.init_var_rad2);
  read(c, "estimator.deck.attitude.init_rate_var", e.attitude.init_rate_var);
  read(c, "estimator.deck.attitude.gate_nis", e.attitude.gate_nis);
  read_forecast(c, "estimator.deck.height_forecast", e.height_forecast);
  read_forecast(c, "estimator.deck.attitude_forecast", e.attitude_forecast);
  read(c, "estimator.deck.ship_timeout_s", e.ship_timeout_s);
  read(c, "estimator.deck.camera_timeout_s", e.camera_timeout_s);
  read(c, "estimator.deck.ins_timeout_s", e.ins_timeout_s);
  read(c, "estimator.deck.valid_sigma_m", e.valid_sigma_m);
  read(c, "estimator.deck.uav_attitude_sigma_rad", d.uav_attitude_sigma_rad);
  read(c, "estimator.camera_pose.corner_sigma_px", d.pose.corner_sigma_px);
  read(c, "estimator.camera_pose.max_rms_px", d.pose.max_rms_px);
  read(c, "estimator.camera_pose.max_iterations", d.pose.max_iterations);
  read(c, "estimator.camera_pose.step_tolerance", d.pose.step_tolerance);
  read(c, "estimator.camera_pose.ambiguity_chi2", d.pose.ambiguity_chi2);
  read(c, "estimator.camera_pose.warm_max_iterations", d.pose.warm_max_iterations);
  read(c, "estimator.camera_pose.warm_max_rms_sigma", d.pose.warm_max_rms_sigma);
  read(c, "estimator.camera_pose.warm_refresh_frames", d.pose.warm_refresh_frames);
  c.validated([&] { d.validate("estimator"); });
}

// Ours: [stack.terminal] (docs/terminal-phase.md).
void read_terminal(const Config& c, stack::StackParams& s) {
  read(c, "stack.terminal.enabled", s.terminal_enabled);
  mission::TerminalParams& t = s.terminal;
  const std::string pre = "stack.terminal";
  read(c, k(pre, "hover_height_m"), t.hover_height_m);
  read(c, k(pre, "contact_height_m"), t.contact_height_m);
  read(c, k(pre, "height_gain_per_s"), t.height_gain_per_s);
  read(c, k(pre, "closing_gain_per_s"), t.closing_gain_per_s);
  read(c, k(pre, "touchdown_speed_mps"), t.touchdown_speed_mps);
  read(c, k(pre, "max_closing_speed_mps"), t.max_closing_speed_mps);
  read(c, k(pre, "lead_s"), t.lead_s);
  read(c, k(pre, "max_deck_speed_mps"), t.max_deck_speed_mps);
  read(c, k(pre, "max_deck_accel_mps2"), t.max_deck_accel_mps2);
  read(c, k(pre, "max_roll_rad"), t.max_roll_rad);
  read(c, k(pre, "max_pitch_rad"), t.max_pitch_rad);
  read(c, k(pre, "max_uav_descent_mps"), t.max_uav_descent_mps);
  read(c, k(pre, "max_uav_climb_mps"), t.max_uav_climb_mps);
  read(c, k(pre, "vehicle_check_s"), t.vehicle_check_s);
  read(c, k(pre, "confidence_sigmas"), t.confidence_sigmas);
  read(c, k(pre, "max_horizontal_error_m"), t.max_horizontal_error_m);
  read(c, k(pre, "min_track_s"), t.min_track_s);
  read(c, k(pre, "abort_margin"), t.abort_margin);
  read(c, k(pre, "abort_horizontal_error_m"), t.abort_horizontal_error_m);
  read(c, k(pre, "camera_timeout_s"), t.camera_timeout_s);
  read(c, k(pre, "committed_gap_m"), t.committed_gap_m);
  read(c, k(pre, "horizontal_gain_per_s"), t.horizontal_gain_per_s);
  read(c, k(pre, "horizontal_lead_s"), t.horizontal_lead_s);
  read(c, k(pre, "camera_only_horizontal_lead_s"), t.camera_only_horizontal_lead_s);
  read(c, k(pre, "pad_hold_after_s"), t.pad_hold_after_s);
  read(c, k(pre, "max_horizontal_correction_mps"), t.max_horizontal_correction_mps);
  c.validated([&] { t.validate(pre); });
}

}  // namespace

stack::StackParams read_stack_params(const Config& c) {
  stack::StackParams s;
  s.pad = read_pad(c);
  s.camera = read_camera(c, s.camera);
  s.mount = c.choice("camera.mount", s.mount,
                     {{"body_down", stack::CameraMount::BodyDown},
                      {"gimbal_level", stack::CameraMount::GimbalLevel}});
  s.p_B_cam_m = read_vec3(c, "camera.p_B_cam_m", s.p_B_cam_m);
  read_ibvs(c, s);
  read_mission(c, s.mission);
  read_estimator(c, s.estimator);
  read(c, "stack.frame_timeout_s", s.frame_timeout_s);
  read(c, "stack.rendezvous_yaw_gain_per_s", s.rendezvous_yaw_gain_per_s);
  const std::initializer_list<std::pair<const char*, stack::ShipVelocitySource>> sources{
      {"fused", stack::ShipVelocitySource::Fused}, {"gps", stack::ShipVelocitySource::Gps}};
  s.hold_velocity = c.choice("stack.hold_velocity", s.hold_velocity, sources);
  s.landing_velocity = c.choice("stack.landing_velocity", s.landing_velocity, sources);
  read_deck(c, s);
  read_terminal(c, s);
  c.validated([&] { s.validate(""); });
  return s;
}

namespace {

void read_gps(const Config& c, const std::string& pre, sim::GpsErrorParams& g) {
  read(c, k(pre, "k_per_s"), g.k_per_s);
  read(c, k(pre, "sigma_ne_m"), g.sigma_ne_m);
  read(c, k(pre, "sigma_d_m"), g.sigma_d_m);
  read(c, k(pre, "ts_ref_s"), g.ts_ref_s);
  read(c, k(pre, "sigma_vel_mps"), g.sigma_vel_mps);
  read(c, k(pre, "rate_hz"), g.rate_hz);
  read(c, k(pre, "latency_s"), g.latency_s);
  c.validated([&] { g.validate(pre); });
}

}  // namespace

sim::KinematicScenario read_kinematic_scenario(const Config& c) {
  sim::KinematicScenario s;
  read(c, "scenario.ship.speed_mps", s.ship.speed_mps);
  read(c, "scenario.ship.heading_rad", s.ship.heading_rad);
  if (c.boolean("scenario.ship.calm", false))
    for (auto& d : s.ship.dof)
      for (auto& sin : d) sin.amplitude = 0.0;
  s.p_S_pad_m = read_vec3(c, "scenario.p_S_pad_m", s.p_S_pad_m);
  s.deck_half_size_m = read_vec2(c, "scenario.deck_half_size_m", s.deck_half_size_m);
  s.p_start_from_pad_W_m = read_vec3(c, "scenario.p_start_from_pad_W_m", s.p_start_from_pad_W_m);
  read(c, "scenario.start_yaw_rad", s.start_yaw_rad);
  read(c, "scenario.uav.velocity_tau_s", s.uav.velocity_tau_s);
  read(c, "scenario.uav.max_tilt_rad", s.uav.max_tilt_rad);
  read(c, "scenario.uav.max_vertical_accel_mps2", s.uav.max_vertical_accel_mps2);
  read_gps(c, "scenario.ship_gps", s.ship_gps);
  read_gps(c, "scenario.uav_gps", s.uav_gps);
  read(c, "scenario.uav_attitude_noise_rad", s.uav_attitude_noise_rad);
  read(c, "scenario.gps_common_mode_fraction", s.gps_common_mode_fraction);
  read(c, "scenario.camera.rate_hz", s.camera.rate_hz);
  read(c, "scenario.camera.latency_s", s.camera.latency_s);
  read(c, "scenario.camera.pixel_noise_px", s.camera.pixel_noise_px);
  read(c, "scenario.camera.min_tag_px", s.camera.min_tag_px);
  read(c, "scenario.camera.frame_drop_probability", s.camera.frame_drop_probability);
  read(c, "scenario.control_rate_hz", s.control_rate_hz);
  read(c, "scenario.integration_step_s", s.integration_step_s);
  read(c, "scenario.timeout_s", s.timeout_s);
  c.validated([&] { s.validate("scenario"); });
  return s;
}

}  // namespace ffibvs::io
