#include "replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/error.hpp"
#include "formats/log_format.hpp"
#include "stack/feed.hpp"

namespace ffibvs::replay {

double pad_nees(const estimation::PadEstimate& e, const Vec2& p_true_NE_m, const Vec2& v_true_NE_mps) {
  const Vec2 dp = e.p_NE_m - p_true_NE_m, dv = e.v_NE_mps - v_true_NE_mps;
  double nees = 0.0;
  for (int a = 0; a < 2; ++a) {
    Eigen::Matrix2d P;
    P << e.P_p_m2(a, a), e.P_pv_m2s(a, a), e.P_pv_m2s(a, a), e.P_v_m2s2(a, a);
    if (!(P.determinant() > 0.0)) return std::numeric_limits<double>::quiet_NaN();
    const Eigen::Vector2d x(dp[a], dv[a]);
    nees += x.dot(P.inverse() * x);
  }
  return nees;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTickMatch_s = 1e-6;  // logged command <-> replayed tick matching

// Regularised lower incomplete gamma P(a, x) (series for x < a + 1, continued fraction else).
double gamma_p(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double gln = std::lgamma(a);
  if (x < a + 1.0) {
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < 1000; ++n) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-15) break;
    }
    return sum * std::exp(-x + a * std::log(x) - gln);
  }
  double b = x + 1.0 - a, c = 1.0 / 1e-300, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::abs(c) < 1e-300) c = 1e-300;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-15) break;
  }
  return 1.0 - std::exp(-x + a * std::log(x) - gln) * h;
}

