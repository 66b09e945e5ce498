#pragma once
/// \file ar_forecaster.hpp
/// Forecast of a scalar deck signal (pad height, deck roll, deck pitch) seconds ahead, from its
/// recent history, with an autoregressive model refitted on a sliding window.
///
/// Why this model (docs/deck-motion.md has the study): ship motion at a point of the deck is a
/// narrow-band process whose spectrum sits around the encounter frequencies. Under model A (the
/// paper's Table 1) it is an exact sum of sinusoids, i.e. an AR process of order 2 x (number of
/// sinusoids) without innovation; under model B (an irregular sea through the ship's dynamics)
/// a fixed sum of sinusoids is wrong, but a finite-order AR model of the sampled signal is the
/// classic and sufficient description for forecasts of a few seconds, and refitting it on a
/// sliding window follows a slowly changing sea. One model, no frequency search, cheap.
///
/// Sampling. push(t, x) is called with the estimate at every control tick (any rate above
/// 2 / sample_period_s); the forecaster keeps the signal on the grid t = k sample_period_s,
/// linearly interpolated between the two pushes around each grid time, in a ring of the last
/// window_s / sample_period_s grid samples.
///
/// Gaps. A non-finite push says "not measured now" (a caller pushes NaN while no source measures
/// the signal, rather than its own unmeasured prediction). When finite pushes resume, the grid
/// samples of the gap are imputed: the forecast made at the gap's start, bridged linearly onto the
/// values on either side (x = F(t) + (1 - s)(x_a - F(t_a)) + s (x_b - F(t_b)), s = (t - t_a) /
/// (t_b - t_a)), the conditional-mean fill of a narrow-band signal, where a straight line would cut
/// through its oscillation. Imputed samples are never scored as forecast targets (the calibration
/// below sees measured samples only). A gap longer than the forecast reaches (or before a fit)
/// restarts the forecaster: a new window, not ready until it has filled again.
///
/// Model. x_k = c + sum_{i=1..p} a_i x_{k-i} + e_k, e_k white with variance s2, fitted by
/// least squares (ridge-regularised normal equations, kept up to date by adding the newest and
/// removing the oldest regression row at every grid sample, re-solved every refit_period_s).
/// Values are stored relative to the first sample (a fixed reference), so the sums stay small.
///
/// Forecast. The AR recursion from the last grid sample gives the grid forecasts f_j, j >= 1;
/// forecast(t, h) interpolates them (cubic Hermite, fourth-order central-difference slopes) at t + h and
/// returns the value, its rate, and the displacement from t (the forecast of x(t + h) - x(t)),
/// which is what a caller combines with its own current estimate. Error variance per grid step
/// j: the larger of the model's s2 sum_{i<j} psi_i^2 (psi: the AR model's impulse response) and
/// the empirical mean square of the forecaster's own past j-step errors over the window (so the
/// interval is calibrated against what actually happened, under either ship model), times
/// variance_inflation.
///
/// Pure: time is an argument, no clock, no I/O, no heap allocation (fixed capacity).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

namespace ffibvs::estimation {

/// Settings of an ArForecaster.  Config keys <prefix>.<field>.
struct ArForecasterParams {
  static constexpr int kMaxOrder = 40;     ///< largest AR order supported
  static constexpr int kMaxSamples = 512;  ///< largest window, in grid samples
  static constexpr int kMaxSteps = 24;     ///< largest forecast horizon, in grid steps

  int order = 16;                 ///< AR order p, in [1, kMaxOrder]
  double sample_period_s = 0.5;   ///< grid step [s] > 0
  double window_s = 90.0;         ///< fit window [s]; window_s / sample_period_s in [3 (p + 1), kMaxSamples]
  double refit_period_s = 1.0;    ///< the coefficients are re-solved this often [s] >= sample_period_s
  double horizon_s = 5.0;         ///< longest forecast [s]; horizon_s / sample_period_s <= kMaxSteps - 3
  /// Ridge term: lambda x mean(diagonal) added to the lag part of the normal equations [-], >= 0.
  double ridge = 1e-6;
  /// Multiplies the forecast variance (1: as measured/modelled), > 0.
  double variance_inflation = 1.0;

