#include "vision/image_camera.hpp"

namespace ffibvs::vision {

ImageCamera::ImageCamera(const pad::PadLayout& pad, const camera::PinholeParams& cam, const RenderParams& render,
                         const DetectorParams& detector)
    : renderer_(pad, cam, render), tracker_(pad, detector) {}

DetectStats ImageCamera::capture(double t_s, const ViewPose& view, std::mt19937_64& rng, pad::CameraFrame& out) {
  if (!(t_s > last_t_s_)) tracker_.reset();
  last_t_s_ = t_s;
  renderer_.render(view, rng, image_);
  return tracker_.detect(image_, t_s, out);
}

}  // namespace ffibvs::vision
