// core/geodesy.hpp against WGS-84 closed forms: known ECEF points, the radii of curvature, a
// point 1 deg north on the meridian checked on the meridian ellipse, and round trips through W.
#include <gtest/gtest.h>

#include <cmath>

#include "core/geodesy.hpp"

namespace ffibvs {
namespace {

constexpr double kDegRad = kPi / 180.0;
// WGS-84 written out here (not the header's constants), so a wrong constant there fails.
constexpr double kA = 6378137.0;
constexpr double kB = 6356752.314245179;  // a (1 - f), f = 1 / 298.257223563
constexpr double kE2 = 6.69437999014e-3;

// WGS-84 radii of curvature (independent of the ECEF route); at height h the arc length of a
// small angle is (radius + h) * angle.
double meridian_radius(double lat_deg) {
  const double s = std::sin(lat_deg * kDegRad);
  return kA * (1 - kE2) / std::pow(1 - kE2 * s * s, 1.5);
}
double normal_radius(double lat_deg) {
  const double s = std::sin(lat_deg * kDegRad);
  return kA / std::sqrt(1 - kE2 * s * s);
}

TEST(Geodesy, EcefOfTheAxes) {
  const Vec3 x = ecef_from_geodetic({0.0, 0.0, 0.0});
  EXPECT_NEAR(x.x(), kA, 1e-9);
  EXPECT_NEAR(x.y(), 0.0, 1e-9);
  EXPECT_NEAR(x.z(), 0.0, 1e-9);
  const Vec3 y = ecef_from_geodetic({0.0, 90.0, 100.0});
  EXPECT_NEAR(y.x(), 0.0, 1e-8);
  EXPECT_NEAR(y.y(), kA + 100.0, 1e-8);
  const Vec3 pole = ecef_from_geodetic({90.0, 0.0, -50.0});
  EXPECT_NEAR(pole.head<2>().norm(), 0.0, 1e-8);
  EXPECT_NEAR(pole.z(), kB - 50.0, 1e-6);
  const Vec3 south = ecef_from_geodetic({-90.0, 0.0, 0.0});
  EXPECT_NEAR(south.z(), -kB, 1e-6);
}

TEST(LocalTangentPlane, MatchesRadiiOfCurvature) {
  const Geodetic o{48.1173, 11.5166667, 545.4};
  const LocalTangentPlane ltp(o);
  EXPECT_NEAR(ltp.ned_m(o).norm(), 0.0, 1e-9);
  const double d = 1e-3;  // deg: ~111 m north, ~74 m east
  const Vec3 n = ltp.ned_m({o.lat_deg + d, o.lon_deg, o.alt_m});
  EXPECT_NEAR(n.x(), (meridian_radius(o.lat_deg + d / 2) + o.alt_m) * d * kDegRad, 2e-3);
  EXPECT_NEAR(n.y(), 0.0, 1e-9);
  EXPECT_NEAR(n.z(), n.x() * n.x() / (2 * 6371000.0), 2e-4);  // the plane leaves the curved surface
  const Vec3 e = ltp.ned_m({o.lat_deg, o.lon_deg + d, o.alt_m});
  EXPECT_NEAR(e.y(), (normal_radius(o.lat_deg) + o.alt_m) * std::cos(o.lat_deg * kDegRad) * d * kDegRad, 2e-3);
  const Vec3 u = ltp.ned_m({o.lat_deg, o.lon_deg, o.alt_m + 10.0});
  EXPECT_NEAR(u.z(), -10.0, 1e-9);
}

// From (0, 0, 0) the point 1 deg north on the meridian: in W its north and down are the
// meridian ellipse's coordinates (z, a - x); the point must lie on x^2/a^2 + z^2/b^2 = 1 with
// its normal (x / a^2, z / b^2) at 1 deg (the geodetic latitude), and the chord must be shorter
// than the meridian arc of 1 deg, 110574.389 m (the published WGS-84 value), by arc^3 / (24 M^2)
// ~ 1.40 m (M: the meridian radius at 0.5 deg).
TEST(LocalTangentPlane, OneDegreeNorthOnTheMeridian) {
  const LocalTangentPlane ltp({0.0, 0.0, 0.0});
  const Vec3 p = ltp.ned_m({1.0, 0.0, 0.0});
  EXPECT_NEAR(p.y(), 0.0, 1e-9);
  const double x = kA - p.z(), z = p.x();
  EXPECT_NEAR(x * x / (kA * kA) + z * z / (kB * kB), 1.0, 1e-14);
  EXPECT_NEAR(std::atan2(z / (kB * kB), x / (kA * kA)), 1.0 * kDegRad, 1e-13);
  const double arc = 110574.389, M = meridian_radius(0.5);
  EXPECT_NEAR(p.norm(), arc - arc * arc * arc / (24 * M * M), 0.01);
  EXPECT_NEAR(p.x(), 110568.775, 1e-3);  // north
  EXPECT_NEAR(p.z(), 964.920, 1e-3);     // down: the plane leaves the surface
}

// W -> geodetic -> W and geodetic -> W -> geodetic, near the surface and up to 20 km, at the
// equator, mid latitudes, across the antimeridian and 11 m from the pole.
TEST(LocalTangentPlane, RoundTrip) {
  const Geodetic origins[] = {{0.0, 0.0, 0.0}, {48.1173, 11.5166667, 545.4}, {-33.9, 179.99, -20.0}, {89.9999, -45.0, 10.0}};
  const Vec3 offsets_W_m[] = {{0.0, 0.0, 0.0}, {1234.5, -678.9, -30.0}, {-40000.0, 25000.0, -20000.0}, {5.0, 5.0, 300.0}};
  for (const Geodetic& o : origins) {
    const LocalTangentPlane ltp(o);
    const Geodetic back = ltp.geodetic(Vec3::Zero());
    EXPECT_NEAR(back.lat_deg, o.lat_deg, 1e-11);
    EXPECT_NEAR(back.alt_m, o.alt_m, 1e-6);
    for (const Vec3& q : offsets_W_m) {
      const Geodetic g = ltp.geodetic(q);
      EXPECT_NEAR((ltp.ned_m(g) - q).norm(), 0.0, 1e-6) << o.lat_deg << " " << q.transpose();
      const Geodetic h = geodetic_from_ecef(ecef_from_geodetic(g));
      EXPECT_NEAR(h.lat_deg, g.lat_deg, 1e-11);
      EXPECT_NEAR(std::remainder(h.lon_deg - g.lon_deg, 360.0), 0.0, 1e-9);
      EXPECT_NEAR(h.alt_m, g.alt_m, 1e-6);
    }
  }
  // Across the antimeridian: 2 km east of 179.99 E is west longitude.
  const LocalTangentPlane ltp({-33.9, 179.99, 0.0});
  EXPECT_LT(ltp.geodetic({0.0, 2000.0, 0.0}).lon_deg, -179.9);
}

}  // namespace
}  // namespace ffibvs
