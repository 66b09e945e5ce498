#pragma once
/// \file ship_estimator.hpp
/// The paper's ship estimator (Fig. 5): a GPS/INS filter and a camera filter on the same
/// state -- the horizontal position of the landing pad in W (north, east) and its derivatives
/// up to Order (5 = constant crackle) -- merged by track-to-track fusion each step.
///
///   ShipEstimator est(params);
///   est.add(gps_measurement);       // any time, any number
///   est.add(camera_measurement);
///   EstimatorOutput out = est.step(t);   // at the control rate (paper: 10 Hz)
///
/// step(t): both source filters advance to t with the same transition F(t - t_prev) (see
/// source_filter.hpp for buffering, age compensation, pseudo-measurement, gating, liveness,
/// (re)initialisation); for BarShalomCampo the track cross-covariance is propagated
///   P12 <- (I - K1 H1) (F P12 F^T + Q12) (I - K2 H2)^T,   Q12 = Q(dt, sqrt(q_gps q_cam)),
/// (P12 = 0 whenever a filter (re)initialises); then the live sources are fused per axis (full
/// 6x6 covariances) and the fused position/velocity reported.  One live source: the fused
/// output is that source's.  None live (both timed out): the initialised sources are fused as
/// they are (pure predictions; check the `live` flags).  `valid` is false until a source has
/// initialised and whenever the fused position's sigma exceeds `valid_sigma_m`.  No heap
/// allocation per step.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "estimation/fusion.hpp"
#include "estimation/source_filter.hpp"

namespace ffibvs::estimation {

using Mat2 = Eigen::Matrix2d;

/// Estimator configuration.  Config keys: <prefix>.gps.*, <prefix>.camera.*, <prefix>.fusion.
struct EstimatorParams {
  SourceParams gps = SourceParams::gps_defaults();        ///< GPS/INS filter
  SourceParams camera = SourceParams::camera_defaults();  ///< camera filter
  FusionRule fusion = FusionRule::Paper;                  ///< track-to-track fusion rule
  /// Largest standard deviation of the fused pad position (north or east) for which the estimate
  /// counts as valid [m] > 0 (key "<prefix>.valid_sigma_m"). Beyond it the estimate is a pure
  /// prediction that knows nothing (e.g. a ship log dead-reckoned for days: variance 1e81) and
  /// EstimatorOutput::valid is false. Not the paper's: with a live source the sigma is below 1 m,
  /// and the landing stack steers by no prediction anyway (LandingStack::step).
  double valid_sigma_m = 100.0;

  /// Validates both sources (keys "<prefix>.gps.<field>", "<prefix>.camera.<field>") and the
  /// rule ("<prefix>.fusion").
  void validate(std::string_view prefix) const {
    gps.validate(check::join_key(prefix, "gps"));
    camera.validate(check::join_key(prefix, "camera"));
    check::positive(prefix, "valid_sigma_m", valid_sigma_m);
    const int r = static_cast<int>(fusion);
    if (r < 0 || r > static_cast<int>(FusionRule::CovarianceIntersection))
      throw InvalidParameter(check::join_key(prefix, "fusion"), std::to_string(r),
                             "Paper, BarShalomCampo, CovarianceIntersection");
  }
};

/// Horizontal pad position and velocity in W with covariances (N, E axes independent, so
/// the 2x2 matrices are diagonal).
struct PadEstimate {
  Vec2 p_NE_m = Vec2::Zero();     ///< pad position in W (north, east) [m]
  Vec2 v_NE_mps = Vec2::Zero();   ///< pad velocity over ground in W (north, east) [m/s]
  Mat2 P_p_m2 = Mat2::Zero();     ///< covariance of p_NE_m [m^2]
  Mat2 P_v_m2s2 = Mat2::Zero();   ///< covariance of v_NE_mps [m^2/s^2]
  Mat2 P_pv_m2s = Mat2::Zero();   ///< cross-covariance E[dp dv^T] [m^2/s]
};

/// State of one source after a step.
struct SourceStatus {
  bool initialised = false;  ///< the source filter has initialised
  bool live = false;         ///< updated within its timeout; contributes to the fusion
  bool updated = false;      ///< a measurement update was applied at this step
  bool gated = false;        ///< a measurement was rejected by the NIS gate at this step
  /// NIS of this step's measurement (both axes, pseudo-measurement excluded), NaN if none.
  double nis = std::numeric_limits<double>::quiet_NaN();
  int nis_dof = 0;           ///< degrees of freedom of nis (GPS 4, camera 2), 0 if none
  PadEstimate estimate;      ///< this source's estimate (zero until initialised)
};

/// Result of ShipEstimator::step.
struct EstimatorOutput {
  double t_s = 0.0;       ///< time of the estimate [s]
  /// false while no source has initialised (then `fused` is zero), and while the fused position's
  /// standard deviation exceeds EstimatorParams::valid_sigma_m (then `fused` is the prediction).
  bool valid = false;
  int fused_sources = 0;  ///< number of sources in `fused` (0, 1 or 2)
  PadEstimate fused;      ///< track-to-track fused estimate
  SourceStatus gps;       ///< GPS/INS filter
  SourceStatus camera;    ///< camera filter
  /// Covariance-intersection weight of the GPS track per axis (N, E); NaN otherwise.
  Vec2 ci_omega = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
};

/// GPS/INS + camera ship estimator with a derivative chain of compile-time Order (>= 2).
template <int Order>
class BasicShipEstimator {
 public:
  using Gps = SourceFilter<Order, PositionVelocityMeasurement>;
  using Camera = SourceFilter<Order, PositionMeasurement>;
  using KF = typename Gps::KF;
  using Mat = typename KF::Mat;
  static constexpr int N = KF::N;

