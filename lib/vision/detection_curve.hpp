#pragma once
/// \file detection_curve.hpp
/// The measured counterpart of the altitude bands (bands.hpp), as `ffibvs bands --curve` runs it
/// (docs/vision.md): at each height, random views of the pad (scenes.hpp) are rendered
/// (renderer.hpp) and their tags detected (detector.hpp) by the full-frame path, the fast path, or
/// both on the same images; a level counts as detected when all four of its features are found
/// while all four are in view. Every detected tag's corners are also compared with the true
/// projection, binned by the tag's shortest projected side. Deterministic in the seed; no clock is
/// read (the caller's `now_ms` times rendering and detection); the reports are returned as text.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "pad/pad.hpp"
#include "vision/bands.hpp"
#include "vision/detector.hpp"
#include "vision/renderer.hpp"
#include "vision/scenes.hpp"

namespace ffibvs::vision {

/// The heights of a curve from "a:b:n" (n heights log-spaced from a to b, 0 < a < b, 2 <= n <= 1000)
/// or a comma list of positive heights [m]. Throws InvalidParameter naming `key` otherwise.
std::vector<double> parse_heights(const std::string& spec, std::string_view key = "--heights");

/// Which detector a curve runs.
enum class CurveDetector { Full, Fast, Both };

/// What a curve measures.
struct DetectionCurveOptions {
  std::vector<double> heights_m;                  ///< Camera heights above the pad [m], > 0.
  int views = 40;                                 ///< Random views per height, >= 1.
  std::uint64_t seed = 1;                         ///< Views and image noise (seed), fast-path predictions (seed + 1).
  CurveDetector detector = CurveDetector::Full;
  ViewScatter scatter{};
  /// The fast path is given the true corners shifted by N(0, this^2) per axis (a previous
  /// frame's worth of error) [px].
  double prediction_shift_sigma_px = 10.0;
};

/// One height of the curve. Index l = level - 1; detector index 0 = full frame, 1 = fast path.
struct CurveRow {
  double height_m = 0.0;
  int views = 0;
  std::array<int, pad::kLevels> in_view{};                  ///< views with all four features in the image
  std::array<std::array<int, pad::kLevels>, 2> detected{};  ///< ... and found by that detector
  std::array<int, pad::kLevels> fast_lost{};                ///< found by the full frame, not by the fast path (Both)
};

/// Corner and feature errors of the tags whose shortest side is in [lo_px, hi_px).
struct ErrorBin {
  double lo_px = 0.0, hi_px = 0.0;  ///< hi_px = +inf for the last bin
  double corner_se_px2 = 0.0;       ///< sum of squared corner errors [px^2]
  double feature_se_px2 = 0.0;      ///< sum of squared feature errors (tag centres; level 3: corners) [px^2]
  int corners = 0, features = 0;
};

/// A measured curve.
struct DetectionCurve {
  CurveDetector detector = CurveDetector::Full;
  int views = 0;
  std::uint64_t seed = 0;
  std::vector<CurveRow> rows;  ///< per height, in the options' order
  /// Errors of the fast path with CurveDetector::Fast, else of the full frame. Bins of the
  /// shortest side [px]: 10, 20, 40, 70, 100, 200, 400, inf.
  std::vector<ErrorBin> bins;
  int frames = 0;                    ///< images rendered
  double render_ms = 0.0;            ///< total rendering time (0 without a clock) [ms]
  std::array<double, 2> detect_ms{};  ///< total detection time per detector [ms]
  bool runs_full() const { return detector != CurveDetector::Fast; }
  bool runs_fast() const { return detector != CurveDetector::Full; }
};

/// Renders and detects options.views random views at each height (file comment). `now_ms`
/// (optional) returns a wall-clock time in milliseconds for the timing fields.
/// Throws InvalidParameter for empty heights, a non-positive height or views < 1.
DetectionCurve measure_detection_curve(const pad::PadLayout& pad, const camera::PinholeParams& cam,
                                       const RenderParams& render, const DetectorParams& detector,
                                       const DetectionCurveOptions& options,
                                       const std::function<double()>& now_ms = {});

/// The curve CSV (docs/vision.md): height_m, views, then per level l: l<l>_in_view and, per
/// detector run, l<l>_<full|fast>_detected and l<l>_<full|fast>_rate (found / in view, nan when none
/// in view), and l<l>_fast_lost with both.
std::string detection_curve_csv(const DetectionCurve& c);

/// The curve as a console table (rates in %, "not in view" where no view had the level in view).
std::string detection_curve_text(const DetectionCurve& c);

/// The accuracy CSV: side_min_px, side_max_px, corner_rms_px, corners, feature_rms_px, features.
std::string accuracy_csv(const DetectionCurve& c);

/// The accuracy table for the console.
std::string accuracy_text(const DetectionCurve& c);

/// "N frames: render x ms, full frame y ms, fast path z ms per frame (wall clock)".
std::string timing_text(const DetectionCurve& c);

}  // namespace ffibvs::vision
