// The fast path (TrackingDetector) against the full-frame detector on a rendered landing
// approach from 16 m to 0.4 m: it never loses a level the full frame finds, its corners are as
// accurate, and it hands aruco a small fraction of the pixels.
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
