#include "vision/detector.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pad/pad_pose.hpp"
#include "vision/aruco.hpp"
#include "vision/scene.hpp"

namespace ffibvs::vision {

void DetectorParams::validate(std::string_view prefix) const {
  check::open(prefix, "refine_window_cells", refine_window_cells, 0.0, 2.0);
  check::closed(prefix, "refine_window_min_px", refine_window_min_px, 1, 50);
  check::closed(prefix, "refine_window_max_px", refine_window_max_px, refine_window_min_px, 50);
  check::closed(prefix, "refine_max_iterations", refine_max_iterations, 1, 1000);
  check::positive(prefix, "refine_epsilon_px", refine_epsilon_px);
  check::non_negative(prefix, "roi_margin_sides", roi_margin_sides);
  check::non_negative(prefix, "roi_margin_px", roi_margin_px);
  check::closed(prefix, "decimation_target_px", decimation_target_px, 10.0, 1000.0);
  check::closed(prefix, "max_decimation", max_decimation, 1, 8);
  check::closed(prefix, "threshold_window_cells", threshold_window_cells, 0.5, 20.0);
  check::non_negative(prefix, "expect_min_side_px", expect_min_side_px);
}

PadDetector::PadDetector(const pad::PadLayout& pad, const DetectorParams& p, std::string_view prefix)
    : pad_(pad), p_(p) {
  validate_pad_for_aruco(pad_, "pad");
  p_.validate(prefix);
  dict_ = dictionary_from_name(pad_.dictionary);
  cells_ = marker_cells(*dict_);
  defaults_ = cv::aruco::DetectorParameters::create();
  tuned_ = cv::aruco::DetectorParameters::create();
}

void PadDetector::run_aruco(const cv::Mat& img, const cv::Ptr<cv::aruco::DetectorParameters>& params,
                            double scale, cv::Point2f offset, std::vector<Raw>& raw) {
  corners_.clear();
  ids_.clear();
  cv::aruco::detectMarkers(img, dict_, corners_, ids_, params);
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    if (pad_.find(ids_[i]) < 0 || corners_[i].size() != 4) continue;
    Raw r{ids_[i], {}, scale};
    for (std::size_t k = 0; k < 4; ++k)
      r.c[k] = corners_[i][k] * static_cast<float>(scale) + offset;
    raw.push_back(r);
  }
}

void PadDetector::finish(const cv::Mat& gray, double t_s, std::vector<Raw>& raw, bool refine,
                         pad::CameraFrame& out) {
  out.t_s = t_s;
  out.count = 0;
  // One detection per id: the finest (least decimated), then the largest.
  auto perimeter = [](const Raw& r) {
    double s = 0;
    for (std::size_t k = 0; k < 4; ++k) s += cv::norm(r.c[(k + 1) % 4] - r.c[k]);
    return s;
  };
  std::sort(raw.begin(), raw.end(), [&](const Raw& a, const Raw& b) {
    if (a.id != b.id) return a.id < b.id;
    if (a.scale != b.scale) return a.scale < b.scale;
    return perimeter(a) > perimeter(b);
  });
  std::vector<cv::Point2f> pts(4);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (i > 0 && raw[i].id == raw[i - 1].id) continue;
    const Raw& r = raw[i];
    std::copy(r.c.begin(), r.c.end(), pts.begin());
    if (refine) {
      const double cell_px = 0.25 * perimeter(r) / cells_;
      const int w = std::clamp(static_cast<int>(std::lround(p_.refine_window_cells * cell_px)),
                               p_.refine_window_min_px, p_.refine_window_max_px);
      cv::cornerSubPix(gray, pts, cv::Size(w, w), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                        p_.refine_max_iterations, p_.refine_epsilon_px));
      for (std::size_t k = 0; k < 4; ++k)  // a corner that ran away keeps its aruco position
        if (!(cv::norm(pts[k] - r.c[k]) <= w)) pts[k] = r.c[k];
    }
    pad::Detection d;
    d.id = r.id;
    for (std::size_t k = 0; k < 4; ++k) d.corners_px[k] = Vec2(pts[k].x + 0.5, pts[k].y + 0.5);
    out.add(d);
  }
}

