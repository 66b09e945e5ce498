#include "estimation/deck/deck_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/error.hpp"

namespace ffibvs::estimation {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The ship's down position and velocity may be NaN (not available): apply_ship skips them.
bool finite(const DeckShipSample& s) {
  return std::isfinite(s.t_s) && s.p_W_m.head<2>().allFinite() && s.v_W_mps.head<2>().allFinite();
}
bool finite(const DeckUavSample& s) { return std::isfinite(s.t_s) && s.p_W_m.allFinite() && s.v_W_mps.allFinite(); }
bool finite(const DeckCameraFix& f) {
  const bool att = !f.has_attitude ||
                   (std::isfinite(f.roll_rad) && std::isfinite(f.pitch_rad) && f.var_attitude_rad2 > 0.0 &&
                    std::isfinite(f.var_attitude_rad2));
  return std::isfinite(f.t_s) && f.p_W_pad_from_uav_m.allFinite() && f.var_W_m2.allFinite() &&
         (f.var_W_m2.array() > 0.0).all() && att;
}
// A deck attitude that no deck reaches: |roll|, |pitch| beyond 60 degrees is a bad sample.
bool plausible_attitude(double roll, double pitch) {
  return std::abs(roll) < deg2rad(60.0) && std::abs(pitch) < deg2rad(60.0);
}
}  // namespace

void DeckAttitudeParams::validate(std::string_view prefix) const {
  check::non_negative(prefix, "q_psd", q_psd);
  check::positive(prefix, "r_ins_rad2", r_ins_rad2);
  check::positive(prefix, "init_var_rad2", init_var_rad2);
  check::positive(prefix, "init_rate_var", init_rate_var);
  if (!(gate_nis >= 0.0))
    throw InvalidParameter(check::join_key(prefix, "gate_nis"), check::fmt(gate_nis), "[0, inf]");
}

RelativeTrackParams DeckEstimatorParams::horizontal_defaults() {
  RelativeTrackParams p;
  p.q_psd = 1.0;
  p.gps.sigma_m = 4.93;  // 0.21 m at 1 s with k = 1/1100 1/s: 0.21 / sqrt(1 - exp(-2/1100))
  p.gps.tau_s = 1100.0;
  p.gps.common_fraction = 0.95;
  return p;
}

RelativeTrackParams DeckEstimatorParams::vertical_defaults() {
  RelativeTrackParams p;
  p.q_psd = 20.0;        // the deck's heave: ~5 m/s^2 peaks at ~1 rad/s
  p.gps.sigma_m = 9.38;  // 0.40 m at 1 s with k = 1/1100 1/s
  p.gps.tau_s = 1100.0;
  p.gps.common_fraction = 0.95;
  return p;
}

void DeckEstimatorParams::validate(std::string_view prefix) const {
  horizontal.validate(check::join_key(prefix, "horizontal"));
  vertical.validate(check::join_key(prefix, "vertical"));
  attitude.validate(check::join_key(prefix, "attitude"));
  height_forecast.validate(check::join_key(prefix, "height_forecast"));
  attitude_forecast.validate(check::join_key(prefix, "attitude_forecast"));
  check::positive(prefix, "ship_timeout_s", ship_timeout_s);
  check::positive(prefix, "camera_timeout_s", camera_timeout_s);
  check::positive(prefix, "ins_timeout_s", ins_timeout_s);
  check::positive(prefix, "valid_sigma_m", valid_sigma_m);
}

DeckEstimator::DeckEstimator(const DeckEstimatorParams& params)
    : p_((params.validate("estimator.deck"), params)),
      h_(p_.horizontal, "estimator.deck.horizontal"),
      v_(p_.vertical, "estimator.deck.vertical"),
      fc_height_(p_.height_forecast, "estimator.deck.height_forecast"),
      fc_roll_(p_.attitude_forecast, "estimator.deck.attitude_forecast"),
      fc_pitch_(p_.attitude_forecast, "estimator.deck.attitude_forecast") {}

