#pragma once
/// \file estimator_fit.hpp
/// Estimator-noise fit: the spectral density q_psd, the measurement variances r_pos_m2 and
/// r_vel_m2s2 and the pseudo-measurement variance r_pseudo of one source filter (GPS/INS or
/// camera), fitted in log space on measurement series.
///
/// Two objectives:
///  - VelocityError (with truth: synthetic or simulated data). The stack's own filter
///    (estimation::SourceFilter: buffering, age compensation, pseudo-measurement, timeouts) is
///    stepped through the series; the residuals are its pad-velocity errors v_est - v_true
///    [m/s] at every step with truth. Ceres Problem, DynamicNumericDiffCostFunction (CENTRAL),
///    Levenberg-Marquardt.
///  - Likelihood (no truth needed: recorded data). The negative log-likelihood of the
///    measurements by the prediction-error decomposition,
///      NLL = sum_k 0.5 (sum_axes y_k^T S_k^-1 y_k + axes ln det S_k + axes m ln 2 pi),
///    with the innovation y_k and its covariance S_k = H P_k|k-1 H^T + R of a Kalman filter on
///    the same constant-crackle model, run at the measurement times (its own loop over
///    estimation::DerivativeChainKF: the likelihood needs S, which SourceFilter does not
///    expose). The pseudo-measurement, a modelling device and not data, is applied after each
///    data update and kept out of the likelihood. Ceres GradientProblem (L-BFGS) with a central
///    difference gradient in log space.
/// Pure: no clock, no I/O.

#include <cstdint>
#include <string>
#include <vector>

#include "estimation/source_filter.hpp"

namespace ffibvs::tune {

/// Which source a series feeds: GPS/INS (position + velocity) or camera (position).
enum class NoiseSource { Gps, Camera };

/// One step of a series: the time the filter is stepped to and what arrived before it.
struct NoiseStep {
  double t_s = 0.0;               ///< step time [s] (non-decreasing)
  bool has_measurement = false;   ///< a measurement was delivered since the previous step
  double t_meas_s = 0.0;          ///< its time of validity [s] (<= t_s)
  Vec2 p_NE_m = Vec2::Zero();     ///< measured pad position, W north/east [m]
  Vec2 v_NE_mps = Vec2::Zero();   ///< measured pad velocity [m/s] (GPS only)
  bool has_truth = false;         ///< v_true_NE_mps is known
  Vec2 v_true_NE_mps = Vec2::Zero();  ///< true pad velocity at t_s [m/s]
};

/// A measurement series of one source.
struct NoiseSeries {
  NoiseSource source = NoiseSource::Gps;
  std::vector<NoiseStep> steps;
};

/// Velocity errors (2 per step with truth: north, east; 0 until the filter has initialised) of
/// estimation::SourceFilter<5> with params p run through s [m/s].
std::vector<double> velocity_errors(const NoiseSeries& s, const estimation::SourceParams& p);

/// Negative log-likelihood of the measurements of s under p (file comment) [-]. The first
/// measurement initialises the filter (state from it, covariance from p's init_* fields) and is
/// not scored.
double negative_log_likelihood(const NoiseSeries& s, const estimation::SourceParams& p);

/// A series drawn from the model itself: per axis, the state [p, p', ..., p^(5)] starts at
/// x0 (north) / 0 (east) and evolves with the exact discretisation of white noise of density
/// truth.q_psd on the 6th derivative; measurements every dt_s with white noise of variances
/// truth.r_pos_m2 (and truth.r_vel_m2s2 for GPS), truth stored. Deterministic in seed.
NoiseSeries synthesize_series(NoiseSource source, const estimation::SourceParams& truth, double dt_s,
                              int steps, std::uint64_t seed, double v0_north_mps = 5.14);

/// The noise objective.
enum class NoiseObjective { VelocityError, Likelihood };

/// What the fit does.
struct NoiseFitOptions {
  NoiseObjective objective = NoiseObjective::Likelihood;
  /// Fields fitted, among "q_psd", "r_pos_m2", "r_vel_m2s2" (GPS only), "r_pseudo".
  std::vector<std::string> fit{"q_psd", "r_pos_m2", "r_vel_m2s2"};
  /// Bounds of each fitted value as factors of its start: [start / range, start * range]
  /// (VelocityError: Ceres bounds in log space; Likelihood: unbounded L-BFGS, checked after).
  double range = 1e4;
  int max_iterations = 100;
  /// Keys prefix + "." + field.
  void validate(std::string_view prefix, NoiseSource source) const;
};

/// Result of fit_source_noise.
struct NoiseFitResult {
  estimation::SourceParams initial, fitted;
  double initial_cost = 0.0, final_cost = 0.0;  ///< NLL, or 0.5 sum of squared velocity errors
  int iterations = 0;
  bool usable = false;
  std::string brief_report, full_report;
  std::vector<double> trace;                    ///< cost per iteration
};

/// Fits options.fit of `initial` on the series (all of one source). Throws InvalidParameter for
/// bad options (prefix "tune.estimator_noise") or an empty data set.
NoiseFitResult fit_source_noise(const std::vector<NoiseSeries>& data, const estimation::SourceParams& initial,
                                const NoiseFitOptions& options);

}  // namespace ffibvs::tune
