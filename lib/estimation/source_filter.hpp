#pragma once
/// \file source_filter.hpp
/// One Kalman filter per measurement source (the GPS/INS filter and the camera filter of the
/// paper's Fig. 5): north and east, two independent derivative chains on the pad's horizontal
/// position in W and its derivatives, held as one DerivativeChainKF<Order, 2> (their
/// covariances are identical, see derivative_chain_kf.hpp).  Rules (docs/estimation.md,
/// "Source filters"):
///  - Buffering: add() buffers; step(t) uses the buffered measurement if its time t_m <= t
///    (a measurement taken between two steps is used at the next one, as in the paper).  Only
///    one is kept: if several arrive before a step, the one with the latest t_m is used and the
///    others are counted as `superseded`.  One update per source per step: constant cost, one
///    NIS per step.
///  - Age: the measurement is applied at the step time t with H = H_sel F(t_m - t) (it
///    observes x(t_m) = F(t_m - t) x(t); the process noise over |t - t_m| is neglected), which
///    removes the lag bias v (t - t_m) that using it "as if taken at t" would leave.
///  - Pseudo-measurement: every step with dt > 0 also applies 0 = p^(Order) + v_pseudo,
///    v_pseudo ~ N(0, r_pseudo), stacked with the measurement (the paper's y = [x, y, x', y', 0,
///    0]) or alone when no measurement was used (or it was gated).  r_pseudo = +inf disables it.
///  - Out of order: a measurement with t_m <= the time of the last one used is rejected at
///    add() and counted (`out_of_order`); non-finite ones are counted as `invalid`.
///  - NIS / gate: the NIS of the measurement (both axes, the pseudo row excluded: it is a
///    modelling device, not data) is reported; with gate_nis > 0 (finite) a measurement whose
///    NIS exceeds it is not applied (only the pseudo-measurement is) and counted (`gated`).
///  - Liveness: live at t when initialised and t - (time of the last accepted measurement)
///    <= timeout_s.  A measurement arriving after such a silence (t_m - t_last_accepted >
///    timeout_s), and the first one ever, (re)initialises the filter: state from the
///    measurement (measured derivatives; the others 0), covariance diag(init_pos_var_m2,
///    init_vel_var, init_higher_var, ...), then predicted from t_m to t.
/// Fixed-size, no heap allocation.

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "estimation/derivative_chain_kf.hpp"
#include "estimation/measurements.hpp"

namespace ffibvs::estimation {

/// Tuning of one source filter.  Config keys: <prefix>.<field name>.
/// Units for the default Order = 5; for another Order replace 5 by Order.
struct SourceParams {
  /// Spectral density of the white noise on d/dt p^(Order), per axis [m^2/s^(2*Order+1)]
  /// (= m^2/s^11 for Order 5).  >= 0; 0 = a deterministic polynomial.
  double q_psd = 1.0e4;
  /// Variance of one position measurement, per axis [m^2].  > 0.
  double r_pos_m2 = 0.21 * 0.21;
  /// Variance of one velocity measurement, per axis [m^2/s^2].  > 0.  GPS only: a
  /// position-only source (camera) ignores it.
  double r_vel_m2s2 = 0.05 * 0.05;
  /// Variance of the zero pseudo-measurement of the highest derivative, applied once per
  /// step [m^2/s^(2*Order)].  In (0, +inf]; +inf disables the pseudo-measurement.
  double r_pseudo = 100.0;
  /// A source whose last accepted measurement is older than this is not live [s].  > 0.
  double timeout_s = 1.0;
  /// Chi-square gate on the measurement NIS (dof 2 x measured derivatives).  [0, +inf];
  /// 0 or +inf = no gate.
  double gate_nis = 0.0;
  /// Initial position variance (state set to the first measurement) [m^2].  > 0; should be
  /// >= r_pos_m2.
  double init_pos_var_m2 = 0.25;
  /// Initial velocity variance [m^2/s^2] (state = measured velocity, or 0 for a position-only
  /// source: then it must cover the ship's speed).  > 0.
  double init_vel_var = 0.01;
  /// Initial variance of every derivative of order >= 2 (state 0), each in its own units
  /// [m^2/s^(2k)].  > 0.
  double init_higher_var = 100.0;

