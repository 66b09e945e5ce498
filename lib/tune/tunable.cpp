#include "tune/tunable.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace ffibvs::tune {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One home for the key -> field map (keys as docs/config.md names them).
double* field(stack::StackParams& p, std::string_view key) {
  if (key == "ibvs.k_per_px") return &p.ibvs.k_per_px;
  if (key == "ibvs.c0_px") return &p.ibvs.c0_px;
  if (key == "ibvs.max_vxy_mps") return &p.ibvs.max_vxy_mps;
  if (key == "ibvs.max_vz_mps") return &p.ibvs.max_vz_mps;
  for (std::size_t l = 0; l < 3; ++l) {
    const std::string pre = "ibvs.level" + std::to_string(l + 1) + ".";
    if (key == pre + "lambda") return &p.levels[l].lambda;
    if (key == pre + "desired_altitude_m") return &p.levels[l].desired_altitude_m;
    if (key == pre + "completion_threshold_px") return &p.mission.completion_threshold_px[l];
  }
  for (auto* src : {&p.estimator.gps, &p.estimator.camera}) {
    const std::string pre = src == &p.estimator.gps ? "estimator.gps." : "estimator.camera.";
    if (key == pre + "q_psd") return &src->q_psd;
    if (key == pre + "r_pos_m2") return &src->r_pos_m2;
    if (key == pre + "r_vel_m2s2") return &src->r_vel_m2s2;
    if (key == pre + "r_pseudo") return &src->r_pseudo;
  }
  if (key == "mission.landing_descent_rate_mps") return &p.mission.landing_descent_rate_mps;
  if (key == "mission.level_complete_s") return &p.mission.level_complete_s;
  if (key == "stack.frame_timeout_s") return &p.frame_timeout_s;
  if (key == "estimator.deck.horizontal.q_psd") return &p.deck.estimator.horizontal.q_psd;
  if (key == "estimator.deck.vertical.q_psd") return &p.deck.estimator.vertical.q_psd;
  mission::TerminalParams& t = p.terminal;
  for (auto [name, v] : {std::pair{"hover_height_m", &t.hover_height_m}, {"closing_gain_per_s", &t.closing_gain_per_s},
                         {"touchdown_speed_mps", &t.touchdown_speed_mps}, {"lead_s", &t.lead_s},
                         {"max_deck_speed_mps", &t.max_deck_speed_mps}, {"max_deck_accel_mps2", &t.max_deck_accel_mps2},
                         {"confidence_sigmas", &t.confidence_sigmas}, {"max_horizontal_error_m", &t.max_horizontal_error_m},
                         {"abort_horizontal_error_m", &t.abort_horizontal_error_m},
                         {"horizontal_gain_per_s", &t.horizontal_gain_per_s}, {"horizontal_lead_s", &t.horizontal_lead_s},
                         {"camera_only_horizontal_lead_s", &t.camera_only_horizontal_lead_s}})
    if (key == std::string("stack.terminal.") + name) return v;
  return nullptr;
}

std::string key_list() {
  std::string s;
  for (const TunableKey& k : tunable_keys()) s += (s.empty() ? "" : ", ") + std::string(k.key);
  return "one of " + s;
}

}  // namespace

const std::vector<TunableKey>& tunable_keys() {
  static const std::vector<TunableKey> keys = {
      {"ibvs.k_per_px", 0.0, true},
      {"ibvs.c0_px", -kInf, false},
      {"ibvs.max_vxy_mps", 0.0, true},
      {"ibvs.max_vz_mps", 0.0, true},
      {"ibvs.level1.lambda", 0.0, true},
      {"ibvs.level2.lambda", 0.0, true},
      {"ibvs.level3.lambda", 0.0, true},
      {"ibvs.level1.desired_altitude_m", 0.0, true},
      {"ibvs.level2.desired_altitude_m", 0.0, true},
      {"ibvs.level3.desired_altitude_m", 0.0, true},
      {"ibvs.level1.completion_threshold_px", 0.0, true},
      {"ibvs.level2.completion_threshold_px", 0.0, true},
      {"ibvs.level3.completion_threshold_px", 0.0, true},
      {"estimator.gps.q_psd", 0.0, true},
      {"estimator.gps.r_pos_m2", 0.0, true},
      {"estimator.gps.r_vel_m2s2", 0.0, true},
      {"estimator.gps.r_pseudo", 0.0, true},
      {"estimator.camera.q_psd", 0.0, true},
      {"estimator.camera.r_pos_m2", 0.0, true},
      {"estimator.camera.r_pseudo", 0.0, true},
      {"mission.landing_descent_rate_mps", 0.0, true},
      {"mission.level_complete_s", 0.0, false},
      {"stack.frame_timeout_s", 0.0, true},
      {"estimator.deck.horizontal.q_psd", 0.0, true},
      {"estimator.deck.vertical.q_psd", 0.0, true},
      {"stack.terminal.hover_height_m", 0.0, true},
      {"stack.terminal.closing_gain_per_s", 0.0, true},
      {"stack.terminal.touchdown_speed_mps", 0.0, true},
      {"stack.terminal.lead_s", 0.0, false},
      {"stack.terminal.max_deck_speed_mps", 0.0, true},
      {"stack.terminal.max_deck_accel_mps2", 0.0, true},
      {"stack.terminal.confidence_sigmas", 0.0, false},
      {"stack.terminal.max_horizontal_error_m", 0.0, true},
      {"stack.terminal.abort_horizontal_error_m", 0.0, true},
      {"stack.terminal.horizontal_gain_per_s", 0.0, true},
      {"stack.terminal.horizontal_lead_s", 0.0, false},
      {"stack.terminal.camera_only_horizontal_lead_s", 0.0, false},
  };
  return keys;
}

