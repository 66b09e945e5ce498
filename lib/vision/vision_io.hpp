#pragma once
/// \file vision_io.hpp
/// The files of the vision front end (the only file I/O in ffibvs_vision): image sequences
/// (a directory of images or a video) with their timestamps. Every error is an InputError naming
/// the file (and the line and field when there is one). The detections the front end produces
/// are written and read by the dataset format's one writer and reader (io::detections_csv,
/// io::read_detections_csv; docs/log-format.md).
///
/// times.csv: a header line naming the columns, then one row per image. Column `t_s` (exposure
/// time [s], required, finite, non-decreasing); optional column `image` (file name inside the
/// image directory); optional column `t_rx_s` (when the frame reached the landing stack [s],
/// finite). Without `image`, rows go to the images in sorted file-name order (or to the video's
/// frames in order). Lines starting with '#' and blank lines are skipped.

#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "camera/pinhole.hpp"
#include "pad/pad.hpp"
#include "stack/feed.hpp"
#include "stack/measurements.hpp"
#include "vision/detector.hpp"

namespace ffibvs::vision {

/// The rows of a times.csv.
struct FrameTimes {
  std::vector<double> t_s;          ///< One per row [s].
  std::vector<std::string> image;   ///< File names per row (empty when the column is absent).
  std::vector<double> t_rx_s;       ///< Arrival times per row [s] (empty when the column is absent).
  std::vector<int> line;            ///< Line number of each row (for messages).
};

/// Reads a times.csv. Throws InputError "<file>:<line>: t_s: ..." for a missing, non-numeric,
/// non-finite or decreasing time (t_rx_s: missing, non-numeric or non-finite), a missing header
/// column, or a file that cannot be read.
FrameTimes read_frame_times(const std::filesystem::path& file);

/// One camera frame as logged: its detections (m.t_s = exposure time [s]) and the time they
/// reached the landing stack (t_rx_s [s], the detections format's column; replay feeds the frame
/// then). The one "sample plus when it arrived" type (stack/feed.hpp).
using LoggedFrame = stack::Received<stack::CameraFrame>;

/// A timed sequence of grayscale images: a directory of image files (.png .jpg .jpeg .bmp .tif
/// .tiff .pgm .ppm, sorted by name) or a video file, paired with a times.csv.
class ImageSequence {
 public:
  /// Opens `images` and pairs it with `times`. Throws InputError naming the path when it does
  /// not exist or is not a readable video, or when an image has no timestamp (or a timestamp no
  /// image). width_px/height_px > 0: every image must have that size.
  ImageSequence(const std::filesystem::path& images, const std::filesystem::path& times,
                int width_px = 0, int height_px = 0);
  ~ImageSequence();
  ImageSequence(ImageSequence&&) noexcept;
  ImageSequence& operator=(ImageSequence&&) noexcept;

  /// Number of frames (rows of times.csv).
  std::size_t size() const;
  /// The rows of times.csv (frame i of next() is row i).
  const FrameTimes& times() const;
  /// Reads the next frame as CV_8UC1 (colour converted to gray). Returns false after the last.
  /// `name` receives the file name or "<video>#<frame index>". Throws InputError naming the
  /// file for an unreadable or wrongly sized image.
  bool next(cv::Mat& gray, double& t_s, std::string& name);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Called by detect_sequence after each frame: the image's name, the frame, what the detector did.
using OnDetectedFrame = std::function<void(const std::string& name, const LoggedFrame& f, const DetectStats& st)>;

/// Detects every frame of a sequence: the fast path (TrackingDetector) or, with full_frame, the
/// full-frame detector on each image. Each frame's t_rx_s is times.csv's t_rx_s when the column is
/// there, else t_s + latency_s [s]. `on_frame` (optional) sees each frame as it comes.
std::vector<LoggedFrame> detect_sequence(ImageSequence& seq, const pad::PadLayout& pad,
                                         const DetectorParams& params, bool full_frame,
                                         double latency_s = 0.0, const OnDetectedFrame& on_frame = {});

/// Images in place of detections, in one call (what `ffibvs detect` and replay from images use):
/// opens `images` (a directory or a video) with `times` (times.csv), checks every image is
/// cam.width_px x cam.height_px, and detects it (detect_sequence). Throws InputError naming the
/// file (line, field) for bad input, InvalidParameter for a bad layout or detector parameters.
std::vector<LoggedFrame> detect_images(const std::filesystem::path& images, const std::filesystem::path& times,
                                       const pad::PadLayout& pad, const camera::PinholeParams& cam,
                                       const DetectorParams& params = {}, bool full_frame = false,
                                       double latency_s = 0.0);

}  // namespace ffibvs::vision
