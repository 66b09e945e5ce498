// ShipEstimator::step allocates nothing: the global operator new is replaced in this
// executable to count calls, and a run of fused steps (both sources updated, every fusion
// rule, plus steps with nothing, a gated outlier and a re-initialisation) must not call it.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "estimation/ship_estimator.hpp"
#include "estimation/stacked_crackle_kf.hpp"

namespace {
std::atomic<long> g_news{0};
}

// The replacements below pair malloc / aligned_alloc with free, which is correct; GCC's
// new/delete pairing heuristic cannot see that through the replaced operators.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t al) {
  ++g_news;
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace ffibvs::estimation {
namespace {

TEST(ShipEstimatorNoAlloc, CounterSeesAllocations) {
  const long before = g_news.load();
  auto* v = new std::vector<double>(100);
  delete v;
  EXPECT_GE(g_news.load() - before, 2);  // the vector object and its buffer
}

TEST(ShipEstimatorNoAlloc, StepAllocatesNothing) {
  for (FusionRule rule : {FusionRule::Paper, FusionRule::BarShalomCampo,
                          FusionRule::CovarianceIntersection}) {
    EstimatorParams prm;
    prm.fusion = rule;
    prm.gps.gate_nis = 18.47;
    ShipEstimator est(prm);
    long during = 0;
    for (int k = 0; k < 300; ++k) {
      const double t = 0.1 * k;
      const long before = g_news.load();
      // Both sources every step, a gap (k in [100, 120): nothing, camera times out),
      // an outlier GPS fix at k = 150.
      if (k < 100 || k >= 120) {
        const double jump = (k == 150) ? 50.0 : 0.0;
        est.add(PositionVelocityMeasurement{t - 0.03, Vec2(5.0 * t + jump, 1.0), Vec2(5.0, 0.0)});
        est.add(PositionMeasurement{t - 0.01, Vec2(5.0 * t, 1.0)});
      }
      const EstimatorOutput o = est.step(t);
      during += g_news.load() - before;
      ASSERT_TRUE(o.valid);
    }
    EXPECT_EQ(during, 0) << to_string(rule);
    EXPECT_GE(est.gps().counters().gated, 1u);
    EXPECT_GE(est.camera().counters().initialisations, 2u);
  }
}

TEST(ShipEstimatorNoAlloc, StackedBaselineAllocatesNothing) {
  StackedCrackleKF a, b;
  a.reset(StackedCrackleKF::Vec::Zero(), StackedCrackleKF::Mat::Identity());
  b.reset(StackedCrackleKF::Vec::Zero(), StackedCrackleKF::Mat::Identity());
  const long before = g_news.load();
  StackedCrackleKF::Vec x;
  StackedCrackleKF::Mat P;
  for (int k = 0; k < 10; ++k) {
    a.predict(0.1, 1e4);
    b.predict(0.1, 1e4);
    a.update(Eigen::Matrix<double, 6, 1>::Zero(), StackedCrackleKF::H_vel(),
             Eigen::Matrix<double, 6, 6>::Identity());
    b.update(Eigen::Matrix<double, 4, 1>::Zero(), StackedCrackleKF::H_pos(),
             Eigen::Matrix<double, 4, 4>::Identity());
    StackedCrackleKF::fuse_paper(a.x(), a.P(), b.x(), b.P(), x, P);
  }
  EXPECT_EQ(g_news.load() - before, 0);
}

}  // namespace
}  // namespace ffibvs::estimation
