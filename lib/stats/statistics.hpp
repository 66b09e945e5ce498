#pragma once
/// \file statistics.hpp
/// Statistics a safety case can quote (docs/statistics.md is the one home of the definitions):
/// the exact (Clopper–Pearson) interval of a binomial rate, sample quantiles (Hyndman–Fan type 7),
/// the exact McNemar test of two stacks flown on the same seeds, and how many runs a claimed rate
/// needs. Pure functions: no state, no I/O, no allocation except where a vector is returned.
///
/// The special function behind all of them is the regularised incomplete beta function
/// I_x(a, b) = B(x; a, b) / B(a, b), evaluated by its continued fraction (modified Lentz) and
/// inverted by a bracketed Newton iteration (statistics.cpp). Measured relative accuracy against
/// exact binomial sums (tests/stats/clopper_pearson_reference.py): <= 1e-11 for a, b <= 60,
/// <= 1.1e-12 up to a + b = 1e6.

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace ffibvs::stats {

/// I_x(a, b), the regularised incomplete beta function (the CDF of Beta(a, b) at x), for a, b > 0
/// and 0 <= x <= 1. Throws InvalidParameter (a std::invalid_argument
/// naming the function and argument) outside that domain, NaN included.
double regularized_incomplete_beta(double a, double b, double x);

/// The x in [0, 1] with I_x(a, b) = p (the p-quantile of Beta(a, b)), for a, b > 0 and
/// 0 <= p <= 1; 0 for p = 0 and 1 for p = 1. Throws InvalidParameter outside the domain.
double inverse_regularized_incomplete_beta(double a, double b, double p);

/// P(X <= k) for X ~ Binomial(n, p): 1 for k >= n, 0 for k < 0. Requires n >= 0, 0 <= p <= 1
/// (else InvalidParameter).
double binomial_cdf(std::int64_t k, std::int64_t n, double p);

/// A closed interval [low, high] of a rate (a fraction in [0, 1]).
struct RateInterval {
  double low = 0.0;
  double high = 1.0;
};

/// The exact two-sided Clopper–Pearson interval of a binomial rate with `successes` out of
/// `trials` at confidence level `confidence` (0.95: the 95 % interval): low is the α/2 quantile
/// of Beta(s, n − s + 1) (0 when s = 0), high the 1 − α/2 quantile of Beta(s + 1, n − s) (1 when
/// s = n), α = 1 − confidence. Its coverage is at least `confidence` for every true rate; low is
/// a one-sided lower confidence bound at level 1 − α/2 (97.5 % for the 95 % interval). trials = 0
/// gives [0, 1]. Throws InvalidParameter unless 0 <= successes <= trials and
/// 0 < confidence < 1.
RateInterval clopper_pearson(std::int64_t successes, std::int64_t trials, double confidence = 0.95);

/// The p-quantile of a sample by Hyndman & Fan's definition 7 (numpy's and R's default): with
/// the sample sorted ascending x_0 <= ... <= x_{n−1} and h = (n − 1) p, the value
/// x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋+1 − x_⌊h⌋). `sorted` must be sorted ascending, non-empty and free of
/// NaN; 0 <= p <= 1. Throws std::invalid_argument otherwise (the order is checked; a p outside
/// [0, 1] is an InvalidParameter).
double quantile_sorted(std::span<const double> sorted, double p);

/// The quantiles p50, p95 and p99 (type 7) of a sample; NaN for an empty sample.
struct Quantiles {
  double p50 = std::numeric_limits<double>::quiet_NaN();
  double p95 = std::numeric_limits<double>::quiet_NaN();
  double p99 = std::numeric_limits<double>::quiet_NaN();
};
/// Sorts a copy of `values` (finite values required; throws std::invalid_argument for NaN) and
/// returns its p50, p95, p99 by quantile_sorted; all NaN when `values` is empty.
Quantiles quantiles_p50_p95_p99(std::span<const double> values);

/// A paired comparison of two stacks A and B flown on the same seeds: the 2 × 2 table of
/// success and the exact McNemar test on its discordant pairs.
struct PairedComparison {
  std::int64_t pairs = 0;      ///< Seeds flown by both.
  std::int64_t both = 0;       ///< Both succeeded.
  std::int64_t only_a = 0;     ///< A succeeded, B failed (b in McNemar's notation).
  std::int64_t only_b = 0;     ///< A failed, B succeeded (c).
  std::int64_t neither = 0;    ///< Both failed.
  /// Two-sided exact McNemar p-value: min(1, 2 P(X <= min(b, c))), X ~ Binomial(b + c, 1/2);
  /// 1 without discordant pairs. Small: the stacks' success rates differ.
  double p_value = 1.0;
};

/// The exact McNemar p-value for b = only_a and c = only_b discordant pairs (see
/// PairedComparison::p_value). Throws InvalidParameter for a negative count.
double mcnemar_exact_p(std::int64_t only_a, std::int64_t only_b);

/// The paired comparison of the success flags of A and B on the same seeds (element i of both
/// is seed i). Throws std::invalid_argument if the lengths differ.
PairedComparison compare_paired(const std::vector<bool>& success_a, const std::vector<bool>& success_b);

/// How many runs a claimed success rate needs: the smallest n such that n runs with `failures`
/// failures give a Clopper–Pearson interval (at `confidence`, two-sided) whose lower bound is at
/// least `claimed_rate`, i.e. P(at most `failures` failures in n | rate = claimed_rate) <= α/2.
/// With no failures this is n = ⌈ln(α/2) / ln(claimed_rate)⌉ (e.g. 736 runs for 99.5 % at 95 %).
/// Requires 0 < claimed_rate < 1, failures >= 0, 0 < confidence < 1; throws InvalidParameter
/// otherwise, or if n would exceed 2^53.
std::int64_t runs_needed(double claimed_rate, std::int64_t failures, double confidence = 0.95);

}  // namespace ffibvs::stats
