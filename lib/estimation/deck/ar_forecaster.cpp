#include "estimation/deck/ar_forecaster.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace ffibvs::estimation {

int ArForecasterParams::window_samples() const {
  return static_cast<int>(std::floor(window_s / sample_period_s + 1e-9));
}

int ArForecasterParams::horizon_steps() const {
  // + 1 for a query up to a grid step after the newest sample, + 2 for the interpolation's slopes.
  return static_cast<int>(std::ceil(horizon_s / sample_period_s - 1e-9)) + 3;
}

void ArForecasterParams::validate(std::string_view prefix) const {
  if (order < 1 || order > kMaxOrder)
    throw InvalidParameter(check::join_key(prefix, "order"), std::to_string(order),
                           "[1, " + std::to_string(kMaxOrder) + "]");
  check::open(prefix, "sample_period_s", sample_period_s, 0.0, 60.0);
  check::positive(prefix, "window_s", window_s);
  const int n = window_samples();
  if (n < 3 * (order + 1) || n > kMaxSamples)
    throw InvalidParameter(check::join_key(prefix, "window_s"), check::fmt(window_s),
                           "a window of 3 (order + 1) = " + std::to_string(3 * (order + 1)) + " to " +
                               std::to_string(kMaxSamples) + " samples of sample_period_s");
  if (!(refit_period_s >= sample_period_s && std::isfinite(refit_period_s)))
    throw InvalidParameter(check::join_key(prefix, "refit_period_s"), check::fmt(refit_period_s),
                           "[sample_period_s, inf)");
  check::positive(prefix, "horizon_s", horizon_s);
  if (horizon_steps() > kMaxSteps)
    throw InvalidParameter(check::join_key(prefix, "horizon_s"), check::fmt(horizon_s),
                           "at most " + std::to_string(kMaxSteps - 3) + " samples of sample_period_s");
  check::non_negative(prefix, "ridge", ridge);
  check::positive(prefix, "variance_inflation", variance_inflation);
}

ArForecaster::ArForecaster(const ArForecasterParams& params, std::string_view prefix) : p_(params) {
  p_.validate(prefix);
  n_window_ = p_.window_samples();
  n_steps_ = p_.horizon_steps();
  refit_every_ = std::max(1, static_cast<int>(std::lround(p_.refit_period_s / p_.sample_period_s)));
  const int m = p_.order + 1;
  A_.setZero(m, m);
  b_.setZero(m);
  w_.setZero(m);
  err2_mean_.fill(std::numeric_limits<double>::quiet_NaN());
}

double ArForecaster::sample(int back) const {
  int i = head_ - back;
  if (i < 0) i += ArForecasterParams::kMaxSamples + 1;
  return ring_[static_cast<std::size_t>(i)];
}

double ArForecaster::last_grid_time() const { return t_last_grid_; }

void ArForecaster::regression_row(int newest_back, VecN& row) const {
  // The row predicting sample `newest_back`: [1, x_{k-1}, ..., x_{k-p}].
  const int p = p_.order;
  row.resize(p + 1);
  row(0) = 1.0;
  for (int i = 1; i <= p; ++i) row(i) = sample(newest_back + i);
}

void ArForecaster::restart() {
  const ArForecasterParams p = p_;
  *this = ArForecaster(p);  // fixed-capacity members: no allocation
}

