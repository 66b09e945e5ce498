#pragma once
/// \file dead_reckoning.hpp
/// The UAV's position in W by integrating its navigation velocity: smooth (its error is the
/// integral of the velocity's white error, a random walk of a few cm over a minute at 0.05 m/s),
/// where the GPS position wanders by metres. It starts at the first navigation sample's position;
/// after that positions only integrate velocities. The estimator (relative_track_filter.hpp)
/// carries its error as a state and ties it to the GPS.
///
/// Integration: the velocity is linear between samples (trapezoid), constant after the last one.
/// position_at(t) answers for any t back to the oldest sample kept (a ring of kCapacity samples,
/// 6.4 s at 10 Hz) and forward of the last. Fixed-size, no heap allocation.

#include <array>
#include <cmath>
#include <limits>

#include "core/frames.hpp"

namespace ffibvs::estimation {

/// Integrates UAV velocity samples into a smooth position (see the file comment).
class UavDeadReckoner {
 public:
  static constexpr int kCapacity = 64;

  /// Adds a navigation sample (time [s], position [m] (used by the first sample only), velocity
  /// [m/s], all in W). Samples must come in increasing time; others and non-finite ones are ignored.
  void add(double t_s, const Vec3& p_W_m, const Vec3& v_W_mps) {
    if (!std::isfinite(t_s) || !v_W_mps.allFinite()) return;
    if (n_ == 0) {
      if (!p_W_m.allFinite()) return;
      push(t_s, p_W_m, v_W_mps);
      return;
    }
    const Sample& last = at(0);
    if (!(t_s > last.t_s)) return;
    const Vec3 p = last.p_W_m + 0.5 * (t_s - last.t_s) * (last.v_W_mps + v_W_mps);
    push(t_s, p, v_W_mps);
  }

  bool started() const { return n_ > 0; }
  /// Time of the first sample [s] (NaN before).
  double start_time() const { return n_ ? t_start_ : std::numeric_limits<double>::quiet_NaN(); }
  /// Time of the newest sample [s] (NaN before).
  double last_time() const { return n_ ? at(0).t_s : std::numeric_limits<double>::quiet_NaN(); }
  /// Velocity of the newest sample [m/s].
  Vec3 last_velocity() const { return n_ ? at(0).v_W_mps : Vec3::Zero(); }

  /// Dead-reckoned position at t_s [m]: NaN before the oldest kept sample or before any sample.
  Vec3 position_at(double t_s) const {
    if (n_ == 0 || !std::isfinite(t_s)) return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    const Sample& last = at(0);
    if (t_s >= last.t_s) return last.p_W_m + (t_s - last.t_s) * last.v_W_mps;
    for (int i = 1; i < n_; ++i) {
      const Sample& a = at(i);  // older
      if (t_s >= a.t_s) {
        const Sample& b = at(i - 1);
        const double T = b.t_s - a.t_s, s = t_s - a.t_s;
        // Trapezoid of the linear velocity from a to t: v(s) = va + (vb - va) s / T.
        return a.p_W_m + s * a.v_W_mps + (0.5 * s * s / T) * (b.v_W_mps - a.v_W_mps);
      }
    }
    return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  }

 private:
  struct Sample {
    double t_s = 0.0;
    Vec3 p_W_m = Vec3::Zero();
    Vec3 v_W_mps = Vec3::Zero();
  };
  void push(double t_s, const Vec3& p, const Vec3& v) {
    if (n_ == 0) t_start_ = t_s;
    head_ = (head_ + 1) % kCapacity;
    ring_[static_cast<std::size_t>(head_)] = Sample{t_s, p, v};
    if (n_ < kCapacity) ++n_;
  }
  const Sample& at(int back) const {
    int i = head_ - back;
    if (i < 0) i += kCapacity;
    return ring_[static_cast<std::size_t>(i)];
  }

  std::array<Sample, kCapacity> ring_{};
  int head_ = -1 + kCapacity;  // so the first push lands at 0
  int n_ = 0;
  double t_start_ = 0.0;
};

}  // namespace ffibvs::estimation
