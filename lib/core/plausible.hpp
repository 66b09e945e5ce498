#pragma once
/// \file plausible.hpp
/// Physical plausibility bounds of every input stream (docs/verbs.md, "Plausible inputs"): one
/// home for the largest magnitude a logged number may have before it is refused as input, by the
/// dataset reader, the ship-track reader and the importers. They are generous (a ship or a
/// multirotor anywhere on Earth, any realistic log); what they stop is a finite but absurd
/// number (a pad at n = 1e300 m) that would otherwise flow into commands of 1e294 m/s and scores
/// of null with exit code 0.

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace ffibvs::plausible {

inline constexpr double kTime_s = 1e7;        ///< |t| of a sample or a reception [s] (~116 days)
inline constexpr double kPosition_m = 2e7;    ///< |n|, |e| of a local position [m] (half the Earth's circumference)
inline constexpr double kDown_m = 1e5;        ///< |d| of a position [m]
inline constexpr double kSpeed_mps = 340.0;   ///< |velocity component| [m/s] (ships and multirotors are subsonic)
inline constexpr double kAngle_rad = 1e3;     ///< |angle| [rad] (an unwrapped yaw may count turns)
/// |deck roll| and |deck pitch| (ZYX) of an INS/MRU [rad]: a deck tilted beyond 90 degrees is no deck
inline constexpr double kTilt_rad = 1.5707963267948966;
inline constexpr double kRate_radps = 100.0;  ///< |angular rate| [rad/s] (16 turns a second)
inline constexpr double kPixel_px = 1e5;      ///< |image coordinate| [px]
inline constexpr double kLatency_s = 10.0;    ///< a reception delay or clock latency [s], in [0, this]
inline constexpr double kClockOffset_s = 1e9; ///< |offset| between two logs' clocks [s] (~31 years)

/// "" when |v| <= limit (v finite), else the reason, e.g. "1e+300 m is not plausible (|value| <= 2e+07 m)".
inline std::string why_not(double v, double limit, const char* unit) {
  if (std::isfinite(v) && std::abs(v) <= limit) return {};
  return check::fmt(v) + " " + unit + " is not plausible (|value| <= " + check::fmt(limit) + " " + unit + ")";
}

/// Throws InvalidParameter(key) unless 0 <= v <= kLatency_s.
inline void latency(const std::string& key, double v) { check::closed("", key, v, 0.0, kLatency_s); }

}  // namespace ffibvs::plausible
