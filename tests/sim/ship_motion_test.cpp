#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <vector>

#include "core/error.hpp"
#include "sim/ship_motion.hpp"

using namespace ffibvs;
using namespace ffibvs::sim;

namespace {
// |DFT| of x sampled at dt, evaluated at frequency f [Hz], scaled to a sinusoid's amplitude.
double amplitude_at(const std::vector<double>& x, double dt, double f) {
  std::complex<double> s = 0;
  const std::complex<double> step = std::polar(1.0, -2.0 * kPi * f * dt);
  std::complex<double> w = 1;
  for (double v : x) {
    s += v * w;
    w *= step;
  }
  return 2.0 * std::abs(s) / static_cast<double>(x.size());
}
}  // namespace

TEST(TableShipMotion, SpectrumPeaksAtTable1PeriodsWithTable1Amplitudes) {
  TableMotionParams p = TableMotionParams::paper_table1();
  p.randomize_phases(42);
  const TableShipMotion ship(p);
  const double dt = 0.25, T = 4000.0;
  const int n = static_cast<int>(T / dt);
  std::array<std::vector<double>, kDofs> x;
  for (int i = 0; i < n; ++i) {
    std::array<double, kDofs> v{}, vd{};
    ship.dof(i * dt, v, vd);
    for (int d = 0; d < kDofs; ++d) x[static_cast<std::size_t>(d)].push_back(v[static_cast<std::size_t>(d)]);
  }
  const double df = 1.0 / T;
  for (int d = 0; d < kDofs; ++d) {
    const auto& xd = x[static_cast<std::size_t>(d)];
    // Amplitude spectrum on the DFT grid up to 1.2 Hz; its three largest local maxima.
    std::vector<double> a;
    for (double f = df; f < 1.2; f += df) a.push_back(amplitude_at(xd, dt, f));
    std::vector<std::pair<double, double>> peaks;  // (amplitude, frequency)
    for (std::size_t i = 1; i + 1 < a.size(); ++i)
      if (a[i] > a[i - 1] && a[i] >= a[i + 1]) peaks.emplace_back(a[i], df * static_cast<double>(i + 1));
    std::sort(peaks.rbegin(), peaks.rend());
    ASSERT_GE(peaks.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      const Sinusoid& s = p.dof[static_cast<std::size_t>(d)][static_cast<std::size_t>(k)];
      const double f0 = 1.0 / s.period_s;
      bool found = false;
      for (int j = 0; j < 3; ++j) found |= std::abs(peaks[static_cast<std::size_t>(j)].second - f0) <= 1.5 * df;
      EXPECT_TRUE(found) << "dof " << d << " component " << k << " period " << s.period_s;
      EXPECT_NEAR(amplitude_at(xd, dt, f0), s.amplitude, 0.02 * s.amplitude) << "dof " << d << " k " << k;
    }
  }
}

TEST(TableShipMotion, MovesAtSpeedOnHeadingAndVelocityIsTheDerivative) {
  TableMotionParams p = TableMotionParams::paper_table1();
  p.heading_rad = 0.7;
  p.randomize_phases(3);
  const TableShipMotion ship(p);
  // Mean velocity over many periods is U along the heading.
  const ShipState a = ship.state(0.0), b = ship.state(3000.0);
  const Vec3 mean_v = (b.p_W_m - a.p_W_m) / 3000.0;
  EXPECT_NEAR(mean_v.x(), 5.14 * std::cos(0.7), 2e-3);
  EXPECT_NEAR(mean_v.y(), 5.14 * std::sin(0.7), 2e-3);
  for (double t : {1.0, 17.3, 55.5}) {
    const double h = 1e-5;
    const ShipState s = ship.state(t);
    const Vec3 fd = (ship.state(t + h).p_W_m - ship.state(t - h).p_W_m) / (2 * h);
    EXPECT_LT((fd - s.v_W_mps).norm(), 1e-6);
    const double dyaw = (ship.state(t + h).attitude_rad.yaw - ship.state(t - h).attitude_rad.yaw) / (2 * h);
    EXPECT_NEAR(dyaw, s.euler_rates_radps.z(), 1e-6);
  }
}

// The DOF -> ShipState rule (docs/frames.md, "Ship motion") on a case worked by hand: heading
// 90 deg (the ship steams east), so "along" is east and "across" (starboard) is south.
TEST(ShipMeanPath, AssemblesTheStateFromTheDofsAsDocumented) {
  const ShipMeanPath path(5.0, kPi / 2, Vec3(10.0, 20.0, 30.0));
  const DofValues x{1.0, 2.0, 3.0, 0.1, 0.2, 0.3};     // surge, sway, heave, roll, pitch, yaw
  const DofValues xd{0.5, -0.25, 0.75, 0.01, 0.02, 0.03};
  const double t = 2.0;
  const ShipState s = path.state(t, x, xd);
  // p = p0 + (U t + surge) east + sway south + heave down = (10 - 2, 20 + 11, 30 + 3).
  EXPECT_LT((s.p_W_m - Vec3(8.0, 31.0, 33.0)).norm(), 1e-12);
  // v = (U + surge') east + sway' south + heave' down.
  EXPECT_LT((s.v_W_mps - Vec3(0.25, 5.5, 0.75)).norm(), 1e-12);
  EXPECT_EQ(s.attitude_rad.roll, 0.1);
  EXPECT_EQ(s.attitude_rad.pitch, 0.2);
  EXPECT_EQ(s.attitude_rad.yaw, kPi / 2 + 0.3);
  EXPECT_EQ(s.euler_rates_radps, Vec3(0.01, 0.02, 0.03));
  // pose() is state()'s position and attitude, bit for bit.
  Vec3 p;
  Euler a;
  path.pose(t, x, p, a);
  EXPECT_EQ(p, s.p_W_m);
  EXPECT_EQ(a.roll, s.attitude_rad.roll);
  EXPECT_EQ(a.pitch, s.attitude_rad.pitch);
  EXPECT_EQ(a.yaw, s.attitude_rad.yaw);
}

