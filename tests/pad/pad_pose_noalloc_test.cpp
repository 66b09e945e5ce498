// estimate_pad_pose allocates nothing: malloc (which Eigen's dynamic matrices and the default
// operator new both reach) and operator new are replaced in this executable to count calls, and
// a pose from 9 tags, from 1 tag, with noise, with a prior and with rejections must not call them.
// (glibc: the replacement forwards to __libc_malloc. Under a sanitizer, which owns malloc, only
// operator new is counted.)
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "pad/pad_pose.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FFIBVS_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define FFIBVS_COUNT_MALLOC 0
#endif
#endif
#if !defined(FFIBVS_COUNT_MALLOC) && defined(__GLIBC__)
#define FFIBVS_COUNT_MALLOC 1
#elif !defined(FFIBVS_COUNT_MALLOC)
#define FFIBVS_COUNT_MALLOC 0
#endif

namespace {
std::atomic<long> g_allocs{0};
}

#if FFIBVS_COUNT_MALLOC
extern "C" void* __libc_malloc(std::size_t n);
extern "C" void* malloc(std::size_t n) {
  ++g_allocs;
  return __libc_malloc(n);
}
namespace {
void* raw_alloc(std::size_t n) { return __libc_malloc(n); }  // counted once, by operator new
}  // namespace
#else
namespace {
void* raw_alloc(std::size_t n) { return std::malloc(n); }
}  // namespace
#endif

// The replacements pair malloc with free, which is correct; GCC's new/delete pairing heuristic
// cannot see that through the replaced operators.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = raw_alloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocs;
  if (void* p = raw_alloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace ffibvs::pad {
namespace {

// The detections of every tag for a camera at (0.3, -0.2, -h) above a tilted deck.
CameraFrame frame_at(const camera::PinholeCamera& cam, const PadLayout& pad, double h) {
  const Mat3 R_W_C = rotation_from_euler(Euler{0.05, -0.08, 0.0}) * R_body_cam_down();
  const Mat3 R_C_D = R_W_C.transpose() * rotation_from_euler(Euler{0.15, -0.1, 0.0});
  const Vec3 p_C_pad = R_W_C.transpose() * -Vec3(0.3, -0.2, -h);
  CameraFrame f;
  for (const Tag& t : pad.tags) {
    Detection d;
    d.id = t.id;
    bool ok = true;
    const auto c = tag_corners_D_m(t);
    for (std::size_t j = 0; j < 4 && ok; ++j)
      ok = cam.project(R_C_D * Vec3(c[j].x(), c[j].y(), 0.0) + p_C_pad, d.corners_px[j]) &&
           cam.in_image(d.corners_px[j]);
    if (ok) f.add(d);
  }
  return f;
}

TEST(PadPoseNoAlloc, CounterSeesMallocAndNew) {
  const long before = g_allocs.load();
  void* p = ::operator new(16);  // a direct call: not subject to new-expression elision
  ::operator delete(p);
  EXPECT_EQ(g_allocs.load() - before, 1);
#if FFIBVS_COUNT_MALLOC
  void* volatile q = std::malloc(24);
  std::free(q);
  EXPECT_EQ(g_allocs.load() - before, 2);
#endif
}

TEST(PadPoseNoAlloc, EstimatePadPose) {
  camera::PinholeParams cp = camera::pinhole_from_hfov(1.79, 2048, 1536);
  cp.distortion = camera::Distortion{-0.05, 0.01, 2e-4, -1e-4, 0.0};
  const camera::PinholeCamera cam(cp);
  const PadLayout pad = PadLayout::paper_default();
  const CameraFrame all = frame_at(cam, pad, 6.0);
  ASSERT_EQ(all.count, 9);
  CameraFrame one;
  one.add(all.detections[8]);
  CameraFrame noisy = all;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.5);
  for (int i = 0; i < noisy.count; ++i)
    for (Vec2& c : noisy.detections[static_cast<std::size_t>(i)].corners_px) c += Vec2(n(rng), n(rng));
  CameraFrame mirrored = all;
  for (int i = 0; i < mirrored.count; ++i)
    std::swap(mirrored.detections[static_cast<std::size_t>(i)].corners_px[1],
              mirrored.detections[static_cast<std::size_t>(i)].corners_px[3]);
  const PadPoseOptions opt;
  const Vec3 prior = Vec3::UnitZ();
  const long before = g_allocs.load();
  int valid = 0;
  for (int k = 0; k < 10; ++k) {
    valid += estimate_pad_pose(pad, cam, all, opt).valid ? 1 : 0;
    valid += estimate_pad_pose(pad, cam, one, opt, prior).valid ? 1 : 0;
    valid += estimate_pad_pose(pad, cam, noisy, opt, prior).valid ? 1 : 0;
    valid += estimate_pad_pose(pad, cam, mirrored, opt).valid ? 1 : 0;   // rejected
    valid += estimate_pad_pose(pad, cam, CameraFrame{}, opt).valid ? 1 : 0;  // rejected
  }
  const long allocs = g_allocs.load() - before;
  EXPECT_EQ(allocs, 0);
  EXPECT_EQ(valid, 30);
}

}  // namespace
}  // namespace ffibvs::pad
