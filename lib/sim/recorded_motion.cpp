#include "sim/recorded_motion.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace ffibvs::sim {

RecordedShipMotion::RecordedShipMotion(std::vector<ShipTrackSample> samples, std::string_view prefix)
    : samples_(std::move(samples)) {
  const std::size_t n = samples_.size();
  if (n < 4)
    throw InvalidParameter(check::join_key(prefix, "samples"), std::to_string(n) + " samples", ">= 4 samples");
  for (std::size_t i = 0; i < n; ++i) {
    const ShipTrackSample& s = samples_[i];
    const std::string key = check::join_key(prefix, "samples[" + std::to_string(i) + "]");
    check::finite(key, "t_s", s.t_s);
    check::finite(key, "p_W_m", s.p_W_m.norm());
    check::finite(key, "v_W_mps", s.v_W_mps.norm());
    check::finite(key, "attitude_rad", std::abs(s.attitude_rad.roll) + std::abs(s.attitude_rad.pitch) +
                                           std::abs(s.attitude_rad.yaw));
    if (i > 0 && !(s.t_s > samples_[i - 1].t_s))
      throw InvalidParameter(check::join_key(key, "t_s"), check::fmt(s.t_s),
                             "> the previous sample's t_s (" + check::fmt(samples_[i - 1].t_s) + ")");
  }
  t_.resize(n);
  p_.resize(n);
  v_.resize(n);
  angles_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ShipTrackSample& s = samples_[i];
    t_[i] = s.t_s - samples_[0].t_s;
    p_[i] = s.p_W_m;
    v_[i] = s.v_W_mps;
    double yaw = s.attitude_rad.yaw;
    if (i > 0) yaw = angles_[i - 1].z() + wrap_pi(yaw - angles_[i - 1].z());  // unwrap
    angles_[i] = Vec3(s.attitude_rad.roll, s.attitude_rad.pitch, yaw);
    mean_p_ += s.p_W_m / static_cast<double>(n);
  }
  // Natural cubic spline (M_0 = M_{n-1} = 0) for each angle: tridiagonal system, Thomas algorithm.
  //   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (d_i - d_{i-1}),
  //   d_i = (y_{i+1} - y_i) / h_i.
  m2_.assign(n, Vec3::Zero());
  std::vector<double> c(n, 0.0);
  std::vector<Vec3> r(n, Vec3::Zero());
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
    const Vec3 rhs = 6.0 * ((angles_[i + 1] - angles_[i]) / h1 - (angles_[i] - angles_[i - 1]) / h0);
    const double a = i > 1 ? h0 : 0.0;  // M_0 = 0 drops the sub-diagonal term of the first row
    const double b = 2.0 * (h0 + h1) - a * c[i - 1];
    c[i] = h1 / b;
    r[i] = (rhs - a * r[i - 1]) / b;
  }
  m2_[n - 2] = r[n - 2];
  for (std::size_t i = n - 3; i >= 1; --i) m2_[i] = r[i] - c[i] * m2_[i + 1];
}

std::size_t RecordedShipMotion::segment(double t) const {
  // Index i of the segment [t_i, t_{i+1}] holding t, clamped to the first / last segment.
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const std::ptrdiff_t i = (it - t_.begin()) - 1;
  return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i, 0, static_cast<std::ptrdiff_t>(t_.size()) - 2));
}

ShipState RecordedShipMotion::state(double t) const {
  const std::size_t i = segment(t);
  const double h = t_[i + 1] - t_[i];
  const double s = (t - t_[i]) / h, s2 = s * s, s3 = s2 * s;
  ShipState st;
  // Cubic Hermite (position, velocity).
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
  st.p_W_m = h00 * p_[i] + h10 * h * v_[i] + h01 * p_[i + 1] + h11 * h * v_[i + 1];
  st.v_W_mps = (d00 * p_[i] + d01 * p_[i + 1]) / h + d10 * v_[i] + d11 * v_[i + 1];
  // Natural cubic spline (angles).
  const double A = 1.0 - s, B = s;
  const Vec3 y = A * angles_[i] + B * angles_[i + 1] +
                 ((A * A * A - A) * m2_[i] + (B * B * B - B) * m2_[i + 1]) * (h * h / 6.0);
  const Vec3 dy = (angles_[i + 1] - angles_[i]) / h - (3 * A * A - 1) / 6.0 * h * m2_[i] +
                  (3 * B * B - 1) / 6.0 * h * m2_[i + 1];
  st.attitude_rad = Euler{y.x(), y.y(), y.z()};
  st.euler_rates_radps = dy;
  return st;
}

}  // namespace ffibvs::sim
