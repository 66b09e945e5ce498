#pragma once
/// \file tunable.hpp
/// The landing-stack settings the tuner may fit, by config key, and how a fitted parameter is
/// mapped to the coordinate Ceres sees.
///
/// Coordinates: a smooth bounded map, no Ceres bounds. Ceres' trust region with
/// SetParameterLower/UpperBound follows every step with a projected line search, which on a
/// piecewise-constant closed-loop objective shrinks a cost-raising first step to nothing (the
/// parameters never move). So Ceres gets an unbounded coordinate u per parameter and runs plain
/// Levenberg-Marquardt; the value is
///   y     = sigmoid((u - kStartU) / kWidth + logit(y0))     (box fraction, in (0, 1))
///   value = g_inv(g(lower) + (g(upper) - g(lower)) y),       g = ln (log space) or identity,
/// clamped into [lower, upper] against round-off. Every finite u is a value inside the bounds, so
/// neither a trust-region step nor a numeric-difference step can leave them. y0 is the box
/// fraction of the start value (kept kStartMargin inside the box); the start is u = kStartU,
/// where to_value returns the start value bit for bit (a parameter Ceres did not move is written
/// back unchanged).
///
/// Step size. Ceres' central difference steps by max(sqrt(eps), |u| relative_step_size): at the
/// start, kStartU r = 0.075 for r = 0.05, i.e. dy = 0.075 y0 (1 - y0) / kWidth, 7.5 % of the
/// box at y0 = 0.5 and 5 % at y0 = 0.2. Near the start the map is y ~ y0 + (u - kStartU)
/// 4 y0 (1 - y0), close to the affine box map u = 1 + y. A closed-loop objective is piecewise
/// constant at small scales (discrete events: a tick earlier or later), so the step must be this
/// coarse. Towards the bounds the sigmoid flattens (dy/du -> 0): steps in value shrink there.

#include <string>
#include <string_view>
#include <vector>

#include "stack/landing_stack.hpp"

namespace ffibvs::tune {

/// A key of StackParams the tuner knows: its config key, physical lower limit and whether it is
/// naturally fitted in log space (a positive scale parameter such as a variance or a gain).
struct TunableKey {
  const char* key;            ///< config key (docs/config.md), e.g. "ibvs.k_per_px"
  double physical_min;        ///< the value must stay strictly above this (-inf: unbounded)
  bool positive_scale;        ///< a positive scale: log space is the natural coordinate
};

/// Every key the tuner can fit (ibvs gain, per-level IBVS settings, estimator noise, a few
/// mission/stack timings).
const std::vector<TunableKey>& tunable_keys();

/// The entry of `key`; throws InvalidParameter(key, "(unknown)", list of keys) when the tuner
/// does not know it.
const TunableKey& tunable_key(std::string_view key);

/// Reference to the field of `p` that `key` names (see tunable_keys()); throws like
/// tunable_key().
double& stack_value(stack::StackParams& p, std::string_view key);
/// Value of the field `key` names.
double stack_value(const stack::StackParams& p, std::string_view key);

/// One fitted parameter: key, bounds in value units, coordinate mapping (file comment).
struct ParamSpec {
  std::string key;            ///< tunable key
  double lower = 0.0;         ///< lower bound [units of the key]
  double upper = 0.0;         ///< upper bound [units of the key]
  bool log_space = false;     ///< fit ln(value) (requires lower > 0)

  /// key known, lower < upper, both finite, lower > physical_min of the key, log_space =>
  /// lower > 0. Keys prefix + ".key", ".lower", ".upper".
  void validate(std::string_view prefix) const;
};

/// Maps parameter values to Ceres coordinates and back (file comment).
class Coordinates {
 public:
  static constexpr double kStartU = 1.5;        ///< Ceres coordinate of the start
  static constexpr double kWidth = 0.25;        ///< u per unit of logit(y): dy/du = 1 at y = 1/2
  static constexpr double kStartMargin = 0.05;  ///< the start's box fraction is kept in [m, 1 - m]

  /// specs (validated, prefix "tune.params"); relative_step_size in (0, 0.3] is the
  /// NumericDiffOptions value the solver uses; start_values[i] the start of parameter i [key
  /// units] (moved kStartMargin inside the box if it is not; NaN or <= 0 in log space: the
  /// lower margin).
  Coordinates(std::vector<ParamSpec> specs, double relative_step_size, const std::vector<double>& start_values);

  std::size_t size() const { return specs_.size(); }
  const std::vector<ParamSpec>& specs() const { return specs_; }
  /// The start of parameter i [key units]: the given start value when it lies inside the
  /// margin, else the margin point.
  double start_value(std::size_t i) const { return start_v_[i]; }
  /// True when the given start value of parameter i was kept (not moved into the margin).
  bool start_kept(std::size_t i) const { return start_kept_[i]; }
  /// Box fraction y in [0, 1] of value v (g space; v is clamped into [lower, upper]).
  double box_fraction(std::size_t i, double v) const;
  /// Ceres coordinate of value v of parameter i: kStartU for the start value exactly; +-inf at
  /// or beyond the bounds.
  double to_u(std::size_t i, double v) const;
  /// Value of parameter i at coordinate u, inside [lower, upper] for every u; the start value
  /// exactly at u = kStartU.
  double to_value(std::size_t i, double u) const;
  /// Half the box fraction spanned by Ceres' central difference at u, (y(u + h) - y(u - h)) / 2
  /// with h = max(sqrt(eps), |u| relative_step_size).
  double step_box_fraction(std::size_t i, double u) const;
  /// The stack parameters `base` with parameter values taken from coordinates u.
  stack::StackParams apply(const stack::StackParams& base, const double* u) const;

 private:
  double g(std::size_t i, double v) const;
  double g_inv(std::size_t i, double y) const;
  double y_of_u(std::size_t i, double u) const;
  std::vector<ParamSpec> specs_;
  double rel_;
  std::vector<double> start_v_, logit_y0_;
  std::vector<bool> start_kept_;
};

}  // namespace ffibvs::tune
