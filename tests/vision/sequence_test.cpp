// The fast path against the full-frame detector: on a rendered landing approach from 16 m to
// 0.4 m (TrackingDetector) it never loses a level the full frame finds, its corners are as
// accurate, and it hands aruco a small fraction of the pixels; on random low views, where big
// tags sit at the image border, it never loses a level either.
#include <gtest/gtest.h>

#include <cmath>

#include "vision/detector.hpp"
#include "vision/renderer.hpp"
#include "vision/scenes.hpp"

using namespace ffibvs;
using namespace ffibvs::vision;

namespace {
const camera::PinholeParams kCam = camera::pinhole_from_hfov(1.79, 2048, 1536);
}  // namespace

TEST(TrackingDetector, NeverLosesALevelTheFullFrameFindsOnALandingApproach) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  PadDetector full(p);
  TrackingDetector fast(p);
  LandingSequenceParams lp;
  lp.rate_hz = 5.0;  // twice the paper's frame spacing: more motion between frames
  lp.max_descent_mps = 1.5;
  lp.time_constant_s = 3.0;
  const auto seq = landing_sequence(lp, 7);
  ASSERT_GT(seq.size(), 60u);
  std::mt19937_64 rng(24);
  std::array<int, 3> n_full{}, n_fast{};
  double se = 0, px_fast = 0, px_full = 0;
  int n = 0, fallbacks = 0;
  for (const SequenceFrame& s : seq) {
    const cv::Mat img = r.render(s.view, rng);
    pad::CameraFrame a, b;
    full.detect_full(img, s.t_s, a);
    const DetectStats st = fast.detect(img, s.t_s, b);
    px_full += static_cast<double>(img.total());
    px_fast += st.pixels;
    fallbacks += st.fell_back;
    const auto la = pad::extract_features(p, a), lb = pad::extract_features(p, b);
    for (std::size_t l = 0; l < 3; ++l) {
      n_full[l] += la[l].complete;
      n_fast[l] += lb[l].complete;
      EXPECT_TRUE(!la[l].complete || lb[l].complete)
          << "t " << s.t_s << " s, h " << s.view.height_above_deck_m() << " m: level " << l + 1 << " lost";
    }
    // The fast path's corners are as good as the full frame's.
    const pad::CameraFrame truth = project_pad(r.camera(), p, s.view, s.t_s);
    for (int i = 0; i < b.count; ++i)
      for (int j = 0; j < truth.count; ++j)
        if (truth.detections[static_cast<std::size_t>(j)].id == b.detections[static_cast<std::size_t>(i)].id)
          for (std::size_t k = 0; k < 4; ++k) {
            se += (b.detections[static_cast<std::size_t>(i)].corners_px[k] -
                   truth.detections[static_cast<std::size_t>(j)].corners_px[k]).squaredNorm();
            ++n;
          }
  }
  for (std::size_t l = 0; l < 3; ++l) {
    EXPECT_GT(n_full[l], 20) << "level " << l + 1 << " hardly seen: the sequence does not test it";
    EXPECT_GE(n_fast[l], n_full[l]);
  }
  EXPECT_LT(std::sqrt(se / n), 0.4);
  // The fast path hands aruco a small fraction of the pixels (the reason it is fast).
  EXPECT_LT(px_fast, 0.25 * px_full);
  EXPECT_LT(fallbacks, static_cast<int>(seq.size()) / 10);
}

TEST(PadDetector, FastPathNeverLosesALevelOnRandomLowViews) {
  // 0.8 m and 1.8 m: the heights where level-2 and level-1 tags are big and often cut by, or
  // touching, the image border. The prediction is the truth shifted as by a frame's motion.
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PadRenderer r(p, kCam, RenderParams{});
  PadDetector det(p);
  std::mt19937_64 rng(27);
  std::normal_distribution<double> N(0.0, 10.0);
  const ViewScatter scatter;
  int compared = 0;
  for (const double h : {0.8, 1.8}) {
    for (int k = 0; k < 12; ++k) {
      const ViewPose v = random_view(h, scatter, rng);
      const cv::Mat img = r.render(v, rng);
      pad::CameraFrame pred = project_pad(r.camera(), p, v, 0.0), full, fast;
      const Vec2 shift(N(rng), N(rng));
      for (int i = 0; i < pred.count; ++i)
        for (auto& c : pred.detections[static_cast<std::size_t>(i)].corners_px) c += shift;
      det.detect_full(img, 0.0, full);
      det.detect_predicted(img, 0.0, pred, fast);
      const auto la = pad::extract_features(p, full), lb = pad::extract_features(p, fast);
      for (std::size_t l = 0; l < 3; ++l) {
        compared += la[l].complete;
        EXPECT_TRUE(!la[l].complete || lb[l].complete) << "h " << h << " view " << k << " level " << l + 1;
      }
    }
  }
  EXPECT_GT(compared, 30);
}
