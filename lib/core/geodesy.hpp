#pragma once
/// \file geodesy.hpp
/// Geodetic positions and the local tangent plane W (docs/frames.md: W is local NED at a fixed
/// reference point; docs/import.md: how the importers choose that point).
///
/// Datum: WGS-84 (semi-major axis a = 6378137 m, flattening f = 1/298.257223563). Latitude and
/// longitude in degrees (north and east positive), heights in metres above the ellipsoid
/// (ellipsoidal heights; an MSL altitude used as one shifts W vertically by the geoid
/// undulation, see docs/import.md). ECEF positions in metres. No flat-earth approximation: a
/// position in W is the exact ECEF difference to the origin rotated into the origin's
/// north-east-down axes, so W's z leaves the curved surface (about d^2 / (2 R) at distance d).
/// Pure functions, no state but the plane's origin.

#include <cmath>

#include "core/frames.hpp"

namespace ffibvs {

/// WGS-84 semi-major axis [m].
inline constexpr double kWgs84A_m = 6378137.0;
/// WGS-84 flattening [-].
inline constexpr double kWgs84F = 1.0 / 298.257223563;
/// WGS-84 first eccentricity squared e^2 = f (2 - f) [-].
inline constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);

/// A WGS-84 geodetic position.
struct Geodetic {
  double lat_deg = 0.0;  ///< Latitude [deg], north positive.
  double lon_deg = 0.0;  ///< Longitude [deg], east positive.
  double alt_m = 0.0;    ///< Height [m] (ellipsoidal; see docs/import.md for MSL inputs).
};

namespace geodesy_detail {
inline constexpr double kDeg = kPi / 180.0;
}  // namespace geodesy_detail

/// Earth-centred, earth-fixed position of g [m] (WGS-84).
inline Vec3 ecef_from_geodetic(const Geodetic& g) {
  using geodesy_detail::kDeg;
  const double phi = g.lat_deg * kDeg, lam = g.lon_deg * kDeg;
  const double s = std::sin(phi), c = std::cos(phi);
  const double N = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * s * s);
  return Vec3((N + g.alt_m) * c * std::cos(lam), (N + g.alt_m) * c * std::sin(lam),
              (N * (1.0 - kWgs84E2) + g.alt_m) * s);
}

/// The geodetic position of an ECEF point p_E_m [m] (WGS-84), the inverse of
/// ecef_from_geodetic: longitude atan2(y, x) in (-180, 180] deg; latitude by the fixed-point
/// iteration phi <- atan2(z + e^2 N(phi) sin(phi), p), p = |(x, y)|, 10 iterations (each gains a
/// factor ~e^2 = 0.0067 near the surface: round-off after 6), height p cos(phi) + z sin(phi) -
/// a sqrt(1 - e^2 sin^2(phi)) (well conditioned at the poles too). For points farther than
/// ~100 km from the Earth's centre (the iteration's contraction needs it).
inline Geodetic geodetic_from_ecef(const Vec3& p_E_m) {
  using geodesy_detail::kDeg;
  const double p = std::hypot(p_E_m.x(), p_E_m.y()), z = p_E_m.z();
  double phi = std::atan2(z, p * (1.0 - kWgs84E2));
  for (int i = 0; i < 10; ++i) {
    const double s = std::sin(phi);
    const double N = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * s * s);
    phi = std::atan2(z + kWgs84E2 * N * s, p);
  }
  const double s = std::sin(phi), c = std::cos(phi);
  Geodetic g;
  g.lat_deg = phi / kDeg;
  g.lon_deg = std::atan2(p_E_m.y(), p_E_m.x()) / kDeg;
  g.alt_m = p * c + z * s - kWgs84A_m * std::sqrt(1.0 - kWgs84E2 * s * s);
  return g;
}

/// The local tangent plane W: NED axes at `origin`, positions by the exact ECEF difference
/// rotated into the origin's north-east-down axes.
class LocalTangentPlane {
 public:
  explicit LocalTangentPlane(const Geodetic& origin) : origin_(origin), ecef0_(ecef_from_geodetic(origin)) {
    using geodesy_detail::kDeg;
    const double phi = origin.lat_deg * kDeg, lam = origin.lon_deg * kDeg;
    const double sp = std::sin(phi), cp = std::cos(phi), sl = std::sin(lam), cl = std::cos(lam);
    R_ned_ecef_ << -sp * cl, -sp * sl, cp,  //
        -sl, cl, 0.0,                       //
        -cp * cl, -cp * sl, -sp;
  }
  /// Position of g in W [m].
  Vec3 ned_m(const Geodetic& g) const { return R_ned_ecef_ * (ecef_from_geodetic(g) - ecef0_); }
  /// The geodetic position of p_W_m [m] (the inverse of ned_m, through geodetic_from_ecef).
  Geodetic geodetic(const Vec3& p_W_m) const {
    return geodetic_from_ecef(ecef0_ + R_ned_ecef_.transpose() * p_W_m);
  }
  /// The plane's origin (W's (0, 0, 0)).
  const Geodetic& origin() const { return origin_; }

 private:
  Geodetic origin_;
  Vec3 ecef0_;       ///< ECEF position of the origin [m].
  Mat3 R_ned_ecef_;  ///< ECEF axes -> the origin's NED axes.
};

}  // namespace ffibvs