void DeckEstimator::add(const DeckShipSample& s) {
  if (!finite(s)) {
    ++counters_.rejected;
    return;
  }
  ++counters_.ship;
  q_ship_.push(s);
}
void DeckEstimator::add(const DeckUavSample& s) {
  if (!finite(s)) {
    ++counters_.rejected;
    return;
  }
  ++counters_.uav;
  q_uav_.push(s);
}
void DeckEstimator::add(const DeckCameraFix& f) {
  if (!finite(f)) {
    ++counters_.rejected;
    return;
  }
  ++counters_.camera;
  q_cam_.push(f);
}

void DeckEstimator::count(DeckSourceStatus& st, const UpdateResult& r) {
  if (r.dof == 0) return;
  if (!r.accepted) {
    ++counters_.gated;
    return;
  }
  st.updated = true;
  if (std::isfinite(r.nis)) {
    st.nis = std::isfinite(st.nis) ? st.nis + r.nis : r.nis;
    st.nis_dof += r.dof;
  }
}

void DeckEstimator::apply_uav(const DeckUavSample& s) {
  // The dead reckoner integrates every sample; its GPS position ties e_dr and b_u.
  dr_.add(s.t_s, s.p_W_m, s.v_W_mps);
  const Vec3 u_dr = dr_.position_at(s.t_s);
  if (!u_dr.allFinite()) return;
  const Vec3 z = s.p_W_m - u_dr;
  UpdateResult rh = h_.update_uav_gps(s.t_s, z.head<2>());
  UpdateResult rv = v_.update_uav_gps(s.t_s, Eigen::Matrix<double, 1, 1>(z.z()));
  count(est_.uav, rh);
  count(est_.uav, rv);
  t_uav_ = s.t_s;
}

void DeckEstimator::apply_ship(const DeckShipSample& s) {
  count(est_.ship, h_.update_ship(s.t_s, s.p_W_m.head<2>(), s.v_W_mps.head<2>(), true, true));
  // The down channel takes what the sample has (a receiver without altitude gives NaN d).
  count(est_.ship, v_.update_ship(s.t_s, Eigen::Matrix<double, 1, 1>(s.p_W_m.z()),
                                  Eigen::Matrix<double, 1, 1>(s.v_W_mps.z()), std::isfinite(s.p_W_m.z()),
                                  std::isfinite(s.v_W_mps.z())));
  t_ship_ = s.t_s;
  have_pad_ = true;
  if (std::isfinite(s.roll_rad) && std::isfinite(s.pitch_rad) && plausible_attitude(s.roll_rad, s.pitch_rad)) {
    attitude_update(s.t_s, s.roll_rad, s.pitch_rad, p_.attitude.r_ins_rad2, est_.ins);
    t_ins_ = s.t_s;
  }
}

void DeckEstimator::apply_camera(const DeckCameraFix& f) {
  const Vec3 u_dr = dr_.position_at(f.t_s);
  if (!u_dr.allFinite()) return;  // no navigation yet: the fix cannot be placed
  const Vec3 z = f.p_W_pad_from_uav_m + u_dr;
  // North and east share one covariance: one variance for both (their mean).
  const double var_ne = 0.5 * (f.var_W_m2.x() + f.var_W_m2.y());
  count(est_.camera, h_.update_camera(f.t_s, z.head<2>(), var_ne));
  count(est_.camera, v_.update_camera(f.t_s, Eigen::Matrix<double, 1, 1>(z.z()), f.var_W_m2.z()));
  t_cam_ = f.t_s;
  have_pad_ = true;
  if (f.has_attitude && plausible_attitude(f.roll_rad, f.pitch_rad)) {
    attitude_update(f.t_s, f.roll_rad, f.pitch_rad, f.var_attitude_rad2, est_.camera);
    t_cam_att_ = f.t_s;
  }
}

void DeckEstimator::attitude_update(double t_m, double roll, double pitch, double var, DeckSourceStatus& st) {
  using Att = Attitude;
  if (!att_started_) {
    Att::State x0 = Att::State::Zero();
    x0(0, 0) = roll;
    x0(0, 1) = pitch;
    Att::Mat P0 = Att::Mat::Zero();
    P0(0, 0) = var;
    for (int k = 1; k < Att::N; ++k) P0(k, k) = p_.attitude.init_rate_var;
    att_.reset(x0, P0);
    att_.predict(t_ - t_m, Att::process_noise(t_ - t_m, p_.attitude.q_psd));
    att_started_ = true;
    have_attitude_ = true;
    t_att_ = t_;
    return;
  }
  // Back-dated to t_m: H = e_0^T F(t_m - t).
  const auto c = Att::transition_coefficients(t_m - t_att_);
  Eigen::Matrix<double, 1, Att::N> H;
  for (int j = 0; j < Att::N; ++j) H(0, j) = c[static_cast<std::size_t>(j)];
  Eigen::Matrix<double, 1, 2> z(roll, pitch);
  Eigen::Matrix<double, 1, 1> R;
  R(0, 0) = var;
  count(st, att_.update<1>(z, H, R, p_.attitude.gate_nis));
}

