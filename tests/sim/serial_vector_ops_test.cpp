// install_serial_vector_ops: every kernel gives SUNDIALS' own result bit for bit, for the
// coefficient special cases and the aliasings CVODE uses.
#include "sim/internal/serial_vector_ops.hpp"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

namespace ffibvs::sim::internal {
namespace {

constexpr int kN = 23;  // odd: covers any unrolled or vectorised tail
constexpr int kVectors = 4;

/// Two sets of kVectors serial vectors with equal contents: stock[i] has SUNDIALS' kernels,
/// fast[i] ffibvs' (clones of a vector with the kernels installed, as CVODE makes them).
class SerialVectorOpsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SUNContext_Create(nullptr, &ctx_), 0);
    N_Vector fast_proto = N_VNew_Serial(kN, ctx_);
    install_serial_vector_ops(fast_proto);
    for (int i = 0; i < kVectors; ++i) {
      stock_[i] = N_VNew_Serial(kN, ctx_);
      fast_[i] = N_VClone(fast_proto);
    }
    N_VDestroy(fast_proto);
    fill(1);
  }
  void TearDown() override {
    for (int i = 0; i < kVectors; ++i) {
      N_VDestroy(stock_[i]);
      N_VDestroy(fast_[i]);
    }
    SUNContext_Free(&ctx_);
  }
  /// Same random contents in both sets, with zeros, negatives and spread magnitudes.
  void fill(unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_int_distribution<int> e(-8, 8);
    for (int v = 0; v < kVectors; ++v)
      for (int j = 0; j < kN; ++j) {
        const double x = (j % 7 == 3 && v != 1) ? 0.0 : std::ldexp(u(rng), e(rng));
        NV_Ith_S(stock_[v], j) = x;
        NV_Ith_S(fast_[v], j) = x;
      }
  }
  /// Runs op on both sets and expects identical contents (every bit) and identical results.
  template <class Op>
  void expect_same(const char* what, Op op) {
    const auto a = op(stock_);
    const auto b = op(fast_);
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what << ": returned " << a << " against " << b;
    for (int v = 0; v < kVectors; ++v)
      EXPECT_EQ(std::memcmp(N_VGetArrayPointer(stock_[v]), N_VGetArrayPointer(fast_[v]), kN * sizeof(double)), 0)
          << what << ": vector " << v << " differs";
  }

  SUNContext ctx_ = nullptr;
  std::array<N_Vector, kVectors> stock_{};
  std::array<N_Vector, kVectors> fast_{};
};

using V = std::array<N_Vector, kVectors>;

// Without this the comparisons below would compare SUNDIALS with itself.
TEST_F(SerialVectorOpsTest, KernelsAreInstalledAndClonedAndOnlyOnSerialVectors) {
  EXPECT_EQ(stock_[0]->ops->nvlinearsum, &N_VLinearSum_Serial);
  EXPECT_NE(fast_[0]->ops->nvlinearsum, &N_VLinearSum_Serial);
  EXPECT_NE(fast_[0]->ops->nvwrmsnorm, &N_VWrmsNorm_Serial);
  EXPECT_NE(fast_[0]->ops->nvscale, &N_VScale_Serial);
  EXPECT_EQ(fast_[0]->ops->nvlinearcombination, nullptr);  // composed by SUNDIALS from the kernels
  install_serial_vector_ops(nullptr);                      // no-op, no crash
}

TEST_F(SerialVectorOpsTest, LinearSumEveryCoefficientCaseAndAliasing) {
  const std::array<double, 7> cs = {1.0, -1.0, 0.0, 0.3, -0.3, 2.5, 1.0 / 3.0};
  int cases = 0;
  for (double a : cs)
    for (double b : cs)
      for (int alias = 0; alias < 3; ++alias) {  // z distinct, z == x, z == y
        fill(static_cast<unsigned>(++cases));
        expect_same("N_VLinearSum", [&](V& v) {
          N_Vector z = alias == 0 ? v[2] : alias == 1 ? v[0] : v[1];
          N_VLinearSum(a, v[0], b, v[1], z);
          return 0;
        });
      }
  // a == b and a == -b round differently from a x + b y: these cases are the ones that matter.
  fill(99);
  expect_same("a == b", [](V& v) { N_VLinearSum(0.1, v[0], 0.1, v[1], v[2]); return 0; });
  expect_same("a == -b", [](V& v) { N_VLinearSum(0.1, v[0], -0.1, v[1], v[2]); return 0; });
}