void ArForecaster::push(double t_s, double value) {
  if (!std::isfinite(t_s) || !std::isfinite(value)) {
    in_gap_ = have_prev_;
    return;
  }
  const double dt = p_.sample_period_s;
  if (in_gap_) {
    in_gap_ = false;
    if (t_s < t_prev_) return;
    // Bridge the gap on the forecast made at its start (file comment), or restart when the gap
    // is beyond the forecast's reach.
    const double u_end = (t_s - t_last_grid_) / dt;  // grid steps from the last grid sample
    if (!fitted_ || !forecast_valid_ || !(u_end <= static_cast<double>(n_steps_))) {
      restart();
      push(t_s, value);
      return;
    }
    const std::array<double, ArForecasterParams::kMaxSteps + 1> F = f_;  // from t_last_grid_
    const double t0 = t_last_grid_;
    const auto forecast_at = [&](double t) {  // linear between the grid forecasts, absolute (ref_ added back)
      const double u = std::clamp((t - t0) / dt, 0.0, static_cast<double>(n_steps_));
      const int j = std::min(static_cast<int>(std::floor(u)), n_steps_ - 1);
      const double s = u - j;
      return (1.0 - s) * F[static_cast<std::size_t>(j)] + s * F[static_cast<std::size_t>(j + 1)] + ref_;
    };
    const double ea = x_prev_ - forecast_at(t_prev_), eb = value - forecast_at(t_s);
    const double span = t_s - t_prev_;
    for (;;) {
      const double tg = static_cast<double>(k_next_) * dt;
      if (tg > t_s + 1e-9 * std::max(1.0, std::abs(t_s))) break;
      const double s = span > 0.0 ? std::clamp((tg - t_prev_) / span, 0.0, 1.0) : 1.0;
      add_grid_sample(forecast_at(tg) + (1.0 - s) * ea + s * eb, false);
      t_last_grid_ = tg;
      ++k_next_;
    }
    t_prev_ = t_s;
    x_prev_ = value;
    return;
  }
  if (!have_prev_) {
    have_prev_ = true;
    t_prev_ = t_s;
    x_prev_ = value;
    // First grid time at or after t_s.
    const long k = static_cast<long>(std::ceil(t_s / dt - 1e-9));
    k_next_ = std::max(k_next_, k);
    if (std::abs(static_cast<double>(k_next_) * dt - t_s) <= 1e-9 * std::max(1.0, std::abs(t_s))) {
      add_grid_sample(value);
      t_last_grid_ = static_cast<double>(k_next_) * dt;
      ++k_next_;
    }
    return;
  }
  if (t_s < t_prev_) return;  // out of order: ignored
  for (;;) {
    const double tg = static_cast<double>(k_next_) * dt;
    if (tg > t_s + 1e-9 * std::max(1.0, std::abs(t_s))) break;
    const double span = t_s - t_prev_;
    const double f = span > 0.0 ? std::clamp((tg - t_prev_) / span, 0.0, 1.0) : 1.0;
    add_grid_sample(x_prev_ + f * (value - x_prev_));
    t_last_grid_ = tg;
    ++k_next_;
  }
  t_prev_ = t_s;
  x_prev_ = value;
}

void ArForecaster::add_grid_sample(double x, bool measured) {
  if (!have_ref_) {
    have_ref_ = true;
    ref_ = x;
  }
  const int p = p_.order;
  head_ = (head_ + 1) % (ArForecasterParams::kMaxSamples + 1);
  ring_[static_cast<std::size_t>(head_)] = x - ref_;
  measured_[static_cast<std::size_t>(head_)] = measured;
  count_ = std::min(count_ + 1, ArForecasterParams::kMaxSamples + 1);
  ++total_;
  VecN r;
  // Add the row that predicts the new sample.
  if (count_ > p) {
    regression_row(0, r);
    const double y = sample(0);
    A_.noalias() += r * r.transpose();
    b_.noalias() += y * r;
    yy_ += y * y;
    ++rows_;
  }
  // Remove the row that predicted the sample now leaving the window (it is n_window_ back).
  if (rows_ > n_window_ - p) {
    const int back = n_window_ - p;  // rows kept: samples 0 .. back-1 as targets
    regression_row(back, r);
    const double y = sample(back);
    A_.noalias() -= r * r.transpose();
    b_.noalias() -= y * r;
    yy_ -= y * y;
    --rows_;
  }
  score_past_forecasts();
  if (rows_ >= 2 * (p + 1) && (!fitted_ || total_ % refit_every_ == 0)) refit();
  if (fitted_) forecast_grid();
}

