#pragma once
/// \file measurements.hpp
/// The timestamped measurements the landing stack consumes. The simulator generates them,
/// replay reads them from logs; the stack never asks where they came from.

#include <limits>

#include "core/frames.hpp"
#include "pad/pad.hpp"

namespace ffibvs::stack {

/// The ship's GPS/INS, mounted at the pad centre: pad position, velocity and heading, and, from an
/// INS/MRU that gives them, the deck's roll and pitch.
struct ShipNavSample {
  double t_s = 0.0;                 ///< Measurement time [s].
  Vec3 p_W_m = Vec3::Zero();        ///< Pad position in W (NED) [m].
  Vec3 v_W_mps = Vec3::Zero();      ///< Pad velocity in W [m/s].
  double heading_rad = 0.0;         ///< Ship yaw [rad].
  /// Deck roll and pitch (D in W, ZYX) [rad]; NaN when the receiver gives none (optional: a NaN
  /// here does not reject the sample).
  double roll_rad = std::numeric_limits<double>::quiet_NaN();
  double pitch_rad = std::numeric_limits<double>::quiet_NaN();
};

/// The UAV's own navigation solution (GPS/INS).
struct UavNavSample {
  double t_s = 0.0;                 ///< Measurement time [s].
  Vec3 p_W_m = Vec3::Zero();        ///< UAV position in W [m].
  Vec3 v_W_mps = Vec3::Zero();      ///< UAV velocity in W [m/s].
  Euler attitude_rad;               ///< Roll, pitch, yaw of B in W [rad].
};

/// One camera frame's tag detections (see pad::CameraFrame).
using CameraFrame = pad::CameraFrame;

}  // namespace ffibvs::stack
