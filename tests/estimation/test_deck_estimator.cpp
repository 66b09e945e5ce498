// DeckEstimator against a synthetic world whose truth is known: a pad moving as the paper's stern
// pad does (5.14 m/s, Table-1-like sway and heave + pitch lever arm, roll and pitch), two GPS
// receivers with the slow Gauss-Markov errors of the sim (95 % common), a UAV hovering above it,
// a camera fix of the pad relative to the UAV with 50 ms latency, an INS attitude. Checks: NEES
// of the pad's horizontal and vertical position and velocity by Monte Carlo, the relative position
// the camera pins, the camera-only pad velocity (ship GPS lost), the attitude, the forecast, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "estimation/deck/deck_estimator.hpp"

namespace ffibvs::estimation {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

struct Truth {
  Vec3 p_pad, v_pad, p_uav, v_uav;
  double roll = 0.0, pitch = 0.0;
};

/// A deterministic pad/UAV trajectory (phases from the seed) and the sensors of the sim.
class SyntheticWorld {
 public:
  explicit SyntheticWorld(std::uint64_t seed, double gps_sigma_ne = 4.93, double gps_sigma_d = 9.38)
      : rng_(seed), sig_ne_(gps_sigma_ne), sig_d_(gps_sigma_d) {
    std::uniform_real_distribution<double> u(0.0, kTwoPi);
    for (double& p : ph_) p = u(rng_);
    for (int a = 0; a < 3; ++a) {
      const double s = a < 2 ? sig_ne_ : sig_d_;
      c_[a] = s * n_(rng_);
      os_[a] = s * n_(rng_);
      ou_[a] = s * n_(rng_);
    }
  }

  Truth truth(double t) const {
    Truth x;
    const double w[6] = {kTwoPi / 7.5, kTwoPi / 3.75, kTwoPi / 11.3, kTwoPi / 6.25, kTwoPi / 6.3, kTwoPi / 2.28};
    const double roll = deg2rad(11.0) * std::sin(w[0] * t + ph_[0]) + deg2rad(3.97) * std::sin(w[1] * t + ph_[1]);
    const double droll = deg2rad(11.0) * w[0] * std::cos(w[0] * t + ph_[0]) + deg2rad(3.97) * w[1] * std::cos(w[1] * t + ph_[1]);
    const double pitch = deg2rad(3.1) * std::sin(w[4] * t + ph_[4]) + deg2rad(0.5) * std::sin(w[5] * t + ph_[5]);
    const double dpitch = deg2rad(3.1) * w[4] * std::cos(w[4] * t + ph_[4]) + deg2rad(0.5) * w[5] * std::cos(w[5] * t + ph_[5]);
    const double heave = std::sin(w[2] * t + ph_[2]) + 0.33 * std::sin(w[3] * t + ph_[3]);
    const double dheave = w[2] * std::cos(w[2] * t + ph_[2]) + 0.33 * w[3] * std::cos(w[3] * t + ph_[3]);
    // Stern pad 20 m aft, 3 m up: down = heave + 20 sin(pitch) - 3 cos(pitch) cos(roll); east = 3 sin(roll).
    x.p_pad = Vec3(5.14 * t + 0.5 * std::sin(0.52 * t + ph_[3]), 3.0 * std::sin(roll),
                   heave + 20.0 * std::sin(pitch) - 3.0 * std::cos(pitch) * std::cos(roll));
    x.v_pad = Vec3(5.14 + 0.26 * std::cos(0.52 * t + ph_[3]), 3.0 * std::cos(roll) * droll,
                   dheave + 20.0 * std::cos(pitch) * dpitch + 3.0 * (std::sin(pitch) * dpitch * std::cos(roll) +
                                                                     std::cos(pitch) * std::sin(roll) * droll));
    // UAV: 4 m above the mean deck, 1 m behind, swaying slowly.
    x.p_uav = Vec3(5.14 * t - 1.0 + 0.3 * std::sin(0.3 * t), 0.4 * std::sin(0.2 * t), -7.0 + 0.5 * std::sin(0.25 * t));
    x.v_uav = Vec3(5.14 + 0.09 * std::cos(0.3 * t), 0.08 * std::cos(0.2 * t), 0.125 * std::cos(0.25 * t));
    x.roll = roll;
    x.pitch = pitch;
    return x;
  }

