// One fused step of the ship estimator with both sources updated (GPS/INS position+velocity,
// camera position, pseudo-measurements, fusion): the per-axis ShipEstimator for each fusion
// rule vs the paper's stacked 12-state form (two dense 12x12 filters + the literal 12x12
// fusion); and ours' deck estimator (docs/deck-motion.md) with every source at every tick, beside
// them in the same run.  Measurements are precomputed so that only the estimator is timed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "estimation/deck/deck_estimator.hpp"
#include "estimation/ship_estimator.hpp"
#include "estimation/stacked_crackle_kf.hpp"

namespace {

using namespace ffibvs;
using namespace ffibvs::estimation;

constexpr int kSamples = 4096;  // power of two
constexpr double kDt = 0.1;

struct Stream {
  std::vector<PositionVelocityMeasurement> gps;
  std::vector<PositionMeasurement> cam;
  Stream() {
    std::mt19937_64 g(1);
    std::normal_distribution<double> nd;
    for (int k = 0; k < kSamples; ++k) {
      const double t = k * kDt;
      gps.push_back({0.0, Vec2(5.14 * t + 0.21 * nd(g), 0.21 * nd(g)),
                     Vec2(5.14 + 0.05 * nd(g), 0.05 * nd(g))});
      cam.push_back({0.0, Vec2(5.14 * t + 0.1 * nd(g), 0.1 * nd(g))});
    }
  }
};
const Stream& stream() {
  static const Stream s;
  return s;
}

// range(0): fusion rule; range(1): 0 = measurements taken at the step time (H a selection),
// 1 = GPS 37 ms and camera 20 ms old (age-compensated H = H_sel F(t_m - t), dense rows).
void BM_ShipEstimatorFusedStep(benchmark::State& state) {
  EstimatorParams prm;
  prm.fusion = static_cast<FusionRule>(state.range(0));
  const bool aged = state.range(1) != 0;
  ShipEstimator est(prm);
  const Stream& s = stream();
  long k = 0;
  double t = 0.0;
  for (auto _ : state) {
    const int i = static_cast<int>(k & (kSamples - 1));
    PositionVelocityMeasurement g = s.gps[i];
    PositionMeasurement c = s.cam[i];
    g.t_s = aged ? t - 0.037 : t;
    c.t_s = aged ? t - 0.020 : t;
    est.add(g);
    est.add(c);
    EstimatorOutput o = est.step(t);
    benchmark::DoNotOptimize(o);
    ++k;
    t += kDt;
  }
  state.SetLabel(std::string(to_string(prm.fusion)) + (aged ? ", aged" : ""));
}
BENCHMARK(BM_ShipEstimatorFusedStep)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({0, 1})
    ->Args({1, 1});

// Ours' deck estimator (lib/estimation/deck): a 10 Hz tick with a ship GPS/INS sample (position,
// velocity, roll, pitch), a UAV GPS sample and a camera fix with the deck attitude, all at the
// tick: every filter updated (horizontal and vertical relative tracks, attitude), then the
// forecasters fed and the forecast at 2 s read, as the landing stack does each tick.
void BM_DeckEstimatorStep(benchmark::State& state) {
  DeckEstimator est;
  const Stream& s = stream();
  long k = 0;
  double t = 0.0;
  for (auto _ : state) {
    const int i = static_cast<int>(k & (kSamples - 1));
    const double heave = 0.8 * std::sin(0.6 * t), roll = 0.1 * std::sin(0.8 * t);
    DeckShipSample ship;
    ship.t_s = t;
    ship.p_W_m = Vec3(s.gps[i].p_NE_m.x(), s.gps[i].p_NE_m.y(), heave);
    ship.v_W_mps = Vec3(s.gps[i].v_NE_mps.x(), s.gps[i].v_NE_mps.y(), 0.48 * std::cos(0.6 * t));
    ship.roll_rad = roll;
    ship.pitch_rad = 0.3 * roll;
    DeckUavSample uav;
    uav.t_s = t;
    uav.p_W_m = Vec3(s.cam[i].p_NE_m.x() - 1.0, s.cam[i].p_NE_m.y(), heave - 6.0);
    uav.v_W_mps = Vec3(5.14, 0.0, 0.0);
    DeckCameraFix cam;
    cam.t_s = t;
    cam.p_W_pad_from_uav_m = Vec3(1.0, 0.0, 6.0) + 0.01 * Vec3(s.cam[i].p_NE_m.y(), s.gps[i].p_NE_m.y(), 0.0);
    cam.var_W_m2 = Vec3::Constant(1e-4);
    cam.has_attitude = true;
    cam.roll_rad = roll;
    cam.pitch_rad = 0.3 * roll;
    cam.var_attitude_rad2 = 3e-5;
    est.add(ship);
    est.add(uav);
    est.add(cam);
    const DeckEstimate e = est.step(t);
    benchmark::DoNotOptimize(e);
    const DeckForecast f = est.forecast(2.0);
    benchmark::DoNotOptimize(f);
    ++k;
    t += kDt;
  }
}
BENCHMARK(BM_DeckEstimatorStep);

// The same step in the paper's stacked 12-state form: predict both filters (F, Q of Eq. (7)),
// update with H_vel (6 rows) and H_pos (4 rows), fuse with the literal 12x12 inverses.
void BM_StackedFusedStep(benchmark::State& state) {
  const SourceParams pg = SourceParams::gps_defaults(), pc = SourceParams::camera_defaults();
  StackedCrackleKF::Mat P0 = StackedCrackleKF::Mat::Identity();
  StackedCrackleKF gk(StackedCrackleKF::Vec::Zero(), P0), ck(StackedCrackleKF::Vec::Zero(), P0);
  Eigen::Matrix<double, 6, 6> Rg = Eigen::Matrix<double, 6, 6>::Zero();
  Rg.diagonal() << pg.r_pos_m2, pg.r_pos_m2, pg.r_vel_m2s2, pg.r_vel_m2s2, pg.r_pseudo,
      pg.r_pseudo;
  Eigen::Matrix4d Rc = Eigen::Matrix4d::Zero();
  Rc.diagonal() << pc.r_pos_m2, pc.r_pos_m2, pc.r_pseudo, pc.r_pseudo;
  const Stream& s = stream();
  long k = 0;
  StackedCrackleKF::Vec X;
  StackedCrackleKF::Mat P;
  for (auto _ : state) {
    const int i = static_cast<int>(k & (kSamples - 1));
    const StackedCrackleKF::Mat F = StackedCrackleKF::transition(kDt);
    gk.predict(F, StackedCrackleKF::process_noise(kDt, pg.q_psd));
    ck.predict(F, StackedCrackleKF::process_noise(kDt, pc.q_psd));
    Eigen::Matrix<double, 6, 1> zg;
    zg << s.gps[i].p_NE_m, s.gps[i].v_NE_mps, 0.0, 0.0;
    gk.update(zg, StackedCrackleKF::H_vel(), Rg);
    Eigen::Vector4d zc;
    zc << s.cam[i].p_NE_m, 0.0, 0.0;
    ck.update(zc, StackedCrackleKF::H_pos(), Rc);
    StackedCrackleKF::fuse_paper(gk.x(), gk.P(), ck.x(), ck.P(), X, P);
    benchmark::DoNotOptimize(X);
    benchmark::DoNotOptimize(P);
    ++k;
  }
  state.SetLabel("Paper, literal");
}
BENCHMARK(BM_StackedFusedStep);

// Building blocks of the per-axis step.
void BM_AxisPredict(benchmark::State& state) {
  CrackleKF kf(CrackleKF::Vec::Zero(), CrackleKF::Mat::Identity());
  const CrackleKF::Mat Q = CrackleKF::process_noise(kDt, 1e4);
  for (auto _ : state) {
    kf.predict(kDt, Q);
    benchmark::DoNotOptimize(kf);
  }
}
BENCHMARK(BM_AxisPredict);

void BM_AxisUpdateGps(benchmark::State& state) {
  const CrackleKF::Mat P0 = CrackleKF::Mat::Identity();
  CrackleKF kf(CrackleKF::Vec::Zero(), P0);
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H(0, 0) = H(1, 1) = H(2, 5) = 1.0;
  const Eigen::Matrix3d R = Eigen::Vector3d(0.04, 0.0025, 100.0).asDiagonal();
  const Eigen::Vector3d z(0.1, 0.2, 0.0);
  for (auto _ : state) {
    kf.reset(CrackleKF::Vec::Zero(), P0);
    benchmark::DoNotOptimize(kf.update(z, H, R));
  }
}
BENCHMARK(BM_AxisUpdateGps);

}  // namespace