  /// Defaults for the ship's GPS/INS (= a default-constructed SourceParams): velocity sigma
  /// 0.05 m/s (paper), position sigma 0.21 m; q_psd and r_pseudo chosen on the Table-1 ship
  /// (5.14 m/s + surge/sway, 10 Hz; see docs/estimation.md), to be tuned.
  static SourceParams gps_defaults() { return SourceParams{}; }

  /// Defaults for the camera (pad position in W, sigma 0.1 m).
  static SourceParams camera_defaults() {
    SourceParams p;
    p.q_psd = 1.0e4;
    p.r_pos_m2 = 0.1 * 0.1;
    p.r_vel_m2s2 = 1.0;  // unused by a position-only source
    p.r_pseudo = 100.0;
    p.timeout_s = 1.0;
    p.gate_nis = 0.0;
    p.init_pos_var_m2 = 0.04;
    p.init_vel_var = 100.0;
    p.init_higher_var = 100.0;
    return p;
  }

  /// Checks every field (see each field's comment), naming the key prefix + "." + field.
  void validate(std::string_view prefix) const {
    check::non_negative(prefix, "q_psd", q_psd);
    check::positive(prefix, "r_pos_m2", r_pos_m2);
    check::positive(prefix, "r_vel_m2s2", r_vel_m2s2);
    if (!(r_pseudo > 0.0))  // +inf allowed (= off), NaN rejected
      throw InvalidParameter(check::join_key(prefix, "r_pseudo"), check::fmt(r_pseudo),
                             "(0, inf]");
    check::positive(prefix, "timeout_s", timeout_s);
    if (!(gate_nis >= 0.0))  // +inf allowed (= no gate), NaN rejected
      throw InvalidParameter(check::join_key(prefix, "gate_nis"), check::fmt(gate_nis),
                             "[0, inf]");
    check::positive(prefix, "init_pos_var_m2", init_pos_var_m2);
    check::positive(prefix, "init_vel_var", init_vel_var);
    check::positive(prefix, "init_higher_var", init_higher_var);
  }
};

/// What happened to the measurements given to a SourceFilter, since construction / reset().
struct SourceCounters {
  std::uint64_t received = 0;         ///< add() calls
  std::uint64_t invalid = 0;          ///< rejected at add(): non-finite time or value
  std::uint64_t out_of_order = 0;     ///< rejected at add(): t_m <= time of the last one used
  std::uint64_t superseded = 0;       ///< dropped: a later one was buffered before the step
  std::uint64_t initialisations = 0;  ///< (re)initialisations from a measurement
  std::uint64_t accepted = 0;         ///< measurement updates applied
  std::uint64_t gated = 0;            ///< measurements rejected by the NIS gate
};

/// What one SourceFilter::step did.
struct SourceStepReport {
  bool initialised = false;  ///< (re)initialised from a measurement at this step
  bool updated = false;      ///< a measurement update was applied
  bool gated = false;        ///< a measurement was rejected by the gate
  /// NIS of the measurement processed this step (both axes, pseudo row excluded); NaN when
  /// none was (an initialising measurement has none).
  double nis = std::numeric_limits<double>::quiet_NaN();
  int dof = 0;     ///< degrees of freedom of `nis` (2 x measured derivatives), 0 if none
  bool live = false;  ///< live after this step
};

/// Kalman filter of one source: north and east, each a DerivativeChainKF<Order> chain, fed by
/// `Measurement` (PositionVelocityMeasurement or PositionMeasurement); rules in the file
/// comment.  The two axes share one covariance (same model, noise and schedule: see
/// derivative_chain_kf.hpp), so they are held as one DerivativeChainKF<Order, 2>.  Time is the
/// caller's: step(t) must be called with non-decreasing t.
template <int Order, class Measurement>
class SourceFilter {
 public:
  using Traits = MeasurementTraits<Measurement>;
  using KF = DerivativeChainKF<Order, 2>;
  using Vec = typename KF::Vec;
  using Mat = typename KF::Mat;
  using State = typename KF::State;
  static constexpr int N = KF::N;
  static constexpr int kMeas = Traits::kDerivatives;  ///< measured derivatives per axis
  static_assert(Order >= kMeas,
                "SourceFilter: the pseudo-measured highest derivative must not be measured");

