#include "vision/scenes.hpp"

#include <cmath>

namespace ffibvs::vision {

void ViewScatter::validate(std::string_view prefix) const {
  check::closed(prefix, "offset_frac", offset_frac, 0.0, 2.0);
  check::closed(prefix, "tilt_sigma_rad", tilt_sigma_rad, 0.0, 0.5);
  check::closed(prefix, "deck_roll_max_rad", deck_roll_max_rad, 0.0, 0.6);
  check::closed(prefix, "deck_pitch_max_rad", deck_pitch_max_rad, 0.0, 0.6);
}

ViewPose random_view(double h, const ViewScatter& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  ViewPose v;
  v.p_W_pad_m = Vec3::Zero();
  v.R_W_D = rotation_from_euler({s.deck_roll_max_rad * (2 * U(rng) - 1),
                                 s.deck_pitch_max_rad * (2 * U(rng) - 1), 2 * kPi * U(rng)});
  const double r = s.offset_frac * h * std::sqrt(U(rng)), a = 2 * kPi * U(rng);
  v.p_W_cam_m = Vec3(r * std::cos(a), r * std::sin(a), -h);
  const Euler uav{s.tilt_sigma_rad * N(rng), s.tilt_sigma_rad * N(rng), 2 * kPi * U(rng)};
  v.R_W_C = rotation_from_euler(uav) * R_body_cam_down();
  return v;
}

void LandingSequenceParams::validate(std::string_view prefix) const {
  check::positive(prefix, "end_height_m", end_height_m);
  check::open(prefix, "start_height_m", start_height_m, end_height_m, 1000.0);
  check::open(prefix, "rate_hz", rate_hz, 0.0, 1000.0);
  check::positive(prefix, "max_descent_mps", max_descent_mps);
  check::positive(prefix, "time_constant_s", time_constant_s);
  check::closed(prefix, "wander_frac", wander_frac, 0.0, 1.0);
  check::closed(prefix, "tilt_amplitude_rad", tilt_amplitude_rad, 0.0, 0.5);
  check::finite(prefix, "ship_speed_mps", ship_speed_mps);
}

std::vector<SequenceFrame> landing_sequence(const LandingSequenceParams& p, std::uint64_t seed) {
  p.validate("sequence");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 2 * kPi);
  const double ph_roll = U(rng), ph_pitch = U(rng), ph_heave = U(rng), ph_yaw = U(rng);
  const double ph_x = U(rng), ph_y = U(rng), ph_ur = U(rng), ph_up = U(rng);
  const double heading0 = U(rng);
  auto sine = [](double amp, double period, double ph, double t) { return amp * std::sin(2 * kPi * t / period + ph); };
  std::vector<SequenceFrame> out;
  const double dt = 1.0 / p.rate_hz;
  double h = p.start_height_m;
  for (int k = 0; h > p.end_height_m; ++k) {
    const double t = k * dt;
    SequenceFrame f;
    f.t_s = t;
    // Deck: Table 1 first harmonics of roll, pitch, heave, yaw.
    const double heave = sine(1.0, 11.3, ph_heave, t);
    f.view.p_W_pad_m = Vec3(p.ship_speed_mps * t, 0.0, heave);
    f.view.R_W_D = rotation_from_euler({deg2rad(sine(11.0, 7.5, ph_roll, t)), deg2rad(sine(3.1, 6.3, ph_pitch, t)),
                                        deg2rad(sine(2.14, 12.5, ph_yaw, t))});
    // Camera: about h above the pad (tracking the heave with a 5 % residual), wandering around
    // it, attitude oscillating.
    const double w = p.wander_frac * h;
    f.view.p_W_cam_m = Vec3(p.ship_speed_mps * t + sine(w, 9.0, ph_x, t), sine(w, 7.0, ph_y, t),
                            heave - h * (1.0 + sine(0.05, 11.3, ph_heave + 1.0, t)));
    const Euler uav{sine(p.tilt_amplitude_rad, 2.3, ph_ur, t), sine(p.tilt_amplitude_rad, 3.1, ph_up, t),
                    heading0 + 0.02 * t};
    f.view.R_W_C = rotation_from_euler(uav) * R_body_cam_down();
    out.push_back(f);
    h -= dt * std::min(p.max_descent_mps, h / p.time_constant_s);
  }
  return out;
}

}  // namespace ffibvs::vision
