#pragma once
/// \file measurements.hpp
/// Time-stamped measurements of the landing pad's horizontal motion in the world frame W
/// (local NED: index 0 = north, 1 = east), as fed to the ship estimator.
///  - PositionVelocityMeasurement: the ship's GPS/INS (on the deck, at the pad): pad position
///    and velocity over ground.
///  - PositionMeasurement: the camera: the pad position in W, already computed by the caller
///    from the UAV's navigation solution and the camera's pad-relative position (its noise
///    therefore includes the UAV's navigation error).
/// MeasurementTraits<> tells SourceFilter which derivatives a measurement type observes.

#include <cmath>

#include "core/frames.hpp"

namespace ffibvs::estimation {

/// GPS/INS measurement of the pad: position and velocity, north/east in W.
struct PositionVelocityMeasurement {
  double t_s = 0.0;                ///< time of validity [s] (the estimator's time base)
  Vec2 p_NE_m = Vec2::Zero();      ///< pad position in W (north, east) [m]
  Vec2 v_NE_mps = Vec2::Zero();    ///< pad velocity over ground in W (north, east) [m/s]
};

/// Camera measurement of the pad position, north/east in W.
struct PositionMeasurement {
  double t_s = 0.0;                ///< time of validity (image exposure) [s]
  Vec2 p_NE_m = Vec2::Zero();      ///< pad position in W (north, east) [m]
};

/// What a measurement type observes, per axis: derivatives 0 .. kDerivatives-1 of the pad
/// position (value(m, axis, k) is the k-th derivative on `axis`, in m/s^k).
template <class Measurement>
struct MeasurementTraits;

template <>
struct MeasurementTraits<PositionVelocityMeasurement> {
  static constexpr int kDerivatives = 2;  ///< position and velocity
  static double value(const PositionVelocityMeasurement& m, int axis, int k) {
    return k == 0 ? m.p_NE_m[axis] : m.v_NE_mps[axis];
  }
  static bool finite(const PositionVelocityMeasurement& m) {
    return std::isfinite(m.t_s) && m.p_NE_m.allFinite() && m.v_NE_mps.allFinite();
  }
};

template <>
struct MeasurementTraits<PositionMeasurement> {
  static constexpr int kDerivatives = 1;  ///< position only
  static double value(const PositionMeasurement& m, int axis, int /*k*/) { return m.p_NE_m[axis]; }
  static bool finite(const PositionMeasurement& m) {
    return std::isfinite(m.t_s) && m.p_NE_m.allFinite();
  }
};

}  // namespace ffibvs::estimation
