#pragma once
/// \file adaptive_gain.hpp
/// Adaptive vertical gain (paper Sec. "IBVS for under-actuated system", notes item 4).

#include <cmath>

namespace ffibvs::ibvs {

/// Sigmoid gain on the vertical command: ad_z = 1 / (1 + exp(k (c - c0))), dimensionless in
/// (0, 1). c_px [px] is the distance, in the virtual image, between the centroid of the
/// (fitted) features and the principal point; k_per_px [1/px] >= 0 the steepness; c0_px [px]
/// the offset at which ad_z = 1/2. The paper's ad_z = 1 - 1/(1 + exp(-k c)) is the case c0 = 0
/// (ad_z = 0.5 at c = 0, falling toward 0 as the features leave the centre, so the UAV descends
/// slowly while it is far off the pad). Evaluated without overflow for any k (c - c0):
/// exp() is only taken of a non-positive argument.
inline double adaptive_gain(double c_px, double k_per_px, double c0_px) {
  const double x = k_per_px * (c_px - c0_px);
  if (x > 0.0) {
    const double e = std::exp(-x);  // in (0, 1)
    return e / (1.0 + e);
  }
  return 1.0 / (1.0 + std::exp(x));
}

}  // namespace ffibvs::ibvs
