#pragma once
/// \file scene.hpp
/// A view of the pad: where the deck and the camera are, and the exact (noise-free) projection of
/// every tag corner that the renderer and the detector are measured against.

#include "camera/pinhole.hpp"
#include "pad/pad.hpp"

namespace ffibvs::vision {

/// The pose of the deck and of the camera in the world frame W for one image.
/// The simulator fills it from its DeckState (p_W_pad_m, R_W_D) and the UAV pose
/// (p_W_cam = p_W_uav + R_W_B p_B_cam, R_W_C = R_W_B R_B_C).
struct ViewPose {
  Vec3 p_W_pad_m = Vec3::Zero();   ///< Pad centre (origin of D) in W [m].
  Mat3 R_W_D = Mat3::Identity();   ///< Deck attitude: maps D coordinates to W.
  Vec3 p_W_cam_m = Vec3::Zero();   ///< Optical centre in W [m].
  Mat3 R_W_C = R_body_cam_down();  ///< Camera attitude (OpenCV optical frame C) in W.

  /// Rotation taking D coordinates to C coordinates.
  Mat3 R_C_D() const { return R_W_C.transpose() * R_W_D; }
  /// Position of the pad centre in C [m].
  Vec3 p_C_pad_m() const { return R_W_C.transpose() * (p_W_pad_m - p_W_cam_m); }
  /// A point of the deck plane, (x, y) in D [m], in C [m].
  Vec3 p_C(const Vec2& p_D_m) const {
    return R_C_D() * Vec3(p_D_m.x(), p_D_m.y(), 0.0) + p_C_pad_m();
  }
  /// Height of the camera above the deck plane, along the deck normal [m] (positive above).
  double height_above_deck_m() const { return -(R_W_D.transpose() * (p_W_cam_m - p_W_pad_m)).z(); }
};

/// The exact detections of a view: every tag whose four corners are in front of the camera and
/// in the image, and whose shortest side is at least min_side_px, with the corners projected by
/// `cam` (distortion included) in the project's pixel convention (pixel i spans [i, i+1)).
/// Same rule and corner order (pad::tag_corners_D_m) as sim::FeatureCamera without noise.
pad::CameraFrame project_pad(const camera::PinholeCamera& cam, const pad::PadLayout& pad,
                             const ViewPose& view, double t_s, double min_side_px = 0.0);

/// Shortest side of a detected quadrilateral [px].
double min_side_px(const std::array<Vec2, 4>& corners_px);
/// Longest side of a detected quadrilateral [px].
double max_side_px(const std::array<Vec2, 4>& corners_px);

}  // namespace ffibvs::vision