  /// Validates `params` (key prefix "estimator"; throws InvalidParameter).
  explicit BasicShipEstimator(const EstimatorParams& params = {})
      : params_((params.validate("estimator"), params)),
        gps_(params.gps, "estimator.gps"),
        cam_(params.camera, "estimator.camera") {}

  /// Buffers a GPS/INS measurement (used at the first step with t >= m.t_s).
  void add(const PositionVelocityMeasurement& m) { gps_.add(m); }
  /// Buffers a camera measurement (used at the first step with t >= m.t_s).
  void add(const PositionMeasurement& m) { cam_.add(m); }

  /// Advances the estimate to t_s [s] (non-decreasing; throws std::invalid_argument if it
  /// goes back) and returns it.
  EstimatorOutput step(double t_s) {
    double dt = 0.0;
    if (started_) {
      dt = t_s - t_prev_;
      if (!(dt >= 0.0))
        throw std::invalid_argument("ShipEstimator::step: time went backwards (" +
                                    check::fmt(t_s) + " < " + check::fmt(t_prev_) + ")");
    }
    started_ = true;
    t_prev_ = t_s;
    if (dt != Qu_dt_) {  // fixed-rate loops reuse it
      Qu_ = KF::process_noise(dt, 1.0);
      Qu_dt_ = dt;
    }
    const Mat& Qu = Qu_;
    const bool bc = params_.fusion == FusionRule::BarShalomCampo;
    const bool both_before = gps_.initialised() && cam_.initialised();
    const bool track12 = bc && both_before;
    if (track12) {  // P12 <- F P12 F^T + Q12, then (I - K_gps H_gps) on the left ...
      P12_ = KF::propagate(dt, P12_);
      P12_ += std::sqrt(params_.gps.q_psd * params_.camera.q_psd) * Qu;
    }
    const SourceStepReport rg = gps_.step(t_s, Qu, track12 ? &P12_ : nullptr);
    Mat P21;
    if (track12) P21 = P12_.transpose();  // ... and (I - K_cam H_cam)^T on the right
    const SourceStepReport rc = cam_.step(t_s, Qu, track12 ? &P21 : nullptr);
    if (track12) P12_ = P21.transpose();
    if (bc && (!both_before || rg.initialised || rc.initialised)) P12_.setZero();

    EstimatorOutput out;
    out.t_s = t_s;
    fill_status(out.gps, gps_, rg);
    fill_status(out.camera, cam_, rc);
    // Fusion inputs: the live sources; if none is live, the initialised ones.
    bool use_g = gps_.live(), use_c = cam_.live();
    if (!use_g && !use_c) {
      use_g = gps_.initialised();
      use_c = cam_.initialised();
    }
    out.valid = use_g || use_c;
    out.fused_sources = int(use_g) + int(use_c);
    if (use_g && use_c) {
      const FusedEstimate<2, 2> f = fuse_tracks<2>(params_.fusion, gps_.filter().x(), gps_.P(),
                                                   cam_.filter().x(), cam_.P(), P12_);
      for (int a = 0; a < 2; ++a) {
        set_axis(out.fused, a, f.x.col(a), f.P);
        out.ci_omega[a] = f.omega;
      }
    } else if (use_g) {
      out.fused = out.gps.estimate;
    } else if (use_c) {
      out.fused = out.camera.estimate;
    }
    // A NaN variance fails the bound too.
    const double var_max = std::max(out.fused.P_p_m2(0, 0), out.fused.P_p_m2(1, 1));
    if (!(var_max <= params_.valid_sigma_m * params_.valid_sigma_m)) out.valid = false;
    return out;
  }

  /// Back to the just-constructed state (both sources uninitialised, no time).
  void reset() { *this = BasicShipEstimator(params_); }

  const EstimatorParams& params() const { return params_; }
  const Gps& gps() const { return gps_; }
  const Camera& camera() const { return cam_; }
  /// Bar-Shalom-Campo cross-covariance E[e_gps e_cam^T] of each axis' state (the same for
  /// north and east); maintained only with FusionRule::BarShalomCampo (zero otherwise).
  const Mat& cross_covariance() const { return P12_; }

 private:
  template <class Derived1, class Derived2>
  static void set_axis(PadEstimate& e, int a, const Eigen::MatrixBase<Derived1>& x,
                       const Eigen::MatrixBase<Derived2>& P) {
    e.p_NE_m[a] = x[0];
    e.v_NE_mps[a] = x[1];
    e.P_p_m2(a, a) = P(0, 0);
    e.P_v_m2s2(a, a) = P(1, 1);
    e.P_pv_m2s(a, a) = P(0, 1);
  }

  template <class Source>
  static void fill_status(SourceStatus& s, const Source& src, const SourceStepReport& r) {
    s.initialised = src.initialised();
    s.live = src.live();
    s.updated = r.updated;
    s.gated = r.gated;
    s.nis = r.nis;
    s.nis_dof = r.dof;
    if (s.initialised)
      for (int a = 0; a < 2; ++a) set_axis(s.estimate, a, src.filter().x().col(a), src.P());
  }

  EstimatorParams params_;
  Gps gps_;
  Camera cam_;
  Mat P12_ = Mat::Zero();
  Mat Qu_ = Mat::Zero();  // unit-PSD process noise for Qu_dt_
  double Qu_dt_ = 0.0;
  bool started_ = false;
  double t_prev_ = 0.0;
};

/// The paper's estimator (constant crackle).
using ShipEstimator = BasicShipEstimator<5>;

}  // namespace ffibvs::estimation
