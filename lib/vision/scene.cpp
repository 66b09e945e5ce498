#include "vision/scene.hpp"

#include <algorithm>

namespace ffibvs::vision {

double min_side_px(const std::array<Vec2, 4>& c) {
  double s = (c[1] - c[0]).norm();
  for (std::size_t k = 1; k < 4; ++k) s = std::min(s, (c[(k + 1) % 4] - c[k]).norm());
  return s;
}

double max_side_px(const std::array<Vec2, 4>& c) {
  double s = (c[1] - c[0]).norm();
  for (std::size_t k = 1; k < 4; ++k) s = std::max(s, (c[(k + 1) % 4] - c[k]).norm());
  return s;
}

pad::CameraFrame project_pad(const camera::PinholeCamera& cam, const pad::PadLayout& pad,
                             const ViewPose& view, double t_s, double min_side) {
  pad::CameraFrame out;
  out.t_s = t_s;
  for (const pad::Tag& tag : pad.tags) {
    pad::Detection d;
    d.id = tag.id;
    const auto c_D = pad::tag_corners_D_m(tag);
    bool ok = true;
    for (std::size_t k = 0; k < 4 && ok; ++k)
      ok = cam.project(view.p_C(c_D[k]), d.corners_px[k]) && cam.in_image(d.corners_px[k]);
    if (ok && min_side_px(d.corners_px) >= min_side) out.add(d);
  }
  return out;
}

}  // namespace ffibvs::vision