DeckEstimate DeckEstimator::step(double t_s) {
  if (!std::isfinite(t_s) || (started_ && t_s < t_))
    throw std::invalid_argument("DeckEstimator::step: time must be finite and non-decreasing (" +
                                check::fmt(t_s) + " after " + check::fmt(t_) + ")");
  started_ = true;
  t_ = t_s;
  est_.ship = est_.camera = est_.ins = est_.uav = DeckSourceStatus{};
  h_.predict_to(t_s);
  v_.predict_to(t_s);
  if (att_started_ && t_s > t_att_) {
    att_.predict(t_s - t_att_, Attitude::process_noise(t_s - t_att_, p_.attitude.q_psd));
    t_att_ = t_s;
  }
  // Due measurements, navigation first (the camera fix and the GPS tie need the dead reckoner up
  // to their time), each source in arrival order; the rest stay buffered.
  const auto drain = [&](auto& q, auto&& apply) {
    int kept = 0;
    for (int i = 0; i < q.n; ++i) {
      const auto& m = q.items[static_cast<std::size_t>(i)];
      if (m.t_s <= t_s) apply(m);
      else q.items[static_cast<std::size_t>(kept++)] = m;
    }
    q.n = kept;
  };
  drain(q_uav_, [&](const DeckUavSample& s) { apply_uav(s); });
  if (dr_.started()) {
    drain(q_ship_, [&](const DeckShipSample& s) { apply_ship(s); });
    drain(q_cam_, [&](const DeckCameraFix& f) { apply_camera(f); });
  }
  fill_estimate(t_s);
  // The height forecaster sees the integral of the estimated heave rate, not the estimated down
  // position: the absolute position is unobservable (both receivers' common error) and its optimal
  // estimate wanders with half that error's increments; the rate is measured (INS, camera + dead
  // reckoning) and its integral is the heave displacement to within centimetres.
  // A forecaster is fed only while a source measures its signal: a measurement within one of its
  // grid steps. Otherwise it is told of a gap (NaN), never given the filter's free prediction,
  // which the derivative chain runs away with within a second (docs/deck-motion.md, "Gaps").
  constexpr double kGap = std::numeric_limits<double>::quiet_NaN();
  if (est_.valid) {
    const bool measured = t_s - std::max(t_ship_, t_cam_) <= p_.height_forecast.sample_period_s;
    if (!measured) {
      heave_gap_ = have_heave_;
      fc_height_.push(t_s, kGap);
    } else {
      if (heave_gap_) {
        // Resume where the forecast says the heave went meanwhile (the free prediction of the
        // rate is not integrated): the gap is then bridged without a step.
        const ArForecast g = fc_height_.forecast(t_s, 0.0);
        if (g.valid) heave_int_m_ = g.value;
        heave_gap_ = false;
      } else if (have_heave_) {
        heave_int_m_ += 0.5 * (t_s - t_heave_) * (est_.vd_pad_mps + vd_prev_);
      }
      have_heave_ = true;
      t_heave_ = t_s;
      vd_prev_ = est_.vd_pad_mps;
      fc_height_.push(t_s, heave_int_m_);
    }
  }
  if (have_attitude_) {
    const bool measured = t_s - std::max(t_ins_, t_cam_att_) <= p_.attitude_forecast.sample_period_s;
    fc_roll_.push(t_s, measured ? est_.roll_rad : kGap);
    fc_pitch_.push(t_s, measured ? est_.pitch_rad : kGap);
  }
  return est_;
}

