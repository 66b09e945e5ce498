// No heap allocation in the per-step code: ibvs_step, command_4dof, fit_square, the camera
// projection and the virtual-image transform. Eigen's own allocations are caught with
// EIGEN_RUNTIME_NO_MALLOC (this translation unit is the only one in its executable that
// includes Eigen, and eigen_assert throws so the check also works in Release); other
// allocations are counted by replacing the global operator new.
#include <atomic>
#include <cstdlib>
#include <new>
#include <stdexcept>

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) \
  do { if (!(x)) throw std::logic_error("eigen_assert failed: " #x); } while (false)

#include <gtest/gtest.h>

#include "camera/virtual_image.hpp"
#include "ibvs/ibvs.hpp"

namespace {
std::atomic<long> g_new_calls{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_new_calls;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ffibvs::ibvs {
namespace {

// RAII guard: forbids Eigen heap allocation and records operator-new calls in its scope.
struct NoHeap {
  long start = g_new_calls.load();
  NoHeap() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoHeap() { Eigen::internal::set_is_malloc_allowed(true); }
  long news() const { return g_new_calls.load() - start; }
};

TEST(NoHeapAllocation, DetectorCatchesEigenAndNewAllocations) {
  {
    NoHeap guard;
    EXPECT_THROW({ Eigen::MatrixXd m(10, 10); m.setZero(); }, std::logic_error);
  }
  NoHeap guard;
  void* p = ::operator new(16);  // a direct call: not subject to new-expression elision
  ::operator delete(p);
  EXPECT_EQ(guard.news(), 1);
}

TEST(NoHeapAllocation, PerStepFunctions) {
  const camera::PinholeParams cp = camera::pinhole_from_hfov(1.79, 2048, 1536);
  camera::PinholeParams dp = cp;
  dp.distortion = camera::Distortion{-0.2, 0.05, 1e-3, -1e-3, 0.0};
  const camera::PinholeCamera cam(dp);
  IbvsParams params;
  params.max_vxy_mps = 0.01;  // exercise the saturation branches too
  params.max_vz_mps = 0.01;
  params.max_yaw_rate_radps = 0.001;
  LevelParams level;
  const std::array<Vec2, 4> s = square_corners(Vec2(120.0, -40.0), 300.0, 0.2);
  std::array<Vec2, 16> s16, s16_d;
  for (int i = 0; i < 16; ++i) {
    s16[i] = Vec2(10.0 * i, -7.0 * i + 3.0);
    s16_d[i] = Vec2(9.0 * i, -6.0 * i);
  }
  const Mat3 R_VC_C = R_virtual_from_cam(0.1, -0.2, R_body_cam_down());

  double sink = 0.0;
  NoHeap guard;
  for (int rep = 0; rep < 3; ++rep) {
    for (const bool comp : {false, true}) {
      params.square_compensation = comp;
      params.depth = comp ? DepthSource::MarkerGeometry : DepthSource::Altitude;
      const IbvsOutput out = ibvs_step(params, level, cp.fx_px, cp.fy_px, s, 7.0);
      sink += out.v_VC.sum() + out.condition_number;
    }
    double cond = 0.0;
    sink += command_4dof(s16, s16_d, 9.0, cp.fx_px, cp.fy_px, 0.5, 1e-6, &cond).sum() + cond;
    sink += command_4dof(s, s, 9.0, cp.fx_px, cp.fy_px, 0.5, 1e-6).sum();
    sink += fit_square(s).side_px;
    Vec2 px;
    Eigen::Matrix<double, 2, 3> J;
    if (cam.project(Vec3(0.3, -0.2, 5.0), px, &J)) sink += px.sum() + J.sum();
    const Vec2 v = camera::to_virtual(cam, px, R_VC_C);
    sink += camera::from_virtual(cam, v, R_VC_C).sum();
    sink += world_command(Vec4(1, 2, 3, 4), 0.3, R_body_cam_down(), Vec2(5.14, 0.0)).sum();
  }
  EXPECT_EQ(guard.news(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace ffibvs::ibvs
