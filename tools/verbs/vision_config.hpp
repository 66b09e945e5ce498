#pragma once
// The config of the vision verbs (pad, bands, detect): the usual config file ([camera], [pad], ...
// through io::read_stack_params) plus the optional [vision.*] sections documented in
// docs/vision.md. Every key is checked: unknown keys and out-of-range values are errors naming
// the file, the line and the key.

#include <memory>
#include <string>

#include "io/params_io.hpp"
#include "sim/world.hpp"
#include "vision/aruco.hpp"
#include "vision/bands.hpp"
#include "vision/detector.hpp"
#include "vision/image_camera.hpp"
#include "vision/pad_print.hpp"
#include "vision/renderer.hpp"

namespace ffibvs::tools {

/// Everything a vision verb needs from a config.
struct VisionConfig {
  stack::StackParams stack;
  vision::DetectorParams detector;
  vision::RenderParams render;
  vision::BandParams bands;
  vision::PrintParams print;
};

namespace vision_config_detail {
inline void read(const io::Config& c, const std::string& key, double& v) { v = c.number(key, v); }
inline void read(const io::Config& c, const std::string& key, int& v) { v = c.integer(key, v); }
inline void read(const io::Config& c, const std::string& key, bool& v) { v = c.boolean(key, v); }
}  // namespace vision_config_detail

/// Reads and validates the config; the rest of the file is read too (so that reject_unknown()
/// sees every section the other verbs know) and unknown keys are rejected.
inline VisionConfig read_vision_config(const io::Config& c) {
  using vision_config_detail::read;
  VisionConfig v;
  v.stack = io::read_stack_params(c);
  (void)io::read_kinematic_scenario(c);
  c.touch("demo");
  c.validated([&] { vision::validate_pad_for_aruco(v.stack.pad, "pad"); });
  const std::string d = "vision.detector.";
  auto& dp = v.detector;
  read(c, d + "refine_window_cells", dp.refine_window_cells);
  read(c, d + "refine_window_min_px", dp.refine_window_min_px);
  read(c, d + "refine_window_max_px", dp.refine_window_max_px);
  read(c, d + "refine_max_iterations", dp.refine_max_iterations);
  read(c, d + "refine_epsilon_px", dp.refine_epsilon_px);
  read(c, d + "roi_margin_sides", dp.roi_margin_sides);
  read(c, d + "roi_margin_px", dp.roi_margin_px);
  read(c, d + "decimation_target_px", dp.decimation_target_px);
  read(c, d + "max_decimation", dp.max_decimation);
  read(c, d + "tune_thresholds", dp.tune_thresholds);
  read(c, d + "threshold_window_cells", dp.threshold_window_cells);
  read(c, d + "expect_min_side_px", dp.expect_min_side_px);
  read(c, d + "fallback_full", dp.fallback_full);
  c.validated([&] { dp.validate("vision.detector"); });
  const std::string r = "vision.render.";
  auto& rp = v.render;
  read(c, r + "exposure", rp.exposure);
  read(c, r + "white_level", rp.white_level);
  read(c, r + "ink_reflectance", rp.ink_reflectance);
  read(c, r + "deck_reflectance", rp.deck_reflectance);
  read(c, r + "deck_contrast", rp.deck_contrast);
  read(c, r + "sea_reflectance", rp.sea_reflectance);
  read(c, r + "sky_reflectance", rp.sky_reflectance);
  read(c, r + "deck_half_size_m", rp.deck_half_size_m);
  read(c, r + "deck_texel_m", rp.deck_texel_m);
  read(c, r + "board_margin_m", rp.board_margin_m);
  read(c, r + "blur_sigma_px", rp.blur_sigma_px);
  read(c, r + "noise_sigma", rp.noise_sigma);
  read(c, r + "supersample", rp.supersample);
  int seed = static_cast<int>(rp.texture_seed);
  read(c, r + "texture_seed", seed);
  if (seed < 0) c.fail(r + "texture_seed", std::to_string(seed) + ": allowed [0, 2^31)");
  rp.texture_seed = static_cast<std::uint64_t>(seed);
  c.validated([&] { rp.validate("vision.render"); });
  const std::string b = "vision.bands.";
  read(c, b + "min_tag_px", v.bands.min_tag_px);
  read(c, b + "border_px", v.bands.border_px);
  read(c, b + "quiet_cells", v.bands.quiet_cells);
  v.bands.cells = vision::marker_cells(*vision::dictionary_from_name(v.stack.pad.dictionary));
  c.validated([&] { v.bands.validate("vision.bands"); });
  read(c, "vision.print.margin_m", v.print.margin_m);
  read(c, "vision.print.dpi", v.print.dpi);
  c.validated([&] { v.print.validate("vision.print"); });
  return v;
}

/// The bands report of `ffibvs bands` and `ffibvs pad` for the config's pad, camera and mission
/// (vision::bands_text with vision::mission_level_use).
inline std::string bands_text(const VisionConfig& v, const vision::BandParams& bp) {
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
inline sim::CameraFrameHook image_camera_hook(const VisionConfig& v) {
  auto cam = std::make_shared<vision::ImageCamera>(v.stack.pad, v.stack.camera, v.render, v.detector);
  return [cam](const sim::CameraView& view, std::mt19937_64& rng, pad::CameraFrame& frame) {
    const vision::ViewPose pose{view.deck.p_W_pad_m, view.deck.R_W_D, view.p_W_cam_m, view.R_W_C};
    cam->capture(view.t_s, pose, rng, frame);
  };
}

}  // namespace ffibvs::tools
