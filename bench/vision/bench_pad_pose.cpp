// The pad's pose from one frame (pad::estimate_pad_pose) beside OpenCV's solvePnP on the same
// points in the same run. Camera: the paper's 2048 x 1536, HFOV 1.79 rad, with a barrel lens;
// corners exact plus 0.5 px Gaussian noise (seed 5).
//   case 0 "9 tags": every tag of paper_default() at 6 m (36 points), deck rolled 9 deg.
//   case 1 "1 tag":  the level-3 tag alone at 1.5 m (4 points).
//   BM_PadPose/<case>:             estimate_pad_pose (undistortion, DLT, IPPE, LM from both
//                                  planar solutions, covariance), from the CameraFrame
//   BM_SolvePnPIterative/<case>:   cv::solvePnP, SOLVEPNP_ITERATIVE (its own initialisation + LM)
//   BM_SolvePnPIppe/<case>:        cv::solvePnP, SOLVEPNP_IPPE (both planar solutions, no LM)
//   BM_SolvePnPIppeRefine/<case>:  SOLVEPNP_IPPE + cv::solvePnPRefineLM (the same pipeline as ours
//                                  minus the second LM and the covariance)
// OpenCV's inputs (std::vector of points in its pixel convention) are built outside the timed
// loop. Counters: rot_err_deg and pos_err_mm, the error against the true pose (the same for
// every method that reaches the least-squares minimum).
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "core/so3.hpp"
#include "pad/pad_pose.hpp"
#include "vision/scene.hpp"

namespace {

using namespace ffibvs;

struct Case {
  pad::PadLayout pad = pad::PadLayout::paper_default();
  camera::PinholeCamera cam{[] {
    camera::PinholeParams p = camera::pinhole_from_hfov(1.79, 2048, 1536);
    p.distortion = camera::Distortion{-0.05, 0.01, 2e-4, -1e-4, 0.0};
    return p;
  }()};
  vision::ViewPose view;
  pad::CameraFrame frame;
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  cv::Matx33d K;
  std::vector<double> dist;
};

const Case& test_case(int which) {
  static const std::array<Case, 2> cases = [] {
    std::array<Case, 2> c;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 0.5);
    for (int k = 0; k < 2; ++k) {
      Case& t = c[static_cast<std::size_t>(k)];
      const double h = k == 0 ? 6.0 : 1.5;
      t.view.R_W_D = rotation_from_euler(Euler{deg2rad(9), deg2rad(-4), 0.2});
      t.view.p_W_cam_m = Vec3(0.3, -0.2, -h);
      t.view.R_W_C = rotation_from_euler(Euler{0.1, -0.15, 0.5}) * R_body_cam_down();
      const pad::CameraFrame all = vision::project_pad(t.cam, t.pad, t.view, 0.0);
      for (int i = 0; i < all.count; ++i) {
        const pad::Detection& d = all.detections[static_cast<std::size_t>(i)];
        if (k == 0 || t.pad.tags[static_cast<std::size_t>(t.pad.find(d.id))].level == 3) t.frame.add(d);
      }
      const camera::PinholeParams& cp = t.cam.params();
      t.K = cv::Matx33d(cp.fx_px, 0, cp.cx_px - 0.5, 0, cp.fy_px, cp.cy_px - 0.5, 0, 0, 1);
      t.dist = {cp.distortion.k1, cp.distortion.k2, cp.distortion.p1, cp.distortion.p2, cp.distortion.k3};
      for (int i = 0; i < t.frame.count; ++i) {
        pad::Detection& d = t.frame.detections[static_cast<std::size_t>(i)];
        const auto cD = pad::tag_corners_D_m(t.pad.tags[static_cast<std::size_t>(t.pad.find(d.id))]);
        for (std::size_t j = 0; j < 4; ++j) {
          d.corners_px[j] += Vec2(n(rng), n(rng));
          t.obj.emplace_back(cD[j].x(), cD[j].y(), 0.0);
          t.img.emplace_back(d.corners_px[j].x() - 0.5, d.corners_px[j].y() - 0.5);  // OpenCV pixels
        }
      }
    }
    return c;
  }();
  return cases[static_cast<std::size_t>(which)];
}

void set_errors(benchmark::State& state, const Case& c, const Mat3& R_C_D, const Vec3& p_C_pad) {
  state.counters["rot_err_deg"] = rad2deg(so3_log(R_C_D.transpose() * c.view.R_C_D()).norm());
  state.counters["pos_err_mm"] = 1e3 * (p_C_pad - c.view.p_C_pad_m()).norm();
  state.counters["points"] = static_cast<double>(c.obj.size());
}

void set_errors_cv(benchmark::State& state, const Case& c, const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Mat3 R_C_D;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R_C_D(i, j) = R.at<double>(i, j);
  set_errors(state, c, R_C_D, Vec3(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

void BM_PadPose(benchmark::State& state) {
  const Case& c = test_case(static_cast<int>(state.range(0)));
  const pad::PadPoseOptions opt;
  pad::PadPose p;
  for (auto _ : state) {
    p = pad::estimate_pad_pose(c.pad, c.cam, c.frame, opt);
    benchmark::DoNotOptimize(p);
  }
  if (!p.valid) state.SkipWithError(pad::to_string(p.status));
  set_errors(state, c, p.R_C_D, p.p_C_pad_m);
  state.counters["iterations"] = p.iterations;
}
BENCHMARK(BM_PadPose)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void solve_pnp(benchmark::State& state, int flags, bool refine) {
  const Case& c = test_case(static_cast<int>(state.range(0)));
  cv::Mat rvec, tvec;
  for (auto _ : state) {
    cv::solvePnP(c.obj, c.img, c.K, c.dist, rvec, tvec, false, flags);
    if (refine) cv::solvePnPRefineLM(c.obj, c.img, c.K, c.dist, rvec, tvec);
    benchmark::DoNotOptimize(tvec.data);
  }
  set_errors_cv(state, c, rvec, tvec);
}
void BM_SolvePnPIterative(benchmark::State& state) { solve_pnp(state, cv::SOLVEPNP_ITERATIVE, false); }
void BM_SolvePnPIppe(benchmark::State& state) { solve_pnp(state, cv::SOLVEPNP_IPPE, false); }
void BM_SolvePnPIppeRefine(benchmark::State& state) { solve_pnp(state, cv::SOLVEPNP_IPPE, true); }
BENCHMARK(BM_SolvePnPIterative)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolvePnPIppe)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolvePnPIppeRefine)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
