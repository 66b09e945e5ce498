// The image-level camera (render + detect) alone, and as the simulator's camera hook: in a closed
// loop it is called once per camera frame with the pose FeatureCamera uses, and what it returns is
// what the landing stack receives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim/world.hpp"
#include "vision/image_camera.hpp"

using namespace ffibvs;
using namespace ffibvs::vision;

namespace {

const pad::Detection* find(const pad::CameraFrame& f, int id) {
  for (int i = 0; i < f.count; ++i)
    if (f.detections[static_cast<std::size_t>(i)].id == id) return &f.detections[static_cast<std::size_t>(i)];
  return nullptr;
}

}  // namespace

TEST(ImageCamera, DetectsWhatTheViewShowsAndTracksUntilTimeGoesBack) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  const camera::PinholeParams cam = camera::pinhole_from_hfov(1.79, 2048, 1536);
  ImageCamera ic(p, cam, RenderParams{}, DetectorParams{});
  std::mt19937_64 rng(41);
  ViewPose v;
  v.p_W_cam_m = Vec3(0.1, -0.05, -3.0);
  v.R_W_C = rotation_from_euler(Euler{0.03, -0.02, 0.4}) * R_body_cam_down();
  const pad::CameraFrame truth = project_pad(ic.renderer().camera(), p, v, 0.0);
  ASSERT_EQ(truth.count, 9);
  pad::CameraFrame f;
  EXPECT_FALSE(ic.capture(1.0, v, rng, f).predicted);  // first frame: full-frame search
  EXPECT_EQ(ic.image().cols, 2048);
  EXPECT_DOUBLE_EQ(f.t_s, 1.0);
  EXPECT_TRUE(ic.capture(1.1, v, rng, f).predicted);   // then tracked
  ASSERT_EQ(f.count, truth.count);
  double se = 0;
  for (int i = 0; i < truth.count; ++i) {
    const pad::Detection& t = truth.detections[static_cast<std::size_t>(i)];
    const pad::Detection* d = find(f, t.id);
    ASSERT_NE(d, nullptr) << t.id;
    for (std::size_t k = 0; k < 4; ++k) se += (d->corners_px[k] - t.corners_px[k]).squaredNorm();
  }
  EXPECT_LT(std::sqrt(se / (4.0 * truth.count)), 0.5);
  EXPECT_FALSE(ic.capture(0.0, v, rng, f).predicted);  // time went back: a new run, no prediction
}

TEST(ImageCamera, AsTheWorldsCameraHookSeesWhatFeatureCameraSees) {
  stack::StackParams sp;
  sp.p_B_cam_m = Vec3(0.0, 0.0, 0.1);
  sim::WorldParams w;
  w.p_start_from_pad_W_m = Vec3(0.2, -0.1, -5.0);  // above the pad, moving with the ship
  w.v_start_W_mps = Vec3(w.ship_a.speed_mps, 0.0, 0.0);
  w.start_state = mission::State::Ibvs2;
  w.timeout_s = 2.0;
  ImageCamera ic(sp.pad, sp.camera, RenderParams{}, DetectorParams{});
  int calls = 0, matched = 0;
  double se = 0, worst = 0;
  std::vector<pad::CameraFrame> produced;
  w.camera.frame_hook = [&](const sim::CameraView& v, std::mt19937_64& rng, pad::CameraFrame& f) {
    ++calls;
    EXPECT_DOUBLE_EQ(f.t_s, v.t_s);
    const pad::CameraFrame features = f;  // FeatureCamera's: the truth + 0.5 px noise
    ic.capture(v.t_s, ViewPose{v.deck.p_W_pad_m, v.deck.R_W_D, v.p_W_cam_m, v.R_W_C}, rng, f);
    for (int i = 0; i < features.count; ++i) {
      const pad::Detection& t = features.detections[static_cast<std::size_t>(i)];
      bool clear = min_side_px(t.corners_px) >= 30.0;
      for (const Vec2& c : t.corners_px) clear = clear && c.x() > 20 && c.y() > 20 && c.x() < 2028 && c.y() < 1516;
      if (!clear) continue;
      const pad::Detection* d = find(f, t.id);
      EXPECT_NE(d, nullptr) << "t " << v.t_s << " id " << t.id;
      if (!d) continue;
      ++matched;
      for (std::size_t k = 0; k < 4; ++k) {
        const double e = (d->corners_px[k] - t.corners_px[k]).norm();
        se += e * e;
        worst = std::max(worst, e);
      }
    }
    produced.push_back(f);
  };
  sim::WorldRecord rec;
  const sim::WorldOutcome o = sim::run_world(sp, w, 5, &rec);
  EXPECT_EQ(o.termination, sim::Termination::Timeout);
  EXPECT_GE(calls, 19);  // 10 Hz for 2 s
  EXPECT_GE(matched, 5 * calls);  // most of the 8 tags of levels 2 and 3 clear of the border in every frame
  // A wrong camera pose (frame, lever arm) would put the rendered tags pixels to metres away.
  EXPECT_LT(std::sqrt(se / (4.0 * matched)), 1.0);  // 0.5 px noise per axis ~ 0.71 px, + detection
  EXPECT_LT(worst, 3.0);
  // The stack received the hook's frames.
  ASSERT_FALSE(rec.camera.empty());
  for (const auto& del : rec.camera) {
    const auto it = std::find_if(produced.begin(), produced.end(),
                                 [&](const pad::CameraFrame& f) { return f.t_s == del.m.t_s; });
    ASSERT_NE(it, produced.end());
    ASSERT_EQ(del.m.count, it->count);
    for (int i = 0; i < it->count; ++i)
      EXPECT_EQ(del.m.detections[static_cast<std::size_t>(i)].corners_px[0],
                it->detections[static_cast<std::size_t>(i)].corners_px[0]);
  }
}
