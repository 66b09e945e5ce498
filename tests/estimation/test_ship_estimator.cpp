// ShipEstimator: Monte-Carlo consistency of both source filters and of the fusion rules on
// data drawn from the filters' own model, the Bar-Shalom-Campo cross-covariance against the
// empirical one, BC / paper = the centralised filter in the static case, starvation and
// liveness, and the Table-1 ship velocity RMSE.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "estimation/ship_estimator.hpp"
#include "estimation_test_util.hpp"

namespace ffibvs::estimation {
namespace {

using Mat6 = CrackleKF::Mat;
using Vec6 = CrackleKF::Vec;
using test::gaussian;
using test::mean_chi2_band95;

// NEES of the fused [p, v] of both axes (4 dof) from an output.
double fused_nees(const PadEstimate& e, const Vec2& p, const Vec2& v) {
  double s = 0.0;
  for (int a = 0; a < 2; ++a) {
    Eigen::Matrix2d P;
    P << e.P_p_m2(a, a), e.P_pv_m2s(a, a), e.P_pv_m2s(a, a), e.P_v_m2s2(a, a);
    const Eigen::Vector2d d(e.p_NE_m[a] - p[a], e.v_NE_mps[a] - v[a]);
    s += d.dot(P.inverse() * d);
  }
  return s;
}

template <class Source>
double source_nees(const Source& s, const Vec6 truth[2]) {
  double n = 0.0;
  for (int a = 0; a < 2; ++a) {
    const Vec6 e = s.x(a) - truth[a];
    n += e.dot(s.P().ldlt().solve(e));
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
// Monte Carlo on the filters' own model.  Truth per axis: the constant-crackle model with
// spectral density q (simulated exactly at every event time), initial velocity ~ N(0, 25),
// higher derivatives ~ N(0, 1).  GPS: position + velocity taken 0 .. 50 ms before each 10 Hz
// step; camera: position 0 .. 80 ms before, 20 % of the steps without one.  The
// pseudo-measurement is off (r_pseudo = inf): it has no generative counterpart, so only
// without it is the data exactly the filters' model.  Initial priors match the truth's.
struct McStats {
  double nees_gps = 0, nees_cam = 0, nis_gps = 0, nis_cam = 0;
  // Fused [p, v] of both axes (the estimator's output, 4 dof).
  double nees_paper = 0, nees_bc = 0, nees_ci = 0;
  // Fused full state of both axes (12 dof), fusing the estimator's source tracks.
  double full_paper = 0, full_bc = 0, full_ci = 0;
  // Empirical vs predicted cross-covariance of the two tracks (north axis), and the scales.
  Mat6 emp12 = Mat6::Zero(), pred12 = Mat6::Zero();
  Vec6 var_g = Vec6::Zero(), var_c = Vec6::Zero();
};

McStats run_estimator_mc(double q, int runs, int steps, std::uint64_t seed) {
  EstimatorParams prm;
  prm.gps.q_psd = prm.camera.q_psd = q;
  prm.gps.r_pseudo = prm.camera.r_pseudo = INFINITY;
  prm.gps.init_pos_var_m2 = prm.gps.r_pos_m2;
  prm.gps.init_vel_var = prm.gps.r_vel_m2s2;
  prm.camera.init_pos_var_m2 = prm.camera.r_pos_m2;
  prm.camera.init_vel_var = 25.0;
  prm.gps.init_higher_var = prm.camera.init_higher_var = 1.0;
  prm.gps.timeout_s = prm.camera.timeout_s = 10.0;
  const double sg_p = std::sqrt(prm.gps.r_pos_m2), sg_v = std::sqrt(prm.gps.r_vel_m2s2),
               sc_p = std::sqrt(prm.camera.r_pos_m2);
  std::mt19937_64 g(seed);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  McStats st;
  const double dt = 0.1;
  for (int r = 0; r < runs; ++r) {
    EstimatorParams pp = prm, pb = prm, pc = prm;
    pp.fusion = FusionRule::Paper;
    pb.fusion = FusionRule::BarShalomCampo;
    pc.fusion = FusionRule::CovarianceIntersection;
    ShipEstimator ep(pp), eb(pb), ec(pc);
    Vec6 x[2];
    for (int a = 0; a < 2; ++a) {
      x[a] << 0.0, 5.0 * nd(g), nd(g), nd(g), nd(g), nd(g);
    }
    double t_truth = -dt;
    auto advance = [&](double t) {
      const double h = t - t_truth;
      if (h <= 0.0) return;
      const Mat6 F = CrackleKF::transition(h), Q = CrackleKF::process_noise(h, q);
      for (int a = 0; a < 2; ++a) x[a] = F * x[a] + gaussian<6>(g, Q);
      t_truth = t;
    };
    EstimatorOutput op, ob, oc;
    for (int k = 0; k < steps; ++k) {
      const double t = k * dt;
      const double tg = t - 0.05 * u01(g);
      const bool have_cam = k == steps - 1 || k == 0 || u01(g) > 0.2;
      const double tc = t - 0.08 * u01(g);
      // Events in time order.
      struct Ev {
        double t;
        int kind;
      } ev[2] = {{tg, 0}, {have_cam ? tc : t, have_cam ? 1 : 2}};
      if (ev[1].t < ev[0].t) std::swap(ev[0], ev[1]);
      for (const Ev& e : ev) {
        advance(e.t);
        if (e.kind == 0) {
          const PositionVelocityMeasurement m{
              e.t, Vec2(x[0][0] + sg_p * nd(g), x[1][0] + sg_p * nd(g)),
              Vec2(x[0][1] + sg_v * nd(g), x[1][1] + sg_v * nd(g))};
          ep.add(m);
          eb.add(m);
          ec.add(m);
        } else if (e.kind == 1) {
          const PositionMeasurement m{e.t,
                                      Vec2(x[0][0] + sc_p * nd(g), x[1][0] + sc_p * nd(g))};
          ep.add(m);
          eb.add(m);
          ec.add(m);
        }
      }
      advance(t);
      op = ep.step(t);
      ob = eb.step(t);
      oc = ec.step(t);
    }
    const Vec2 p(x[0][0], x[1][0]), v(x[0][1], x[1][1]);
    st.nees_gps += source_nees(eb.gps(), x);
    st.nees_cam += source_nees(eb.camera(), x);
    st.nis_gps += ob.gps.nis;
    st.nis_cam += ob.camera.nis;
    st.nees_paper += fused_nees(op.fused, p, v);
    st.nees_bc += fused_nees(ob.fused, p, v);
    st.nees_ci += fused_nees(oc.fused, p, v);
    const auto& G = eb.gps();
    const auto& C = eb.camera();
    const FusedEstimate<6, 2> fp = fuse_paper<6>(G.filter().x(), G.P(), C.filter().x(), C.P());
    const FusedEstimate<6, 2> fb = fuse_bar_shalom_campo<6>(G.filter().x(), G.P(),
                                                            C.filter().x(), C.P(),
                                                            eb.cross_covariance());
    const FusedEstimate<6, 2> fc =
        fuse_covariance_intersection<6>(G.filter().x(), G.P(), C.filter().x(), C.P());
    for (int a = 0; a < 2; ++a)
      for (const auto& [f, acc] : {std::pair{&fp, &st.full_paper}, std::pair{&fb, &st.full_bc},
                                   std::pair{&fc, &st.full_ci}}) {
        const Vec6 e = f->x.col(a) - x[a];
        *acc += e.dot(f->P.ldlt().solve(e));
      }
    st.emp12 += (G.x(0) - x[0]) * (C.x(0) - x[0]).transpose();
    st.pred12 += eb.cross_covariance();
    st.var_g += G.P().diagonal();
    st.var_c += C.P().diagonal();
    // The three estimators share the source filters' maths: same per-source estimates.
    EXPECT_EQ(op.gps.estimate.p_NE_m, ob.gps.estimate.p_NE_m);
  }
  const double n = runs;
  st.nees_gps /= n;
  st.nees_cam /= n;
  st.nis_gps /= n;
  st.nis_cam /= n;
  st.nees_paper /= n;
  st.nees_bc /= n;
  st.nees_ci /= n;
  st.full_paper /= n;
  st.full_bc /= n;
  st.full_ci /= n;
  st.emp12 /= n;
  st.pred12 /= n;
  st.var_g /= n;
  st.var_c /= n;
  return st;
}

TEST(ShipEstimator, MonteCarloConsistencyOfSourcesAndFusionRules) {
  const int runs = 500;
  const McStats s = run_estimator_mc(2000.0, runs, 120, 3);
  const test::Band b12 = mean_chi2_band95(runs, 12), b4 = mean_chi2_band95(runs, 4),
                   b2 = mean_chi2_band95(runs, 2);
  std::printf("NEES gps %.3f cam %.3f (band [%.2f, %.2f]); NIS gps %.3f [%.2f, %.2f] cam %.3f "
              "[%.2f, %.2f]\n",
              s.nees_gps, s.nees_cam, b12.lo, b12.hi, s.nis_gps, b4.lo, b4.hi, s.nis_cam, b2.lo,
              b2.hi);
  std::printf("fused [p,v] NEES: paper %.3f, Bar-Shalom-Campo %.3f, CI %.3f (band [%.2f, %.2f])\n",
              s.nees_paper, s.nees_bc, s.nees_ci, b4.lo, b4.hi);
  EXPECT_TRUE(b12.contains(s.nees_gps)) << s.nees_gps;
  EXPECT_TRUE(b12.contains(s.nees_cam)) << s.nees_cam;
  EXPECT_TRUE(b4.contains(s.nis_gps)) << s.nis_gps;
  EXPECT_TRUE(b2.contains(s.nis_cam)) << s.nis_cam;
  std::printf("fused full-state NEES: paper %.3f, Bar-Shalom-Campo %.3f, CI %.3f (band [%.2f, "
              "%.2f])\n",
              s.full_paper, s.full_bc, s.full_ci, b12.lo, b12.hi);
  EXPECT_TRUE(b4.contains(s.nees_bc)) << s.nees_bc;
  EXPECT_TRUE(b12.contains(s.full_bc)) << s.full_bc;
  // The paper's rule ignores the errors the tracks share (common process noise): optimistic.
  EXPECT_GT(s.full_paper, b12.hi);
  // CI is conservative whatever the correlation.
  EXPECT_LT(s.nees_ci, b4.hi);
  EXPECT_LT(s.full_ci, b12.hi);
  // The cross-covariance recursion matches the empirical cross-covariance of the errors
  // (normalised: correlation coefficients; Monte-Carlo standard error < 0.05).
  double worst = 0.0, strongest = 0.0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const double scale = std::sqrt(s.var_g[i] * s.var_c[j]);
      worst = std::max(worst, std::abs(s.emp12(i, j) - s.pred12(i, j)) / scale);
      strongest = std::max(strongest, std::abs(s.pred12(i, j)) / scale);
    }
  std::printf("cross-covariance: strongest predicted correlation %.2f, worst |empirical - "
              "predicted| %.3f\n",
              strongest, worst);
  EXPECT_LT(worst, 0.25);
  EXPECT_GT(strongest, 0.5);  // the correlation is large: the check has power
}

// ---------------------------------------------------------------------------------------------
// Static case (q = 0): the two tracks' errors stay uncorrelated (P12 = 0), and the fusion
// (paper = Bar-Shalom-Campo here) equals the centralised filter that processes both sources'
// measurements (and both pseudo-measurements) with the sum of the two initial informations.
TEST(ShipEstimator, FusionEqualsCentralisedFilterInTheStaticCase) {
  EstimatorParams prm;
  prm.gps.q_psd = prm.camera.q_psd = 0.0;
  prm.fusion = FusionRule::BarShalomCampo;
  ShipEstimator est(prm);
  EstimatorParams prm_p = prm;
  prm_p.fusion = FusionRule::Paper;
  ShipEstimator est_p(prm_p);
  std::mt19937_64 g(3);
  std::normal_distribution<double> nd;
  CrackleKF central[2];
  const double dt = 0.1;
  for (int k = 0; k < 60; ++k) {
    const double t = k * dt, tg = t - 0.03, tc = t - 0.01;
    const PositionVelocityMeasurement mg{tg, Vec2(5.0 * tg + 0.2 * nd(g), 0.2 * nd(g)),
                                         Vec2(5.0 + 0.05 * nd(g), 0.05 * nd(g))};
    const PositionMeasurement mc{tc, Vec2(5.0 * tc + 0.1 * nd(g), 0.1 * nd(g))};
    est.add(mg);
    est.add(mc);
    est_p.add(mg);
    est_p.add(mc);
    const EstimatorOutput o = est.step(t);
    const EstimatorOutput op = est_p.step(t);
    ASSERT_EQ(o.fused_sources, 2);
    for (int a = 0; a < 2; ++a) {
      if (k == 0) {
        // Centralised prior: information sum of the two initial (predicted) priors.
        const Mat6 Yg = est.gps().P().inverse(), Yc = est.camera().P().inverse();
        const Mat6 Pc = (Yg + Yc).inverse();
        central[a].reset(Pc * (Yg * est.gps().x(a) + Yc * est.camera().x(a)), Pc);
      } else {
        central[a].predict(dt, 0.0);
        Eigen::Matrix<double, 3, 6> Hg;
        Hg.topRows<2>() = CrackleKF::transition(tg - t).topRows<2>();
        Hg.row(2) << 0, 0, 0, 0, 0, 1;
        central[a].update(Eigen::Vector3d(mg.p_NE_m[a], mg.v_NE_mps[a], 0.0), Hg,
                          Eigen::Vector3d(prm.gps.r_pos_m2, prm.gps.r_vel_m2s2,
                                          prm.gps.r_pseudo)
                              .asDiagonal()
                              .toDenseMatrix());
        Eigen::Matrix<double, 2, 6> Hc;
        Hc.row(0) = CrackleKF::transition(tc - t).row(0);
        Hc.row(1) << 0, 0, 0, 0, 0, 1;
        central[a].update(Eigen::Vector2d(mc.p_NE_m[a], 0.0), Hc,
                          Eigen::Vector2d(prm.camera.r_pos_m2, prm.camera.r_pseudo)
                              .asDiagonal()
                              .toDenseMatrix());
      }
      EXPECT_LT(est.cross_covariance().norm(), 1e-300);
      const double sp = std::sqrt(central[a].P()(0, 0)), sv = std::sqrt(central[a].P()(1, 1));
      EXPECT_NEAR(o.fused.p_NE_m[a], central[a].x()[0], 1e-6 * sp) << k;
      EXPECT_NEAR(o.fused.v_NE_mps[a], central[a].x()[1], 1e-6 * sv) << k;
      EXPECT_NEAR(o.fused.P_p_m2(a, a), central[a].P()(0, 0), 1e-6 * sp * sp) << k;
      EXPECT_NEAR(o.fused.P_v_m2s2(a, a), central[a].P()(1, 1), 1e-6 * sv * sv) << k;
      EXPECT_NEAR(o.fused.P_pv_m2s(a, a), central[a].P()(0, 1), 1e-6 * sp * sv) << k;
      EXPECT_NEAR(op.fused.p_NE_m[a], o.fused.p_NE_m[a], 1e-9 * sp);
    }
  }
}

// ---------------------------------------------------------------------------------------------
struct Feed {
  test::Table1Ship ship{42};
  std::mt19937_64 g{9};
  std::normal_distribution<double> nd;
  PositionVelocityMeasurement gps(double t) {
    Vec2 p, v;
    ship.eval(t, p, v);
    return {t, p + 0.21 * Vec2(nd(g), nd(g)), v + 0.05 * Vec2(nd(g), nd(g))};
  }
  PositionMeasurement cam(double t) {
    Vec2 p, v;
    ship.eval(t, p, v);
    return {t, p + 0.1 * Vec2(nd(g), nd(g))};
  }
};

TEST(ShipEstimator, InvalidUntilASourceInitialisesThenSingleSourceOutputIsThatSource) {
  ShipEstimator est;
  Feed f;
  EstimatorOutput o = est.step(0.0);
  EXPECT_FALSE(o.valid);
  EXPECT_EQ(o.fused_sources, 0);
  EXPECT_EQ(o.fused.p_NE_m, Vec2::Zero());
  for (int k = 1; k <= 10; ++k) {
    est.add(f.cam(0.1 * k));
    o = est.step(0.1 * k);
    EXPECT_TRUE(o.valid);
    EXPECT_EQ(o.fused_sources, 1);
    EXPECT_FALSE(o.gps.initialised);
    EXPECT_TRUE(o.camera.live);
    EXPECT_EQ(o.fused.p_NE_m, o.camera.estimate.p_NE_m);
    EXPECT_EQ(o.fused.P_v_m2s2, o.camera.estimate.P_v_m2s2);
    if (k > 1) {
      EXPECT_EQ(o.camera.nis_dof, 2);
    }
    EXPECT_TRUE(std::isnan(o.gps.nis));
  }
}

void starve(FusionRule rule, bool starve_camera) {
  EstimatorParams prm;
  prm.fusion = rule;
  ShipEstimator est(prm);
  Feed f;
  const double timeout = starve_camera ? prm.camera.timeout_s : prm.gps.timeout_s;
  for (int k = 0; k <= 100; ++k) {  // 10 s of both
    const double t = 0.1 * k;
    est.add(f.gps(t));
    est.add(f.cam(t));
    const EstimatorOutput o = est.step(t);
    if (k > 0) {
      EXPECT_TRUE(o.gps.updated && o.camera.updated);
      EXPECT_EQ(o.fused_sources, 2);
    }
  }
  for (int k = 101; k <= 200; ++k) {  // then one source only
    const double t = 0.1 * k;
    if (starve_camera) est.add(f.gps(t)); else est.add(f.cam(t));
    const EstimatorOutput o = est.step(t);
    const SourceStatus& starved = starve_camera ? o.camera : o.gps;
    const SourceStatus& other = starve_camera ? o.gps : o.camera;
    EXPECT_FALSE(starved.updated);
    EXPECT_TRUE(std::isnan(starved.nis));
    EXPECT_TRUE(other.live);
    const bool should_be_live = t - 10.0 <= timeout + 1e-9;
    EXPECT_EQ(starved.live, should_be_live) << t;
    if (!starved.live) {
      EXPECT_EQ(o.fused_sources, 1);
      EXPECT_EQ(o.fused.p_NE_m, other.estimate.p_NE_m);
      EXPECT_EQ(o.fused.v_NE_mps, other.estimate.v_NE_mps);
      EXPECT_EQ(o.fused.P_p_m2, other.estimate.P_p_m2);
    } else {
      EXPECT_EQ(o.fused_sources, 2);
      // (CI may legitimately put all the weight on one track: omega in {0, 1}.)
      if (rule != FusionRule::CovarianceIntersection) {
        EXPECT_NE(o.fused.p_NE_m, other.estimate.p_NE_m);
      }
    }
  }
}

TEST(ShipEstimator, StarvedCameraGoesNonLiveAndFusedFollowsGps) {
  starve(FusionRule::Paper, true);
  starve(FusionRule::BarShalomCampo, true);
  starve(FusionRule::CovarianceIntersection, true);
}

TEST(ShipEstimator, StarvedGpsGoesNonLiveAndFusedFollowsCamera) {
  starve(FusionRule::Paper, false);
  starve(FusionRule::BarShalomCampo, false);
}

TEST(ShipEstimator, BothSilentFusesThePredictions) {
  ShipEstimator est;
  Feed f;
  for (int k = 0; k <= 20; ++k) {
    est.add(f.gps(0.1 * k));
    est.add(f.cam(0.1 * k));
    est.step(0.1 * k);
  }
  const EstimatorOutput o = est.step(5.0);
  EXPECT_FALSE(o.gps.live);
  EXPECT_FALSE(o.camera.live);
  EXPECT_TRUE(o.valid);
  EXPECT_EQ(o.fused_sources, 2);
}

// issue 19 item 4: a ship log dead-reckoned far beyond its last sample (variance 1e81 after 413
// days) was reported valid. The estimate turns invalid exactly when the fused position sigma
// passes estimator.valid_sigma_m, stays so while only predicted, and is valid again at the next
// measurement; without the bound (1e300) it stays valid.
TEST(ShipEstimator, AnEstimateBeyondTheCovarianceBoundIsInvalid) {
  for (const double bound_m : {100.0, 1e300}) {
    SCOPED_TRACE(bound_m);
    EstimatorParams p;
    p.valid_sigma_m = bound_m;
    ShipEstimator est(p);
    Feed f;
    for (int k = 0; k <= 20; ++k) {
      est.add(f.gps(0.1 * k));
      ASSERT_TRUE(est.step(0.1 * k).valid);
    }
    double t_invalid = -1.0, sigma_before = 0.0, sigma_at = 0.0;
    for (int k = 1; k <= 3000; ++k) {  // silent for 300 s, stepped at 10 Hz
      const EstimatorOutput o = est.step(2.0 + 0.1 * k);
      const double sigma = std::sqrt(std::max(o.fused.P_p_m2(0, 0), o.fused.P_p_m2(1, 1)));
      ASSERT_TRUE(std::isfinite(sigma));
      if (!o.valid && t_invalid < 0.0) {
        t_invalid = o.t_s;
        sigma_at = sigma;
      }
      if (t_invalid < 0.0) sigma_before = sigma;
      if (t_invalid >= 0.0) {
        ASSERT_FALSE(o.valid) << o.t_s;  // the prediction only grows
      }
    }
    if (bound_m < 1e3) {
      ASSERT_GT(t_invalid, 2.0);
      EXPECT_LE(sigma_before, bound_m);
      EXPECT_GT(sigma_at, bound_m);
      std::printf("sigma passes %.0f m %.1f s after the last GPS sample\n", bound_m, t_invalid - 2.0);
    } else {
      EXPECT_LT(t_invalid, 0.0);  // no bound: "valid" throughout (the old behaviour)
    }
    est.add(f.gps(302.05));  // a new sample after the silence re-initialises
    const EstimatorOutput back = est.step(302.1);
    EXPECT_TRUE(back.valid);
    EXPECT_TRUE(back.gps.live);
  }
  EstimatorParams bad;
  bad.valid_sigma_m = 0.0;
  EXPECT_THROW(bad.validate("estimator"), InvalidParameter);
}

TEST(ShipEstimator, TimeBackwardsThrowsAndResetRestarts) {
  ShipEstimator est;
  Feed f;
  est.add(f.gps(1.0));
  EXPECT_TRUE(est.step(1.0).valid);
  EXPECT_THROW(est.step(0.5), std::invalid_argument);
  est.reset();
  EXPECT_FALSE(est.step(0.5).valid);
  EXPECT_FALSE(est.gps().initialised());
}

// Another model order compiles and tracks (constant acceleration ship, Order 3 = constant jerk).
TEST(ShipEstimator, OtherModelOrderTracksAnAcceleratingShip) {
  EstimatorParams prm;
  prm.gps.q_psd = prm.camera.q_psd = 1.0;  // [m^2/s^7] for Order 3
  prm.gps.r_pseudo = prm.camera.r_pseudo = 1.0;
  BasicShipEstimator<3> est(prm);
  std::mt19937_64 g(4);
  std::normal_distribution<double> nd;
  EstimatorOutput o;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.1 * k, a = 0.2;
    const Vec2 p(5.0 * t + 0.5 * a * t * t, -2.0 * t), v(5.0 + a * t, -2.0);
    est.add(PositionVelocityMeasurement{t, p + 0.21 * Vec2(nd(g), nd(g)),
                                        v + 0.05 * Vec2(nd(g), nd(g))});
    est.add(PositionMeasurement{t, p + 0.1 * Vec2(nd(g), nd(g))});
    o = est.step(t);
    if (t > 10.0) {
      EXPECT_LT((o.fused.v_NE_mps - v).norm(), 0.1) << t;
      EXPECT_LT((o.fused.p_NE_m - p).norm(), 0.2) << t;
    }
  }
  EXPECT_EQ(est.gps().x(0).size(), 4);
}

// ---------------------------------------------------------------------------------------------
// The paper's scenario: 5.14 m/s with Table-1 surge and sway, GPS (0.21 m, 0.05 m/s) and
// camera (0.1 m) at 10 Hz, default parameters.  Reports the velocity RMSE and bounds it.
TEST(ShipEstimator, VelocityRmseOnTable1Ship) {
  const char* names[3] = {"Paper", "BarShalomCampo", "CovarianceIntersection"};
  for (int rule = 0; rule < 3; ++rule) {
    EstimatorParams prm;
    prm.fusion = static_cast<FusionRule>(rule);
    double se_v = 0, se_p = 0, se_vg = 0, se_vc = 0;
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      ShipEstimator est(prm);
      test::Table1Ship ship(seed);
      std::mt19937_64 g(100 + seed);
      std::normal_distribution<double> nd;
      for (int k = 0; k <= 1200; ++k) {  // 120 s at 10 Hz
        const double t = 0.1 * k;
        // GPS fixes arrive with a 37 ms phase offset, the image is 20 ms old at the step.
        Vec2 p, v;
        const double tg = t - 0.037, tc = t - 0.02;
        ship.eval(tg, p, v);
        est.add(PositionVelocityMeasurement{tg, p + 0.21 * Vec2(nd(g), nd(g)),
                                            v + 0.05 * Vec2(nd(g), nd(g))});
        ship.eval(tc, p, v);
        est.add(PositionMeasurement{tc, p + 0.1 * Vec2(nd(g), nd(g))});
        const EstimatorOutput o = est.step(t);
        ship.eval(t, p, v);
        if (t >= 10.0) {
          se_v += (o.fused.v_NE_mps - v).squaredNorm();
          se_p += (o.fused.p_NE_m - p).squaredNorm();
          se_vg += (o.gps.estimate.v_NE_mps - v).squaredNorm();
          se_vc += (o.camera.estimate.v_NE_mps - v).squaredNorm();
          ++n;
        }
      }
    }
    const double rmse_v = std::sqrt(se_v / n), rmse_p = std::sqrt(se_p / n);
    std::printf("Table-1 ship, %s: horizontal velocity RMSE fused %.4f m/s (GPS filter %.4f, "
                "camera filter %.4f), position RMSE fused %.4f m\n",
                names[rule], rmse_v, std::sqrt(se_vg / n), std::sqrt(se_vc / n), rmse_p);
    EXPECT_LT(rmse_v, 0.1);   // the raw GPS velocity noise alone is 0.071 m/s (2-D)
    EXPECT_LT(rmse_p, 0.1);   // the raw camera noise alone is 0.14 m (2-D)
  }
}

}  // namespace
}  // namespace ffibvs::estimation