double chi2_quantile(int dof, double p) {
  double lo = 0.0, hi = 10.0 * dof + 100.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (gamma_p(0.5 * dof, 0.5 * mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The truth rows around t_s, the one rule of every truth lookup: a = the last row at or before
/// t_s (the first row before the first), b = the row after it and f in [0, 1) the fraction
/// between them; b = a (f = 0) at a row's time, before the first row or past the last. False
/// outside the rows by more than kTickMatch_s. `i` is a search hint (the last answer's a), so a
/// sequence of non-decreasing queries walks the rows once.
struct TruthBracket {
  const io::TruthRow* a = nullptr;
  const io::TruthRow* b = nullptr;
  double f = 0.0;
};
bool bracket_truth(const std::vector<io::TruthRow>& t, double t_s, std::size_t& i, TruthBracket& out) {
  if (t.empty() || t_s < t.front().t_s - kTickMatch_s || t_s > t.back().t_s + kTickMatch_s) return false;
  if (i >= t.size() || t[i].t_s > t_s) i = 0;
  while (i + 1 < t.size() && t[i + 1].t_s <= t_s) ++i;
  const io::TruthRow& a = t[i];
  if (i + 1 >= t.size() || std::abs(t_s - a.t_s) <= 1e-12 || t_s <= a.t_s) {
    out = {&a, &a, 0.0};
    return true;
  }
  const io::TruthRow& b = t[i + 1];
  out = {&a, &b, (t_s - a.t_s) / (b.t_s - a.t_s)};
  return true;
}

/// Truth at tick times: the pad's north/east position and velocity.
class TruthCursor {
 public:
  explicit TruthCursor(const std::vector<io::TruthRow>& t) : t_(t) {}
  bool at(double t_s, Vec2& p, Vec2& v) {
    TruthBracket k;
    if (!bracket_truth(t_, t_s, i_, k)) return false;
    const io::TruthRow& a = *k.a;
    const io::TruthRow& b = *k.b;
    if (k.a == k.b) {
      p = a.p_W_pad_m.head<2>();
      v = a.v_W_pad_mps.head<2>();
      return true;
    }
    p = (a.p_W_pad_m + k.f * (b.p_W_pad_m - a.p_W_pad_m)).head<2>();
    v = (a.v_W_pad_mps + k.f * (b.v_W_pad_mps - a.v_W_pad_mps)).head<2>();
    return true;
  }

 private:
  const std::vector<io::TruthRow>& t_;
  std::size_t i_ = 0;
};

/// The truth's pad down position [m], down velocity [m/s] and deck roll, pitch [rad] (W, NED).
struct DeckTruth {
  double d_m = 0.0, vd_mps = 0.0, roll_rad = 0.0, pitch_rad = 0.0;
};
/// DeckTruth at t_s (bracket_truth; angles interpolated along the shorter arc).
bool deck_truth_at(const std::vector<io::TruthRow>& t, double t_s, std::size_t& hint, DeckTruth& out) {
  TruthBracket k;
  if (!bracket_truth(t, t_s, hint, k)) return false;
  const io::TruthRow& a = *k.a;
  const io::TruthRow& b = *k.b;
  const double f = k.f;
  const auto lerp = [f](double x, double y) { return x + f * (y - x); };
  const auto lerp_angle = [f](double x, double y) { return x + f * wrap_pi(y - x); };
  out = {lerp(a.p_W_pad_m.z(), b.p_W_pad_m.z()), lerp(a.v_W_pad_mps.z(), b.v_W_pad_mps.z()),
         lerp_angle(a.deck_attitude_rad.roll, b.deck_attitude_rad.roll),
         lerp_angle(a.deck_attitude_rad.pitch, b.deck_attitude_rad.pitch)};
  return true;
}

/// Deck scores (Scores::deck_*) of replayed steps against d.truth (docs/replay.md).
void score_deck(const std::vector<ReplayStep>& steps, const Dataset& d, const ReplayOptions& o, Scores& s) {
  for (const ReplayStep& r : steps) s.deck_active = s.deck_active || r.step.deck_active;
  constexpr std::size_t kH = kDeckForecastHorizons_s.size();
  for (std::size_t i = 0; i < kH; ++i) s.deck_forecast[i].h_s = kDeckForecastHorizons_s[i];
  if (!s.deck_active || d.truth.empty() || steps.empty()) return;
  s.deck_has_truth = true;
  const double t_last = steps.back().step.t_s;
  std::array<double, kH> se{}, se_pers{}, se_cv{}, sig_sum{};
  std::array<int, kH> n{}, covered{};
  double se_roll = 0.0, se_pitch = 0.0, se_vd = 0.0, nees_vd = 0.0;
  int n_vd = 0, n_vd_nees = 0, vd_in = 0;
  const auto band1 = chi_square_band(1, o.band_probability);
  std::size_t hint_now = 0;
  std::array<std::size_t, kH> hint_later{};
  for (const ReplayStep& r : steps) {
    const stack::StackStep& st = r.step;
    if (!st.deck_active) continue;
    const estimation::DeckEstimate& e = st.deck;
    DeckTruth now;
    if (!deck_truth_at(d.truth, st.t_s, hint_now, now)) continue;
    if (e.attitude_valid) {
      ++s.deck_attitude_ticks;
      se_roll += std::pow(wrap_pi(e.roll_rad - now.roll_rad), 2);
      se_pitch += std::pow(wrap_pi(e.pitch_rad - now.pitch_rad), 2);
    }
    if (e.valid) {
      const double err = e.vd_pad_mps - now.vd_mps;
      se_vd += err * err;
      ++n_vd;
      if (e.var_vd_m2s2 > 0.0) {
        const double nees = err * err / e.var_vd_m2s2;
        nees_vd += nees;
        ++n_vd_nees;
        vd_in += nees >= band1[0] && nees <= band1[1];
      }
    }
    for (std::size_t i = 0; i < kH; ++i) {
      const double h = kDeckForecastHorizons_s[i];
      const estimation::DeckForecast& f = r.deck_forecast[i];
      DeckTruth later;
      if (!f.valid || st.t_s + h > t_last + kTickMatch_s || !deck_truth_at(d.truth, st.t_s + h, hint_later[i], later)) continue;
      const double truth_disp = later.d_m - now.d_m;
      const double err = (f.d_pad_m - e.d_pad_m) - truth_disp;
      const double sigma = std::sqrt(std::max(0.0, f.sigma_d_m * f.sigma_d_m - e.var_d_m2));
      se[i] += err * err;
      se_pers[i] += truth_disp * truth_disp;
      se_cv[i] += std::pow(e.vd_pad_mps * h - truth_disp, 2);
      sig_sum[i] += sigma;
      covered[i] += std::abs(err) <= 1.96 * sigma;
      ++n[i];
    }
  }
  for (std::size_t i = 0; i < kH; ++i) {
    DeckForecastScore& f = s.deck_forecast[i];
    f.ticks = n[i];
    if (n[i] == 0) continue;
    f.rmse_m = std::sqrt(se[i] / n[i]);
    f.persistence_rmse_m = std::sqrt(se_pers[i] / n[i]);
    f.const_velocity_rmse_m = std::sqrt(se_cv[i] / n[i]);
    f.coverage_95 = static_cast<double>(covered[i]) / n[i];
    f.sigma_mean_m = sig_sum[i] / n[i];
  }
  if (s.deck_attitude_ticks > 0) {
    s.deck_roll_rmse_deg = rad2deg(std::sqrt(se_roll / s.deck_attitude_ticks));
    s.deck_pitch_rmse_deg = rad2deg(std::sqrt(se_pitch / s.deck_attitude_ticks));
  }
  s.deck_vd_ticks = n_vd;
  if (n_vd > 0) s.deck_vd_rmse_mps = std::sqrt(se_vd / n_vd);
  if (n_vd_nees > 0) {
    s.deck_vd_nees_mean = nees_vd / n_vd_nees;
    s.deck_vd_nees_in_band_fraction = static_cast<double>(vd_in) / n_vd_nees;
  }
}

/// Logged command at a tick (matched within kTickMatch_s).
class CommandCursor {
 public:
  explicit CommandCursor(const std::vector<io::LoggedCommand>& c) : c_(c) {}
  const io::LoggedCommand* at(double t_s) {
    while (i_ < c_.size() && c_[i_].t_s < t_s - kTickMatch_s) ++i_;
    if (i_ < c_.size() && std::abs(c_[i_].t_s - t_s) <= kTickMatch_s) return &c_[i_];
    return nullptr;
  }

 private:
  const std::vector<io::LoggedCommand>& c_;
  std::size_t i_ = 0;
};

/// NIS accumulation of one source.
struct NisAcc {
  double sum = 0.0;
  int n = 0, gated = 0, dof = 0;
  std::vector<double> values;
  void add(const estimation::SourceStatus& s) {
    if (s.gated) ++gated;
    if (!std::isfinite(s.nis)) return;
    sum += s.nis;
    ++n;
    dof = s.nis_dof;
    values.push_back(s.nis);
  }
  NisScore score(double prob) const {
    NisScore r;
    r.updates = n;
    r.gated = gated;
    r.dof = dof;
    if (n == 0) return r;
    r.mean = sum / n;
    const auto band = chi_square_band(dof, prob);
    r.band_lo = band[0];
    r.band_hi = band[1];
    int in = 0;
    for (double v : values) in += v >= band[0] && v <= band[1];
    r.in_band_fraction = static_cast<double>(in) / n;
    return r;
  }
};

/// Fused-estimate errors against truth.
struct TruthAcc {
  Vec2 sp = Vec2::Zero(), sv = Vec2::Zero();
  double nees_sum = 0.0;
  int n = 0, nees_n = 0, nees_in = 0;
  std::array<double, 2> band{};
  void add(const estimation::PadEstimate& e, const Vec2& p, const Vec2& v) {
    const Vec2 dp = e.p_NE_m - p, dv = e.v_NE_mps - v;
    sp += dp.cwiseAbs2();
    sv += dv.cwiseAbs2();
    ++n;
    const double nees = pad_nees(e, p, v);
    if (std::isnan(nees)) return;  // a degenerate covariance: no NEES at this tick
    nees_sum += nees;
    ++nees_n;
    nees_in += nees >= band[0] && nees <= band[1];
  }
};

/// The one replay loop: ticks, feed rule, stack step; calls on_step(step, has_truth, p, v, cmd).
template <class OnStep>
void replay_loop(const stack::StackParams& params, const Dataset& d, const ReplayOptions& o,
                 const std::vector<double>& ticks, OnStep&& on_step) {
  stack::LandingStack stack(params);
  const mission::State start = o.start_state.value_or(d.start_state.value_or(mission::State::Rendezvous));
  if (start != mission::State::Rendezvous) stack.start_in(ticks.empty() ? 0.0 : ticks.front(), start);
  stack::ReceivedCursor<stack::ShipNavSample> qs(d.ship_nav);
  stack::ReceivedCursor<stack::UavNavSample> qu(d.uav_nav);
  stack::ReceivedCursor<stack::CameraFrame> qc(d.camera);
  TruthCursor truth(d.truth);
  CommandCursor cmds(d.commands);
  const auto sink = [&stack](const auto& x) { stack.add(x.m); };
  const auto t_rx = [](const auto& x) { return x.t_rx_s; };
  for (const double t : ticks) {
    stack::feed_due(t, qs, qu, qc, t_rx, sink);
    const stack::StackStep st = stack.step(t);
    Vec2 p = Vec2::Zero(), v = Vec2::Zero();
    const bool has_truth = truth.at(t, p, v);
    on_step(st, has_truth, p, v, cmds.at(t), stack);
  }
}

/// The bounds of a grid replay (ReplayOptions::max_span_s, max_gap_s): every reception time in
/// order, each named by its stream and row; the first violation is an InputError.
void check_grid_bounds(const Dataset& d, const ReplayOptions& o, double t_end) {
  struct Rx {
    double t;
    const char* file;
    std::size_t row;  // 1-based data row (ship/UAV nav: line row + 1; detections: the frame's index)
  };
  std::vector<Rx> rx;
  rx.reserve(d.ship_nav.size() + d.uav_nav.size() + d.camera.size());
  for (std::size_t i = 0; i < d.ship_nav.size(); ++i) rx.push_back({d.ship_nav[i].t_rx_s, "ship_nav.csv row", i + 1});
  for (std::size_t i = 0; i < d.uav_nav.size(); ++i) rx.push_back({d.uav_nav[i].t_rx_s, "uav_nav.csv row", i + 1});
  for (std::size_t i = 0; i < d.camera.size(); ++i) rx.push_back({d.camera[i].t_rx_s, "detections.csv frame", i + 1});
  std::stable_sort(rx.begin(), rx.end(), [](const Rx& a, const Rx& b) { return a.t < b.t; });
  const std::string log = "replay of '" + d.name + "': ";
  const auto name = [](const Rx& r) { return std::string(r.file) + " " + std::to_string(r.row); };
  for (std::size_t i = 0; i < rx.size(); ++i) {
    const double prev = i > 0 ? rx[i - 1].t : 0.0;
    if (!(rx[i].t - prev <= o.max_gap_s))
      throw InputError(log + name(rx[i]) + " (t_rx_s = " + check::fmt(rx[i].t) + "): " + check::fmt(rx[i].t - prev) +
                       " s without any measurement since " +
                       (i > 0 ? name(rx[i - 1]) + " (t_rx_s = " + check::fmt(prev) + ")" : std::string("t = 0")) +
                       ", more than max_gap_s = " + check::fmt(o.max_gap_s) + " s (replay --max-gap-s)");
  }
  if (!(t_end <= o.max_span_s)) {
    const std::string who = !rx.empty() && rx.back().t == t_end ? name(rx.back()) + " (t_rx_s = " + check::fmt(t_end) + ")"
                                                                : "the end time " + check::fmt(t_end) + " s";
    throw InputError(log + who + ": the log spans " + check::fmt(t_end) + " s from t = 0, more than max_span_s = " +
                     check::fmt(o.max_span_s) + " s (replay --max-span-s)");
  }
}

}  // namespace

void ReplayOptions::validate(std::string_view prefix) const {
  check::positive(prefix, "control_rate_hz", control_rate_hz);
  if (!std::isnan(t_end_s)) check::finite(prefix, "t_end_s", t_end_s);
  check::positive(prefix, "max_span_s", max_span_s);
  check::positive(prefix, "max_gap_s", max_gap_s);
  if (!(band_probability > 0.0 && band_probability < 1.0))
    throw InvalidParameter(check::join_key(prefix, "band_probability"), check::fmt(band_probability), "(0, 1)");
}

std::array<double, 2> chi_square_band(int dof, double probability) {
  if (dof < 1 || dof > 1000) throw std::invalid_argument("chi_square_band: dof must be in 1..1000");
  const double a = 0.5 * (1.0 - probability);
  return {chi2_quantile(dof, a), chi2_quantile(dof, 1.0 - a)};
}

std::vector<double> replay_ticks(const Dataset& d, const ReplayOptions& o) {
  o.validate("replay");
  const bool logged = o.ticks == TickSource::Logged || (o.ticks == TickSource::Auto && !d.commands.empty());
  std::vector<double> t;
  if (logged) {
    if (d.commands.empty()) throw std::invalid_argument("replay: the log '" + d.name + "' has no logged ticks (commands.csv)");
    t.reserve(d.commands.size());
    for (const auto& c : d.commands)
      if (std::isnan(o.t_end_s) || c.t_s <= o.t_end_s + stack::kFeedTolerance_s) t.push_back(c.t_s);
    return t;
  }
  // Without an end time: up to the first tick at or after the last reception, so the last
  // measurement is given to the stack (reception times fall between ticks).
  const bool to_last_rx = std::isnan(o.t_end_s);
  const double t_end = to_last_rx ? d.last_rx_s() : o.t_end_s;
  check_grid_bounds(d, o, t_end);
  for (long k = 0;; ++k) {
    const double tk = static_cast<double>(k) / o.control_rate_hz;  // as run_world
    if (tk > t_end + stack::kFeedTolerance_s) {
      if (to_last_rx && (t.empty() || t.back() < t_end - stack::kFeedTolerance_s)) t.push_back(tk);
      break;
    }
    t.push_back(tk);
  }
  return t;
}

std::string Scores::mode() const {
  if (estimator_only) return "estimator_only";
  if (camera_only) return "camera_only";
  if (no_camera) return "gps_only";
  return "gps_and_camera";
}

ReplayResult run_replay(const stack::StackParams& params, const Dataset& d, const ReplayOptions& o) {
  if (d.uav_nav.empty() && d.ship_nav.empty())
    throw InputError("replay of '" + d.name + "': no navigation samples (ship_nav.csv: " +
                     io::stream_producer(io::logfmt::kShipNavFile) + "; uav_nav.csv: " +
                     io::stream_producer(io::logfmt::kUavNavFile) + ")");
  if (d.uav_nav.empty() && params.estimator_model == stack::EstimatorModel::Deck)
    throw InputError("replay of '" + d.name + "': estimator.model = \"deck\" estimates the pad relative to the UAV "
                     "and needs uav_nav.csv (" + io::stream_producer(io::logfmt::kUavNavFile) +
                     "); the paper's estimator (model = \"paper\") replays the ship's GPS/INS alone");
  const std::vector<double> ticks = replay_ticks(d, o);
  ReplayResult res;
  res.steps.reserve(ticks.size());
  replay_loop(params, d, o, ticks,
              [&](const stack::StackStep& st, bool has_truth, const Vec2& p, const Vec2& v,
                  const io::LoggedCommand* logged, const stack::LandingStack& stk) {
                ReplayStep r;
                r.step = st;
                r.has_truth = has_truth;
                r.p_true_NE_m = p;
                r.v_true_NE_mps = v;
                if (logged) {
                  r.has_logged = true;
                  r.logged_command_W = logged->command_W;
                  r.logged_state = logged->state;
                }
                if (st.deck_active)
                  for (std::size_t i = 0; i < kDeckForecastHorizons_s.size(); ++i)
                    r.deck_forecast[i] = stk.deck_estimator().forecast(kDeckForecastHorizons_s[i]);
                res.steps.push_back(r);
              });
  res.scores = score_steps(res.steps, d, o);
  return res;
}

Scores score_steps(const std::vector<ReplayStep>& steps, const Dataset& d, const ReplayOptions& o) {
  o.validate("replay");
  Scores s;
  s.name = d.name;
  s.camera_only = !d.has_ship_nav || d.ship_nav.empty();
  s.estimator_only = d.uav_nav.empty() && !s.camera_only;
  s.no_camera = d.camera.empty();
  NisAcc gps, cam;
  TruthAcc tr;
  tr.band = chi_square_band(4, o.band_probability);
  Vec4 cmd_sq = Vec4::Zero(), cmd_max = Vec4::Zero();
  for (const ReplayStep& r : steps) {
    const stack::StackStep& st = r.step;
    gps.add(st.estimate.gps);
    cam.add(st.estimate.camera);
    if (r.has_truth) s.has_truth = true;
    if (r.has_truth && st.estimate.valid) tr.add(st.estimate.fused, r.p_true_NE_m, r.v_true_NE_mps);
    if (r.has_logged) {
      const Vec4 diff = st.command_W - r.logged_command_W;
      cmd_sq += diff.cwiseAbs2();
      cmd_max = cmd_max.cwiseMax(diff.cwiseAbs());
      ++s.commands_compared;
      s.state_mismatches += st.mission.state != r.logged_state;
    }
  }

  // Per-tick durations: the interval to the next tick (the last tick repeats the one before).
  const std::size_t n = steps.size();
  s.ticks = static_cast<int>(n);
  if (n > 0) {
    s.t_start_s = steps.front().step.t_s;
    s.t_end_s = steps.back().step.t_s;
  }
  const auto dt = [&](std::size_t k) {
    if (n < 2) return 1.0 / o.control_rate_hz;
    return k + 1 < n ? steps[k + 1].step.t_s - steps[k].step.t_s : steps[k].step.t_s - steps[k - 1].step.t_s;
  };
  bool seen = false, lost = false;
  double t_lost = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const stack::StackStep& st = steps[k].step;
    s.time_in_state_s[static_cast<std::size_t>(st.mission.state)] += dt(k);
    if (k > 0 && st.mission.state != steps[k - 1].step.mission.state) ++s.transitions;
    if (st.mission.state == mission::State::Landing && std::isnan(s.t_landing_state_s)) s.t_landing_state_s = st.t_s;
    const bool visible = st.level_visible[0] || st.level_visible[1] || st.level_visible[2];
    if (visible) {
      if (lost) s.longest_marker_gap_s = std::max(s.longest_marker_gap_s, st.t_s - t_lost);
      seen = true;
      lost = false;
    } else if (seen && !lost) {
      lost = true;
      t_lost = st.t_s;
      ++s.marker_losses;
    }
  }
  if (lost) s.longest_marker_gap_s = std::max(s.longest_marker_gap_s, s.t_end_s - t_lost);
  if (s.estimator_only) {  // no UAV: the controller's numbers say nothing
    s.time_in_state_s.fill(kNaN);
    s.transitions = 0;
    s.marker_losses = 0;
    s.longest_marker_gap_s = kNaN;
    s.t_landing_state_s = kNaN;
  }

  s.gps = gps.score(o.band_probability);
  s.camera = cam.score(o.band_probability);
  s.truth_ticks = tr.n;
  if (tr.n > 0) {
    s.pos_rmse_NE_m = (tr.sp / tr.n).cwiseSqrt();
    s.vel_rmse_NE_mps = (tr.sv / tr.n).cwiseSqrt();
  }
  if (tr.nees_n > 0) {
    s.nees_mean = tr.nees_sum / tr.nees_n;
    s.nees_in_band_fraction = static_cast<double>(tr.nees_in) / tr.nees_n;
  }
  if (s.commands_compared > 0) {
    s.command_rms_diff = (cmd_sq / s.commands_compared).cwiseSqrt();
    s.command_max_abs_diff = cmd_max;
  }
  if (d.touchdown && d.touchdown->touchdown) {
    s.t_touchdown_s = d.touchdown->t_s;
    s.touchdown_error_m = d.touchdown->error_m;
  }
  score_deck(steps, d, o, s);
  return s;
}

EstimatorReplay run_estimator_only(const stack::StackParams& params,
                                   const estimation::EstimatorParams& estimator, const Dataset& d,
                                   const ReplayOptions& o) {
  stack::StackParams p = params;
  p.estimator = estimator;
  const std::vector<double> ticks = replay_ticks(d, o);
  EstimatorReplay res;
  res.ticks.reserve(ticks.size());
  NisAcc gps, cam;
  TruthAcc tr;
  tr.band = chi_square_band(4, o.band_probability);
  replay_loop(p, d, o, ticks,
              [&](const stack::StackStep& st, bool has_truth, const Vec2& pt, const Vec2& vt,
                  const io::LoggedCommand*, const stack::LandingStack&) {
                const auto& e = st.estimate;
                if (std::isfinite(e.gps.nis)) res.gps_nis.push_back({st.t_s, e.gps.nis, e.gps.nis_dof, e.gps.gated});
                if (std::isfinite(e.camera.nis))
                  res.camera_nis.push_back({st.t_s, e.camera.nis, e.camera.nis_dof, e.camera.gated});
                gps.add(e.gps);
                cam.add(e.camera);
                if (has_truth && e.valid) tr.add(e.fused, pt, vt);
                res.ticks.push_back({e, has_truth, pt, vt});
              });
  res.gps = gps.score(o.band_probability);
  res.camera = cam.score(o.band_probability);
  if (tr.n > 0) res.vel_rmse_NE_mps = (tr.sv / tr.n).cwiseSqrt();
  if (tr.nees_n > 0) res.nees_mean = tr.nees_sum / tr.nees_n;
  return res;
}

}  // namespace ffibvs::replay
