#pragma once
/// \file bands.hpp
/// Altitude bands of the pad's levels for a camera: the heights above the deck between which all
/// four features of a level are in the image and every tag of the level is large enough to be
/// detected.
///
/// The geometry: the camera looks straight down at a level deck with its optical axis through
/// the pad centre (what IBVS converges to). A tag counts as seen when its four corners and a
/// quiet zone of one cell around it project into the image at least `border_px` from the edge,
/// and its shortest projected side is at least `min_tag_px` (the same side rule as
/// sim::FeatureCamera). Distortion is included (PinholeCamera::project).

#include <array>
#include <string>

#include "camera/pinhole.hpp"
#include "pad/pad.hpp"

namespace ffibvs::vision {

/// Where one level can be used.
struct AltitudeBand {
  int level = 1;
  double min_aligned_m = 0.0;  ///< Lowest height with the pad's bow at the image top [m].
  double min_any_yaw_m = 0.0;  ///< Lowest height for every yaw of the pad in the image [m].
  double max_m = 0.0;          ///< Highest height: the level's smallest tag is min_tag_px [m].
  double tag_size_m = 0.0;     ///< The level's smallest tag side [m].
  /// True when the band is not empty (min_any_yaw_m < max_m).
  bool usable() const { return min_any_yaw_m < max_m; }
};

/// What counts as detectable.
struct BandParams {
  double min_tag_px = 20.0;   ///< Shortest tag side still detected [px].
  double border_px = 3.0;     ///< Margin from the image edge (aruco's minDistanceToBorder) [px].
  double quiet_cells = 1.0;   ///< White margin needed around a tag, in cells of that tag.
  int cells = 6;              ///< Cells along a marker side (4x4 bits + border = 6).
  void validate(std::string_view prefix) const;
};

/// The band of each level (index 0 = level 1). Heights are found by bisection on the exact
/// projection to 1e-4 m.
std::array<AltitudeBand, pad::kLevels> altitude_bands(const pad::PadLayout& pad,
                                                      const camera::PinholeParams& cam,
                                                      const BandParams& p);

/// Height at which a tag of side `size_m` seen straight down at the image centre is `side_px`
/// pixels (no distortion): f * size / side [m], f = min(fx, fy).
double height_for_tag_px(const camera::PinholeParams& cam, double size_m, double side_px);

/// Where the mission uses a level: the camera height from `from_m` down to `to_m` [m].
struct LevelUse {
  double from_m = 0.0;
  double to_m = 0.0;
};

/// Level 1 from the top of the rendezvous zone (rendezvous_height_m + rendezvous_zone_height_m / 2)
/// down to its own desired altitude; level l from level l-1's desired altitude down to its own
/// (level 3 on, to touchdown). Heights [m].
std::array<LevelUse, pad::kLevels> mission_level_use(double rendezvous_height_m, double rendezvous_zone_height_m,
                                                     const std::array<double, pad::kLevels>& desired_altitude_m);

/// The bands report of `ffibvs bands` and `ffibvs pad`: the camera and detectability settings, the
/// band of each level (altitude_bands), and whether each band covers the level's use.
std::string bands_text(const pad::PadLayout& pad, const camera::PinholeParams& cam, const BandParams& p,
                       const std::array<LevelUse, pad::kLevels>& use);

}  // namespace ffibvs::vision