  /// Validates `params` with key prefix `key_prefix` (throws InvalidParameter).
  explicit SourceFilter(const SourceParams& params, std::string_view key_prefix = "source")
      : params_(params) {
    params_.validate(key_prefix);
  }

  /// Buffers a measurement for the next step (see the file comment for the rules).
  void add(const Measurement& m) {
    ++counters_.received;
    if (!Traits::finite(m)) {
      ++counters_.invalid;
      return;
    }
    if (any_used_ && m.t_s <= t_last_used_) {
      ++counters_.out_of_order;
      return;
    }
    if (pending_valid_) {
      ++counters_.superseded;  // one of the two is dropped
      if (m.t_s <= pending_.t_s) return;
    }
    pending_ = m;
    pending_valid_ = true;
  }

  /// Advances to t_s [s] (>= time()) and processes the buffered measurement.
  SourceStepReport step(double t_s) {
    const double dt = initialised_ ? t_s - t_state_ : 0.0;
    return step(t_s, KF::process_noise(dt, 1.0), nullptr);
  }

  /// As step(t_s), with the unit-PSD process noise Q_unit = KF::process_noise(t_s - time(), 1)
  /// supplied by the caller (shared between sources; ignored while uninitialised).  If `cross`
  /// is not null it is a cross-covariance E[e e_other^T] of this filter's (predicted) error
  /// with another estimate's, replaced by (I - K H) cross for this step's update(s) (left
  /// unchanged by a (re)initialisation: the caller resets it).
  SourceStepReport step(double t_s, const Mat& Q_unit, Mat* cross) {
    if (initialised_ && !(t_s >= t_state_))
      throw std::invalid_argument("SourceFilter::step: time went backwards (" +
                                  check::fmt(t_s) + " < " + check::fmt(t_state_) + ")");
    SourceStepReport rep;
    const bool have = pending_valid_ && pending_.t_s <= t_s;
    if (have) {
      pending_valid_ = false;
      t_last_used_ = pending_.t_s;
      any_used_ = true;
    }
    if (have && (!initialised_ || pending_.t_s - t_last_accepted_ > params_.timeout_s)) {
      initialise(pending_, t_s);
      rep.initialised = true;
    } else if (initialised_) {
      const double dt = t_s - t_state_;
      kf_.predict(dt, (params_.q_psd * Q_unit).eval());
      t_state_ = t_s;
      const bool pseudo = pseudo_enabled() && dt > 0.0;
      bool applied = false;
      if (have) applied = measurement_update(pending_, t_s, pseudo, rep, cross);
      if (!applied && pseudo) pseudo_update(cross);
    }
    live_ = initialised_ && t_s - t_last_accepted_ <= params_.timeout_s;
    rep.live = live_;
    return rep;
  }

  /// Back to uninitialised, buffer and counters cleared.
  void reset() { *this = SourceFilter(params_, Skip{}); }

  bool initialised() const { return initialised_; }
  /// Live as of the last step.
  bool live() const { return live_; }
  /// Time of the state [s] (NaN before initialisation).
  double time() const { return initialised_ ? t_state_ : std::numeric_limits<double>::quiet_NaN(); }
  /// Time of validity of the last accepted measurement (or the initialising one) [s].
  double last_accepted_time() const { return t_last_accepted_; }
  /// The filter: column 0 = north, 1 = east; one covariance for both.
  const KF& filter() const { return kf_; }
  /// State of axis a (0 = north, 1 = east): [p m, p' m/s, ..., p^(Order) m/s^Order] in W.
  Vec x(int a) const { return kf_.x(a); }
  /// Error covariance of each axis' state.
  const Mat& P() const { return kf_.P(); }
  const SourceParams& params() const { return params_; }
  const SourceCounters& counters() const { return counters_; }
  /// True when a measurement is buffered for a coming step.
  bool has_pending() const { return pending_valid_; }

