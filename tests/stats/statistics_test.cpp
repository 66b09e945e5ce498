// Tests of lib/stats against ground truth: values tabulated by an independent computation
// (tests/stats/clopper_pearson_reference.py: exact binomial sums in 60-digit decimals, which also
// reproduce R's binom.test to its printed digits), closed forms, identities, and exact coverage.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "stats/statistics.hpp"

namespace ffibvs::stats {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// |got − want| <= rel · |want| (or <= rel when want = 0).
::testing::AssertionResult near_rel(double got, double want, double rel) {
  const double tol = want == 0.0 ? rel : rel * std::abs(want);
  if (std::abs(got - want) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "got " << got << ", want " << want << " (rel. error "
                                       << std::abs(got - want) / (want == 0.0 ? 1.0 : std::abs(want)) << ")";
}

/// P(X >= a) for X ~ Binomial(a + b − 1, x) in long double, the sum of its terms: equals
/// I_x(a, b) for integer a, b (an evaluation sharing nothing with the continued fraction).
long double binomial_upper_tail(int a, int b, long double x) {
  const int n = a + b - 1;
  long double sum = 0.0L;
  for (int j = a; j <= n; ++j) {
    const long double log_c = std::lgamma(static_cast<long double>(n + 1)) - std::lgamma(static_cast<long double>(j + 1)) -
                              std::lgamma(static_cast<long double>(n - j + 1));
    sum += std::exp(log_c + j * std::log(x) + (n - j) * std::log1p(-x));
  }
  return sum;
}

// --- the incomplete beta function ----------------------------------------------------------

TEST(IncompleteBeta, MatchesTheBinomialSumForIntegerParameters) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> shape(1, 60);
  std::uniform_real_distribution<double> unit(0.001, 0.999);
  for (int i = 0; i < 400; ++i) {
    const int a = shape(rng), b = shape(rng);
    const double x = unit(rng);
    const double want = static_cast<double>(binomial_upper_tail(a, b, x));
    if (want < 1e-280) continue;  // beyond double's range: nothing to compare
    EXPECT_TRUE(near_rel(regularized_incomplete_beta(a, b, x), want, 1e-11)) << "a " << a << " b " << b << " x " << x;
  }
}

TEST(IncompleteBeta, LargeParametersMatchExactSums) {
  // 10^4 to 10^6 trials (a campaign's size), from the reference script at the exact doubles x.
  struct Case {
    double a, b, x, want;
  };
  const Case cases[] = {
      {4410, 5591, 0.44, 4.23961357329224421e-1},    {4410, 5591, 0.43, 1.35517081744290671e-2},
      {9000, 1001, 0.9, 5.08421039265268800e-1},     {19990, 11, 0.9993, 1.75588391614979922e-1},
      {199000, 1001, 0.995, 5.08409393580956112e-1}, {995000, 5001, 0.9948, 2.64019064451569059e-3},
  };
  for (const Case& c : cases)
    EXPECT_TRUE(near_rel(regularized_incomplete_beta(c.a, c.b, c.x), c.want, 2e-12)) << c.a << " " << c.b;
}

TEST(IncompleteBeta, ClosedFormsForNonIntegerParameters) {
  // I_x(1/2, 1/2) = (2/π) asin(√x) (the arcsine law); I_x(a, 1) = x^a; I_x(1, b) = 1 − (1 − x)^b.
  for (double x : {1e-8, 0.01, 0.2, 0.5, 0.77, 0.999, 1.0 - 1e-9}) {
    // (near 1 through the complement: asin is ill-conditioned at 1)
    const double arcsine = x < 0.5 ? 2.0 / kPi * std::asin(std::sqrt(x)) : 1.0 - 2.0 / kPi * std::asin(std::sqrt(1.0 - x));
    EXPECT_TRUE(near_rel(regularized_incomplete_beta(0.5, 0.5, x), arcsine, 1e-13)) << x;
    EXPECT_TRUE(near_rel(regularized_incomplete_beta(3.7, 1.0, x), std::pow(x, 3.7), 1e-13)) << x;
    EXPECT_TRUE(near_rel(regularized_incomplete_beta(1.0, 2.3, x), -std::expm1(2.3 * std::log1p(-x)), 1e-13)) << x;
  }
  EXPECT_EQ(regularized_incomplete_beta(2.0, 3.0, 0.0), 0.0);
  EXPECT_EQ(regularized_incomplete_beta(2.0, 3.0, 1.0), 1.0);
}

TEST(IncompleteBeta, SymmetryHoldsAcrossTheSwitchPoint) {
  // I_x(a, b) + I_{1−x}(b, a) = 1, evaluated on both branches of the continued fraction.
  for (double a : {0.3, 2.0, 17.5, 400.0})
    for (double b : {0.7, 3.0, 90.0, 2500.0})
      for (double x : {0.05, 0.3, 0.5, 0.81, 0.97})
        EXPECT_NEAR(regularized_incomplete_beta(a, b, x) + regularized_incomplete_beta(b, a, 1.0 - x), 1.0, 1e-12)
            << a << " " << b << " " << x;
}

TEST(IncompleteBeta, InverseRoundTripsIncludingFarTailsAndLargeParameters) {
  for (double a : {0.4, 1.0, 2.0, 35.0, 1e3, 1e5})
    for (double b : {0.6, 1.0, 7.0, 260.0, 1e4, 1e6})
      for (double p : {1e-12, 1e-6, 0.025, 0.3, 0.5, 0.975, 1.0 - 1e-9}) {
        const double x = inverse_regularized_incomplete_beta(a, b, p);
        ASSERT_TRUE(x >= 0.0 && x <= 1.0);
        // I(x) = p, or, where the root is not representable (e.g. 1 − x below the spacing of
        // doubles at 1), x is within 2 ulps of it: I brackets p over [x − 2 ulp, x + 2 ulp].
        const double down = std::nextafter(std::nextafter(x, 0.0), 0.0);
        const double up = std::nextafter(std::nextafter(x, 1.0), 1.0);
        EXPECT_TRUE(near_rel(regularized_incomplete_beta(a, b, x), p, 1e-9) ||
                    (regularized_incomplete_beta(a, b, down) <= p && p <= regularized_incomplete_beta(a, b, up)))
            << a << " " << b << " " << p << ": x = " << x;
      }
  EXPECT_EQ(inverse_regularized_incomplete_beta(2.0, 5.0, 0.0), 0.0);
  EXPECT_EQ(inverse_regularized_incomplete_beta(2.0, 5.0, 1.0), 1.0);
}

// --- Clopper–Pearson --------------------------------------------------------------------------

struct CpCase {
  long s, n;
  double low, high;
};

TEST(ClopperPearson, MatchesTabulatedValues) {
  // From clopper_pearson_reference.py (R's binom.test prints the same to its 7 digits, e.g.
  // 1/10: 0.002528579 0.445016117; 5/10: 0.187086 0.812914; 0/10: 0 0.3084971).
  const CpCase cases[] = {
      {0, 10, 0.0, 3.08497107818760824e-1},
      {10, 10, 6.91502892181239176e-1, 1.0},
      {1, 10, 2.52857854446178450e-3, 4.45016117028195420e-1},
      {5, 10, 1.87086028447398532e-1, 8.12913971552601468e-1},
      {3, 7, 9.89882784425078646e-2, 8.15948432359916988e-1},
      {82, 200, 3.41130645671467464e-1, 4.81578414787221066e-1},  // reports/paper_ss4: 82/200
      {196, 200, 9.49586390910103699e-1, 9.94524434120443550e-1},
      {0, 1000, 0.0, 3.68208389686567209e-3},
      {999, 1000, 9.94441075720173327e-1, 9.99974682512508706e-1},
  };
  for (const CpCase& c : cases) {
    const RateInterval r = clopper_pearson(c.s, c.n);
    EXPECT_TRUE(near_rel(r.low, c.low, 1e-11)) << c.s << "/" << c.n << " low";
    EXPECT_TRUE(near_rel(r.high, c.high, 1e-11)) << c.s << "/" << c.n << " high";
  }
}

TEST(ClopperPearson, NoneAndAllHaveClosedForms) {
  // 0/n: [0, 1 − (α/2)^(1/n)]; n/n: [(α/2)^(1/n), 1].
  for (long n : {1L, 2L, 10L, 137L, 5000L, 1000000L}) {
    const double log_b = std::log(0.025) / static_cast<double>(n), b = std::exp(log_b);
    const RateInterval none = clopper_pearson(0, n), all = clopper_pearson(n, n);
    EXPECT_EQ(none.low, 0.0);
    EXPECT_TRUE(near_rel(none.high, -std::expm1(log_b), 1e-12)) << n;
    EXPECT_TRUE(near_rel(all.low, b, 1e-14)) << n;
    EXPECT_EQ(all.high, 1.0);
  }
  const RateInterval empty = clopper_pearson(0, 0);
  EXPECT_EQ(empty.low, 0.0);
  EXPECT_EQ(empty.high, 1.0);
}

TEST(ClopperPearson, OtherConfidenceLevelsAndLargeCampaigns) {
  // 90 %, 7/20, from the reference script.
  const RateInterval r = clopper_pearson(7, 20, 0.90);
  EXPECT_TRUE(near_rel(r.low, 1.77310917574449116e-1, 1e-11));
  EXPECT_TRUE(near_rel(r.high, 5.58034511315488724e-1, 1e-11));
  // 10^6 landings: the bounds bracket the rate, are ordered, and shrink like 1/sqrt(n).
  const RateInterval big = clopper_pearson(995000, 1000000);
  EXPECT_LT(big.low, 0.995);
  EXPECT_GT(big.high, 0.995);
  const double half = 1.96 * std::sqrt(0.995 * 0.005 / 1e6);  // normal approximation, fine here
  EXPECT_NEAR(big.low, 0.995 - half, 0.05 * half);
  EXPECT_NEAR(big.high, 0.995 + half, 0.05 * half);
}

TEST(ClopperPearson, ExactCoverageIsAtLeastTheConfidenceForEveryRate) {
  // Coverage(p) = sum over s of P(S = s | n, p) [low(s) <= p <= high(s)]: computed exactly.
  const int n = 40;
  std::vector<RateInterval> iv;
  for (int s = 0; s <= n; ++s) iv.push_back(clopper_pearson(s, n));
  for (int i = 1; i < 200; ++i) {
    const double p = i / 200.0;
    double coverage = 0.0;
    for (int s = 0; s <= n; ++s) {
      const double pmf = binomial_cdf(s, n, p) - binomial_cdf(s - 1, n, p);
      if (iv[static_cast<std::size_t>(s)].low <= p && p <= iv[static_cast<std::size_t>(s)].high) coverage += pmf;
    }
    EXPECT_GE(coverage, 0.95 - 1e-12) << "p = " << p;
  }
}

TEST(ClopperPearson, InvalidArgumentsNameTheArgument) {
  const auto key_of = [](auto f) {
    try {
      f();
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("no throw");
  };
  EXPECT_EQ(key_of([] { clopper_pearson(11, 10); }), "clopper_pearson.successes");
  EXPECT_EQ(key_of([] { clopper_pearson(-1, 10); }), "clopper_pearson.successes");
  EXPECT_EQ(key_of([] { clopper_pearson(0, -3); }), "clopper_pearson.trials");
  EXPECT_EQ(key_of([] { clopper_pearson(3, 10, 1.0); }), "clopper_pearson.confidence");
  EXPECT_EQ(key_of([] { clopper_pearson(3, 10, std::nan("")); }), "clopper_pearson.confidence");
  EXPECT_EQ(key_of([] { regularized_incomplete_beta(0.0, 1.0, 0.5); }), "regularized_incomplete_beta.a");
  EXPECT_EQ(key_of([] { regularized_incomplete_beta(1.0, -2.0, 0.5); }), "regularized_incomplete_beta.b");
  EXPECT_EQ(key_of([] { regularized_incomplete_beta(1.0, 2.0, 1.5); }), "regularized_incomplete_beta.x");
  EXPECT_EQ(key_of([] { inverse_regularized_incomplete_beta(1.0, 2.0, -0.1); }), "inverse_regularized_incomplete_beta.p");
  EXPECT_EQ(key_of([] { binomial_cdf(1, -1, 0.5); }), "binomial_cdf.n");
  EXPECT_EQ(key_of([] { binomial_cdf(1, 3, 2.0); }), "binomial_cdf.p");
  EXPECT_EQ(key_of([] { mcnemar_exact_p(-1, 3); }), "mcnemar_exact_p.only_a");
  EXPECT_EQ(key_of([] { mcnemar_exact_p(1, -3); }), "mcnemar_exact_p.only_b");
  EXPECT_EQ(key_of([] { runs_needed(1.0, 0); }), "runs_needed.claimed_rate");
  EXPECT_EQ(key_of([] { runs_needed(0.0, 0); }), "runs_needed.claimed_rate");
  EXPECT_EQ(key_of([] { runs_needed(0.9, -1); }), "runs_needed.failures");
  EXPECT_EQ(key_of([] { runs_needed(0.9, 0, 0.0); }), "runs_needed.confidence");
  EXPECT_EQ(key_of([] { runs_needed(1.0 - 1e-17, 0); }), "runs_needed.claimed_rate");  // rounds to 1
  EXPECT_EQ(key_of([] { quantile_sorted(std::vector<double>{1.0}, 1.5); }), "quantile_sorted.p");
}

// --- quantiles ------------------------------------------------------------------------------

TEST(Quantiles, Type7OnKnownSamples) {
  // numpy.percentile([1, 2, 3, 4], [50, 95, 99]) = [2.5, 3.85, 3.97] (h = 3p).
  const std::vector<double> four{1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(quantile_sorted(four, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile_sorted(four, 0.95), 3.85);
  EXPECT_DOUBLE_EQ(quantile_sorted(four, 0.99), 3.97);
  EXPECT_EQ(quantile_sorted(four, 0.0), 1.0);
  EXPECT_EQ(quantile_sorted(four, 1.0), 4.0);
  // 1..100: h = 99p; p95 = 95 + 0.05, p99 = 99 + 0.01, p50 = 50.5.
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);  // unsorted input: the helper sorts a copy
  const Quantiles q = quantiles_p50_p95_p99(hundred);
  EXPECT_DOUBLE_EQ(q.p50, 50.5);
  EXPECT_DOUBLE_EQ(q.p95, 95.05);
  EXPECT_DOUBLE_EQ(q.p99, 99.01);
  EXPECT_EQ(hundred.front(), 100.0);  // the input is not modified
  // One value: every quantile is that value; none: NaN.
  const Quantiles one = quantiles_p50_p95_p99(std::vector<double>{0.7});
  EXPECT_EQ(one.p50, 0.7);
  EXPECT_EQ(one.p99, 0.7);
  EXPECT_TRUE(std::isnan(quantiles_p50_p95_p99(std::vector<double>{}).p95));
}

TEST(Quantiles, RejectsUnsortedAndNaN) {
  EXPECT_THROW(quantile_sorted(std::vector<double>{2.0, 1.0}, 0.5), std::invalid_argument);
  EXPECT_THROW(quantile_sorted(std::vector<double>{}, 0.5), std::invalid_argument);
  EXPECT_THROW(quantiles_p50_p95_p99(std::vector<double>{1.0, std::nan(""), 3.0}), std::invalid_argument);
}

// --- McNemar ----------------------------------------------------------------------------------

TEST(McNemar, ExactPValuesOfConstructedTables) {
  // b = 10, c = 2: 2 P(X <= 2), X ~ Bin(12, 1/2) = 2 (1 + 12 + 66) / 4096 = 79/2048.
  EXPECT_TRUE(near_rel(mcnemar_exact_p(10, 2), 79.0 / 2048.0, 1e-13));
  EXPECT_TRUE(near_rel(mcnemar_exact_p(2, 10), 79.0 / 2048.0, 1e-13));
  EXPECT_TRUE(near_rel(mcnemar_exact_p(0, 6), 2.0 / 64.0, 1e-13));
  EXPECT_EQ(mcnemar_exact_p(5, 5), 1.0);
  EXPECT_EQ(mcnemar_exact_p(0, 0), 1.0);
  // b = 25, c = 40 from the reference script (exact binomial sum).
  EXPECT_TRUE(near_rel(mcnemar_exact_p(25, 40), 8.16815339415400597e-2, 1e-11));
}

TEST(McNemar, PairedComparisonCountsTheTable) {
  // Seeds 0..11: A succeeds on 0..9, B on 8..11 -> both 2, only A 8, only B 2, neither 0.
  std::vector<bool> a(12, false), b(12, false);
  for (int i = 0; i < 10; ++i) a[static_cast<std::size_t>(i)] = true;
  for (int i = 8; i < 12; ++i) b[static_cast<std::size_t>(i)] = true;
  const PairedComparison c = compare_paired(a, b);
  EXPECT_EQ(c.pairs, 12);
  EXPECT_EQ(c.both, 2);
  EXPECT_EQ(c.only_a, 8);
  EXPECT_EQ(c.only_b, 2);
  EXPECT_EQ(c.neither, 0);
  // 2 P(X <= 2), X ~ Bin(10, 1/2) = 2 (1 + 10 + 45) / 1024.
  EXPECT_TRUE(near_rel(c.p_value, 112.0 / 1024.0, 1e-13));
  EXPECT_THROW(compare_paired(a, std::vector<bool>(11)), std::invalid_argument);
}

// --- runs needed --------------------------------------------------------------------------------

TEST(RunsNeeded, ZeroFailuresMatchesTheClosedForm) {
  // n = ceil(ln(α/2) / ln(claim)): e.g. 736 runs for 99.5 %, 3688 for 99.9 %.
  for (double claim : {0.5, 0.8, 0.9, 0.95, 0.99, 0.995, 0.999, 0.9999, 0.99999}) {
    const auto want = static_cast<std::int64_t>(std::ceil(std::log(0.025) / std::log(claim)));
    EXPECT_EQ(runs_needed(claim, 0), want) << claim;
  }
  EXPECT_EQ(runs_needed(0.995, 0), 736);
  EXPECT_EQ(runs_needed(0.999, 0), 3688);
}

TEST(RunsNeeded, WithFailuresMatchesTheReferenceAndTheDefinition) {
  // From the reference script (exact binomial sums).
  EXPECT_EQ(runs_needed(0.9, 1), 54);
  EXPECT_EQ(runs_needed(0.99, 1), 555);
  EXPECT_EQ(runs_needed(0.99, 3), 874);
  EXPECT_EQ(runs_needed(0.995, 2), 1443);
  // The definition through the interval: at n the lower bound reaches the claim, at n − 1 not.
  for (double claim : {0.9, 0.97, 0.995})
    for (std::int64_t k : {0, 1, 4, 20}) {
      const std::int64_t n = runs_needed(claim, k);
      EXPECT_GE(clopper_pearson(n - k, n).low, claim * (1.0 - 1e-12)) << claim << " " << k;
      EXPECT_LT(clopper_pearson(n - 1 - k, n - 1).low, claim) << claim << " " << k;
    }
}

}  // namespace
}  // namespace ffibvs::stats
