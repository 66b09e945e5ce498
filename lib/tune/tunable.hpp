#pragma once
/// \file tunable.hpp
/// The landing-stack settings the tuner may fit, by config key, and how a fitted parameter is
/// mapped to the coordinate Ceres sees.
///
/// Coordinates. Ceres' central difference steps by max(sqrt(eps), |u| relative_step_size), so a
/// coordinate near 0 gets a useless step (and c0_px = 0 gets sqrt(eps) px). Every parameter is
/// therefore given to Ceres as
///   u = 1 + (g(value) - g(lower)) / (g(upper) - g(lower)),   g = ln (log space) or identity,
/// so u runs over [1, 2] across the bounds and Ceres' step is relative_step_size x u of the
/// bound width in g units: with relative_step_size 0.05, a step of 5 % (at the lower bound) to
/// 10 % (at the upper bound) of the box. A closed-loop objective is piecewise constant at small
/// scales (discrete events: a tick earlier or later), so the step must be this coarse.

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
  /// specs (validated, prefix "tune.params"); relative_step_size in (0, 0.3] is the
  /// NumericDiffOptions value the solver uses.
  Coordinates(std::vector<ParamSpec> specs, double relative_step_size);

  std::size_t size() const { return specs_.size(); }
  const std::vector<ParamSpec>& specs() const { return specs_; }
  /// Ceres coordinate of value v of parameter i.
  double to_u(std::size_t i, double v) const;
  /// Value of parameter i at coordinate u.
  double to_value(std::size_t i, double u) const;
  /// Ceres bounds (the same for every parameter): [1, 2] pulled inside by one numeric
  /// difference step, 1/(1 - r) and 2/(1 + r), so that u +- r|u| stays inside the value bounds.
  double u_lower() const { return 1.0 / (1.0 - rel_); }
  double u_upper() const { return 2.0 / (1.0 + rel_); }
  /// Coordinate of value v clamped into [u_lower(), u_upper()] (a feasible start for Ceres).
  double to_u_feasible(std::size_t i, double v) const;
  /// The stack parameters `base` with parameter values taken from coordinates u.
  stack::StackParams apply(const stack::StackParams& base, const double* u) const;

 private:
  double g(std::size_t i, double v) const;
  double g_inv(std::size_t i, double y) const;
  std::vector<ParamSpec> specs_;
  double rel_;
};

}  // namespace ffibvs::tune