void PadDetector::detect_full(const cv::Mat& gray, double t_s, pad::CameraFrame& out, bool refine) {
  CV_Assert(gray.type() == CV_8UC1);
  std::vector<Raw> raw;
  run_aruco(gray, defaults_, 1.0, cv::Point2f(0, 0), raw);
  finish(gray, t_s, raw, refine, out);
}

bool PadDetector::predict_all(const pad::CameraFrame& frame, pad::CameraFrame& all) const {
  std::vector<Vec2> src, dst;
  for (int i = 0; i < frame.count; ++i) {
    const pad::Detection& d = frame.detections[static_cast<std::size_t>(i)];
    const int k = pad_.find(d.id);
    if (k < 0) continue;
    const auto c_D = pad::tag_corners_D_m(pad_.tags[static_cast<std::size_t>(k)]);
    for (std::size_t j = 0; j < 4; ++j) {
      src.push_back(c_D[j]);
      dst.push_back(d.corners_px[j]);
    }
  }
  all.t_s = frame.t_s;
  all.count = 0;
  if (src.size() < 4) return false;
  const Mat3 M = pad::homography_dlt(src.data(), dst.data(), static_cast<int>(src.size()));
  if (!M.allFinite()) return false;
  // The side of the deck plane the camera sees: the sign of w at the detected corners.
  const double side = (M * src[0].homogeneous()).z() > 0 ? 1.0 : -1.0;
  for (const pad::Tag& t : pad_.tags) {
    pad::Detection d;
    d.id = t.id;
    bool ok = true;
    const auto c_D = pad::tag_corners_D_m(t);
    for (std::size_t j = 0; j < 4 && ok; ++j) {
      const Vec3 h = M * c_D[j].homogeneous();
      ok = h.z() * side > 1e-12;
      d.corners_px[j] = h.hnormalized();
    }
    if (ok) all.add(d);
  }
  return true;
}