void ArForecaster::refit() {
  const int m = p_.order + 1;
  MatN A = A_;
  const double scale = A.diagonal().tail(m - 1).mean();
  for (int i = 1; i < m; ++i) A(i, i) += p_.ridge * scale + 1e-300;
  const Eigen::LLT<MatN> llt(A);
  if (llt.info() != Eigen::Success) return;  // keep the previous fit
  const VecN w = llt.solve(b_);
  if (!w.allFinite()) return;
  w_ = w;
  // Residual variance: (y - R w)^T (y - R w) / (rows - m) = (yy - 2 w.b + w.A w) / dof.
  const double sse = yy_ - 2.0 * w_.dot(b_) + w_.dot(A_ * w_);
  s2_ = std::max(sse, 0.0) / std::max(1, rows_ - m);
  // Impulse response psi_0 = 1, psi_j = sum_i a_i psi_{j-i}; cumulative squares.
  std::array<double, ArForecasterParams::kMaxSteps + 1> psi{};
  psi[0] = 1.0;
  psi2_cum_[0] = 0.0;
  for (int j = 1; j <= n_steps_; ++j) {
    double s = 0.0;
    for (int i = 1; i <= p_.order && i <= j; ++i) s += w_(i) * psi[static_cast<std::size_t>(j - i)];
    psi[static_cast<std::size_t>(j)] = s;
    psi2_cum_[static_cast<std::size_t>(j)] =
        psi2_cum_[static_cast<std::size_t>(j - 1)] + psi[static_cast<std::size_t>(j - 1)] * psi[static_cast<std::size_t>(j - 1)];
  }
  fitted_ = true;
}

void ArForecaster::forecast_grid() {
  const int p = p_.order;
  // Recursion on a small local history: h[0..p-1] = x_k, x_{k-1}, ...; forecasts appended.
  std::array<double, ArForecasterParams::kMaxOrder + ArForecasterParams::kMaxSteps + 1> h{};
  // h index: position q holds x_{k + q - p + 1}... simpler: hist[i] = x_{k-(p-1)+i}, i < p.
  for (int i = 0; i < p; ++i) h[static_cast<std::size_t>(i)] = sample(p - 1 - i);
  f_[0] = h[static_cast<std::size_t>(p - 1)];
  double lo = f_[0], hi = f_[0];
  for (int i = 0; i < std::min(count_, n_window_); ++i) {
    lo = std::min(lo, sample(i));
    hi = std::max(hi, sample(i));
  }
  const double span = std::max(hi - lo, 1e-9);
  forecast_valid_ = true;
  for (int j = 1; j <= n_steps_; ++j) {
    double x = w_(0);
    const int last = p - 1 + j - 1;  // index of x_{k+j-1}
    for (int i = 1; i <= p; ++i) x += w_(i) * h[static_cast<std::size_t>(last - i + 1)];
    h[static_cast<std::size_t>(last + 1)] = x;
    f_[static_cast<std::size_t>(j)] = x;
    // An unstable fit runs away: a forecast beyond twice the window's range is not believed.
    if (!(x > lo - span && x < hi + span)) forecast_valid_ = false;
  }
  // Keep this forecast for scoring when its targets arrive.
  const auto slot = static_cast<std::size_t>(total_ % (n_steps_ + 1));
  past_[slot] = f_;
  past_valid_[slot] = forecast_valid_;
}

void ArForecaster::score_past_forecasts() {
  // The sample just added (index total_ - 1 in grid count, value sample(0)) is the j-step target
  // of the forecast made j grid samples ago.
  if (!measured_[static_cast<std::size_t>(head_)]) return;  // an imputed sample is no target
  const double x = sample(0);
  const double forget = 1.0 / static_cast<double>(n_window_);
  for (int j = 1; j <= n_steps_ && j < total_; ++j) {
    const auto slot = static_cast<std::size_t>((total_ - j) % (n_steps_ + 1));
    if (!past_valid_[slot]) continue;
    const double e = x - past_[slot][static_cast<std::size_t>(j)];
    const auto js = static_cast<std::size_t>(j);
    ++err_n_[js];
    // Mean square: an exact mean for the first window, then exponentially forgetting.
    const double a = std::max(forget, 1.0 / static_cast<double>(err_n_[js]));
    err2_sum_[js] = err_n_[js] == 1 ? e * e : (1.0 - a) * err2_sum_[js] + a * e * e;
    err2_mean_[js] = err2_sum_[js];
  }
  // The forecast stored in the slot being overwritten next is consumed; nothing else to do.
}

