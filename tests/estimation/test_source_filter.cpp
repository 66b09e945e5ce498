// SourceFilter: initialisation, buffering (latest wins, superseded counted), future
// measurements held, out-of-order / invalid rejection, age compensation, the stacked and the
// lone pseudo-measurement, NIS and the gate, timeouts / liveness / re-initialisation.
#include <gtest/gtest.h>

#include "estimation/source_filter.hpp"
#include "estimation_test_util.hpp"

namespace ffibvs::estimation {
namespace {

using Mat6 = CrackleKF::Mat;
using Vec6 = CrackleKF::Vec;

PositionVelocityMeasurement gps(double t, double pn, double pe, double vn, double ve) {
  return {t, Vec2(pn, pe), Vec2(vn, ve)};
}
PositionMeasurement cam(double t, double pn, double pe) { return {t, Vec2(pn, pe)}; }

SourceParams gps_params() {
  SourceParams p = SourceParams::gps_defaults();
  p.q_psd = 100.0;
  return p;
}


TEST(SourceFilter, InitialisesFromFirstMeasurementWithDocumentedPrior) {
  const SourceParams p = gps_params();
  GpsFilter f(p);
  EXPECT_FALSE(f.initialised());
  SourceStepReport r = f.step(0.0);  // nothing yet
  EXPECT_FALSE(r.initialised);
  EXPECT_FALSE(f.initialised());
  EXPECT_FALSE(r.live);
  f.add(gps(0.1, 10.0, -3.0, 5.0, 1.0));
  r = f.step(0.1);
  EXPECT_TRUE(r.initialised);
  EXPECT_FALSE(r.updated);
  EXPECT_TRUE(std::isnan(r.nis));
  EXPECT_TRUE(r.live);
  EXPECT_TRUE(f.initialised());
  EXPECT_DOUBLE_EQ(f.time(), 0.1);
  Vec6 xn = Vec6::Zero();
  xn << 10.0, 5.0, 0, 0, 0, 0;
  EXPECT_EQ(f.x(0), xn);
  EXPECT_DOUBLE_EQ(f.x(1)[0], -3.0);
  EXPECT_DOUBLE_EQ(f.x(1)[1], 1.0);
  Mat6 P0 = Mat6::Zero();
  P0.diagonal() << p.init_pos_var_m2, p.init_vel_var, p.init_higher_var, p.init_higher_var,
      p.init_higher_var, p.init_higher_var;
  EXPECT_EQ(f.P(), P0);
  EXPECT_EQ(f.counters().initialisations, 1u);

  // Camera: velocity 0 with init_vel_var.
  CameraFilter c(SourceParams::camera_defaults());
  c.add(cam(0.0, 1.0, 2.0));
  c.step(0.0);
  EXPECT_DOUBLE_EQ(c.x(0)[0], 1.0);
  EXPECT_DOUBLE_EQ(c.x(0)[1], 0.0);
  EXPECT_DOUBLE_EQ(c.P()(1, 1), SourceParams::camera_defaults().init_vel_var);
}

TEST(SourceFilter, InitialisationIsPredictedToTheStepTime) {
  const SourceParams p = gps_params();
  GpsFilter f(p);
  f.add(gps(0.95, 10.0, 0.0, 4.0, 0.0));
  f.step(1.0);
  CrackleKF ref;
  Vec6 x0 = Vec6::Zero();
  x0 << 10.0, 4.0, 0, 0, 0, 0;
  Mat6 P0 = Mat6::Zero();
  P0.diagonal() << p.init_pos_var_m2, p.init_vel_var, p.init_higher_var, p.init_higher_var,
      p.init_higher_var, p.init_higher_var;
  ref.reset(x0, P0);
  ref.predict(0.05, p.q_psd);
  EXPECT_NEAR(f.x(0)[0], 10.2, 1e-12);
  EXPECT_LT((f.P() - ref.P()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(f.time(), 1.0);
  EXPECT_DOUBLE_EQ(f.last_accepted_time(), 0.95);
}

// A measurement step equals a manual predict + the paper's stacked update y = [p, v, 0].
TEST(SourceFilter, MeasurementStepEqualsPredictPlusStackedPseudoUpdate) {
  const SourceParams p = gps_params();
  GpsFilter f(p);
  f.add(gps(0.0, 0.0, 0.0, 5.0, 0.0));
  f.step(0.0);
  CrackleKF ref(f.x(0), f.P());
  f.add(gps(0.1, 0.52, 0.01, 5.1, 0.02));
  const SourceStepReport r = f.step(0.1);
  EXPECT_TRUE(r.updated);
  ref.predict(0.1, p.q_psd);
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H(0, 0) = H(1, 1) = H(2, 5) = 1.0;
  const Eigen::Matrix3d R = Eigen::Vector3d(p.r_pos_m2, p.r_vel_m2s2, p.r_pseudo).asDiagonal();
  ref.update(Eigen::Vector3d(0.52, 5.1, 0.0), H, R);
  EXPECT_LT((f.x(0) - ref.x()).norm(), 1e-12);
  EXPECT_LT((f.P() - ref.P()).norm(), 1e-12);
}

TEST(SourceFilter, PseudoMeasurementAloneWhenNothingArrived) {
  const SourceParams p = gps_params();
  GpsFilter f(p);
  f.add(gps(0.0, 0.0, 0.0, 5.0, 0.0));
  f.step(0.0);
  f.add(gps(0.1, 0.5, 0.0, 5.0, 0.0));
  f.step(0.1);
  CrackleKF ref(f.x(0), f.P());
  const SourceStepReport r = f.step(0.2);  // nothing arrived
  EXPECT_FALSE(r.updated);
  EXPECT_TRUE(std::isnan(r.nis));
  EXPECT_EQ(r.dof, 0);
  ref.predict(0.1, p.q_psd);
  Eigen::Matrix<double, 1, 6> H = Eigen::Matrix<double, 1, 6>::Zero();
  H(0, 5) = 1.0;
  ref.update(Eigen::Matrix<double, 1, 1>::Zero(), H,
             Eigen::Matrix<double, 1, 1>::Constant(p.r_pseudo));
  EXPECT_LT((f.x(0) - ref.x()).norm(), 1e-12);
  EXPECT_LT((f.P() - ref.P()).norm(), 1e-12);
  // A second step at the same time changes nothing (dt = 0: no pseudo-measurement again).
  const Mat6 P = f.P();
  f.step(0.2);
  EXPECT_EQ(f.P(), P);
}

TEST(SourceFilter, InfinitePseudoVarianceDisablesThePseudoMeasurement) {
  SourceParams p = gps_params();
  p.r_pseudo = INFINITY;
  GpsFilter f(p);
  f.add(gps(0.0, 0.0, 0.0, 5.0, 0.0));
  f.step(0.0);
  CrackleKF ref(f.x(0), f.P());
  f.step(0.1);
  ref.predict(0.1, p.q_psd);
  EXPECT_EQ(f.x(0), ref.x());
  EXPECT_LT((f.P() - ref.P()).norm(), 1e-12);
  // With a measurement: only [p, v] rows.
  f.add(gps(0.2, 1.0, 0.0, 5.0, 0.0));
  f.step(0.2);
  ref.predict(0.1, p.q_psd);
  Eigen::Matrix<double, 2, 6> H = Eigen::Matrix<double, 2, 6>::Zero();
  H(0, 0) = H(1, 1) = 1.0;
  ref.update(Eigen::Vector2d(1.0, 5.0), H,
             Eigen::Vector2d(p.r_pos_m2, p.r_vel_m2s2).asDiagonal().toDenseMatrix());
  EXPECT_LT((f.x(0) - ref.x()).norm(), 1e-12);
}

TEST(SourceFilter, LatestOfSeveralIsUsedOthersCountedSuperseded) {
  const SourceParams p = gps_params();
  GpsFilter a(p), b(p);
  for (GpsFilter* f : {&a, &b}) {
    f->add(gps(0.0, 0.0, 0.0, 5.0, 0.0));
    f->step(0.0);
  }
  a.add(gps(0.04, 0.3, 0.1, 5.2, 0.1));
  a.add(gps(0.09, 0.4, -0.1, 4.9, 0.0));
  a.add(gps(0.02, 9.9, 9.9, 9.9, 9.9));  // older than the buffered one: superseded too
  b.add(gps(0.09, 0.4, -0.1, 4.9, 0.0));
  a.step(0.1);
  b.step(0.1);
  EXPECT_EQ(a.counters().superseded, 2u);
  EXPECT_EQ(b.counters().superseded, 0u);
  EXPECT_EQ(a.x(0), b.x(0));
  EXPECT_EQ(a.P(), b.P());
}

TEST(SourceFilter, FutureMeasurementIsHeldForALaterStep) {
  GpsFilter f(gps_params());
  f.add(gps(0.0, 0.0, 0.0, 5.0, 0.0));
  f.step(0.0);
  f.add(gps(0.15, 0.75, 0.0, 5.0, 0.0));
  SourceStepReport r = f.step(0.1);
  EXPECT_FALSE(r.updated);
  EXPECT_TRUE(f.has_pending());
  r = f.step(0.2);
  EXPECT_TRUE(r.updated);
  EXPECT_FALSE(f.has_pending());
  EXPECT_EQ(f.counters().accepted, 1u);
}

TEST(SourceFilter, OutOfOrderAndInvalidMeasurementsAreRejectedAndCounted) {
  const SourceParams p = gps_params();
  GpsFilter f(p), ref(p);
  for (GpsFilter* g : {&f, &ref}) {
    g->add(gps(0.0, 0.0, 0.0, 5.0, 0.0));
    g->step(0.0);
    g->add(gps(1.0, 5.0, 0.0, 5.0, 0.0));
    g->step(1.0);
  }
  f.add(gps(0.95, 100.0, 0.0, 5.0, 0.0));  // older than the last used (1.0)
  f.add(gps(1.0, 100.0, 0.0, 5.0, 0.0));   // equal: also out of order
  f.add(gps(1.05, NAN, 0.0, 5.0, 0.0));    // invalid
  f.add(gps(NAN, 1.0, 0.0, 5.0, 0.0));     // invalid time
  EXPECT_EQ(f.counters().out_of_order, 2u);
  EXPECT_EQ(f.counters().invalid, 2u);
  EXPECT_EQ(f.counters().received, 6u);
  EXPECT_FALSE(f.has_pending());
  f.step(1.1);
  ref.step(1.1);
  EXPECT_EQ(f.x(0), ref.x(0));
  // A late measurement that is still newer than the last used is accepted.
  f.add(gps(1.08, 5.4, 0.0, 5.0, 0.0));
  EXPECT_TRUE(f.step(1.2).updated);
}

// Measurements taken before the step (age 0.05 s) of a 5 m/s noise-free track: the position at
// the step time is right (no v * age = 0.25 m lag).
TEST(SourceFilter, MeasurementAgeIsCompensated) {
  SourceParams p = gps_params();
  p.r_pos_m2 = 1e-4;
  CameraFilter c(SourceParams::camera_defaults());
  GpsFilter g(p);
  const double v = 5.0, age = 0.05;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.1 * k, tm = t - age;
    c.add(cam(tm, v * tm, -0.5 * v * tm));
    g.add(gps(tm, v * tm, -0.5 * v * tm, v, -0.5 * v));
    c.step(t);
    g.step(t);
  }
  const double t = 20.0;
  EXPECT_NEAR(c.x(0)[0], v * t, 0.01);
  EXPECT_NEAR(c.x(1)[0], -0.5 * v * t, 0.01);
  EXPECT_NEAR(c.x(0)[1], v, 0.01);
  EXPECT_NEAR(g.x(0)[0], v * t, 0.01);
  EXPECT_NEAR(g.x(1)[1], -0.5 * v, 0.01);
}

TEST(SourceFilter, NisIsReportedAndTheGateRejectsOutliers) {
  SourceParams p = gps_params();
  p.gate_nis = 18.47;  // chi2_4 99.9 %
  GpsFilter f(p), ref(p);
  for (GpsFilter* g : {&f, &ref}) {
    g->add(gps(0.0, 0.0, 0.0, 5.0, 0.0));
    g->step(0.0);
    for (int k = 1; k <= 20; ++k) {
      g->add(gps(0.1 * k, 0.5 * k, 0.0, 5.0, 0.0));
      g->step(0.1 * k);
    }
  }
  // Expected NIS of the next measurement, computed by hand from the predicted state.
  const PositionVelocityMeasurement good = gps(2.1, 10.55, 0.05, 5.02, -0.01);
  double nis = 0.0;
  for (int a = 0; a < 2; ++a) {
    CrackleKF kf(f.x(a), f.P());
    kf.predict(0.1, p.q_psd);
    Eigen::Matrix<double, 2, 6> H = Eigen::Matrix<double, 2, 6>::Zero();
    H(0, 0) = H(1, 1) = 1.0;
    const Eigen::Vector2d z(good.p_NE_m[a], good.v_NE_mps[a]);
    const Eigen::Matrix2d S =
        H * kf.P() * H.transpose() + Eigen::Vector2d(p.r_pos_m2, p.r_vel_m2s2).asDiagonal().toDenseMatrix();
    const Eigen::Vector2d y = z - H * kf.x();
    nis += y.dot(S.inverse() * y);
  }
  f.add(good);
  SourceStepReport r = f.step(2.1);
  EXPECT_TRUE(r.updated);
  EXPECT_FALSE(r.gated);
  EXPECT_EQ(r.dof, 4);
  EXPECT_NEAR(r.nis, nis, 1e-9 * nis);
  // An outlier (5 m off) is gated: only the pseudo-measurement is applied.
  ref.add(good);
  ref.step(2.1);
  f.add(gps(2.2, 16.0, 0.0, 5.0, 0.0));
  r = f.step(2.2);
  EXPECT_TRUE(r.gated);
  EXPECT_FALSE(r.updated);
  EXPECT_GT(r.nis, p.gate_nis);
  EXPECT_EQ(f.counters().gated, 1u);
  ref.step(2.2);  // nothing arrived: pseudo only
  EXPECT_EQ(f.x(0), ref.x(0));
  EXPECT_EQ(f.P(), ref.P());
  // Gated measurements do not keep the source live.
  EXPECT_DOUBLE_EQ(f.last_accepted_time(), 2.1);
}

TEST(SourceFilter, TimeoutMakesTheSourceNonLiveAndANewMeasurementReinitialises) {
  SourceParams p = SourceParams::camera_defaults();
  p.timeout_s = 0.5;
  CameraFilter f(p);
  for (int k = 0; k <= 20; ++k) {
    f.add(cam(0.1 * k, 0.5 * k, 0.0));
    f.step(0.1 * k);
  }
  EXPECT_TRUE(f.live());
  // Silent from t = 2.0: live while t - 2.0 <= 0.5.
  EXPECT_TRUE(f.step(2.3).live);
  EXPECT_TRUE(f.step(2.5).live);
  EXPECT_FALSE(f.step(2.6).live);
  EXPECT_FALSE(f.live());
  EXPECT_TRUE(f.initialised());  // still predicting
  // The next measurement re-initialises (velocity prior reset), and the source is live again.
  f.add(cam(3.0, 15.0, 0.0));
  const SourceStepReport r = f.step(3.0);
  EXPECT_TRUE(r.initialised);
  EXPECT_TRUE(r.live);
  EXPECT_EQ(f.counters().initialisations, 2u);
  EXPECT_DOUBLE_EQ(f.x(0)[0], 15.0);
  EXPECT_DOUBLE_EQ(f.P()(1, 1), p.init_vel_var);
  // A measurement within the timeout does not re-initialise.
  f.add(cam(3.4, 17.0, 0.0));
  EXPECT_FALSE(f.step(3.4).initialised);
}

TEST(SourceFilter, GateLockoutRecoversThroughTimeout) {
  SourceParams p = gps_params();
  p.gate_nis = 18.47;
  p.timeout_s = 0.5;
  GpsFilter f(p);
  f.add(gps(0.0, 0.0, 0.0, 0.0, 0.0));
  f.step(0.0);
  for (int k = 1; k <= 5; ++k) {
    f.add(gps(0.1 * k, 0.0, 0.0, 0.0, 0.0));
    f.step(0.1 * k);
  }
  // The ship jumps by 50 m (e.g. a GPS reset): every fix is gated until the timeout, then the
  // filter re-initialises on the new position.
  bool reinit = false;
  for (int k = 6; k <= 20 && !reinit; ++k) {
    f.add(gps(0.1 * k, 50.0, 0.0, 0.0, 0.0));
    reinit = f.step(0.1 * k).initialised;
  }
  EXPECT_TRUE(reinit);
  EXPECT_DOUBLE_EQ(f.x(0)[0], 50.0);
  EXPECT_GE(f.counters().gated, 5u);
}

TEST(SourceFilter, StepBackwardsInTimeThrows) {
  GpsFilter f(gps_params());
  f.add(gps(1.0, 0.0, 0.0, 0.0, 0.0));
  f.step(1.0);
  EXPECT_THROW(f.step(0.9), std::invalid_argument);
}

TEST(SourceFilter, ResetReturnsToUninitialised) {
  GpsFilter f(gps_params());
  f.add(gps(1.0, 0.0, 0.0, 0.0, 0.0));
  f.step(1.0);
  f.reset();
  EXPECT_FALSE(f.initialised());
  EXPECT_EQ(f.counters().received, 0u);
  f.add(gps(0.5, 0.0, 0.0, 0.0, 0.0));  // earlier than before the reset: fine
  EXPECT_TRUE(f.step(0.5).initialised);
}

}  // namespace
}  // namespace ffibvs::estimation
