// Benchmarks of the vision front end on a 2048 x 1536 camera (the paper's HFOV 1.79 rad).
// The test set: a rendered landing approach, 16 m -> 0.4 m at the paper's 10 Hz (vision/scenes.hpp,
// seed 3, ~210 frames), rendered once before the first benchmark. One iteration = the whole set,
// so the time per frame is the mean over every height. Counters: ms_per_frame (wall), cpu_ms_per_frame
// (process CPU time: on a loaded machine the fairer single-thread figure), p50_ms and max_ms (wall,
// per frame, over all iterations).
//   BM_DetectDefaults/<threads>:        cv::aruco::detectMarkers, OpenCV's default DetectorParameters, full frame
//   BM_DetectDefaultsRefined/<threads>: the same + our cornerSubPix refinement (the reference detector)
//   BM_DetectFast/<threads>/<stage>:    TrackingDetector: regions of interest around the prediction
//                                       (stage 0: OpenCV's default parameters in each region, no
//                                       decimation), + decimation (stage 1), + tuned thresholds and size
//                                       limits (stage 2 = the default DetectorParams); full-frame
//                                       fallback and refinement in every stage
//   BM_Render:                          PadRenderer::render, one frame
// Counters l1/l2/l3 = fraction of frames in which each level is complete (the detection rate),
// fallbacks = frames the fast path re-detected on the full frame.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <opencv2/core.hpp>

#include "vision/detector.hpp"
#include "vision/renderer.hpp"
#include "vision/scenes.hpp"

namespace {

using namespace ffibvs;
using namespace ffibvs::vision;

struct TestSet {
  pad::PadLayout pad = pad::PadLayout::paper_default();
  camera::PinholeParams cam = camera::pinhole_from_hfov(1.79, 2048, 1536);
  std::vector<SequenceFrame> seq;
  std::vector<cv::Mat> images;
};

const TestSet& test_set() {
  static const TestSet s = [] {
    TestSet t;
    t.seq = landing_sequence(LandingSequenceParams{}, 3);
    PadRenderer r(t.pad, t.cam, RenderParams{});
    std::mt19937_64 rng(4);
    for (const SequenceFrame& f : t.seq) t.images.push_back(r.render(f.view, rng));
    return t;
  }();
  return s;
}

/// Per-frame wall and CPU times of one benchmark.
struct FrameTimer {
  std::vector<double> wall_ms;
  double cpu_ms = 0;
  std::chrono::steady_clock::time_point t0;
  std::clock_t c0 = 0;
  void start() {
    t0 = std::chrono::steady_clock::now();
    c0 = std::clock();
  }
  void stop() {
    wall_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu_ms += 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  }
};

void report(benchmark::State& state, const std::array<double, 3>& complete, double fallbacks, std::size_t n,
            FrameTimer& timer) {
  const double frames = static_cast<double>(n) * static_cast<double>(state.iterations());
  double sum = 0;
  for (double w : timer.wall_ms) sum += w;
  std::sort(timer.wall_ms.begin(), timer.wall_ms.end());
  state.counters["ms_per_frame"] = sum / frames;
  state.counters["cpu_ms_per_frame"] = timer.cpu_ms / frames;
  state.counters["p50_ms"] = timer.wall_ms[timer.wall_ms.size() / 2];
  state.counters["max_ms"] = timer.wall_ms.back();
  state.counters["l1"] = complete[0] / frames;
  state.counters["l2"] = complete[1] / frames;
  state.counters["l3"] = complete[2] / frames;
  state.counters["fallbacks"] = fallbacks / state.iterations();
  state.counters["frames"] = static_cast<double>(n);
}

void count(const pad::PadLayout& pad, const pad::CameraFrame& f, std::array<double, 3>& complete) {
  const auto lv = pad::extract_features(pad, f);
  for (std::size_t l = 0; l < 3; ++l) complete[l] += lv[l].complete;
}

void BM_DetectDefaults(benchmark::State& state) {
  const TestSet& t = test_set();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  PadDetector det(t.pad);
  pad::CameraFrame f;
  std::array<double, 3> complete{};
  FrameTimer timer;
  for (auto _ : state)
    for (std::size_t i = 0; i < t.images.size(); ++i) {
      timer.start();
      det.detect_full(t.images[i], t.seq[i].t_s, f, false);
      timer.stop();
      count(t.pad, f, complete);
    }
  report(state, complete, 0, t.images.size(), timer);
}
BENCHMARK(BM_DetectDefaults)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_DetectDefaultsRefined(benchmark::State& state) {
  const TestSet& t = test_set();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  PadDetector det(t.pad);
  pad::CameraFrame f;
  std::array<double, 3> complete{};
  FrameTimer timer;
  for (auto _ : state)
    for (std::size_t i = 0; i < t.images.size(); ++i) {
      timer.start();
      det.detect_full(t.images[i], t.seq[i].t_s, f, true);
      timer.stop();
      count(t.pad, f, complete);
    }
  report(state, complete, 0, t.images.size(), timer);
}
BENCHMARK(BM_DetectDefaultsRefined)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_DetectFast(benchmark::State& state) {
  const TestSet& t = test_set();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  DetectorParams p;
  if (state.range(1) < 2) p.tune_thresholds = false;
  if (state.range(1) < 1) p.max_decimation = 1;
  TrackingDetector det(t.pad, p);
  pad::CameraFrame f;
  std::array<double, 3> complete{};
  FrameTimer timer;
  double fallbacks = 0;
  for (auto _ : state) {
    det.reset();  // each pass starts with a full-frame search, as a real approach does
    for (std::size_t i = 0; i < t.images.size(); ++i) {
      timer.start();
      fallbacks += det.detect(t.images[i], t.seq[i].t_s, f).fell_back;
      timer.stop();
      count(t.pad, f, complete);
    }
  }
  report(state, complete, fallbacks, t.images.size(), timer);
}
BENCHMARK(BM_DetectFast)
    ->ArgNames({"threads", "stage"})
    ->Args({1, 0})->Args({1, 1})->Args({1, 2})->Args({2, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_Render(benchmark::State& state) {
  const TestSet& t = test_set();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  PadRenderer r(t.pad, t.cam, RenderParams{});
  std::mt19937_64 rng(5);
  cv::Mat img;
  std::size_t i = 0;
  for (auto _ : state) {
    r.render(t.seq[i].view, rng, img);
    benchmark::DoNotOptimize(img.data);
    i = (i + 7) % t.seq.size();
  }
}
BENCHMARK(BM_Render)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
