#pragma once
/// \file detector.hpp
/// Tag detection in camera images with OpenCV's aruco module (4.6 contrib API): the pad's tags,
/// their corners refined to sub-pixel accuracy, in the project's pixel convention and ArUco corner
/// order (TL, TR, BR, BL = the tag's (+x,-y), (+x,+y), (-x,+y), (-x,-y) corners, docs/frames.md).
///
/// Two paths:
///  - full frame (`detect_full`): cv::aruco::detectMarkers on the whole image with OpenCV's
///    default DetectorParameters (the reference, and the search when nothing is predicted);
///  - fast (`detect_predicted`, `TrackingDetector`): from a prediction of where the tags are
///    (typically the previous frame), every tag of the pad is predicted through the homography
///    deck -> image; tags that cannot be entirely in the image are dropped; tags near the image
///    border are searched at full resolution with OpenCV's default parameters; the others are
///    grouped by the decimation their predicted size allows and each group is detected in its own
///    region of interest, decimated, with thresholding and size limits tuned to the predicted
///    sizes. When a level whose four tags were all predicted inside the image comes out
///    incomplete, the frame is detected again on the full frame.
/// Either way the corners are refined with cv::cornerSubPix on the full-resolution image, with a
/// window proportional to the tag's cell size, and only tags of the pad are reported.
///
/// Pixel convention: the project's (pixel i spans [i, i+1)): a corner OpenCV reports at (x, y) is
/// reported at (x + 0.5, y + 0.5).

#include <array>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "pad/pad.hpp"

namespace ffibvs::vision {

/// Detector options (config section [vision.detector]).
struct DetectorParams {
  double refine_window_cells = 0.4;  ///< cornerSubPix half window, in cells of the tag [-].
  int refine_window_min_px = 2;      ///< Smallest half window [px].
  int refine_window_max_px = 12;     ///< Largest half window [px].
  int refine_max_iterations = 40;    ///< cornerSubPix iterations.
  double refine_epsilon_px = 0.01;   ///< cornerSubPix stop when a step is below this [px].
  double roi_margin_sides = 0.5;     ///< Region grown around each predicted tag by this many of its sides [-].
  double roi_margin_px = 40.0;       ///< ... plus this many pixels [px].
  double decimation_target_px = 40.0;///< Decimate so the smallest predicted tag of a region keeps this side [px].
  int max_decimation = 4;            ///< Largest decimation factor (1 = none).
  bool tune_thresholds = true;       ///< Fast path: set aruco's thresholding windows and perimeter limits
                                     ///< from the predicted sizes (false: OpenCV's defaults in each region).
  double threshold_window_cells = 3.0; ///< Adaptive-threshold window, in cells of the expected tags [-].
  double expect_min_side_px = 16.0;  ///< A predicted tag smaller than this is not expected to be found [px]
                                     ///< (OpenCV's default minMarkerPerimeterRate 0.03 x 2048 px = 15.4 px a side).
  bool fallback_full = true;         ///< Re-detect on the full frame when an expected level is lost.
  /// Every field in range; keys prefix + "." + field.
  void validate(std::string_view prefix) const;
};

/// What one fast-path call did.
struct DetectStats {
  bool predicted = false;     ///< A prediction was available (else: full frame).
  bool fell_back = false;     ///< An expected level was lost and the full frame was searched.
  int regions = 0;            ///< Regions of interest searched.
  double pixels = 0.0;        ///< Pixels handed to aruco (after decimation), full frame = w*h.
};

/// Detects one pad's tags. Holds the dictionary and parameters; not thread-safe (scratch images).
class PadDetector {
 public:
  /// Throws InvalidParameter for a bad layout ("pad...") or parameters (`prefix`).
  explicit PadDetector(const pad::PadLayout& pad, const DetectorParams& p = {},
                       std::string_view prefix = "vision.detector");

  /// Full-frame detection with OpenCV's default DetectorParameters; `refine` = false skips the
  /// sub-pixel refinement (for timing the bare defaults). `gray` is CV_8UC1.
  void detect_full(const cv::Mat& gray, double t_s, pad::CameraFrame& out, bool refine = true);

  /// Fast path around `prediction` (corners of any subset of the pad's tags, same convention as
  /// the output). An empty prediction (no tag of the pad) means a full-frame search.
  DetectStats detect_predicted(const cv::Mat& gray, double t_s, const pad::CameraFrame& prediction,
                               pad::CameraFrame& out);

  /// Every tag's corners predicted from the pad tags in `frame` (one tag: the exact homography of
  /// its corners; more: least squares over all corners, normalised DLT). False when `frame` has no pad tag.
  bool predict_all(const pad::CameraFrame& frame, pad::CameraFrame& all) const;

  const pad::PadLayout& pad() const { return pad_; }
  const DetectorParams& params() const { return p_; }

 private:
  struct Raw {  // a candidate in full-resolution OpenCV coordinates
    int id;
    std::array<cv::Point2f, 4> c;
    double scale;  ///< decimation it was found at
  };
  void run_aruco(const cv::Mat& img, const cv::Ptr<cv::aruco::DetectorParameters>& params,
                 double scale, cv::Point2f offset, std::vector<Raw>& raw);
  void finish(const cv::Mat& gray, double t_s, std::vector<Raw>& raw, bool refine, pad::CameraFrame& out);

  pad::PadLayout pad_;
  DetectorParams p_;
  cv::Ptr<cv::aruco::Dictionary> dict_;
  int cells_ = 6;
  cv::Ptr<cv::aruco::DetectorParameters> defaults_;
  cv::Ptr<cv::aruco::DetectorParameters> tuned_;
  std::vector<std::vector<cv::Point2f>> corners_;
  std::vector<int> ids_;
  cv::Mat small_;
};

/// The fast path with its own prediction: the previous frame's detections (full frame on the
/// first call and after a frame without any tag).
class TrackingDetector {
 public:
  explicit TrackingDetector(const pad::PadLayout& pad, const DetectorParams& p = {},
                            std::string_view prefix = "vision.detector")
      : det_(pad, p, prefix) {}
  /// Detects `gray` using the last output as the prediction.
  DetectStats detect(const cv::Mat& gray, double t_s, pad::CameraFrame& out) {
    const DetectStats s = det_.detect_predicted(gray, t_s, last_, out);
    last_ = out;
    return s;
  }
  /// Forgets the prediction (the next frame is searched in full).
  void reset() { last_ = pad::CameraFrame{}; }
  PadDetector& detector() { return det_; }

 private:
  PadDetector det_;
  pad::CameraFrame last_;
};

}  // namespace ffibvs::vision
