// Benchmarks of the per-step IBVS code: one ibvs_step (4 points: square fit, 8x4 SVD, gain,
// saturation) and the 4-DOF truncated pseudo-inverse command for 4 and 16 points, plus the
// virtual-image transform of the 4 features that precedes a step. Baseline: the command with
// dynamic-size Eigen types (BM_Command4dofDynamic).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "camera/virtual_image.hpp"
#include "ibvs/ibvs.hpp"

namespace {

using namespace ffibvs;

template <std::size_t N>
std::array<Vec2, N> random_features(std::uint64_t seed, double spread_px) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::array<Vec2, N> s;
  for (auto& x : s) x = Vec2(spread_px * U(rng), spread_px * U(rng));
  return s;
}

void BM_IbvsStep(benchmark::State& state) {
  const camera::PinholeParams cp = camera::pinhole_from_hfov(1.79, 2048, 1536);
  ibvs::IbvsParams params;
  ibvs::LevelParams level;
  std::array<Vec2, 4> s = ibvs::square_corners(Vec2(120.0, -40.0), 300.0, 0.2);
  const auto noise = random_features<4>(1, 3.0);
  for (int i = 0; i < 4; ++i) s[i] += noise[i];
  for (auto _ : state) {
    benchmark::DoNotOptimize(s);
    const ibvs::IbvsOutput out = ibvs::ibvs_step(params, level, cp.fx_px, cp.fy_px, s, 9.0);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_IbvsStep);

template <std::size_t N>
void BM_Command4dof(benchmark::State& state) {
  const auto s = random_features<N>(2, 600.0);
  const auto s_d = random_features<N>(3, 600.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(s);
    double cond = 0.0;
    const Vec4 v = ibvs::command_4dof<N>(s, s_d, 9.0, 820.0, 820.0, 0.5, 1e-6, &cond);
    benchmark::DoNotOptimize(v);
    benchmark::DoNotOptimize(cond);
  }
}
BENCHMARK(BM_Command4dof<4>);
BENCHMARK(BM_Command4dof<16>);

// Baseline for the two above: the same command with dynamic-size Eigen types (heap-allocated
// L, e and SVD), the way it is often written. Same maths, same result.
Vec4 command_4dof_dynamic(const std::vector<Vec2>& s, const std::vector<Vec2>& s_d, double Z_m,
                          double fx, double fy, double lambda, double min_ratio) {
  const Eigen::Index n = static_cast<Eigen::Index>(s.size());
  Eigen::MatrixXd L(2 * n, 4);
  Eigen::VectorXd e(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    L.block<2, 4>(2 * i, 0) = ibvs::interaction_matrix_4dof(s[k], Z_m, fx, fy);
    e.segment<2>(2 * i) = s[k] - s_d[k];
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(L, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(sigma.size());
  for (Eigen::Index i = 0; i < sigma.size(); ++i)
    if (sigma(i) > min_ratio * sigma(0)) inv(i) = 1.0 / sigma(i);
  const Eigen::VectorXd v = svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose() * e;
  return -lambda * Vec4(v(0), v(1), v(2), v(3));
}

template <std::size_t N>
void BM_Command4dofDynamic(benchmark::State& state) {
  const auto a = random_features<N>(2, 600.0), b = random_features<N>(3, 600.0);
  const std::vector<Vec2> s(a.begin(), a.end()), s_d(b.begin(), b.end());
  const Vec4 fixed = ibvs::command_4dof<N>(a, b, 9.0, 820.0, 820.0, 0.5, 1e-6);
  const Vec4 dyn = command_4dof_dynamic(s, s_d, 9.0, 820.0, 820.0, 0.5, 1e-6);
  if (!((fixed - dyn).norm() <= 1e-9 * (1.0 + fixed.norm()))) state.SkipWithError("baseline differs");
  for (auto _ : state) {
    benchmark::DoNotOptimize(s);
    const Vec4 v = command_4dof_dynamic(s, s_d, 9.0, 820.0, 820.0, 0.5, 1e-6);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_Command4dofDynamic<4>);
BENCHMARK(BM_Command4dofDynamic<16>);

void BM_ToVirtual4Points(benchmark::State& state) {
  camera::PinholeParams cp = camera::pinhole_from_hfov(deg2rad(102.0), 2048, 1536);
  cp.distortion = camera::Distortion{-0.28, 0.09, 1.2e-3, -0.8e-3, -0.012};
  const camera::PinholeCamera cam(cp);
  const Mat3 R_VC_C = R_virtual_from_cam(0.1, -0.15, R_body_cam_down());
  auto px = random_features<4>(4, 500.0);
  for (auto& p : px) p += Vec2(cp.cx_px, cp.cy_px);
  for (auto _ : state) {
    benchmark::DoNotOptimize(px);
    std::array<Vec2, 4> out;
    for (int i = 0; i < 4; ++i) out[i] = camera::to_virtual(cam, px[i], R_VC_C);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_ToVirtual4Points);

}  // namespace