const TunableKey& tunable_key(std::string_view key) {
  for (const TunableKey& k : tunable_keys())
    if (key == k.key) return k;
  throw InvalidParameter(std::string(key), "(not tunable)", key_list());
}

double& stack_value(stack::StackParams& p, std::string_view key) {
  tunable_key(key);  // throws for an unknown key
  return *field(p, key);
}

double stack_value(const stack::StackParams& p, std::string_view key) {
  return stack_value(const_cast<stack::StackParams&>(p), key);
}

void ParamSpec::validate(std::string_view prefix) const {
  const auto known = [&]() -> const TunableKey& {
    try {
      return tunable_key(key);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter(check::join_key(prefix, "key"), "\"" + key + "\"", e.allowed());
    }
  };
  const TunableKey& k = known();
  if (!(std::isfinite(lower) && lower > k.physical_min))
    throw InvalidParameter(check::join_key(prefix, "lower"), check::fmt(lower),
                           "(" + check::fmt(k.physical_min) + ", inf) for " + key);
  if (log_space && !(lower > 0.0))
    throw InvalidParameter(check::join_key(prefix, "lower"), check::fmt(lower), "(0, inf) in log space");
  if (!(std::isfinite(upper) && upper > lower))
    throw InvalidParameter(check::join_key(prefix, "upper"), check::fmt(upper),
                           "(" + check::fmt(lower) + ", inf) (above lower)");
}

Coordinates::Coordinates(std::vector<ParamSpec> specs, double relative_step_size,
                         const std::vector<double>& start_values)
    : specs_(std::move(specs)), rel_(relative_step_size) {
  check::open("tune", "relative_step_size", rel_, 0.0, 0.3 + 1e-12);
  for (std::size_t i = 0; i < specs_.size(); ++i)
    specs_[i].validate("tune.params[" + std::to_string(i) + "]");
  if (start_values.size() != specs_.size())
    throw InvalidParameter("tune.params", std::to_string(start_values.size()) + " start values",
                           std::to_string(specs_.size()) + " (one per parameter)");
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const double v = start_values[i];
    const double lo = g(i, specs_[i].lower), hi = g(i, specs_[i].upper);
    const bool defined = std::isfinite(v) && !(specs_[i].log_space && !(v > 0.0));
    const double y = defined ? (g(i, v) - lo) / (hi - lo) : kStartMargin;
    const bool kept = defined && y >= kStartMargin && y <= 1.0 - kStartMargin;
    const double y0 = std::clamp(y, kStartMargin, 1.0 - kStartMargin);
    start_kept_.push_back(kept);
    start_v_.push_back(kept ? v : std::clamp(g_inv(i, lo + (hi - lo) * y0), specs_[i].lower, specs_[i].upper));
    logit_y0_.push_back(std::log(y0) - std::log1p(-y0));
  }
}

double Coordinates::g(std::size_t i, double v) const { return specs_[i].log_space ? std::log(v) : v; }
double Coordinates::g_inv(std::size_t i, double y) const {
  return specs_[i].log_space ? std::exp(y) : y;
}

double Coordinates::box_fraction(std::size_t i, double v) const {
  const ParamSpec& s = specs_[i];
  const double lo = g(i, s.lower), hi = g(i, s.upper);
  return std::clamp((g(i, std::clamp(v, s.lower, s.upper)) - lo) / (hi - lo), 0.0, 1.0);
}

double Coordinates::to_u(std::size_t i, double v) const {
  if (v == start_v_[i]) return kStartU;  // exact at the start
  const double y = box_fraction(i, v);
  if (y <= 0.0) return -kInf;
  if (y >= 1.0) return kInf;
  return kStartU + kWidth * (std::log(y) - std::log1p(-y) - logit_y0_[i]);
}

double Coordinates::y_of_u(std::size_t i, double u) const {
  const double t = (u - kStartU) / kWidth + logit_y0_[i];
  if (t >= 0.0) return 1.0 / (1.0 + std::exp(-t));  // stable logistic on both sides
  const double e = std::exp(t);
  return e / (1.0 + e);
}

double Coordinates::to_value(std::size_t i, double u) const {
  if (u == kStartU) return start_v_[i];  // exact at the start
  const ParamSpec& s = specs_[i];
  const double y = y_of_u(i, u);
  if (y <= 0.0) return s.lower;  // the ends exactly (exp(ln x) need not be x)
  if (y >= 1.0) return s.upper;
  const double lo = g(i, s.lower), hi = g(i, s.upper);
  return std::clamp(g_inv(i, lo + (hi - lo) * y), s.lower, s.upper);
}

double Coordinates::step_box_fraction(std::size_t i, double u) const {
  const double h = std::max(std::sqrt(std::numeric_limits<double>::epsilon()), std::abs(u) * rel_);
  return 0.5 * (y_of_u(i, u + h) - y_of_u(i, u - h));
}

stack::StackParams Coordinates::apply(const stack::StackParams& base, const double* u) const {
  stack::StackParams p = base;
  for (std::size_t i = 0; i < specs_.size(); ++i) stack_value(p, specs_[i].key) = to_value(i, u[i]);
  return p;
}

}  // namespace ffibvs::tune
