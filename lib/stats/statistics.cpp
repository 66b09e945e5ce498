#include "stats/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/error.hpp"

namespace ffibvs::stats {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kTiny = 1e-300;  // keeps Lentz's denominators away from 0
constexpr double kPi = 3.14159265358979323846;

void require_shape(const char* fn, double a, double b) {
  check::positive(fn, "a", a);
  check::positive(fn, "b", b);
}

/// δ(a) = ln Γ(a) − ((a − ½) ln a − a + ½ ln 2π), the remainder of Stirling's formula: its
/// asymptotic series for a >= 10 (truncation error < 2e-14), else from lgamma (|ln Γ| < 13 there).
double stirling_remainder(double a) {
  if (a >= 10.0) {
    const double r = 1.0 / a, r2 = r * r;
    return r * (1.0 / 12 - r2 * (1.0 / 360 - r2 * (1.0 / 1260 - r2 * (1.0 / 1680 - r2 / 1188))));
  }
  return std::lgamma(a) - ((a - 0.5) * std::log(a) - a + 0.5 * std::log(2.0 * kPi));
}

/// ln of x^a (1 − x)^b / B(a, b), 0 < x < 1, written around the mean a / (a + b):
/// a ln(x (a + b) / a) + b ln((1 − x)(a + b) / b) + ½ ln(ab / (a + b)) − ½ ln 2π
/// − (δ(a) + δ(b) − δ(a + b)). This keeps its accuracy for large a, b, where a difference of
/// ln Γ values loses ~1e-9 at a + b = 1e6. Near the mean each log is log1p(±t / ·) with
/// t = x (a + b) − a (one rounding, by fma); far from it the logs of the factors.
double log_front(double a, double b, double x) {
  const double t = std::fma(x, a + b, -a);
  const double ta = t / a, tb = -t / b;
  const double la = std::abs(ta) < 0.5 ? std::log1p(ta) : std::log(x) + std::log1p(b / a);
  const double lb = std::abs(tb) < 0.5 ? std::log1p(tb) : std::log1p(-x) + std::log1p(a / b);
  return a * la + b * lb + 0.5 * std::log(a * b / (a + b)) - 0.5 * std::log(2.0 * kPi) -
         (stirling_remainder(a) + stirling_remainder(b) - stirling_remainder(a + b));
}

/// The continued fraction of I_x(a, b) (x^a (1 − x)^b / (a B(a, b)) times it), evaluated by the
/// modified Lentz method; converges fast for x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  // The number of terms grows like sqrt(max(a, b)); the cap is far above that.
  const int max_iter = 1000 + static_cast<int>(50.0 * std::sqrt(std::max(a, b)));
  for (int m = 1; m <= max_iter; ++m) {
    const double m2 = 2.0 * m;
    // Even step: d_{2m} = m (b − m) x / ((a + 2m − 1)(a + 2m)).
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    // Odd step: d_{2m+1} = −(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)).
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) <= 4.0 * kEps) return h;
  }
  throw std::runtime_error("regularized_incomplete_beta: continued fraction did not converge for a = " +
                           check::fmt(a) + ", b = " + check::fmt(b) + ", x = " + check::fmt(x));
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x) {
  require_shape("regularized_incomplete_beta", a, b);
  check::closed("regularized_incomplete_beta", "x", x, 0.0, 1.0);
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  // The fraction converges quickly on the side of the mean where x is small; the other side
  // through the symmetry I_x(a, b) = 1 − I_{1−x}(b, a).
  if (x < (a + 1.0) / (a + b + 2.0))
    return std::exp(log_front(a, b, x)) * beta_continued_fraction(a, b, x) / a;
  return 1.0 - std::exp(log_front(b, a, 1.0 - x)) * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double inverse_regularized_incomplete_beta(double a, double b, double p) {
  require_shape("inverse_regularized_incomplete_beta", a, b);
  check::closed("inverse_regularized_incomplete_beta", "p", p, 0.0, 1.0);
  if (p == 0.0) return 0.0;
  if (p == 1.0) return 1.0;
  // Closed forms: I_x(a, 1) = x^a and I_x(1, b) = 1 − (1 − x)^b.
  if (b == 1.0) return std::pow(p, 1.0 / a);
  if (a == 1.0) return -std::expm1(std::log1p(-p) / b);
  // Above the median solve for 1 − x, I_{1−x}(b, a) = 1 − p (exact in double: p > 0.5): a root
  // near 1 keeps its digits as a small number.
  if (p > 0.5) return 1.0 - inverse_regularized_incomplete_beta(b, a, 1.0 - p);
  // Bracketed Newton: I_x(a, b) − p is increasing in x; keep [lo, hi] around the root and bisect
  // whenever a Newton step leaves it. The density is the derivative.
  double lo = 0.0, hi = 1.0;
  double x = a / (a + b);  // the mean: inside (0, 1)
  for (int it = 0; it < 2000; ++it) {
    const double f = regularized_incomplete_beta(a, b, x) - p;
    if (f == 0.0) return x;
    if (f < 0.0) lo = x;
    else hi = x;
    const double log_density = log_front(a, b, x) - std::log(x) - std::log1p(-x);
    const double density = std::exp(log_density);
    double next = density > 0.0 && std::isfinite(density) ? x - f / density : lo - 1.0;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= kEps * std::max(next, kTiny) || next == lo || next == hi) return next;
    x = next;
  }
  throw std::runtime_error("inverse_regularized_incomplete_beta: no convergence for a = " + check::fmt(a) +
                           ", b = " + check::fmt(b) + ", p = " + check::fmt(p));
}