  /// Number of grid samples in the window.
  int window_samples() const;
  /// Grid steps forecast: the longest horizon rounded up, + 1 (a query up to a step after the
  /// newest sample), + 2 (the interpolation's slopes).
  int horizon_steps() const;
  /// Checks every field and their combinations (keys prefix + "." + field).
  void validate(std::string_view prefix) const;
};

/// One forecast of the signal at t + h.
struct ArForecast {
  bool valid = false;               ///< false before the first fit, past the horizon, or unstable
  double value = std::numeric_limits<double>::quiet_NaN();         ///< x(t + h)
  double rate = std::numeric_limits<double>::quiet_NaN();          ///< dx/dt at t + h [unit/s]
  double displacement = std::numeric_limits<double>::quiet_NaN();  ///< x(t + h) - x(t)
  /// Standard deviation of the displacement (and of value relative to the grid's last sample).
  double sigma = std::numeric_limits<double>::quiet_NaN();
  double rate_sigma = std::numeric_limits<double>::quiet_NaN();    ///< of rate [unit/s]
};

/// Sliding-window AR forecaster of one scalar signal (see the file comment).
class ArForecaster {
 public:
  /// Validates `params` (key prefix `prefix`; throws InvalidParameter).
  explicit ArForecaster(const ArForecasterParams& params = {}, std::string_view prefix = "forecast");

  /// Adds the signal's value at t_s [s] (t_s >= the previous push's; older pushes are ignored).
  /// A non-finite value (or time) marks the signal as not measured: a gap (file comment).
  void push(double t_s, double value);

  /// True once a model has been fitted (the window holds at least 3 (p + 1) grid samples).
  bool ready() const { return fitted_; }
  /// Forecast at t_s + h_s from the state after the last push (t_s >= the last grid time,
  /// 0 <= h_s <= horizon_s; otherwise invalid).
  ArForecast forecast(double t_s, double h_s) const;

  /// AR coefficients a_1..a_p of the current fit (c excluded), for tests and reports.
  Eigen::VectorXd coefficients() const;
  /// Innovation variance s2 of the current fit [unit^2].
  double innovation_variance() const { return s2_; }
  /// Empirical rms of the past j-step forecast errors (j = 1..horizon_steps), NaN while unknown.
  double empirical_rms(int steps) const;
  /// Time of the last grid sample [s] (NaN before the first).
  double last_grid_time() const;
  const ArForecasterParams& params() const { return p_; }

 private:
  using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, ArForecasterParams::kMaxOrder + 1,
                             ArForecasterParams::kMaxOrder + 1>;
  using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, ArForecasterParams::kMaxOrder + 1, 1>;

  void add_grid_sample(double x, bool measured = true);
  void restart();
  double sample(int back) const;  // back = 0: newest grid sample (relative to ref_)
  void regression_row(int newest_back, VecN& row) const;
  void refit();
  void forecast_grid();
  void score_past_forecasts();

  ArForecasterParams p_;
  int n_window_ = 0, n_steps_ = 0, refit_every_ = 1;
  // Grid.
  bool have_prev_ = false;
  double t_prev_ = 0.0, x_prev_ = 0.0;
  bool in_gap_ = false;  // a non-finite push since the last finite one
  long k_next_ = 0;  // index of the next grid time k * dt
  bool have_ref_ = false;
  double ref_ = 0.0;
  std::array<double, ArForecasterParams::kMaxSamples + 1> ring_{};  // window + 1: the row leaving it
  int head_ = 0;     // index of the newest sample in ring_
  int count_ = 0;    // samples in ring_
  long total_ = 0;   // grid samples ever added
  double t_last_grid_ = std::numeric_limits<double>::quiet_NaN();
  // Normal equations of the rows in the window: A = sum r r^T, b = sum r y.
  MatN A_;
  VecN b_;
  double yy_ = 0.0;  // sum y^2
  int rows_ = 0;
  // Fit.
  bool fitted_ = false;
  VecN w_;  // [c, a_1..a_p]
  double s2_ = 0.0;
  std::array<double, ArForecasterParams::kMaxSteps + 1> psi2_cum_{};  // sum_{i<j} psi_i^2
  // Grid forecasts from the newest sample: f_[j] = x_{k+j}, j = 0..n_steps_ (f_[0] = x_k).
  std::array<double, ArForecasterParams::kMaxSteps + 1> f_{};
  bool forecast_valid_ = false;
  // Calibration: the forecasts made at the last n_steps_ grid samples, and the running mean
  // square of their errors per step.
  std::array<std::array<double, ArForecasterParams::kMaxSteps + 1>, ArForecasterParams::kMaxSteps + 1> past_{};
  std::array<bool, ArForecasterParams::kMaxSteps + 1> past_valid_{};
  std::array<bool, ArForecasterParams::kMaxSamples + 1> measured_{};  // per ring_ slot: not imputed
  std::array<double, ArForecasterParams::kMaxSteps + 1> err2_sum_{};
  std::array<long, ArForecasterParams::kMaxSteps + 1> err_n_{};
  std::array<double, ArForecasterParams::kMaxSteps + 1> err2_mean_{};
};

}  // namespace ffibvs::estimation
