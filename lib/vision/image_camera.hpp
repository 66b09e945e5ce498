#pragma once
/// \file image_camera.hpp
/// The image-level camera: renders a view of the pad (PadRenderer) and detects its tags in the
/// image (TrackingDetector, the fast path predicted from the previous frame). The image-level
/// counterpart of sim::FeatureCamera, for the closed loop `ffibvs sim --camera images` (through
/// sim::CameraSensorParams::frame_hook) and for tests. Costs one render (~40-70 ms per
/// 2048 x 1536 frame) plus one detection (a few ms) per frame.

#include <random>

#include "vision/detector.hpp"
#include "vision/renderer.hpp"

namespace ffibvs::vision {

/// Renderer + tracking detector for one camera and pad. Not thread-safe (one per thread).
class ImageCamera {
 public:
  /// Throws InvalidParameter for a bad layout ("pad..."), camera, render ("vision.render...") or
  /// detector ("vision.detector...") parameters.
  ImageCamera(const pad::PadLayout& pad, const camera::PinholeParams& cam, const RenderParams& render,
              const DetectorParams& detector);

  /// Renders `view` at exposure time t_s (image noise drawn from `rng`), detects the tags and
  /// writes them to `out` (out.t_s = t_s). A t_s not after the previous call's starts a new
  /// sequence: the tracker forgets its prediction (a new run of the simulator).
  DetectStats capture(double t_s, const ViewPose& view, std::mt19937_64& rng, pad::CameraFrame& out);

  /// The last rendered image (CV_8UC1, the camera's size; empty before the first capture).
  const cv::Mat& image() const { return image_; }
  PadRenderer& renderer() { return renderer_; }

 private:
  PadRenderer renderer_;
  TrackingDetector tracker_;
  cv::Mat image_;
  double last_t_s_ = -1e300;
};

}  // namespace ffibvs::vision