TEST(HarmonicSum, RateIsTheDerivativeAndTheValueAloneIsTheSame) {
  const std::array<Sinusoid, 3> s{Sinusoid{1.0, 12.0, 0.3}, Sinusoid{0.36, 8.75, 2.0}, Sinusoid{0.096, 3.75, -1.0}};
  const std::array<Harmonic, 3> h = harmonics(s, 1.7);
  EXPECT_EQ(h[1].amplitude, 1.7 * 0.36);
  EXPECT_EQ(h[1].omega_radps, 2.0 * kPi / 8.75);
  for (double t : {0.0, 3.3, 41.0}) {
    double rate = 0.0;
    const double x = harmonic_sum(h, t, rate);
    double expected = 0.0;
    for (const Sinusoid& c : s) expected += 1.7 * c.amplitude * std::sin(2.0 * kPi / c.period_s * t + c.phase_rad);
    EXPECT_NEAR(x, expected, 1e-14);
    EXPECT_EQ(harmonic_sum(h, t), x);  // bit for bit
    const double e = 1e-5;
    double r0 = 0.0;
    EXPECT_NEAR((harmonic_sum(h, t + e, r0) - harmonic_sum(h, t - e, r0)) / (2 * e), rate, 1e-8);
  }
}

TEST(TableShipMotion, PoseIsThePoseOfTheStateBitForBit) {
  for (const double heading : {0.0, 0.7, -2.5}) {
    TableMotionParams p = TableMotionParams::paper_table1();
    p.heading_rad = heading;
    p.p0_W_m = Vec3(120.0, -35.0, 0.5);
    p.randomize_phases(9);
    const TableShipMotion ship(p);
    const Vec3 lever(-20.0, 1.0, -3.0);
    for (double t : {0.0, 0.1, 17.3, 299.9}) {
      const ShipState s = ship.state(t);
      Vec3 pos;
      Euler att;
      ship.pose(t, pos, att);
      EXPECT_EQ(pos, s.p_W_m) << t;
      EXPECT_EQ(att.roll, s.attitude_rad.roll);
      EXPECT_EQ(att.pitch, s.attitude_rad.pitch);
      EXPECT_EQ(att.yaw, s.attitude_rad.yaw);
      const DeckState d = deck_from_ship(s, lever);
      Vec3 p_pad;
      Mat3 R_W_D;
      deck_pose_from_ship(pos, att, lever, p_pad, R_W_D);
      EXPECT_EQ(p_pad, d.p_W_pad_m);
      EXPECT_EQ(R_W_D, d.R_W_D);
    }
  }
}

TEST(DeckFromShip, PadVelocityIsTheDerivativeOfPadPositionWithLeverArm) {
  TableMotionParams p = TableMotionParams::paper_table1();
  p.randomize_phases(5);
  const TableShipMotion ship(p);
  const Vec3 lever(-20.0, 1.0, -3.0);
  for (double t : {0.5, 9.0, 31.0}) {
    const double h = 1e-5;
    const DeckState d = deck_from_ship(ship.state(t), lever);
    const Vec3 fd = (deck_from_ship(ship.state(t + h), lever).p_W_pad_m -
                     deck_from_ship(ship.state(t - h), lever).p_W_pad_m) / (2 * h);
    EXPECT_LT((fd - d.v_W_pad_mps).norm(), 1e-6) << t;
    // The lever arm matters: 20 m of pitch arm moves the pad vertically more than the heave alone.
    EXPECT_GT((d.v_W_pad_mps - ship.state(t).v_W_mps).norm(), 1e-3);
  }
}

TEST(BodyRates, MatchTheRotationDerivative) {
  const Euler e{0.3, -0.2, 1.1};
  const Vec3 r(0.05, -0.1, 0.2);
  const double h = 1e-6;
  const Euler ep{e.roll + h * r.x(), e.pitch + h * r.y(), e.yaw + h * r.z()};
  const Euler em{e.roll - h * r.x(), e.pitch - h * r.y(), e.yaw - h * r.z()};
  const Mat3 dR = (rotation_from_euler(ep) - rotation_from_euler(em)) / (2 * h);
  const Mat3 W = rotation_from_euler(e).transpose() * dR;  // skew(omega_S)
  const Vec3 omega(W(2, 1), W(0, 2), W(1, 0));
  EXPECT_LT((omega - body_rates_from_euler_rates(e, r)).norm(), 1e-8);
}

TEST(TableMotionParams, ValidateNamesTheKey) {
  TableMotionParams p = TableMotionParams::paper_table1();
  p.dof[kRoll][1].period_s = 0.0;
  try {
    p.validate("ship");
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "ship.roll[1].period_s");
  }
  p = TableMotionParams::paper_table1();
  p.speed_mps = -1;
  EXPECT_THROW(p.validate("ship"), InvalidParameter);
}