TEST_F(SerialVectorOpsTest, ElementwiseKernels) {
  for (double c : {1.0, -1.0, 0.0, 0.7, -3.0}) {
    expect_same("N_VScale", [&](V& v) { N_VScale(c, v[0], v[2]); return 0; });
    expect_same("N_VScale in place", [&](V& v) { N_VScale(c, v[0], v[0]); return 0; });
    expect_same("N_VConst", [&](V& v) { N_VConst(c, v[3]); return 0; });
    expect_same("N_VAddConst", [&](V& v) { N_VAddConst(v[1], c, v[2]); return 0; });
    expect_same("N_VCompare", [&](V& v) { N_VCompare(c, v[1], v[2]); return 0; });
    fill(7);
  }
  expect_same("N_VProd", [](V& v) { N_VProd(v[0], v[1], v[2]); return 0; });
  expect_same("N_VDiv", [](V& v) { N_VDiv(v[0], v[1], v[2]); return 0; });  // v[1] has no zero
  expect_same("N_VAbs", [](V& v) { N_VAbs(v[0], v[2]); return 0; });
  expect_same("N_VInv", [](V& v) { N_VInv(v[1], v[2]); return 0; });
  expect_same("N_VInvTest with zeros", [](V& v) { return N_VInvTest(v[0], v[2]); });
  expect_same("N_VInvTest", [](V& v) { return N_VInvTest(v[1], v[2]); });
  expect_same("N_VConstrMask", [](V& v) {
    for (int j = 0; j < kN; ++j) NV_Ith_S(v[3], j) = static_cast<double>(j % 5) - 2.0;  // -2..2
    return N_VConstrMask(v[3], v[0], v[2]);
  });
}

TEST_F(SerialVectorOpsTest, Reductions) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    fill(seed);
    expect_same("N_VDotProd", [](V& v) { return N_VDotProd(v[0], v[1]); });
    expect_same("N_VMaxNorm", [](V& v) { return N_VMaxNorm(v[0]); });
    expect_same("N_VWrmsNorm", [](V& v) { return N_VWrmsNorm(v[0], v[1]); });
    expect_same("N_VWrmsNormMask", [](V& v) { return N_VWrmsNormMask(v[0], v[1], v[2]); });
    expect_same("N_VMin", [](V& v) { return N_VMin(v[0]); });
    expect_same("N_VWL2Norm", [](V& v) { return N_VWL2Norm(v[0], v[1]); });
    expect_same("N_VL1Norm", [](V& v) { return N_VL1Norm(v[0]); });
    expect_same("N_VMinQuotient", [](V& v) { return N_VMinQuotient(v[0], v[2]); });
    expect_same("N_VWSqrSumLocal", [](V& v) { return N_VWSqrSumLocal(v[0], v[1]); });
    expect_same("N_VDotProdLocal", [](V& v) { return N_VDotProdLocal(v[1], v[2]); });
  }
  // The all-zero vector: SUNRsqrt's non-positive branch.
  expect_same("N_VWrmsNorm of zero", [](V& v) { N_VConst(0.0, v[0]); return N_VWrmsNorm(v[0], v[1]); });
}

// The fused operations CVODE calls, composed by SUNDIALS from the kernels.
TEST_F(SerialVectorOpsTest, FusedOperationsComposedFromTheKernels) {
  std::array<double, 3> c = {1.0, -0.25, 0.125};
  expect_same("N_VLinearCombination z == X[0], c0 == 1", [&](V& v) {
    std::array<N_Vector, 3> x = {v[0], v[1], v[2]};
    return N_VLinearCombination(3, c.data(), x.data(), v[0]);
  });
  c[0] = 0.5;
  expect_same("N_VLinearCombination z == X[0]", [&](V& v) {
    std::array<N_Vector, 3> x = {v[0], v[1], v[2]};
    return N_VLinearCombination(3, c.data(), x.data(), v[0]);
  });
  expect_same("N_VLinearCombination", [&](V& v) {
    std::array<N_Vector, 3> x = {v[0], v[1], v[2]};
    return N_VLinearCombination(3, c.data(), x.data(), v[3]);
  });
  expect_same("N_VScaleAddMulti", [&](V& v) {
    std::array<N_Vector, 2> y = {v[1], v[2]};
    std::array<double, 2> a = {1.0, -0.75};
    return N_VScaleAddMulti(2, a.data(), v[0], y.data(), y.data());
  });
}

}  // namespace
}  // namespace ffibvs::sim::internal
