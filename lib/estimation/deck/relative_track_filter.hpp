#pragma once
/// \file relative_track_filter.hpp
/// Kalman filter of the pad's track along one or more axes of W, with the two GPS receivers'
/// slow errors and the UAV's dead-reckoning error as states, so that every measurement a real
/// system has (ship GPS/INS position and velocity, UAV GPS position, camera position of the pad
/// relative to the UAV) enters with its true error model. docs/deck-motion.md derives it.
///
/// Why. The paper's filters (source_filter.hpp) treat the GPS position error as white. The
/// receivers' errors are a first-order Gauss-Markov process with a correlation time of ~1100 s
/// and a stationary sigma of ~5 m (north, east) and ~9 m (down), 95 % common to both receivers:
/// white it is not, hence a NEES of 242 for 4 dof. And a camera fix turned into a pad position
/// with the UAV's GPS position inherits that receiver's error, so the pad velocity from the camera
/// alone swings with the UAV GPS's drift. Here:
///
/// State per axis (N = Order + 4), units m, m/s, ...:
///   x = [p, p', ..., p^(Order),  e_dr,  b_s,  b_u]
///   p      pad centre along the axis in W, and its derivatives (a derivative chain, the model of
///          derivative_chain_kf.hpp, driven by white noise of PSD q_psd on p^(Order+1))
///   e_dr   the UAV dead-reckoning error: dead-reckoned position minus true position (a random
///          walk of PSD q_dead_reckoning: the integral of the UAV velocity's white error)
///   b_s    the ship receiver's position error, b_u the UAV receiver's: a pair of Gauss-Markov
///          processes, b(t + dt) = phi b(t) + w, phi = exp(-dt / tau), stationary covariance
///          sigma^2 [[1, f], [f, 1]] (f: the common fraction of the variance), so
///          Q_b = (1 - phi^2) sigma^2 [[1, f], [f, 1]]
/// Measurements (z, its model, the noise it carries besides the states):
///   ship GPS position          z = p + b_s                    r_ship_pos (white part)
///   ship GPS/INS velocity      z = p'                         r_ship_vel
///   UAV GPS position - U_dr    z = b_u - e_dr                 r_uav_pos
///   camera (pad - UAV) + U_dr  z = p + e_dr                   per measurement (its geometry)
/// where U_dr is the UAV's dead-reckoned position at the measurement's time (dead_reckoning.hpp:
/// the caller forms z). The true UAV position is U_dr - e_dr, so the pad relative to the true UAV
/// is p - U_dr + e_dr, which the camera pins even when both GPS positions are biased by metres.
///
/// Prior: the chain is diffuse (position variance init_pos_var_m2, derivatives init_vel_var,
/// init_higher_var around 0) and every measurement is an update, so the first fixes set it with
/// the right correlations; the error states start at their stationary distribution, with
/// e_dr = b_u exactly (the dead reckoner starts at the first UAV GPS fix): cov(e_dr, .) = cov(b_u, .).
///
/// Time. The filter is advanced to the control tick by step(); a measurement of time t_m <= t is
/// applied at t through x(t_m) = F(t_m - t) x(t) (the chain run backwards, b scaled by
/// phi(t - t_m), e_dr held), the process noise over t - t_m neglected (as source_filter.hpp).
/// Axes > 1 share one covariance (same model, noise, schedule; measurements must give every axis
/// the same variance: the caller passes one variance per update). Fixed-size, no heap allocation.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string_view>

#include "core/error.hpp"
#include "estimation/derivative_chain_kf.hpp"

namespace ffibvs::estimation {

/// The two receivers' slow position errors along one group of axes.
struct GpsBiasModel {
  double sigma_m = 4.93;         ///< stationary standard deviation of each receiver's error [m] > 0
  double tau_s = 1100.0;         ///< correlation time [s] > 0 (Beard & McLain: 1100 s)
  double common_fraction = 0.95; ///< share of the variance common to both receivers, [0, 1)
  void validate(std::string_view prefix) const {
    check::positive(prefix, "sigma_m", sigma_m);
    check::positive(prefix, "tau_s", tau_s);
    if (!(common_fraction >= 0.0 && common_fraction < 1.0))
      throw InvalidParameter(check::join_key(prefix, "common_fraction"), check::fmt(common_fraction), "[0, 1)");
  }
};

/// Tuning of a RelativeTrackFilter (one group of axes).  Config keys <prefix>.<field>.
struct RelativeTrackParams {
  double q_psd = 1.0;              ///< chain driving-noise PSD [m^2/s^(2 Order + 1)] >= 0
  double init_pos_var_m2 = 1e4;    ///< diffuse prior of the pad position [m^2] > 0
  double init_vel_var = 100.0;     ///< prior of its rate [m^2/s^2] > 0
  double init_higher_var = 100.0;  ///< prior of every higher derivative > 0
  GpsBiasModel gps;                ///< the receivers' slow errors
  double r_ship_pos_m2 = 1e-4;     ///< white part of a ship GPS position [m^2] > 0
  double r_ship_vel_m2s2 = 0.0025; ///< ship GPS/INS velocity variance [m^2/s^2] > 0 (paper: 0.05 m/s)
  double r_uav_pos_m2 = 1e-4;      ///< white part of a UAV GPS position [m^2] > 0
  /// PSD of the dead-reckoning error's random walk [m^2/s]: sigma_v^2 x the UAV velocity's sample
  /// period (0.05 m/s at 10 Hz: 2.5e-4). >= 0.
  double q_dead_reckoning_m2_per_s = 2.5e-4;
  double gate_nis = 0.0;           ///< chi-square gate of every update (0 or inf: none) >= 0

