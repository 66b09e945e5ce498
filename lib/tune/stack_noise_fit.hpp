#pragma once
/// \file stack_noise_fit.hpp
/// Estimator-noise fit through replay: the landing stack's own estimator (both source filters
/// and their fusion, fed exactly as online by replay::run_estimator_only, camera fixes from the
/// stack's own frame processing) replayed on datasets while estimator keys (estimator.gps.q_psd,
/// estimator.camera.r_pos_m2, ...) are fitted in log space.
///
/// Objectives:
///  - FusedVelocityError (needs truth): residuals = fused pad-velocity error v_est - v_true
///    [m/s], north and east, at every tick with truth and a valid estimate (0 otherwise). This is
///    the velocity the feed-forward flies.
///  - NisConsistency (no truth): per source, the updates are cut into windows of
///    `nis_window` updates; residual = (mean NIS / dof - 1) sqrt(window dof / 2), which is
///    ~N(0, 1) for a consistent filter (NIS ~ chi-square(dof), variance 2 dof).
/// Ceres Problem, DynamicNumericDiffCostFunction (CENTRAL), LM with bounds [start / range,
/// start x range]. Pure: no clock, no I/O.

#include <string>
#include <vector>

#include "replay/replay.hpp"

namespace ffibvs::tune {

/// The replay objective.
enum class StackNoiseObjective { FusedVelocityError, NisConsistency };

/// Options of fit_stack_noise.
struct StackNoiseFitOptions {
  StackNoiseObjective objective = StackNoiseObjective::FusedVelocityError;
  /// Keys fitted: estimator.{gps,camera}.{q_psd,r_pos_m2,r_pseudo}, estimator.gps.r_vel_m2s2.
  std::vector<std::string> keys{"estimator.gps.q_psd", "estimator.camera.q_psd", "estimator.camera.r_pos_m2"};
  double range = 1e3;     ///< bounds factor (1, inf)
  int max_iterations = 20;
  int nis_window = 50;    ///< updates per NIS window >= 5
  int threads = 1;        ///< Ceres threads (one residual block per dataset) >= 1
  /// Keys prefix + "." + field.
  void validate(std::string_view prefix) const;
};

/// Result of fit_stack_noise.
struct StackNoiseFitResult {
  estimation::EstimatorParams initial, fitted;
  std::vector<double> initial_values, final_values;  ///< per key
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  bool usable = false;
  std::string brief_report, full_report;
  std::vector<double> trace;  ///< cost per iteration
};

/// Fits options.keys of base.estimator on the datasets (one residual block each).
StackNoiseFitResult fit_stack_noise(const stack::StackParams& base, const std::vector<replay::Dataset>& data,
                                    const StackNoiseFitOptions& options);

/// The residuals of one dataset under `stack` (what fit_stack_noise minimises).
std::vector<double> stack_noise_residuals(const stack::StackParams& stack, const replay::Dataset& d,
                                          const StackNoiseFitOptions& options);

}  // namespace ffibvs::tune
