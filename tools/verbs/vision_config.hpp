#pragma once
// What the vision verbs (pad, bands, detect) and `sim --camera images` share on top of the one
// scenario schema (io::read_scenario_config reads [vision.*] with everything else): the bands
// report and the image-level camera hook.

#include <memory>
#include <string>

#include "io/scenario_io.hpp"
#include "sim/world.hpp"
#include "vision/bands.hpp"
#include "vision/image_camera.hpp"

namespace ffibvs::tools {

/// The bands report of `ffibvs bands` and `ffibvs pad` for the config's pad, camera and mission
/// (vision::bands_text with vision::mission_level_use).
inline std::string bands_text(const io::ScenarioConfig& v, const vision::BandParams& bp) {
  const auto& m = v.stack.mission;
  const auto& l = v.stack.levels;
  return vision::bands_text(v.stack.pad, v.stack.camera, bp,
                            vision::mission_level_use(m.rendezvous_height_m, m.rendezvous_zone_height_m,
                                                      {l[0].desired_altitude_m, l[1].desired_altitude_m,
                                                       l[2].desired_altitude_m}));
}

/// The simulator's camera hook for the image-level loop (`ffibvs sim --camera images`): each frame
/// is rendered from the true camera and deck poses with the config's camera, pad and
/// [vision.render], and its tags detected with [vision.detector] (vision::ImageCamera, the fast
/// path tracking the previous frame). One ImageCamera shared by every call: use it from one thread.
inline sim::CameraFrameHook image_camera_hook(const io::ScenarioConfig& v) {
  auto cam = std::make_shared<vision::ImageCamera>(v.stack.pad, v.stack.camera, v.vision.render, v.vision.detector);
  return [cam](const sim::CameraView& view, std::mt19937_64& rng, pad::CameraFrame& frame) {
    const vision::ViewPose pose{view.deck.p_W_pad_m, view.deck.R_W_D, view.p_W_cam_m, view.R_W_C};
    cam->capture(view.t_s, pose, rng, frame);
  };
}

}  // namespace ffibvs::tools
