// Tests of the CVODE wrapper against closed-form solutions of a forced, damped oscillator.
// This file replaces the global operator new/delete (malloc/free based) to count allocations;
// GCC's -Wmismatched-new-delete cannot see that they match.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include "sim/cvode_integrator.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <vector>

#include "core/error.hpp"

// Counts operator new calls, to check that advance_to allocates nothing (C++ side; CVODE's own
// C code allocates only at setup by design).
static std::atomic<long> g_news{0};
void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ffibvs::sim {
namespace {

/// x'' + 2 zeta w x' + w^2 x = F cos(W t).
struct ForcedOscillator {
  static constexpr int kStates = 2;
  double w = 1.3, zeta = 0.05, F = 1.0, W = 0.9;
  void rhs(double t, const double* y, double* yd) const {
    yd[0] = y[1];
    yd[1] = F * std::cos(W * t) - 2.0 * zeta * w * y[1] - w * w * y[0];
  }
};

/// The same with a root function g = x - level.
struct OscillatorWithRoot : ForcedOscillator {
  double level = 0.5;
  int n_roots() const { return 1; }
  void roots(double, const double* y, double* g) const { g[0] = y[0] - level; }
};

/// Closed-form solution of ForcedOscillator from (t0, x0, v0): steady state plus the decaying
/// homogeneous solution.
struct Analytic {
  ForcedOscillator o;
  double t0, X, delta, wd, A, B;
  Analytic(const ForcedOscillator& osc, double t0_, double x0, double v0) : o(osc), t0(t0_) {
    const double a = o.w * o.w - o.W * o.W, b = 2.0 * o.zeta * o.w * o.W;
    X = o.F / std::hypot(a, b);
    delta = std::atan2(b, a);
    wd = o.w * std::sqrt(1.0 - o.zeta * o.zeta);
    A = x0 - xp(t0);
    B = (v0 - vp(t0) + o.zeta * o.w * A) / wd;
  }
  double xp(double t) const { return X * std::cos(o.W * t - delta); }
  double vp(double t) const { return -X * o.W * std::sin(o.W * t - delta); }
  double x(double t) const {
    const double s = t - t0;
    return std::exp(-o.zeta * o.w * s) * (A * std::cos(wd * s) + B * std::sin(wd * s)) + xp(t);
  }
  double v(double t) const {
    const double s = t - t0, zw = o.zeta * o.w;
    return std::exp(-zw * s) * ((-zw * A + wd * B) * std::cos(wd * s) + (-zw * B - wd * A) * std::sin(wd * s)) +
           vp(t);
  }
};

/// Bisection to 1e-15 s of f on [a, b] with a sign change.
template <class F>
double bisect(F f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200 && b - a > 1e-15; ++i) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

class CvodeMethods : public ::testing::TestWithParam<CvodeOptions::Method> {};

TEST_P(CvodeMethods, ForcedOscillatorMatchesClosedFormAndStopsExactly) {
  CvodeOptions o;
  o.method = GetParam();
  const ForcedOscillator osc;
  const Analytic ref(osc, 0.0, 0.0, 0.0);
  const std::array<double, 2> y0{0.0, 0.0};
  Cvode<ForcedOscillator> ode(osc, y0, 0.0, o);
  double max_err = 0.0;
  for (int k = 1; k <= 600; ++k) {
    const double t = k * 0.1;
    const AdvanceResult r = ode.advance_to(t);
    ASSERT_FALSE(r.root_found);
    ASSERT_EQ(r.t_s, t);      // exactly, not approximately
    ASSERT_EQ(ode.t_s(), t);
    max_err = std::max({max_err, std::abs(ode.y()[0] - ref.x(t)), std::abs(ode.y()[1] - ref.v(t))});
  }
  EXPECT_LT(max_err, 1e-6);
  EXPECT_GT(std::abs(ref.x(60.0)), 0.5);  // the solution is not trivially small
  // Same time again: a no-op.
  const long steps = ode.num_steps();
  EXPECT_EQ(ode.advance_to(60.0).t_s, 60.0);
  EXPECT_EQ(ode.num_steps(), steps);
}

TEST_P(CvodeMethods, FindsEveryLevelCrossingAndKeepsExactOutputTimes) {
  // The root is located on CVODE's own solution to ~1e-13 s; its distance to the analytic
  // crossing is the solution's error divided by |x'|, hence the tight tolerances here.
  CvodeOptions o;
  o.method = GetParam();
  o.rtol = 1e-12;
  o.atol = 1e-14;
  OscillatorWithRoot osc;
  const Analytic ref(osc, 0.0, 0.0, 0.0);
  // Analytic crossings of x = level on [0, 60] by a scan + bisection.
  std::vector<double> crossings;
  auto g = [&](double t) { return ref.x(t) - osc.level; };
  for (double t = 0.0; t < 60.0; t += 1e-3)
    if ((g(t) < 0) != (g(t + 1e-3) < 0)) crossings.push_back(bisect(g, t, t + 1e-3));
  ASSERT_GE(crossings.size(), 10u);

  Cvode<OscillatorWithRoot> ode(osc, std::array<double, 2>{0.0, 0.0}, 0.0, o);
  std::size_t found = 0;
  double max_root_err = 0.0, max_err = 0.0;
  for (int k = 1; k <= 600; ++k) {
    const double t = k * 0.1;
    for (;;) {
      const AdvanceResult r = ode.advance_to(t);
      if (!r.root_found) {
        ASSERT_EQ(r.t_s, t);
        break;
      }
      ASSERT_LT(found, crossings.size());
      EXPECT_EQ(r.root_index, 0);
      max_root_err = std::max(max_root_err, std::abs(r.t_s - crossings[found]));
      // Direction: rising when x' > 0 at the crossing.
      EXPECT_EQ(ode.roots_found()[0], ref.v(crossings[found]) > 0 ? 1 : -1);
      EXPECT_NEAR(ode.y()[0], osc.level, 1e-11);
      ++found;
    }
    max_err = std::max(max_err, std::abs(ode.y()[0] - ref.x(t)));
  }
  EXPECT_EQ(found, crossings.size());
  EXPECT_LT(max_root_err, 1e-9);
  EXPECT_LT(max_err, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(AdamsAndBdf, CvodeMethods,
                         ::testing::Values(CvodeOptions::Adams, CvodeOptions::Bdf),
                         [](const auto& info) {
                           return info.param == CvodeOptions::Adams ? std::string("Adams")
                                                                    : std::string("Bdf");
                         });

TEST(Cvode, RootDirectionsReportOnlyTheChosenCrossingsAndLeaveTheSolutionAsItIs) {
  // x = level crossed both ways; with direction -1 only the falling crossings stop the
  // integration, at the same times as without, and the solution at every tick is the same bits.
  OscillatorWithRoot osc;
  CvodeOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  Cvode<OscillatorWithRoot> both(osc, std::array<double, 2>{0.0, 0.0}, 0.0, o);
  Cvode<OscillatorWithRoot> falling(osc, std::array<double, 2>{0.0, 0.0}, 0.0, o);
  falling.set_root_directions(std::array<int, 1>{-1});
  std::vector<double> falls_both, falls_only;
  int rises = 0;
  for (int k = 1; k <= 400; ++k) {
    const double t = k * 0.1;
    for (AdvanceResult r; (r = both.advance_to(t)).root_found;) {
      if (both.roots_found()[0] < 0) falls_both.push_back(r.t_s);
      else ++rises;
    }
    for (AdvanceResult r; (r = falling.advance_to(t)).root_found;) {
      EXPECT_EQ(falling.roots_found()[0], -1);
      falls_only.push_back(r.t_s);
    }
    ASSERT_EQ(both.y()[0], falling.y()[0]) << t;
  }
  EXPECT_GE(rises, 3);
  ASSERT_EQ(falls_only.size(), falls_both.size());
  for (std::size_t i = 0; i < falls_only.size(); ++i) EXPECT_NEAR(falls_only[i], falls_both[i], 1e-9);
  EXPECT_THROW(falling.set_root_directions(std::array<int, 2>{-1, -1}), std::invalid_argument);
}

/// Records the latest time at which the right-hand side was evaluated.
struct Recording : ForcedOscillator {
  mutable double t_max = -1.0;
  void rhs(double t, const double* y, double* yd) const {
    t_max = std::max(t_max, t);
    ForcedOscillator::rhs(t, y, yd);
  }
};

TEST(Cvode, NeverEvaluatesTheRightHandSidePastTheStopTime) {
  // What CVodeSetStopTime buys over plain interpolation: a right-hand side that changes at
  // t_stop (a new control input) is never sampled beyond it.
  for (auto method : {CvodeOptions::Adams, CvodeOptions::Bdf}) {
    CvodeOptions o;
    o.method = method;
    o.max_step_s = 10.0;  // large steps would overshoot without a stop time
    Cvode<Recording> ode(Recording{}, std::array<double, 2>{0.0, 0.0}, 0.0, o);
    for (int k = 1; k <= 200; ++k) {
      const double t = 0.37 * k;
      ode.advance_to(t);
      ASSERT_LE(ode.system().t_max, t) << "k = " << k;
    }
  }
}

TEST(Cvode, InterpolatedDenseOutputIsAccurateAndCheap) {
  const ForcedOscillator osc;
  const Analytic ref(osc, 0.0, 0.0, 0.0);
  Cvode<ForcedOscillator> exact(osc, std::array<double, 2>{0.0, 0.0}, 0.0);
  Cvode<ForcedOscillator> interp(osc, std::array<double, 2>{0.0, 0.0}, 0.0);
  double max_err = 0.0;
  for (int k = 1; k <= 60000; ++k) {  // 1 kHz outputs over 60 s
    const double t = k * 1e-3;
    exact.advance_to(t);
    ASSERT_EQ(interp.advance_to(t, StopMode::Interpolate).t_s, t);
    ASSERT_EQ(interp.t_s(), t);
    max_err = std::max(max_err, std::abs(interp.y()[0] - ref.x(t)));
  }
  EXPECT_LT(max_err, 1e-6);
  EXPECT_GE(exact.num_steps(), 60000);             // one step per output at least
  EXPECT_LT(interp.num_steps() * 20, exact.num_steps());  // steps set by accuracy and max_step
}

TEST(Cvode, ReinitRestartsFromTheNewState) {
  const ForcedOscillator osc;
  Cvode<ForcedOscillator> ode(osc, std::array<double, 2>{0.0, 0.0}, 0.0);
  ode.advance_to(10.0);
  ode.reinit(10.0, std::array<double, 2>{1.0, -0.3});  // a jump of the state
  const Analytic ref(osc, 10.0, 1.0, -0.3);
  double max_err = 0.0;
  for (int k = 1; k <= 300; ++k) {
    const double t = 10.0 + k * 0.1;
    ode.advance_to(t);
    max_err = std::max(max_err, std::abs(ode.y()[0] - ref.x(t)));
  }
  EXPECT_LT(max_err, 1e-6);
  EXPECT_THROW(ode.reinit(0.0, std::array<double, 1>{1.0}), std::invalid_argument);
}

TEST(Cvode, InterpolateRightAfterAnExactAdvanceAndAReinitWorks) {
  // CVodeReInit keeps the stop time of the Exact advance before it (= the reinit time); the
  // wrapper must neutralise it, or this Interpolate call fails with CV_ILL_INPUT.
  const ForcedOscillator osc;
  Cvode<ForcedOscillator> ode(osc, std::array<double, 2>{0.0, 0.0}, 0.0);
  ode.advance_to(5.0, StopMode::Exact);
  ode.reinit(5.0, std::array<double, 2>{1.0, -0.3});
  const Analytic ref(osc, 5.0, 1.0, -0.3);
  double max_err = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const double t = 5.0 + k * 0.1;
    ASSERT_NO_THROW(ode.advance_to(t, StopMode::Interpolate)) << t;
    max_err = std::max(max_err, std::abs(ode.y()[0] - ref.x(t)));
  }
  EXPECT_LT(max_err, 1e-6);
}

TEST(Cvode, AdvanceToAllocatesNothing) {
  Cvode<OscillatorWithRoot> ode(OscillatorWithRoot{}, std::array<double, 2>{0.0, 0.0}, 0.0);
  ode.advance_to(1.0);
  const long before = g_news.load();
  int roots = 0;
  for (int k = 1; k <= 500; ++k)
    while (ode.advance_to(1.0 + k * 0.1).root_found) ++roots;
  EXPECT_EQ(g_news.load() - before, 0);
  EXPECT_GT(roots, 0);  // the root path was exercised too
}

/// y' = -lambda (y - cos t): stiff for large lambda.
struct Stiff {
  static constexpr int kStates = 1;
  double lambda = 1e3;
  void rhs(double t, const double* y, double* yd) const { yd[0] = -lambda * (y[0] - std::cos(t)); }
};

TEST(Cvode, BdfIsConfiguredForStiffProblems) {
  CvodeOptions o;
  o.max_step_s = 1.0;
  o.rtol = 1e-6;
  o.atol = 1e-9;
  o.method = CvodeOptions::Adams;
  Cvode<Stiff> adams(Stiff{}, std::array<double, 1>{1.0}, 0.0, o);
  o.method = CvodeOptions::Bdf;
  Cvode<Stiff> bdf(Stiff{}, std::array<double, 1>{1.0}, 0.0, o);
  adams.advance_to(10.0);
  bdf.advance_to(10.0);
  // Slow manifold y ~ cos t + sin t / lambda.
  const double y_ref = std::cos(10.0) + std::sin(10.0) / 1e3;
  EXPECT_NEAR(bdf.y()[0], y_ref, 1e-5);
  EXPECT_NEAR(adams.y()[0], y_ref, 1e-5);
  EXPECT_LT(bdf.num_steps() * 10, adams.num_steps());  // stability-limited Adams vs BDF
}

TEST(Cvode, TooMuchWorkBecomesCvodeErrorWithFlagName) {
  CvodeOptions o;
  o.max_steps = 5;
  Cvode<ForcedOscillator> ode(ForcedOscillator{}, std::array<double, 2>{0.0, 0.0}, 0.0, o);
  try {
    ode.advance_to(100.0);
    FAIL() << "no exception";
  } catch (const CvodeError& e) {
    EXPECT_EQ(e.flag_name(), "CV_TOO_MUCH_WORK");
    EXPECT_NE(std::string(e.what()).find("CV_TOO_MUCH_WORK"), std::string::npos);
    EXPECT_LT(e.flag(), 0);
  }
}

struct Throwing {
  static constexpr int kStates = 1;
  void rhs(double t, const double*, double* yd) const {
    if (t > 1.0) throw std::domain_error("rhs refused");
    yd[0] = 1.0;
  }
};

TEST(Cvode, ExceptionFromRhsPropagates) {
  Cvode<Throwing> ode(Throwing{}, std::array<double, 1>{0.0}, 0.0);
  EXPECT_THROW(ode.advance_to(2.0), std::domain_error);
}

TEST(Cvode, RejectsBadTimesAndSizes) {
  Cvode<ForcedOscillator> ode(ForcedOscillator{}, std::array<double, 2>{0.0, 0.0}, 0.0);
  ode.advance_to(1.0);
  EXPECT_THROW(ode.advance_to(0.5), std::invalid_argument);
  EXPECT_THROW(ode.advance_to(std::nan("")), std::invalid_argument);
  EXPECT_THROW((Cvode<ForcedOscillator>(ForcedOscillator{}, std::array<double, 3>{}, 0.0)),
               std::invalid_argument);
}

TEST(CvodeOptions, ValidateNamesTheKey) {
  auto key_of = [](auto mutate) {
    CvodeOptions o;
    mutate(o);
    try {
      o.validate("ship.cvode");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("no throw");
  };
  EXPECT_EQ(key_of([](CvodeOptions&) {}), "no throw");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.rtol = 0.0; }), "ship.cvode.rtol");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.atol = -1.0; }), "ship.cvode.atol");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.max_step_s = std::nan(""); }), "ship.cvode.max_step_s");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.max_steps = 0; }), "ship.cvode.max_steps");
  // Bounds CVODE can work with (issue 17: 1e-300 failed inside CVODE naming no key).
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.rtol = 1e-300; }), "ship.cvode.rtol");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.rtol = 2.0; }), "ship.cvode.rtol");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.max_step_s = 1e-300; }), "ship.cvode.max_step_s");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.max_step_s = 100.0; }), "ship.cvode.max_step_s");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.rtol = 1e-15; o.max_step_s = 1e-6; }), "no throw");
  EXPECT_EQ(key_of([](CvodeOptions& o) { o.method = static_cast<CvodeOptions::Method>(7); }),
            "ship.cvode.method");
  // The constructor validates too.
  CvodeOptions bad;
  bad.rtol = -1.0;
  EXPECT_THROW((Cvode<ForcedOscillator>(ForcedOscillator{}, std::array<double, 2>{}, 0.0, bad)),
               InvalidParameter);
}

}  // namespace
}  // namespace ffibvs::sim