DetectStats PadDetector::detect_predicted(const cv::Mat& gray, double t_s,
                                          const pad::CameraFrame& prediction, pad::CameraFrame& out) {
  CV_Assert(gray.type() == CV_8UC1);
  DetectStats st;
  pad::CameraFrame pred;
  if (!predict_all(prediction, pred)) {
    detect_full(gray, t_s, out);
    st.regions = 1;
    st.pixels = static_cast<double>(gray.total());
    return st;
  }
  st.predicted = true;
  const cv::Rect2d image(0, 0, gray.cols, gray.rows);
  // Group 0: tags near the image border, searched at full resolution with OpenCV's default
  // parameters (a decimated image, or thresholds tuned to the tag, lose what the full frame keeps
  // there: aruco's border distance, the contour's inward corner bias). Group d >= 1: the other
  // tags whose predicted size allows decimation d, with tuned parameters.
  struct Group {
    bool used = false;
    cv::Rect2d box;
    double side_min = 1e300, side_max = 0;
  };
  std::vector<Group> groups(static_cast<std::size_t>(p_.max_decimation) + 1);
  std::array<int, pad::kLevels> expected{}, level_tags{};
  for (const pad::Tag& t : pad_.tags) ++level_tags[static_cast<std::size_t>(t.level - 1)];
  for (int i = 0; i < pred.count; ++i) {
    const pad::Detection& d = pred.detections[static_cast<std::size_t>(i)];
    std::array<Vec2, 4> c;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (std::size_t k = 0; k < 4; ++k) {
      c[k] = d.corners_px[k] - Vec2(0.5, 0.5);  // OpenCV coordinates
      x0 = std::min(x0, c[k].x()); x1 = std::max(x1, c[k].x());
      y0 = std::min(y0, c[k].y()); y1 = std::max(y1, c[k].y());
    }
    const double smin = min_side_px(c), smax = max_side_px(c);
    if (!(smin > 1.0) || !(smax < 1e5)) continue;
    // The motion margin: a tag predicted further than this outside the image cannot be entirely
    // inside it now, so it cannot be detected.
    const double m = p_.roi_margin_sides * smax + p_.roi_margin_px;
    const double W = gray.cols - 1, H = gray.rows - 1;
    if (x0 < -m || y0 < -m || x1 > W + m || y1 > H + m) continue;
    const cv::Rect2d grown = cv::Rect2d(x0 - m, y0 - m, x1 - x0 + 2 * m, y1 - y0 + 2 * m) & image;
    if (grown.area() <= 0) continue;
    const double b = 3.0;
    if (x0 >= b && y0 >= b && x1 <= W - b && y1 <= H - b && smin >= p_.expect_min_side_px)
      ++expected[static_cast<std::size_t>(pad_.tags[static_cast<std::size_t>(pad_.find(d.id))].level - 1)];
    const double to_border = std::min({x0, y0, W - x1, H - y1});
    const int gi = to_border < p_.roi_margin_px + 3.0 * p_.max_decimation
                       ? 0
                       : std::clamp(static_cast<int>(std::floor(smin / p_.decimation_target_px)), 1, p_.max_decimation);
    Group& g = groups[static_cast<std::size_t>(gi)];
    g.box = g.used ? (g.box | grown) : grown;
    g.used = true;
    g.side_min = std::min(g.side_min, smin);
    g.side_max = std::max(g.side_max, smax);
  }
  std::vector<Raw> raw;
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const Group& g = groups[gi];
    if (!g.used) continue;
    const int dec = std::max(1, static_cast<int>(gi));
    cv::Rect roi(cv::Point(static_cast<int>(std::floor(g.box.x)), static_cast<int>(std::floor(g.box.y))),
                 cv::Point(static_cast<int>(std::ceil(g.box.x + g.box.width)),
                           static_cast<int>(std::ceil(g.box.y + g.box.height))));
    roi &= cv::Rect(0, 0, gray.cols, gray.rows);
    roi.width -= roi.width % dec;
    roi.height -= roi.height % dec;
    if (roi.width < 8 * dec || roi.height < 8 * dec) continue;
    cv::Mat img = gray(roi);
    if (dec > 1) {
      cv::resize(img, small_, cv::Size(roi.width / dec, roi.height / dec), 0, 0, cv::INTER_AREA);
      img = small_;
    }
    // Thresholding windows and perimeter limits for the predicted sizes in this image.
    cv::aruco::DetectorParameters& tp = *tuned_;
    tp = *defaults_;
    if (gi > 0 && p_.tune_thresholds) {
      auto odd = [](double v) { return std::max(3, static_cast<int>(std::lround(v))) | 1; };
      const double cmin = g.side_min / dec / cells_, cmax = g.side_max / dec / cells_;
      tp.adaptiveThreshWinSizeMin = odd(p_.threshold_window_cells * cmin);
      tp.adaptiveThreshWinSizeMax = std::max(tp.adaptiveThreshWinSizeMin, odd(p_.threshold_window_cells * cmax));
      tp.adaptiveThreshWinSizeStep = std::max(1, tp.adaptiveThreshWinSizeMax - tp.adaptiveThreshWinSizeMin);
      const double maxdim = std::max(img.cols, img.rows);
      tp.minMarkerPerimeterRate = std::clamp(0.5 * 4.0 * g.side_min / dec / maxdim, 1e-3, 4.0);
      tp.maxMarkerPerimeterRate = std::clamp(2.0 * 4.0 * g.side_max / dec / maxdim, tp.minMarkerPerimeterRate, 4.0);
    }
    run_aruco(img, tuned_, dec, cv::Point2f(roi.x + 0.5f * (dec - 1), roi.y + 0.5f * (dec - 1)), raw);
    ++st.regions;
    st.pixels += static_cast<double>(img.total());
  }
  finish(gray, t_s, raw, true, out);
  if (p_.fallback_full) {
    const auto f = pad::extract_features(pad_, out);
    bool lost = false;
    for (std::size_t l = 0; l < pad::kLevels; ++l)
      lost = lost || (expected[l] == level_tags[l] && level_tags[l] > 0 && !f[l].complete);
    if (lost) {
      pad::CameraFrame full;
      detect_full(gray, t_s, full);
      for (int i = 0; i < full.count; ++i) {
        const pad::Detection& d = full.detections[static_cast<std::size_t>(i)];
        bool have = false;
        for (int j = 0; j < out.count && !have; ++j) have = out.detections[static_cast<std::size_t>(j)].id == d.id;
        if (!have) out.add(d);
      }
      st.fell_back = true;
      ++st.regions;
      st.pixels += static_cast<double>(gray.total());
    }
  }
  return st;
}

}  // namespace ffibvs::vision
