#include "sim/kinematic_loop.hpp"

#include <cmath>
#include <random>

#include "sim/world.hpp"
#include "stack/feed.hpp"

namespace ffibvs::sim {

void KinematicUavParams::validate(std::string_view prefix) const {
  check::positive(prefix, "velocity_tau_s", velocity_tau_s);
  check::open(prefix, "max_tilt_rad", max_tilt_rad, 0.0, 1.2);
  check::positive(prefix, "max_vertical_accel_mps2", max_vertical_accel_mps2);
}

void KinematicScenario::validate(std::string_view prefix) const {
  ship.validate(check::join_key(prefix, "ship"));
  uav.validate(check::join_key(prefix, "uav"));
  ship_gps.validate(check::join_key(prefix, "ship_gps"));
  uav_gps.validate(check::join_key(prefix, "uav_gps"));
  camera.validate(check::join_key(prefix, "camera"));
  check::non_negative(prefix, "uav_attitude_noise_rad", uav_attitude_noise_rad);
  check::closed(prefix, "gps_common_mode_fraction", gps_common_mode_fraction, 0.0, 1.0);
  check::open(prefix, "control_rate_hz", control_rate_hz, 0.0, 1000.0);
  check::open(prefix, "integration_step_s", integration_step_s, 0.0, 0.1);
  check::positive(prefix, "timeout_s", timeout_s);
  check::positive(prefix, "deck_half_size_m[0]", deck_half_size_m.x());
  check::positive(prefix, "deck_half_size_m[1]", deck_half_size_m.y());
}

namespace {

// Height of the UAV above the deck plane through the pad, along the world down axis [m].
double height_above_deck(const DeckState& d, const Vec3& p_W_uav) {
  const Vec3 n = d.R_W_D.col(2);  // deck normal, pointing down into the deck
  const double z_plane = d.p_W_pad_m.z() - (n.x() * (p_W_uav.x() - d.p_W_pad_m.x()) +
                                            n.y() * (p_W_uav.y() - d.p_W_pad_m.y())) / n.z();
  return z_plane - p_W_uav.z();
}

Euler tilt_for_acceleration(const Vec3& a_W, double yaw) {
  // Thrust must supply a - g e_z; in the yaw frame the tilt that points it there.
  const Vec3 a_V1 = rot_z(-yaw) * a_W;
  const double up = kGravity - a_V1.z();
  const double pitch = std::atan2(-a_V1.x(), up);
  const double roll = std::atan2(a_V1.y() * std::cos(pitch), up);
  return Euler{roll, pitch, yaw};
}

}  // namespace

LandingResult run_kinematic_landing(const stack::StackParams& stack_params,
                                    const KinematicScenario& sc,
                                    std::vector<KinematicSample>* trace) {
  sc.validate("scenario");
  LandingResult res;
  res.seed = sc.seed;

  // The world's ship (model A) and sensor models, on the world's random streams of the seed
  // (world.hpp, RandomStream): for seed s the ship moves as in the world's run with seed s under
  // model A (same Table 1, speed and heading).
  const TableShipMotion ship(run_ship_a_params(sc.ship, sc.seed));
  CommonGpsError common(sc.uav_gps, stream_seed(sc.seed, RandomStream::CommonGps));
  ShipNavSensor ship_gps(sc.ship_gps, 0.0, sc.gps_common_mode_fraction,
                         stream_seed(sc.seed, RandomStream::ShipGps));  // no heading error here
  UavNavSensor uav_gps(sc.uav_gps, sc.uav_attitude_noise_rad, sc.gps_common_mode_fraction,
                       stream_seed(sc.seed, RandomStream::UavGps));
  std::mt19937_64 rng_cam(stream_seed(sc.seed, RandomStream::Camera));

  stack::LandingStack stack(stack_params);
  const auto& sp = stack.params();
  const FeatureCamera camera(sp.camera, R_body_cam_down(), sp.p_B_cam_m, sc.camera);

  const double dt_ctrl = 1.0 / sc.control_rate_hz;
  const double dt_gps_ship = 1.0 / sc.ship_gps.rate_hz, dt_gps_uav = 1.0 / sc.uav_gps.rate_hz;
  const double dt_cam = 1.0 / sc.camera.rate_hz;

  DeckState deck = deck_from_ship(ship.state(0.0), sc.p_S_pad_m);
  Vec3 p_uav = deck.p_W_pad_m + sc.p_start_from_pad_W_m;
  Vec3 v_uav = Vec3::Zero();
  double yaw = sc.start_yaw_rad;
  Euler att{0, 0, yaw};
  Vec4 cmd = Vec4::Zero();
  const double a_h_max = kGravity * std::tan(sc.uav.max_tilt_rad);

  double t = 0.0, t_next_ctrl = 0.0, t_next_ship = 0.0, t_next_uav = 0.0, t_next_cam = 0.0;
  double h_prev = height_above_deck(deck, p_uav);
  mission::State last_state = mission::State::Rendezvous;
  res.transitions.push_back({0.0, last_state, mission::Reason::Start});
  pad::CameraFrame frame;

  // An event is due at the first integration step whose time t reaches it within the stack's
  // delivery tolerance (stack::is_due: the rounding of the accumulated step times).
  while (t < sc.timeout_s) {
    // Sensors (sampled at their own rates; latency ignored here, the simulator models it).
    if (stack::is_due(t_next_ship, t)) {
      stack.add(ship_gps.sample(t, deck, common));
      t_next_ship += dt_gps_ship;
    }
    if (stack::is_due(t_next_uav, t)) {
      stack.add(uav_gps.sample(t, p_uav, v_uav, att, common));
      t_next_uav += dt_gps_uav;
    }
    if (stack::is_due(t_next_cam, t)) {
      if (camera.capture(t, sp.pad, deck, p_uav, rotation_from_euler(att), rng_cam, frame)) stack.add(frame);
      t_next_cam += dt_cam;
    }
    if (stack::is_due(t_next_ctrl, t)) {
      const stack::StackStep st = stack.step(t);
      cmd = st.command_W;
      if (st.mission.state != last_state) {
        last_state = st.mission.state;
        res.transitions.push_back({t, st.mission.state, st.mission.reason});
      }
      if (trace) trace->push_back(KinematicSample{st, p_uav, v_uav, deck});
      t_next_ctrl += dt_ctrl;
    }

    // Kinematic vehicle: first-order velocity response with acceleration limits.
    const double h = sc.integration_step_s;
    Vec3 a = (cmd.head<3>() - v_uav) / sc.uav.velocity_tau_s;
    const double ah = a.head<2>().norm();
    if (ah > a_h_max) a.head<2>() *= a_h_max / ah;
    a.z() = std::clamp(a.z(), -sc.uav.max_vertical_accel_mps2, sc.uav.max_vertical_accel_mps2);
    p_uav += h * v_uav + 0.5 * h * h * a;
    v_uav += h * a;
    yaw = wrap_pi(yaw + h * cmd[3]);
    att = tilt_for_acceleration(a, yaw);
    t += h;

    deck = deck_from_ship(ship.state(t), sc.p_S_pad_m);
    const double h_now = height_above_deck(deck, p_uav);
    const Vec3 r_D_now = deck.R_W_D.transpose() * (p_uav - deck.p_W_pad_m);
    const bool over_deck = std::abs(r_D_now.x()) <= sc.deck_half_size_m.x() &&
                           std::abs(r_D_now.y()) <= sc.deck_half_size_m.y();
    if (h_now <= 0.0 && h_prev > 0.0 && over_deck) {
      // Contact between the last two steps: interpolate the crossing.
      const double f = h_prev / (h_prev - h_now);
      const double t_c = t - h + f * h;
      const DeckState dc = deck_from_ship(ship.state(t_c), sc.p_S_pad_m);
      const Vec3 p_c = p_uav - (1.0 - f) * h * v_uav;
      const Vec3 r_D = dc.R_W_D.transpose() * (p_c - dc.p_W_pad_m);
      res.landed = true;
      res.in_landing_state = last_state == mission::State::Landing;
      res.t_touchdown_s = t_c;
      res.touchdown_D_m = r_D.head<2>();
      res.touchdown_error_m = r_D.head<2>().norm();
      res.vz_rel_mps = v_uav.z() - dc.v_W_pad_mps.z();
      break;
    }
    h_prev = h_now;
  }
  return res;
}

}  // namespace ffibvs::sim