void DeckEstimator::fill_estimate(double t_s) {
  DeckEstimate& e = est_;
  e.t_s = t_s;
  const auto& xh = h_.x();
  const auto& Ph = h_.P();
  e.p_pad_NE_m = xh.row(0).transpose();
  e.v_pad_NE_mps = xh.row(1).transpose();
  e.a_pad_NE_mps2 = xh.row(2).transpose();
  e.var_p_NE_m2 = Ph(0, 0);
  e.var_v_NE_m2s2 = Ph(1, 1);
  e.cov_pv_NE_m2s = Ph(0, 1);
  e.valid = have_pad_ && dr_.started() && Ph(0, 0) <= p_.valid_sigma_m * p_.valid_sigma_m;
  const Vec3 u_dr = dr_.position_at(t_s);
  if (u_dr.allFinite()) {
    e.pad_from_uav_NE_m = h_.pad_from_uav(u_dr.head<2>());
    e.height_m = v_.pad_from_uav(Eigen::Matrix<double, 1, 1>(u_dr.z()))(0);
  }
  e.var_pad_from_uav_NE_m2 = h_.pad_from_uav_var();
  e.var_height_m2 = v_.pad_from_uav_var();
  const auto& xv = v_.x();
  const auto& Pv = v_.P();
  e.d_pad_m = xv(0, 0);
  e.vd_pad_mps = xv(1, 0);
  e.ad_pad_mps2 = xv(2, 0);
  e.var_d_m2 = Pv(0, 0);
  e.var_vd_m2s2 = Pv(1, 1);
  constexpr double kNever = std::numeric_limits<double>::infinity();
  e.ship.age_s = have_pad_ ? t_s - t_ship_ : kNever;
  e.camera.age_s = t_s - t_cam_;
  e.ins.age_s = t_s - t_ins_;
  e.uav.age_s = t_s - t_uav_;
  e.ship.live = e.ship.age_s <= p_.ship_timeout_s;
  e.camera.live = e.camera.age_s <= p_.camera_timeout_s;
  e.ins.live = e.ins.age_s <= p_.ins_timeout_s;
  e.uav.live = e.uav.age_s <= p_.ship_timeout_s;
  // The attitude is known while a source measures it: the INS, or the camera's deck attitude.
  e.attitude_valid = have_attitude_ && (e.ins.live || t_s - t_cam_att_ <= p_.camera_timeout_s);
  if (have_attitude_) {
    e.roll_rad = att_.x()(0, 0);
    e.pitch_rad = att_.x()(0, 1);
    e.roll_rate_radps = att_.x()(1, 0);
    e.pitch_rate_radps = att_.x()(1, 1);
    e.var_attitude_rad2 = att_.P()(0, 0);
    e.var_attitude_rate = att_.P()(1, 1);
  }
}

DeckForecast DeckEstimator::forecast(double h_s) const {
  DeckForecast f;
  f.h_s = h_s;
  const DeckEstimate& e = est_;
  if (!e.valid || !(h_s >= 0.0)) return f;
  const ArForecast d = fc_height_.forecast(e.t_s, h_s);
  const ArForecast d0 = fc_height_.forecast(e.t_s, 0.0);
  if (!d.valid || !d0.valid) return f;
  // The forecaster's displacement from now, on the filter's estimate of now. Its rate: the
  // forecast's, corrected by the filter's present rate minus the forecast's present rate (the
  // filter sees the INS velocity directly), a correction that fades over ~1 s.
  f.valid = true;
  f.d_pad_m = e.d_pad_m + d.displacement;
  f.sigma_d_m = std::sqrt(e.var_d_m2 + d.sigma * d.sigma);
  f.vd_pad_mps = d.rate + (e.vd_pad_mps - d0.rate) * std::exp(-h_s / 1.0);
  f.sigma_vd_mps = std::sqrt(e.var_vd_m2s2 + d.rate_sigma * d.rate_sigma);
  if (e.attitude_valid) {
    const ArForecast r = fc_roll_.forecast(e.t_s, h_s), p = fc_pitch_.forecast(e.t_s, h_s);
    if (r.valid && p.valid) {
      f.attitude_valid = true;
      f.roll_rad = e.roll_rad + r.displacement;
      f.pitch_rad = e.pitch_rad + p.displacement;
      f.sigma_attitude_rad = std::sqrt(e.var_attitude_rad2 + std::max(r.sigma * r.sigma, p.sigma * p.sigma));
    }
  }
  return f;
}

}  // namespace ffibvs::estimation
