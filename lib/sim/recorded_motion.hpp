#pragma once
/// \file recorded_motion.hpp
/// Ship motion model C: a recorded ship track (time, motion-centre position and velocity, attitude)
/// interpolated smoothly, so that a real ship trial can drive the simulator.
///
/// Interpolation (docs/ship-model.md, model C):
///  - position: cubic Hermite per axis from the recorded position and velocity at each sample
///    (C1; the velocity is the Hermite polynomial's derivative, so position and velocity agree);
///  - attitude: a natural cubic spline per Euler angle (C2), yaw unwrapped first; the Euler rates
///    are the spline's derivative.
/// Outside the track the end segments' polynomials are continued (the world only asks slightly
/// beyond the last sample, when CVODE steps past its stop time). Times are shifted so that the
/// first sample is at t = 0.
///
/// Nothing here reads files: io::read_ship_track_csv (lib/io/world_io.hpp) does.

#include <cstddef>
#include <string_view>
#include <vector>

#include "sim/ship_motion.hpp"

namespace ffibvs::sim {

/// One recorded sample of the ship's motion centre (origin of S), all in W.
struct ShipTrackSample {
  double t_s = 0.0;                 ///< Time [s] (any origin; strictly increasing along a track).
  Vec3 p_W_m = Vec3::Zero();        ///< Motion-centre position [m].
  Vec3 v_W_mps = Vec3::Zero();      ///< Motion-centre velocity over ground [m/s].
  Euler attitude_rad;               ///< Roll, pitch, yaw of S in W [rad] (yaw may wrap).
};

/// Model C: the interpolated track. Immutable after construction; state() is const and
/// allocation-free (a binary search and a few polynomial evaluations).
class RecordedShipMotion {
 public:
  /// Builds the interpolants. Throws InvalidParameter (key prefix + ".samples[i].<field>") for
  /// fewer than 4 samples, a non-finite value or non-increasing times.
  explicit RecordedShipMotion(std::vector<ShipTrackSample> samples,
                              std::string_view prefix = "world.ship_c");

  /// Ship state at t_s [s] (t = 0 is the first sample).
  ShipState state(double t_s) const;
  /// Duration covered by the track [s] (last sample's time minus the first's).
  double duration_s() const { return t_.back(); }
  /// Mean motion-centre position over the samples [m] (the world puts the sea below it).
  const Vec3& mean_p_W_m() const { return mean_p_; }
  std::size_t size() const { return t_.size(); }
  /// The samples as given (times not shifted, yaw not unwrapped).
  const std::vector<ShipTrackSample>& samples() const { return samples_; }

 private:
  std::size_t segment(double t) const;
  std::vector<ShipTrackSample> samples_;
  std::vector<double> t_;                    ///< Shifted times [s].
  std::vector<Vec3> p_, v_;                  ///< Positions [m], velocities [m/s].
  std::vector<Vec3> angles_;                 ///< Roll, pitch, unwrapped yaw [rad].
  std::vector<Vec3> m2_;                     ///< Spline second derivatives [rad/s^2].
  Vec3 mean_p_ = Vec3::Zero();
};

}  // namespace ffibvs::sim