  /// Advances the receivers' errors by dt (the filter's model exactly: GM pair, common fraction f).
  void advance_gps(double dt, double f = 0.95) {
    const double phi = std::exp(-dt / 1100.0);
    for (int a = 0; a < 3; ++a) {
      const double s = (a < 2 ? sig_ne_ : sig_d_) * std::sqrt(1.0 - phi * phi);
      c_[a] = phi * c_[a] + s * n_(rng_);
      os_[a] = phi * os_[a] + s * n_(rng_);
      ou_[a] = phi * ou_[a] + s * n_(rng_);
    }
    f_ = f;
  }
  Vec3 ship_gps_error() const { return std::sqrt(f_) * c_ + std::sqrt(1.0 - f_) * os_; }
  Vec3 uav_gps_error() const { return std::sqrt(f_) * c_ + std::sqrt(1.0 - f_) * ou_; }
  double noise(double s) { return s * n_(rng_); }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  double sig_ne_, sig_d_;
  double ph_[6];
  Vec3 c_ = Vec3::Zero(), os_ = Vec3::Zero(), ou_ = Vec3::Zero();
  double f_ = 0.95;
};

struct RunStats {
  double nees_h = 0.0, nees_v = 0.0;  // mean NEES: horizontal [p, v] (4 dof), vertical (2 dof)
  double rel_rmse = 0.0;              // pad relative to the UAV, horizontal [m]
  double height_rmse = 0.0;           // UAV height above the pad [m]
  double vel_rmse = 0.0;              // pad horizontal velocity [m/s]
  double att_rmse_deg = 0.0;          // roll and pitch
  double fc_rmse = 0.0, cv_rmse = 0.0, fc_coverage = 0.0;  // height forecast at 2 s
  int n = 0;
};

RunStats run(std::uint64_t seed, bool ship_gps, bool camera, bool ins, double T = 200.0) {
  SyntheticWorld w(seed);
  DeckEstimatorParams p;
  DeckEstimator est(p);
  RunStats s;
  const double dt = 0.1, cam_latency = 0.05;
  struct Pending {
    double t;
    Vec3 pos;
    Vec2 v2;
    double h;
  };
  std::vector<Truth> hist;
  std::vector<DeckForecast> fcs;
  std::vector<double> d_now, vd_now;
  int nf = 0, inside = 0;
  double fe2 = 0.0, ce2 = 0.0;
  for (int k = 0; k * dt <= T + 1e-9; ++k) {
    const double t = k * dt;
    w.advance_gps(dt);
    const Truth x = w.truth(t);
    hist.push_back(x);
    est.add(DeckUavSample{t, x.p_uav + w.uav_gps_error(), x.v_uav + Vec3(w.noise(0.05), w.noise(0.05), w.noise(0.05))});
    if (ship_gps) {
      DeckShipSample sh{t, x.p_pad + w.ship_gps_error(), x.v_pad + Vec3(w.noise(0.05), w.noise(0.05), w.noise(0.05))};
      if (ins) {
        sh.roll_rad = x.roll + w.noise(deg2rad(0.1));
        sh.pitch_rad = x.pitch + w.noise(deg2rad(0.1));
      }
      est.add(sh);
    }
    if (camera && k > 0) {
      // Exposed 50 ms ago, delivered now.
      const Truth xc = w.truth(t - cam_latency);
      DeckCameraFix f;
      f.t_s = t - cam_latency;
      f.p_W_pad_from_uav_m = xc.p_pad - xc.p_uav + Vec3(w.noise(0.03), w.noise(0.03), w.noise(0.03));
      f.var_W_m2 = Vec3::Constant(0.03 * 0.03);
      f.has_attitude = true;
      f.roll_rad = xc.roll + w.noise(deg2rad(0.5));
      f.pitch_rad = xc.pitch + w.noise(deg2rad(0.5));
      f.var_attitude_rad2 = std::pow(deg2rad(0.5), 2);
      est.add(f);
    }
    const DeckEstimate e = est.step(t);
    if (t < 60.0 || !e.valid) continue;
    // NEES per axis with the shared 2x2 [p, v] covariance.
    Eigen::Matrix2d Ph;
    Ph << e.var_p_NE_m2, e.cov_pv_NE_m2s, e.cov_pv_NE_m2s, e.var_v_NE_m2s2;
    const Eigen::Matrix2d Pi = Ph.inverse();
    double nees = 0.0;
    for (int a = 0; a < 2; ++a) {
      const Eigen::Vector2d err(e.p_pad_NE_m[a] - x.p_pad[a], e.v_pad_NE_mps[a] - x.v_pad[a]);
      nees += err.dot(Pi * err);
    }
    s.nees_h += nees;
    const auto& Pv = est.vertical().P();
    Eigen::Matrix2d Pvv;
    Pvv << Pv(0, 0), Pv(0, 1), Pv(1, 0), Pv(1, 1);
    const Eigen::Vector2d ev(e.d_pad_m - x.p_pad.z(), e.vd_pad_mps - x.v_pad.z());
    s.nees_v += ev.dot(Pvv.inverse() * ev);
    s.rel_rmse += (e.pad_from_uav_NE_m - (x.p_pad - x.p_uav).head<2>()).squaredNorm();
    s.height_rmse += std::pow(e.height_m - (x.p_pad.z() - x.p_uav.z()), 2);
    s.vel_rmse += (e.v_pad_NE_mps - x.v_pad.head<2>()).squaredNorm();
    if (e.attitude_valid)
      s.att_rmse_deg += std::pow(rad2deg(e.roll_rad - x.roll), 2) + std::pow(rad2deg(e.pitch_rad - x.pitch), 2);
    ++s.n;
    // Height forecast at 2 s: scored against the truth's displacement (docs/deck-motion.md).
    const DeckForecast fc = est.forecast(2.0);
    const int k2 = k + 20;
    if (fc.valid && k2 * dt <= T) {
      fcs.push_back(fc);
      d_now.push_back(e.d_pad_m);
      vd_now.push_back(e.vd_pad_mps);
      const Truth x2 = w.truth(k2 * dt);
      const double true_disp = x2.p_pad.z() - x.p_pad.z();
      const double fe = (fc.d_pad_m - e.d_pad_m) - true_disp;
      const double ce = e.vd_pad_mps * 2.0 - true_disp;
      fe2 += fe * fe;
      ce2 += ce * ce;
      inside += std::abs(fe) <= 1.96 * std::sqrt(fc.sigma_d_m * fc.sigma_d_m - e.var_d_m2);
      ++nf;
    }
  }
  s.nees_h /= s.n;
  s.nees_v /= s.n;
  s.rel_rmse = std::sqrt(s.rel_rmse / s.n);
  s.height_rmse = std::sqrt(s.height_rmse / s.n);
  s.vel_rmse = std::sqrt(s.vel_rmse / (2 * s.n));
  s.att_rmse_deg = std::sqrt(s.att_rmse_deg / (2 * s.n));
  if (nf > 0) {
    s.fc_rmse = std::sqrt(fe2 / nf);
    s.cv_rmse = std::sqrt(ce2 / nf);
    s.fc_coverage = static_cast<double>(inside) / nf;
  }
  return s;
}

TEST(DeckEstimator, NeesOfThePadTrackIsConsistentByMonteCarlo) {
  double nh = 0.0, nv = 0.0;
  const int runs = 8;
  for (int r = 0; r < runs; ++r) {
    const RunStats s = run(100 + r, true, true, true);
    nh += s.nees_h / runs;
    nv += s.nees_v / runs;
  }
  // Mean NEES over runs and ticks: 4 and 2 dof for a consistent filter; the band allows the
  // model's approximations (a derivative chain for sinusoids) without letting a white-noise GPS
  // model (NEES in the hundreds) pass.
  EXPECT_GT(nh, 0.5 * 4);
  EXPECT_LT(nh, 2.0 * 4);
  EXPECT_GT(nv, 0.5 * 2);
  EXPECT_LT(nv, 2.0 * 2);
  std::printf("NEES horizontal %.2f (4 dof), vertical %.2f (2 dof)\n", nh, nv);
}

TEST(DeckEstimator, CameraPinsTheRelativePositionWhereBothGpsPositionsAreMetresOff) {
  const RunStats s = run(7, true, true, true);
  EXPECT_LT(s.rel_rmse, 0.05);
  EXPECT_LT(s.height_rmse, 0.05);
  EXPECT_LT(s.vel_rmse, 0.05);
  EXPECT_LT(s.att_rmse_deg, 0.15);
  std::printf("rel %.3f m, height %.3f m, vel %.3f m/s, attitude %.3f deg\n", s.rel_rmse, s.height_rmse,
              s.vel_rmse, s.att_rmse_deg);
}

TEST(DeckEstimator, CameraOnlyPadVelocityComesFromTheUavVelocityNotItsGpsDrift) {
  const RunStats s = run(11, false, true, false);
  EXPECT_LT(s.vel_rmse, 0.15);
  EXPECT_LT(s.att_rmse_deg, 1.0);
  std::printf("camera only: vel %.3f m/s, rel %.3f m, attitude %.3f deg\n", s.vel_rmse, s.rel_rmse, s.att_rmse_deg);
}

TEST(DeckEstimator, HeightForecastBeatsConstantVelocityAndItsIntervalHolds) {
  const RunStats s = run(21, true, true, true);
  EXPECT_LT(s.fc_rmse, 0.3 * s.cv_rmse);
  EXPECT_GT(s.fc_coverage, 0.85);
  std::printf("forecast 2 s: %.3f m vs constant velocity %.3f m; coverage %.3f\n", s.fc_rmse, s.cv_rmse,
              s.fc_coverage);
}

TEST(DeckEstimator, AnOutageOfEveryAttitudeSourceIsAGapNotAPrediction) {
  // Ship GPS/INS only (no camera); every ship sample lost for 3 s at t = 100 s. While no source
  // measures the attitude it is not valid, and its forecasters are told of a gap instead of being
  // fed the 4th-order filter's free prediction (which runs away within seconds): after the outage
  // the attitude forecast is as tight and as right as before it.
  SyntheticWorld w(7);
  DeckEstimator est;
  const double dt = 0.1;
  double worst_sigma_after = 0.0, worst_err_after = 0.0, sigma_before = 0.0, sigma_free_1s = 0.0;
  bool valid_in_outage = false;
  for (int k = 0; k * dt <= 160.0 + 1e-9; ++k) {
    const double t = k * dt;
    w.advance_gps(dt);
    const Truth x = w.truth(t);
    est.add(DeckUavSample{t, x.p_uav + w.uav_gps_error(), x.v_uav});
    const bool outage = t >= 100.0 && t < 103.0;
    if (!outage) {
      DeckShipSample sh{t, x.p_pad + w.ship_gps_error(), x.v_pad};
      sh.roll_rad = x.roll + w.noise(deg2rad(0.1));
      sh.pitch_rad = x.pitch + w.noise(deg2rad(0.1));
      est.add(sh);
    }
    const DeckEstimate e = est.step(t);
    if (t >= 101.5 && t < 103.0) valid_in_outage = valid_in_outage || e.attitude_valid;
    if (std::abs(t - 101.0) < 1e-9) sigma_free_1s = std::sqrt(e.var_attitude_rad2);  // the free prediction
    const DeckForecast f = est.forecast(2.0);
    if (t > 99.0 && t < 100.0 && f.attitude_valid) sigma_before = std::max(sigma_before, f.sigma_attitude_rad);
    if (t >= 105.0 && t <= 155.0) {
      ASSERT_TRUE(f.attitude_valid) << t;
      worst_sigma_after = std::max(worst_sigma_after, f.sigma_attitude_rad);
      worst_err_after = std::max(worst_err_after, std::abs(f.roll_rad - w.truth(t + 2.0).roll));
    }
  }
  EXPECT_FALSE(valid_in_outage);
  ASSERT_GT(sigma_before, 0.0);
  std::printf("attitude filter 1.1 s after the last INS sample: sigma %.1f deg (free prediction)\n", rad2deg(sigma_free_1s));
  std::printf("attitude forecast at 2 s: sigma %.2f deg before the outage, at most %.2f after; worst error after %.2f deg\n",
              rad2deg(sigma_before), rad2deg(worst_sigma_after), rad2deg(worst_err_after));
  EXPECT_GT(rad2deg(sigma_free_1s), 10.0);  // what the gap rule keeps out of the forecasters
  // The bridge's error enters the calibration honestly (about 1 deg here); a free prediction fed
  // in made it ~100 deg, and pushed the forecasts out of their range (invalid) for a window.
  EXPECT_LT(rad2deg(worst_sigma_after), 2.0);
  EXPECT_LT(rad2deg(worst_err_after), 2.5);
}

TEST(DeckEstimator, BadInputsAreRejectedNotPropagated) {
  DeckEstimator est;
  est.add(DeckUavSample{0.0, Vec3(0, 0, -5), Vec3::Zero()});
  DeckShipSample nan_ship{0.0, Vec3(std::nan(""), 0, 0), Vec3::Zero()};
  est.add(nan_ship);
  DeckCameraFix bad;
  bad.t_s = 0.0;
  bad.p_W_pad_from_uav_m = Vec3(0, 0, 5);
  bad.var_W_m2 = Vec3(0.01, 0.01, 0.0);  // zero variance
  est.add(bad);
  EXPECT_EQ(est.counters().rejected, 2u);
  // A 90-degree tilt from the INS is not a deck: ignored (the position part is used).
  DeckShipSample tilted{0.0, Vec3(10, 0, 0), Vec3(5, 0, 0)};
  tilted.roll_rad = deg2rad(90.0);
  est.add(tilted);
  const DeckEstimate e = est.step(0.0);
  EXPECT_FALSE(e.attitude_valid);
  EXPECT_TRUE(std::isfinite(e.p_pad_NE_m.x()));
  EXPECT_FALSE(est.forecast(1.0).valid);   // nothing fitted yet
  EXPECT_FALSE(est.forecast(-1.0).valid);
  EXPECT_THROW(est.step(-1.0), std::invalid_argument);
  EXPECT_THROW(est.step(std::nan("")), std::invalid_argument);
}

TEST(DeckEstimatorParams, ValidateNamesTheKey) {
  DeckEstimatorParams p;
  p.vertical.gps.common_fraction = 1.0;
  try {
    p.validate("estimator.deck");
    ADD_FAILURE();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "estimator.deck.vertical.gps.common_fraction");
  }
  p = {};
  p.attitude.r_ins_rad2 = 0.0;
  EXPECT_THROW(DeckEstimator{p}, InvalidParameter);
  p = {};
  p.height_forecast.order = 0;
  try {
    DeckEstimator est(p);
    ADD_FAILURE();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "estimator.deck.height_forecast.order");
  }
}

}  // namespace
}  // namespace ffibvs::estimation