  void validate(std::string_view prefix) const {
    check::non_negative(prefix, "q_psd", q_psd);
    check::positive(prefix, "init_pos_var_m2", init_pos_var_m2);
    check::positive(prefix, "init_vel_var", init_vel_var);
    check::positive(prefix, "init_higher_var", init_higher_var);
    gps.validate(check::join_key(prefix, "gps"));
    check::positive(prefix, "r_ship_pos_m2", r_ship_pos_m2);
    check::positive(prefix, "r_ship_vel_m2s2", r_ship_vel_m2s2);
    check::positive(prefix, "r_uav_pos_m2", r_uav_pos_m2);
    check::non_negative(prefix, "q_dead_reckoning_m2_per_s", q_dead_reckoning_m2_per_s);
    if (!(gate_nis >= 0.0))
      throw InvalidParameter(check::join_key(prefix, "gate_nis"), check::fmt(gate_nis), "[0, inf]");
  }
};

/// The filter (see the file comment). Order: highest derivative of the pad chain (>= 1).
template <int Order, int Axes>
class RelativeTrackFilter {
 public:
  using Chain = DerivativeChainKF<Order, 1>;
  static constexpr int kChain = Order + 1;       ///< chain states per axis
  static constexpr int kDr = kChain;             ///< index of e_dr
  static constexpr int kBs = kChain + 1;         ///< index of b_s
  static constexpr int kBu = kChain + 2;         ///< index of b_u
  static constexpr int N = kChain + 3;           ///< states per axis
  using Mat = Eigen::Matrix<double, N, N>;
  using State = Eigen::Matrix<double, N, Axes>;
  using AxisVec = Eigen::Matrix<double, Axes, 1>;

  /// Validates params (key prefix `prefix`).
  explicit RelativeTrackFilter(const RelativeTrackParams& params, std::string_view prefix = "track")
      : p_(params) {
    p_.validate(prefix);
    reset();
  }

  /// Back to the prior (no time).
  void reset() {
    x_.setZero();
    P_.setZero();
    P_(0, 0) = p_.init_pos_var_m2;
    P_(1, 1) = p_.init_vel_var;
    for (int k = 2; k < kChain; ++k) P_(k, k) = p_.init_higher_var;
    const double s2 = p_.gps.sigma_m * p_.gps.sigma_m, f = p_.gps.common_fraction;
    // [e_dr, b_s, b_u]: e_dr = b_u at the start.
    P_(kBs, kBs) = P_(kBu, kBu) = P_(kDr, kDr) = s2;
    P_(kBs, kBu) = P_(kBu, kBs) = f * s2;
    P_(kDr, kBu) = P_(kBu, kDr) = s2;
    P_(kDr, kBs) = P_(kBs, kDr) = f * s2;
    P_(kDr, kDr) += p_.r_uav_pos_m2;
    started_ = false;
  }

  /// Advances to t_s [s] (non-decreasing; the first call only sets the time).
  void predict_to(double t_s) {
    if (!started_) {
      started_ = true;
      t_ = t_s;
      return;
    }
    const double dt = t_s - t_;
    if (!(dt > 0.0)) return;
    t_ = t_s;
    // Chain block: F, Q of the derivative chain; e_dr: identity; b: phi.
    const auto c = Chain::transition_coefficients(dt);
    Mat F = Mat::Identity();
    for (int i = 0; i < kChain; ++i)
      for (int j = i + 1; j < kChain; ++j) F(i, j) = c[static_cast<std::size_t>(j - i)];
    const double phi = std::exp(-dt / p_.gps.tau_s);
    F(kBs, kBs) = F(kBu, kBu) = phi;
    x_ = (F * x_).eval();
    P_ = (F * P_ * F.transpose()).eval();
    P_.template topLeftCorner<kChain, kChain>() += Chain::process_noise(dt, p_.q_psd);
    P_(kDr, kDr) += p_.q_dead_reckoning_m2_per_s * dt;
    const double s2 = (1.0 - phi * phi) * p_.gps.sigma_m * p_.gps.sigma_m;
    P_(kBs, kBs) += s2;
    P_(kBu, kBu) += s2;
    P_(kBs, kBu) += p_.gps.common_fraction * s2;
    P_(kBu, kBs) += p_.gps.common_fraction * s2;
  }