double ArForecaster::empirical_rms(int steps) const {
  if (steps < 1 || steps > n_steps_) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(err2_mean_[static_cast<std::size_t>(steps)]);
}

Eigen::VectorXd ArForecaster::coefficients() const { return w_.tail(p_.order); }

ArForecast ArForecaster::forecast(double t_s, double h_s) const {
  ArForecast out;
  if (!fitted_ || !forecast_valid_ || !std::isfinite(t_s) || !(h_s >= 0.0) ||
      h_s > p_.horizon_s + 1e-9 || !(t_s >= t_last_grid_ - 1e-9))
    return out;
  const double dt = p_.sample_period_s;
  // Position on the grid forecast: u = (t - t_k) / dt steps after the newest sample.
  const double u0 = (t_s - t_last_grid_) / dt;
  const double u1 = u0 + h_s / dt;
  if (u1 > static_cast<double>(n_steps_) - 2.0) return out;
  // Samples around the newest: g(-1) = x_{k-1}, g(j >= 0) = f_j.
  const auto g = [&](int j) { return j < 0 ? sample(-j) : f_[static_cast<std::size_t>(j)]; };
  // Cubic Hermite with fourth-order central-difference slopes at u: value and d/du (the slope
  // error is ~ (w dt)^4 / 30 of the rate, 0.1 % at w dt = 0.4, where Catmull-Rom's is 3 %).
  const auto slope = [&](int j) { return (g(j - 2) - 8.0 * g(j - 1) + 8.0 * g(j + 1) - g(j + 2)) / 12.0; };
  const auto interp = [&](double u, double& v, double& dv) {
    const int j = std::min(static_cast<int>(std::floor(u)), n_steps_ - 3);
    const double s = u - j;
    const double y0 = g(j), y1 = g(j + 1);
    const double m0 = slope(j), m1 = slope(j + 1);
    const double s2 = s * s, s3 = s2 * s;
    v = (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * m1;
    dv = (6 * s2 - 6 * s) * y0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * y1 + (3 * s2 - 2 * s) * m1;
  };
  double v0, dv0, v1, dv1;
  interp(u0, v0, dv0);
  interp(u1, v1, dv1);
  // Variance per grid step: model and empirical, the larger; linear in between.
  const auto var_step = [&](int j) {
    if (j <= 0) return 0.0;
    const double model = s2_ * psi2_cum_[static_cast<std::size_t>(j)];
    const double emp = err2_mean_[static_cast<std::size_t>(j)];
    return std::isfinite(emp) ? std::max(model, emp) : model;
  };
  const auto var_at = [&](double u) {
    const int j = static_cast<int>(std::floor(u));
    const double s = u - j;
    return (1.0 - s) * var_step(j) + s * var_step(j + 1);
  };
  // The displacement's error: both ends are forecasts from x_k whose errors grow with the horizon
  // and are positively correlated; its variance is taken as that of a forecast over the same
  // span, and at least var(u1) - var(u0).
  const double var = std::max(var_at(u1) - var_at(u0), var_at(u1 - u0));
  out.valid = true;
  out.value = v1 + ref_;
  out.rate = dv1 / dt;
  out.displacement = v1 - v0;
  out.sigma = std::sqrt(p_.variance_inflation * var);
  // Rate error: the difference of neighbouring step errors over a step, ~ sqrt(var_step(1)) / dt
  // growing with the horizon like the value's.
  const int j1 = std::max(1, static_cast<int>(std::ceil(u1)));
  out.rate_sigma = std::sqrt(p_.variance_inflation * (var_step(j1) + var_step(1))) / dt;
  return out;
}

}  // namespace ffibvs::estimation