double binomial_cdf(std::int64_t k, std::int64_t n, double p) {
  if (n < 0) throw InvalidParameter("binomial_cdf.n", std::to_string(n), ">= 0");
  check::closed("binomial_cdf", "p", p, 0.0, 1.0);
  if (k < 0) return 0.0;
  if (k >= n) return 1.0;
  // P(X <= k) = P(Beta(n − k, k + 1) >= p) = I_{1−p}(n − k, k + 1).
  return regularized_incomplete_beta(static_cast<double>(n - k), static_cast<double>(k + 1), 1.0 - p);
}

RateInterval clopper_pearson(std::int64_t successes, std::int64_t trials, double confidence) {
  if (trials < 0) throw InvalidParameter("clopper_pearson.trials", std::to_string(trials), ">= 0");
  if (successes < 0 || successes > trials)
    throw InvalidParameter("clopper_pearson.successes", std::to_string(successes),
                           "[0, " + std::to_string(trials) + "] (the trials)");
  check::open("clopper_pearson", "confidence", confidence, 0.0, 1.0);
  RateInterval r;
  if (trials == 0) return r;
  const double alpha = 1.0 - confidence;
  const double s = static_cast<double>(successes), n = static_cast<double>(trials);
  r.low = successes == 0 ? 0.0 : inverse_regularized_incomplete_beta(s, n - s + 1.0, 0.5 * alpha);
  r.high = successes == trials ? 1.0 : inverse_regularized_incomplete_beta(s + 1.0, n - s, 1.0 - 0.5 * alpha);
  return r;
}

double quantile_sorted(std::span<const double> sorted, double p) {
  check::closed("quantile_sorted", "p", p, 0.0, 1.0);
  if (sorted.empty()) throw std::invalid_argument("quantile_sorted: empty sample");
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (std::isnan(sorted[i])) throw std::invalid_argument("quantile_sorted: NaN at index " + std::to_string(i));
    if (i > 0 && sorted[i] < sorted[i - 1])
      throw std::invalid_argument("quantile_sorted: not sorted ascending at index " + std::to_string(i));
  }
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto j = static_cast<std::size_t>(std::floor(h));
  if (j + 1 >= sorted.size()) return sorted.back();
  const double g = h - static_cast<double>(j);
  // Equal neighbours give exactly their value (also for infinite ones).
  return sorted[j] == sorted[j + 1] ? sorted[j] : sorted[j] + g * (sorted[j + 1] - sorted[j]);
}

Quantiles quantiles_p50_p95_p99(std::span<const double> values) {
  Quantiles q;
  if (values.empty()) return q;
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());  // NaN (unordered) is reported by quantile_sorted
  q.p50 = quantile_sorted(v, 0.50);
  q.p95 = quantile_sorted(v, 0.95);
  q.p99 = quantile_sorted(v, 0.99);
  return q;
}

double mcnemar_exact_p(std::int64_t only_a, std::int64_t only_b) {
  if (only_a < 0) throw InvalidParameter("mcnemar_exact_p.only_a", std::to_string(only_a), ">= 0");
  if (only_b < 0) throw InvalidParameter("mcnemar_exact_p.only_b", std::to_string(only_b), ">= 0");
  const std::int64_t n = only_a + only_b;
  if (n == 0) return 1.0;
  return std::min(1.0, 2.0 * binomial_cdf(std::min(only_a, only_b), n, 0.5));
}

PairedComparison compare_paired(const std::vector<bool>& success_a, const std::vector<bool>& success_b) {
  if (success_a.size() != success_b.size())
    throw std::invalid_argument("compare_paired: " + std::to_string(success_a.size()) + " runs of A but " +
                                std::to_string(success_b.size()) + " of B (a paired test needs the same seeds)");
  PairedComparison c;
  c.pairs = static_cast<std::int64_t>(success_a.size());
  for (std::size_t i = 0; i < success_a.size(); ++i) {
    const bool a = success_a[i], b = success_b[i];
    c.both += a && b;
    c.only_a += a && !b;
    c.only_b += !a && b;
    c.neither += !a && !b;
  }
  c.p_value = mcnemar_exact_p(c.only_a, c.only_b);
  return c;
}

std::int64_t runs_needed(double claimed_rate, std::int64_t failures, double confidence) {
  check::open("runs_needed", "claimed_rate", claimed_rate, 0.0, 1.0);
  if (failures < 0) throw InvalidParameter("runs_needed.failures", std::to_string(failures), ">= 0");
  check::open("runs_needed", "confidence", confidence, 0.0, 1.0);
  const double tail = 0.5 * (1.0 - confidence);
  // The lower bound of n − k successes in n reaches the claim iff the Beta(n − k, k + 1) CDF at
  // the claim is at most α/2, i.e. P(at most k failures in n | claimed rate) <= α/2. That
  // probability falls as n grows (k fixed): find the first n by doubling, then bisection.
  const auto enough = [&](std::int64_t n) {
    return n > failures && regularized_incomplete_beta(static_cast<double>(n - failures),
                                                       static_cast<double>(failures + 1), claimed_rate) <= tail;
  };
  constexpr std::int64_t kMax = std::int64_t{1} << 53;
  std::int64_t lo = failures, hi = std::max<std::int64_t>(failures + 1, 1);  // enough(lo) is false: k of k fail
  while (!enough(hi)) {
    lo = hi;
    if (hi > kMax / 2)
      throw InvalidParameter("runs_needed.claimed_rate", check::fmt(claimed_rate),
                             "a rate that fewer than 2^53 runs can show");
    hi *= 2;
  }
  while (hi - lo > 1) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    if (enough(mid)) hi = mid;
    else lo = mid;
  }
  return hi;
}

}  // namespace ffibvs::stats
