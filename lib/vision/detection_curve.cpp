#include "vision/detection_curve.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <random>

#include "core/error.hpp"
#include "vision/scene.hpp"

namespace ffibvs::vision {

namespace {

constexpr std::size_t kL = pad::kLevels;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The whole of s as a number, or nullopt (no partial parse, no trailing characters).
std::optional<double> to_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE) return std::nullopt;
  return v;
}

const char* detector_label(CurveDetector d) {
  return d == CurveDetector::Both ? "full frame / fast path" : d == CurveDetector::Full ? "full frame" : "fast path";
}

double rate(int found, int in_view) { return in_view > 0 ? found / static_cast<double>(in_view) : NAN; }

}  // namespace

std::vector<double> parse_heights(const std::string& spec, std::string_view key) {
  const std::string k(key);
  std::vector<double> h;
  const auto c1 = spec.find(':');
  if (c1 != std::string::npos) {
    const auto c2 = spec.find(':', c1 + 1);
    if (c2 == std::string::npos) throw InvalidParameter(k, spec, "a:b:n or a comma list");
    const auto a = to_double(spec.substr(0, c1)), b = to_double(spec.substr(c1 + 1, c2 - c1 - 1));
    const auto n = to_double(spec.substr(c2 + 1));
    if (!a || !b || !n || *n != std::floor(*n)) throw InvalidParameter(k, spec, "a:b:n or a comma list");
    if (!(*a > 0 && *b > *a && *n >= 2 && *n <= 1000)) throw InvalidParameter(k, spec, "0 < a < b, 2 <= n <= 1000");
    const int count = static_cast<int>(*n);
    for (int i = 0; i < count; ++i) h.push_back(*a * std::pow(*b / *a, static_cast<double>(i) / (count - 1)));
    return h;
  }
  std::size_t start = 0;
  for (;;) {
    const auto comma = spec.find(',', start);
    const auto v = to_double(spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (!v) throw InvalidParameter(k, spec, "a:b:n or a comma list");
    if (!(*v > 0 && std::isfinite(*v))) throw InvalidParameter(k, spec, "positive heights");
    h.push_back(*v);
    if (comma == std::string::npos) return h;
    start = comma + 1;
  }
}

DetectionCurve measure_detection_curve(const pad::PadLayout& pad, const camera::PinholeParams& cam,
                                       const RenderParams& render, const DetectorParams& detector,
                                       const DetectionCurveOptions& o, const std::function<double()>& now_ms) {
  if (o.heights_m.empty()) throw InvalidParameter("heights", "[]", "at least one height");
  for (double h : o.heights_m)
    if (!(h > 0 && std::isfinite(h))) throw InvalidParameter("heights", check::fmt(h), "positive heights");
  if (o.views < 1) throw InvalidParameter("views", std::to_string(o.views), ">= 1");
  o.scatter.validate("scatter");
  check::non_negative("", "prediction_shift_sigma_px", o.prediction_shift_sigma_px);
  const auto now = [&] { return now_ms ? now_ms() : 0.0; };

  DetectionCurve c;
  c.detector = o.detector;
  c.views = o.views;
  c.seed = o.seed;
  c.bins = {{10, 20}, {20, 40}, {40, 70}, {70, 100}, {100, 200}, {200, 400}, {400, kInf}};
  PadRenderer renderer(pad, cam, render);
  PadDetector det(pad, detector);
  std::mt19937_64 rng(o.seed);
  std::mt19937_64 shift_rng(o.seed + 1);  // views do not depend on the detector choice
  std::normal_distribution<double> N(0.0, 1.0);
  const bool run_full = c.runs_full(), run_fast = c.runs_fast();
  for (double h : o.heights_m) {
    CurveRow row;
    row.height_m = h;
    for (int k = 0; k < o.views; ++k) {
      const ViewPose view = random_view(h, o.scatter, rng);
      const double t0 = now();
      const cv::Mat img = renderer.render(view, rng);
      c.render_ms += now() - t0;
      ++c.frames;
      const pad::CameraFrame truth = project_pad(renderer.camera(), pad, view, 0.0);
      const auto ft = pad::extract_features(pad, truth);
      std::array<pad::CameraFrame, 2> found;
      if (run_full) {
        const double a = now();
        det.detect_full(img, 0.0, found[0]);
        c.detect_ms[0] += now() - a;
      }
      if (run_fast) {
        pad::CameraFrame pred = truth;  // a previous frame's worth of error
        const Vec2 shift(o.prediction_shift_sigma_px * N(shift_rng), o.prediction_shift_sigma_px * N(shift_rng));
        for (int i = 0; i < pred.count; ++i)
          for (auto& p : pred.detections[static_cast<std::size_t>(i)].corners_px) p += shift;
        const double a = now();
        det.detect_predicted(img, 0.0, pred, found[1]);
        c.detect_ms[1] += now() - a;
      }
      ++row.views;
      std::array<std::array<bool, kL>, 2> got{};
      for (std::size_t di = 0; di < 2; ++di) {
        if (di == 0 ? !run_full : !run_fast) continue;
        const auto fd = pad::extract_features(pad, found[di]);
        for (std::size_t l = 0; l < kL; ++l) {
          got[di][l] = fd[l].complete && ft[l].complete;
          row.detected[di][l] += got[di][l];
        }
      }
      for (std::size_t l = 0; l < kL; ++l) {
        row.in_view[l] += ft[l].complete;
        row.fast_lost[l] += run_full && run_fast && got[0][l] && !got[1][l];
      }
      // Errors of every detected tag against its true corners, by tag size.
      const pad::CameraFrame& f = found[run_full ? 0 : 1];
      for (int i = 0; i < f.count; ++i) {
        const pad::Detection& d = f.detections[static_cast<std::size_t>(i)];
        for (int j = 0; j < truth.count; ++j) {
          const pad::Detection& t = truth.detections[static_cast<std::size_t>(j)];
          if (t.id != d.id) continue;
          const double side = min_side_px(t.corners_px);
          for (ErrorBin& b : c.bins) {
            if (side < b.lo_px || side >= b.hi_px) continue;
            for (std::size_t q = 0; q < 4; ++q) b.corner_se_px2 += (d.corners_px[q] - t.corners_px[q]).squaredNorm();
            b.corners += 4;
            const pad::Tag& tag = pad.tags[static_cast<std::size_t>(pad.find(d.id))];
            if (tag.level == 3) {
              for (std::size_t q = 0; q < 4; ++q) b.feature_se_px2 += (d.corners_px[q] - t.corners_px[q]).squaredNorm();
              b.features += 4;
            } else {
              b.feature_se_px2 += (pad::tag_centre_px(d.corners_px) - pad::tag_centre_px(t.corners_px)).squaredNorm();
              b.features += 1;
            }
          }
        }
      }
    }
    c.rows.push_back(row);
  }
  return c;
}

std::string detection_curve_csv(const DetectionCurve& c) {
  const bool run_full = c.runs_full(), run_fast = c.runs_fast();
  std::string csv = "height_m,views";
  for (std::size_t l = 1; l <= kL; ++l) {
    const std::string p = ",l" + std::to_string(l);
    csv += p + "_in_view";
    if (run_full) csv += p + "_full_detected" + p + "_full_rate";
    if (run_fast) csv += p + "_fast_detected" + p + "_fast_rate";
    if (run_full && run_fast) csv += p + "_fast_lost";
  }
  csv += "\n";
  char line[512];
  for (const CurveRow& r : c.rows) {
    std::snprintf(line, sizeof line, "%.4f,%d", r.height_m, r.views);
    csv += line;
    for (std::size_t l = 0; l < kL; ++l) {
      std::snprintf(line, sizeof line, ",%d", r.in_view[l]);
      csv += line;
      if (run_full) {
        std::snprintf(line, sizeof line, ",%d,%.4f", r.detected[0][l], rate(r.detected[0][l], r.in_view[l]));
        csv += line;
      }
      if (run_fast) {
        std::snprintf(line, sizeof line, ",%d,%.4f", r.detected[1][l], rate(r.detected[1][l], r.in_view[l]));
        csv += line;
      }
      if (run_full && run_fast) {
        std::snprintf(line, sizeof line, ",%d", r.fast_lost[l]);
        csv += line;
      }
    }
    csv += "\n";
  }
  return csv;
}

std::string detection_curve_text(const DetectionCurve& c) {
  const bool both = c.runs_full() && c.runs_fast();
  char line[512];
  std::snprintf(line, sizeof line,
                "\nmeasured detection (%s, %d random views per height, seed %llu): a level counts when all "
                "four of its features are found;\nrate = found / in view (all four tags inside the image)%s\n"
                "  height [m]",
                detector_label(c.detector), c.views, static_cast<unsigned long long>(c.seed),
                both ? "; lost = the full frame found the level, the fast path did not" : "");
  std::string s = line;
  for (std::size_t l = 1; l <= kL; ++l) {
    std::snprintf(line, sizeof line, "   level %zu %s", l, both ? "(full/fast, lost)   " : "      ");
    s += line;
  }
  s += "\n";
  for (const CurveRow& r : c.rows) {
    std::snprintf(line, sizeof line, "  %10.2f", r.height_m);
    s += line;
    for (std::size_t l = 0; l < kL; ++l) {
      const double rf = rate(r.detected[0][l], r.in_view[l]), rq = rate(r.detected[1][l], r.in_view[l]);
      char cell[128];
      if (r.in_view[l] == 0)
        std::snprintf(cell, sizeof cell, "not in view");
      else if (both)
        std::snprintf(cell, sizeof cell, "%3.0f%%/%3.0f%% of %2d, %d", 100 * rf, 100 * rq, r.in_view[l], r.fast_lost[l]);
      else
        std::snprintf(cell, sizeof cell, "%5.1f%% of %3d", 100 * (c.runs_full() ? rf : rq), r.in_view[l]);
      std::snprintf(line, sizeof line, "   %-25s", cell);
      s += line;
    }
    s += "\n";
  }
  return s;
}

std::string accuracy_csv(const DetectionCurve& c) {
  std::string acc = "side_min_px,side_max_px,corner_rms_px,corners,feature_rms_px,features\n";
  char line[256];
  for (const ErrorBin& b : c.bins) {
    const double cr = b.corners ? std::sqrt(b.corner_se_px2 / b.corners) : NAN;
    const double fr = b.features ? std::sqrt(b.feature_se_px2 / b.features) : NAN;
    std::snprintf(line, sizeof line, "%.0f,%.0f,%.4f,%d,%.4f,%d\n", b.lo_px, b.hi_px, cr, b.corners, fr, b.features);
    acc += line;
  }
  return acc;
}

std::string accuracy_text(const DetectionCurve& c) {
  std::string s = std::string("\nerror of the ") + (c.runs_full() ? "full frame" : "fast path") +
                  " against the true projection, by tag side (shortest, px):\n"
                  "  side [px]      corners RMS [px]  (n)      features RMS [px]  (n)\n";
  char line[256];
  for (const ErrorBin& b : c.bins) {
    const double cr = b.corners ? std::sqrt(b.corner_se_px2 / b.corners) : NAN;
    const double fr = b.features ? std::sqrt(b.feature_se_px2 / b.features) : NAN;
    if (std::isfinite(b.hi_px))
      std::snprintf(line, sizeof line, "  %4.0f .. %-5.0f  %12.3f %8d  %14.3f %8d\n", b.lo_px, b.hi_px, cr, b.corners,
                    fr, b.features);
    else
      std::snprintf(line, sizeof line, "  %4.0f and up    %12.3f %8d  %14.3f %8d\n", b.lo_px, cr, b.corners, fr,
                    b.features);
    s += line;
  }
  return s;
}

std::string timing_text(const DetectionCurve& c) {
  const double n = std::max(1, c.frames);
  char line[256];
  std::snprintf(line, sizeof line, "\n%d frames: render %.1f ms", c.frames, c.render_ms / n);
  std::string s = line;
  if (c.runs_full()) {
    std::snprintf(line, sizeof line, ", full frame %.1f ms", c.detect_ms[0] / n);
    s += line;
  }
  if (c.runs_fast()) {
    std::snprintf(line, sizeof line, ", fast path %.1f ms", c.detect_ms[1] / n);
    s += line;
  }
  return s + " per frame (wall clock)\n";
}

}  // namespace ffibvs::vision
