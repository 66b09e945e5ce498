#pragma once
/// \file pad.hpp
/// The 3-level ArUco landing pad: where each tag sits on the deck, and how the detections of one
/// camera frame become the four IBVS features of each level.
///
/// Levels 1 and 2 use the centres of four tags whose centres form a square (paper: 2.2 m and
/// 0.68 m); level 3 uses the four corners of one central tag. Features are in the template order
/// of docs/frames.md: slot 0..3 = (+x,-y), (+x,+y), (-x,+y), (-x,-y) in the pad frame D.

#include <array>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "core/frames.hpp"

namespace ffibvs::pad {

inline constexpr int kLevels = 3;
/// Most tags a camera frame can carry (the bundled pad has 9).
inline constexpr int kMaxTags = 16;

/// One ArUco tag on the pad.
struct Tag {
  int id = 0;            ///< ArUco id in the pad's dictionary.
  int level = 1;         ///< IBVS level 1..3 it belongs to.
  int slot = 0;          ///< Feature slot 0..3 (levels 1, 2); 0 for the level-3 tag.
  Vec2 centre_D_m{0, 0}; ///< Centre in the pad frame D (x bow, y starboard) [m].
  double size_m = 0.1;   ///< Side of the black square [m].
};

/// The pad: all tags, validated so each level has its features exactly once.
struct PadLayout {
  std::string dictionary = "DICT_4X4_50";  ///< OpenCV aruco predefined dictionary name.
  std::vector<Tag> tags;

  /// Physical side of level l's feature square [m]: the tag-centre square for levels 1 and 2,
  /// the tag side for level 3.
  double feature_side_m(int level) const;
  /// The four feature points of a level in D [m], in slot order.
  std::array<Vec2, 4> features_D_m(int level) const;
  /// Index into `tags` of the tag with this id, or -1.
  int find(int id) const;

  /// Checks ids unique, levels 1..3, slots complete (4 tags at levels 1 and 2, one at level 3),
  /// sizes > 0, the feature squares of levels 1 and 2 square and centred on the pad, no two tags
  /// overlapping. Throws InvalidParameter naming "pad.tags[i].<field>".
  void validate(std::string_view prefix) const;

  /// The paper's pad: level-1 tags on a 2.2 m square, level-2 tags on a 0.68 m square, one
  /// central level-3 tag. Tag sizes (ours, not the paper's): 0.50 m, 0.20 m and 0.20 m.
  static PadLayout paper_default();
};

/// The four image corners of one detected tag, in ArUco order (TL, TR, BR, BL) [px].
struct Detection {
  int id = 0;
  std::array<Vec2, 4> corners_px{{Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()}};
};

/// One camera frame's detections (fixed capacity, no allocation).
struct CameraFrame {
  double t_s = 0.0;  ///< Exposure time [s].
  int count = 0;
  std::array<Detection, kMaxTags> detections{};
  void add(const Detection& d) {
    if (count < kMaxTags) detections[static_cast<std::size_t>(count++)] = d;
  }
};

/// The features of one level in one frame: complete only when all four are present.
struct LevelFeatures {
  bool complete = false;
  std::array<Vec2, 4> points_px{{Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()}};  ///< Raw (distorted) image pixels, slot order.
};

/// Corners of tag `t` in D [m], in ArUco order TL, TR, BR, BL = (+x,-y), (+x,+y), (-x,+y), (-x,-y)
/// around its centre (docs/frames.md: a tag is printed with its top toward the bow), grown by
/// `grow_m` on every side [m]. The one definition of where a tag's corners are: the simulator's
/// camera, the renderer, the detector and the pose estimator all use it. (z_D = 0: the deck plane.)
std::array<Vec2, 4> tag_corners_D_m(const Tag& t, double grow_m = 0.0);

/// Centre of a tag's image: the intersection of its diagonals (the exact projection of the centre
/// under a pinhole camera, unlike the mean of the corners).
Vec2 tag_centre_px(const std::array<Vec2, 4>& corners_px);

/// Features of every level from one frame's detections. Unknown ids are ignored.
std::array<LevelFeatures, kLevels> extract_features(const PadLayout& pad, const CameraFrame& frame);

}  // namespace ffibvs::pad
