#pragma once
/// \file scenes.hpp
/// Views of the pad for measuring the vision front end: random views at a given height (for
/// detection-rate curves) and a continuous landing approach (for the fast path, which needs the
/// frame-to-frame motion of a real descent). Pure functions of their arguments and seed.

#include <random>
#include <vector>

#include "vision/scene.hpp"

namespace ffibvs::vision {

/// How random views scatter around "camera h above the pad, looking down".
struct ViewScatter {
  double offset_frac = 0.25;          ///< Horizontal camera offset from the pad centre, uniform in a disc of this fraction of h [-].
  double tilt_sigma_rad = 0.06;       ///< UAV roll and pitch, each N(0, sigma) [rad].
  double deck_roll_max_rad = 0.192;   ///< Deck roll uniform in +-this [rad] (Table 1 first roll harmonic, 11 deg).
  double deck_pitch_max_rad = 0.054;  ///< Deck pitch uniform in +-this [rad] (3.1 deg).
  void validate(std::string_view prefix) const;
};

/// A random view with the camera h [m] above the pad centre (along world down): the UAV (camera
/// mounted looking down, R_body_cam_down) at a random heading, tilted and offset per `s`, the
/// deck at a random roll and pitch.
ViewPose random_view(double h_m, const ViewScatter& s, std::mt19937_64& rng);

/// A landing approach: the camera descends over the moving pad from start to end height at
/// min(max_descent, h / time_constant) m/s, wandering around the pad centre, with UAV attitude
/// oscillations and the deck rolling, pitching and heaving (Table 1's first harmonics, random
/// phases); the camera follows the heave up to a 5 % residual of its height.
struct LandingSequenceParams {
  double start_height_m = 16.0;       ///< First camera height above the pad [m].
  double end_height_m = 0.4;          ///< Last camera height [m].
  double rate_hz = 10.0;              ///< Frame rate [Hz].
  double max_descent_mps = 1.0;       ///< Descent speed limit [m/s].
  double time_constant_s = 4.0;       ///< Below max_descent * tau, h decays with this time constant [s].
  double wander_frac = 0.15;          ///< Horizontal wander amplitude, fraction of h [-].
  double tilt_amplitude_rad = 0.06;   ///< UAV roll/pitch oscillation amplitude [rad].
  double ship_speed_mps = 5.14;       ///< Ship speed along north [m/s] (the camera keeps up).
  void validate(std::string_view prefix) const;
};

/// One frame of a landing sequence.
struct SequenceFrame {
  double t_s = 0.0;
  ViewPose view;
};

/// The frames of a landing approach, from start to end height.
std::vector<SequenceFrame> landing_sequence(const LandingSequenceParams& p, std::uint64_t seed);

}  // namespace ffibvs::vision
