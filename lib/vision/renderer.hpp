#pragma once
/// \file renderer.hpp
/// A grayscale camera image of the pad on a textured deck, for a given view: the image-level
/// counterpart of sim::FeatureCamera, used by the tests, the benchmarks and the image-level
/// closed loop.
///
/// Model: the deck plane carries a reflectance map (procedural texture, deck markings, the white
/// pad board); each tag multiplies it by its ink (ink on paper). The camera sees the plane
/// through the exact pinhole homography (plus OpenCV distortion through a remap when the camera
/// has any); the sky above the horizon and the sea beyond the deck are uniform. Tags are drawn
/// from exact cell textures (one mip level per power of two of pixels per cell) into a
/// `supersample`-times finer grid and box-filtered, so an edge's gray level is the area
/// coverage of its pixel. Then exposure, Gaussian blur (the optics) and Gaussian noise (the
/// sensor), quantised to 8 bits.
///
/// Pixel convention: the project's (pixel i spans [i, i+1)); a corner the camera projects to
/// (u, v) lies in the image at OpenCV coordinates (u - 0.5, v - 0.5). Corner order and frames as
/// sim::FeatureCamera, so a rendered tag's corners are FeatureCamera's noise-free corners.

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "camera/pinhole.hpp"
#include "pad/pad.hpp"
#include "vision/scene.hpp"

namespace ffibvs::vision {

/// Photometry, deck and image-quality options. Reflectances are relative to the white board
/// (1 = board white, which gives white_level gray at exposure 1).
struct RenderParams {
  double exposure = 1.0;               ///< Multiplies every radiance [-] (> 1 saturates the board).
  double white_level = 220.0;          ///< Gray level of the board at exposure 1 [0..255].
  double ink_reflectance = 0.06;       ///< Tags' black ink [-].
  double deck_reflectance = 0.40;      ///< Mean deck texture [-].
  double deck_contrast = 0.12;         ///< Standard deviation of the deck texture [-].
  double sea_reflectance = 0.15;       ///< Beyond the deck [-].
  double sky_reflectance = 0.95;       ///< Above the horizon [-].
  double deck_half_size_m = 12.0;      ///< Half side of the textured deck square around the pad [m].
  double deck_texel_m = 0.02;          ///< Deck texture resolution [m].
  double board_margin_m = 0.10;        ///< White board beyond the outermost tag edges [m].
  double blur_sigma_px = 0.6;          ///< Gaussian point-spread standard deviation [px] (0 = none).
  double noise_sigma = 2.0;            ///< Additive Gaussian noise standard deviation [gray levels].
  int supersample = 2;                 ///< Sub-pixels per pixel side when drawing tags (1..4).
  std::uint64_t texture_seed = 1;      ///< Seed of the deck texture.
  /// Every field in range; keys prefix + "." + field.
  void validate(std::string_view prefix) const;
};

/// Renders views of one pad with one camera. Building it draws the deck texture and the tag
/// textures (a few tens of MB, ~0.2 s); render() then costs one full-image warp plus one small
/// warp per visible tag. Not thread-safe (it keeps scratch images); one per thread.
class PadRenderer {
 public:
  /// Throws InvalidParameter for a bad layout ("pad..."), camera ("camera...") or params (`prefix`).
  PadRenderer(const pad::PadLayout& pad, const camera::PinholeParams& cam, const RenderParams& p,
              std::string_view prefix = "vision.render");

  /// Renders `view` into `out` (CV_8UC1, the camera's width x height). The noise is drawn from
  /// a cv::RNG seeded by one draw of `rng`.
  void render(const ViewPose& view, std::mt19937_64& rng, cv::Mat& out);
  /// Same, returning a new image.
  cv::Mat render(const ViewPose& view, std::mt19937_64& rng);

  const pad::PadLayout& pad() const { return pad_; }
  const camera::PinholeCamera& camera() const { return cam_; }
  const RenderParams& params() const { return p_; }

 private:
  struct TagTexture {
    double x0_m = 0, y0_m = 0;   ///< D coordinates of the texture's top-left (bow-port) corner.
    double side_m = 0;           ///< Texture side including the quiet zone [m].
    int cells = 0;               ///< Texture side in cells (marker + quiet zone).
    std::vector<cv::Mat> mips;   ///< mips[k]: darkness (255 = ink), 2^k pixels per cell.
  };
  void build_deck();
  void build_tags();
  void draw_tag(const TagTexture& t, const cv::Matx33d& H_idx_D, const ViewPose& view);

  pad::PadLayout pad_;
  camera::PinholeCamera cam_;
  RenderParams p_;
  // Ideal (undistorted) canvas: the image itself without distortion, else larger.
  int ideal_w_ = 0, ideal_h_ = 0;
  double ideal_off_x_ = 0, ideal_off_y_ = 0;
  cv::Mat map1_, map2_;  ///< distorted pixel -> ideal canvas (fixed point), empty without distortion
  std::vector<cv::Mat> deck_mips_;  ///< deck reflectance x 255, level l: texel deck_texel_m * 2^l
  std::vector<TagTexture> tags_;
  cv::Mat base8_, radiance_, distorted_, tag_ss_, tag_1x_, noise_;
};

}  // namespace ffibvs::vision