  /// Ship GPS position (per axis) and/or velocity taken at t_m_s <= time(); NaN rows are skipped.
  /// Returns the update's result (NIS over both kinds and all axes).
  UpdateResult update_ship(double t_m_s, const AxisVec& pos_m, const AxisVec& vel_mps, bool use_pos, bool use_vel) {
    if (use_pos && use_vel) {
      Eigen::Matrix<double, 2, N> H;
      H.row(0) = back(t_m_s, unit_row(0) + unit_row(kBs));
      H.row(1) = back(t_m_s, unit_row(1));
      Eigen::Matrix<double, 2, Axes> Z;
      Z.row(0) = pos_m.transpose();
      Z.row(1) = vel_mps.transpose();
      Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
      R(0, 0) = p_.r_ship_pos_m2;
      R(1, 1) = p_.r_ship_vel_m2s2;
      return detail::joseph_update<N, Axes, 2, 2>(x_, P_, Z, H, R, p_.gate_nis, nullptr);
    }
    if (use_pos) return scalar_update(back(t_m_s, unit_row(0) + unit_row(kBs)), pos_m, p_.r_ship_pos_m2);
    if (use_vel) return scalar_update(back(t_m_s, unit_row(1)), vel_mps, p_.r_ship_vel_m2s2);
    return {};
  }

  /// UAV GPS position minus the dead-reckoned UAV position at t_m_s (both in W, per axis).
  UpdateResult update_uav_gps(double t_m_s, const AxisVec& gps_minus_dr_m) {
    return scalar_update(back(t_m_s, unit_row(kBu) - unit_row(kDr)), gps_minus_dr_m, p_.r_uav_pos_m2);
  }

  /// Camera: the pad relative to the true UAV, plus the dead-reckoned UAV position at t_m_s
  /// (per axis), with variance var_m2 (the same for every axis; > 0).
  UpdateResult update_camera(double t_m_s, const AxisVec& rel_plus_dr_m, double var_m2) {
    return scalar_update(back(t_m_s, unit_row(0) + unit_row(kDr)), rel_plus_dr_m, var_m2);
  }

  /// A direct measurement of the chain's k-th derivative (k < kChain), e.g. an INS heave rate.
  UpdateResult update_chain(double t_m_s, int k, const AxisVec& z, double var) {
    return scalar_update(back(t_m_s, unit_row(k)), z, var);
  }

  double time() const { return started_ ? t_ : std::numeric_limits<double>::quiet_NaN(); }
  bool started() const { return started_; }
  const State& x() const { return x_; }
  const Mat& P() const { return P_; }
  const RelativeTrackParams& params() const { return p_; }

  /// Pad position along axis a [m] and its derivatives: x()(k, a).
  /// The pad relative to the true UAV, given the dead-reckoned UAV position: p - U_dr + e_dr.
  AxisVec pad_from_uav(const AxisVec& u_dr_m) const {
    return (x_.row(0) + x_.row(kDr)).transpose() - u_dr_m;
  }
  /// Variance of pad_from_uav (every axis) [m^2].
  double pad_from_uav_var() const { return P_(0, 0) + P_(kDr, kDr) + 2.0 * P_(0, kDr); }

 private:
  static Eigen::Matrix<double, 1, N> unit_row(int i) {
    Eigen::Matrix<double, 1, N> r = Eigen::Matrix<double, 1, N>::Zero();
    r(i) = 1.0;
    return r;
  }
  /// h x(t_m) as a row on x(t): h F(t_m - t).
  Eigen::Matrix<double, 1, N> back(double t_m_s, const Eigen::Matrix<double, 1, N>& h) const {
    const double dt = t_m_s - t_;  // <= 0
    if (!(dt < 0.0)) return h;
    const auto c = Chain::transition_coefficients(dt);
    Eigen::Matrix<double, 1, N> out = h;
    for (int j = 0; j < kChain; ++j) {
      double s = 0.0;
      for (int i = 0; i <= j; ++i) s += h(i) * c[static_cast<std::size_t>(j - i)];
      out(j) = s;
    }
    const double phi = std::exp(dt / p_.gps.tau_s);  // E[b(t_m) | b(t)] = phi(t - t_m) b(t)
    out(kBs) = h(kBs) * phi;
    out(kBu) = h(kBu) * phi;
    return out;
  }
  UpdateResult scalar_update(const Eigen::Matrix<double, 1, N>& h, const AxisVec& z, double var) {
    Eigen::Matrix<double, 1, Axes> Z = z.transpose();
    Eigen::Matrix<double, 1, 1> R;
    R(0, 0) = var;
    return detail::joseph_update<N, Axes, 1, 1>(x_, P_, Z, h, R, p_.gate_nis, nullptr);
  }

  RelativeTrackParams p_;
  State x_ = State::Zero();
  Mat P_ = Mat::Zero();
  bool started_ = false;
  double t_ = 0.0;
};

}  // namespace ffibvs::estimation