 private:
  struct Skip {};
  SourceFilter(const SourceParams& params, Skip) : params_(params) {}

  bool pseudo_enabled() const { return std::isfinite(params_.r_pseudo); }

  void initialise(const Measurement& m, double t_s) {
    Mat P0 = Mat::Zero();
    P0(0, 0) = params_.init_pos_var_m2;
    P0(1, 1) = params_.init_vel_var;
    for (int k = 2; k < N; ++k) P0(k, k) = params_.init_higher_var;
    State x0 = State::Zero();
    for (int a = 0; a < 2; ++a)
      for (int k = 0; k < kMeas; ++k) x0(k, a) = Traits::value(m, a, k);
    kf_.reset(x0, P0);
    if (t_s > m.t_s) kf_.predict(t_s - m.t_s, params_.q_psd);
    t_state_ = t_s;
    t_last_accepted_ = m.t_s;
    initialised_ = true;
    ++counters_.initialisations;
  }

  /// Gate test and update with measurement m taken at m.t_s, applied at t_s; returns true
  /// when the measurement (with the pseudo row if `pseudo`) was applied.
  bool measurement_update(const Measurement& m, double t_s, bool pseudo, SourceStepReport& rep,
                          Mat* cross) {
    // Rows 0..kMeas-1 of F(t_m - t): the measured derivatives at t_m as functions of x(t).
    const std::array<double, N> c = KF::transition_coefficients(m.t_s - t_s);
    constexpr int M = kMeas + 1;  // measured rows, then the pseudo row
    Eigen::Matrix<double, M, N> H = Eigen::Matrix<double, M, N>::Zero();
    for (int k = 0; k < kMeas; ++k)
      for (int j = k; j < N; ++j) H(k, j) = c[j - k];
    H(kMeas, N - 1) = 1.0;
    Eigen::Matrix<double, M, 2> z = Eigen::Matrix<double, M, 2>::Zero();
    for (int a = 0; a < 2; ++a)
      for (int k = 0; k < kMeas; ++k) z(k, a) = Traits::value(m, a, k);
    Eigen::Matrix<double, M, M> R = Eigen::Matrix<double, M, M>::Zero();
    R(0, 0) = params_.r_pos_m2;
    if constexpr (kMeas > 1) R(1, 1) = params_.r_vel_m2s2;
    R(kMeas, kMeas) = params_.r_pseudo;
    UpdateResult u;
    if (pseudo) {
      u = kf_.template update<M, kMeas>(z, H, R, params_.gate_nis, cross);
    } else {
      u = kf_.template update<kMeas>(z.template topRows<kMeas>(),
                                     H.template topRows<kMeas>().eval(),
                                     R.template topLeftCorner<kMeas, kMeas>(), params_.gate_nis,
                                     cross);
    }
    rep.nis = u.nis;
    rep.dof = u.dof;
    if (u.accepted) {
      rep.updated = true;
      ++counters_.accepted;
      t_last_accepted_ = m.t_s;
      return true;
    }
    if (std::isfinite(u.nis)) {  // finite NIS and not accepted: the gate rejected it
      rep.gated = true;
      ++counters_.gated;
    }
    return false;
  }

  void pseudo_update(Mat* cross) {
    Eigen::Matrix<double, 1, N> H = Eigen::Matrix<double, 1, N>::Zero();
    H(0, N - 1) = 1.0;
    kf_.template update<1>(Eigen::Matrix<double, 1, 2>::Zero(), H,
                           Eigen::Matrix<double, 1, 1>::Constant(params_.r_pseudo), 0.0,
                           cross);
  }

  SourceParams params_;
  KF kf_;
  SourceCounters counters_;
  Measurement pending_{};
  bool pending_valid_ = false;
  bool initialised_ = false;
  bool live_ = false;
  bool any_used_ = false;
  double t_state_ = 0.0;
  double t_last_used_ = 0.0;
  double t_last_accepted_ = 0.0;
};

/// The paper's two filters (constant crackle).
using GpsFilter = SourceFilter<5, PositionVelocityMeasurement>;
using CameraFilter = SourceFilter<5, PositionMeasurement>;

}  // namespace ffibvs::estimation
