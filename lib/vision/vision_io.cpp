#include "vision/vision_io.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "core/file_kind.hpp"
#include "core/plausible.hpp"
#include "io/log_format.hpp"  // header only: the detections columns (no link dependency)

namespace ffibvs::vision {

namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (true) {
    const std::size_t e = line.find(',', a);
    out.push_back(trim(line.substr(a, e == std::string::npos ? std::string::npos : e - a)));
    if (e == std::string::npos) break;
    a = e + 1;
  }
  return out;
}

std::string where(const std::string& file, int line) { return file + ":" + std::to_string(line); }

/// A finite number, or InputError "<file>:<line>: <field>: ...".
double parse_number(const std::string& s, const std::string& file, int line, const std::string& field) {
  if (s.empty()) throw InputError(where(file, line) + ": " + field + ": missing");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE)
    throw InputError(where(file, line) + ": " + field + ": \"" + s + "\" is not a number");
  if (!std::isfinite(v)) throw InputError(where(file, line) + ": " + field + ": " + s + " is not finite");
  return v;
}

int parse_int(const std::string& s, const std::string& file, int line, const std::string& field) {
  if (s.empty()) throw InputError(where(file, line) + ": " + field + ": missing");
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE || v < -1000000 || v > 1000000)
    throw InputError(where(file, line) + ": " + field + ": \"" + s + "\" is not an integer");
  return static_cast<int>(v);
}

std::string read_text(const fs::path& file, const char* what) {
  if (const std::string why = file_kind::problem(file, what); !why.empty()) throw InputError(file.string() + ": " + why);
  std::ifstream f(file, std::ios::binary);
  if (!f) throw InputError(file.string() + ": cannot open");
  std::ostringstream s;
  s << f.rdbuf();
  if (f.bad()) throw InputError(file.string() + ": read failed");
  if (file_kind::starts_with_bom(s.str())) throw InputError(file.string() + ":1: " + file_kind::kBomProblem);
  return s.str();
}

/// Lines of `text` with their numbers, skipping blank and '#' lines.
std::vector<std::pair<int, std::string>> data_lines(const std::string& text) {
  std::vector<std::pair<int, std::string>> out;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    out.emplace_back(n, line);
  }
  return out;
}

bool is_image_file(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* x : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"})
    if (e == x) return true;
  return false;
}

namespace logfmt = io::logfmt;
constexpr std::size_t kCols = logfmt::kDetectionsColumns.size();

/// "t_s,t_rx_s,tag_id,u0_px,...,v3_px".
std::string detections_header() {
  std::string h;
  for (const auto c : logfmt::kDetectionsColumns) {
    if (!h.empty()) h += ',';
    h += c;
  }
  return h;
}

}  // namespace

FrameTimes read_frame_times(const fs::path& file) {
  const std::string name = file.string();
  const auto lines = data_lines(read_text(file, "times file"));
  if (lines.empty()) throw InputError(name + ": empty: expected a header line with a column t_s");
  const auto header = split(lines[0].second);
  int c_t = -1, c_img = -1, c_rx = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "t_s") c_t = static_cast<int>(i);
    if (header[i] == "image") c_img = static_cast<int>(i);
    if (header[i] == "t_rx_s") c_rx = static_cast<int>(i);
  }
  if (c_t < 0)
    throw InputError(where(name, lines[0].first) + ": header has no column t_s (got \"" + lines[0].second + "\")");
  FrameTimes ft;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const int ln = lines[k].first;
    const auto f = split(lines[k].second);
    if (f.size() != header.size())
      throw InputError(where(name, ln) + ": " + std::to_string(f.size()) + " fields, the header has " +
                       std::to_string(header.size()));
    // The stream rule of a dataset's frames (docs/log-format.md): t_s strictly increasing,
    // t_rx_s non-decreasing and never before t_s, so detect never writes what replay refuses.
    const double t = parse_number(f[static_cast<std::size_t>(c_t)], name, ln, "t_s");
    if (!ft.t_s.empty() && !(t > ft.t_s.back()))
      throw InputError(where(name, ln) + ": t_s: " + check::fmt(t) +
                       (t == ft.t_s.back() ? " repeats" : " is before") + " the previous row's " +
                       check::fmt(ft.t_s.back()));
    if (!(std::abs(t) <= plausible::kTime_s))
      throw InputError(where(name, ln) + ": t_s: " + plausible::why_not(t, plausible::kTime_s, "s"));
    ft.t_s.push_back(t);
    ft.line.push_back(ln);
    if (c_rx >= 0) {
      const double rx = parse_number(f[static_cast<std::size_t>(c_rx)], name, ln, "t_rx_s");
      if (rx < t)
        throw InputError(where(name, ln) + ": t_rx_s: " + check::fmt(rx) + " is before the frame's t_s " + check::fmt(t));
      if (!ft.t_rx_s.empty() && rx < ft.t_rx_s.back())
        throw InputError(where(name, ln) + ": t_rx_s: " + check::fmt(rx) + " is before the previous row's " +
                         check::fmt(ft.t_rx_s.back()));
      if (!(rx <= plausible::kTime_s))
        throw InputError(where(name, ln) + ": t_rx_s: " + plausible::why_not(rx, plausible::kTime_s, "s"));
      ft.t_rx_s.push_back(rx);
    }
    if (c_img >= 0) {
      const std::string& im = f[static_cast<std::size_t>(c_img)];
      if (im.empty()) throw InputError(where(name, ln) + ": image: missing");
      ft.image.push_back(im);
    }
  }
  if (ft.t_s.empty()) throw InputError(name + ": no rows after the header");
  return ft;
}

struct ImageSequence::Impl {
  std::string times_name;
  FrameTimes times;
  std::vector<fs::path> files;  // directory mode, one per row
  bool video = false;
  std::string video_name;
  cv::VideoCapture cap;
  std::size_t next = 0;
  int width = 0, height = 0;
  cv::Mat frame;
};

ImageSequence::ImageSequence(const fs::path& images, const fs::path& times, int width_px, int height_px)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.width = width_px;
  m.height = height_px;
  m.times_name = times.string();
  std::error_code ec;
  if (!fs::exists(images, ec)) throw InputError(images.string() + ": no such image directory or video");
  m.times = read_frame_times(times);
  const std::size_t rows = m.times.t_s.size();
  if (fs::is_directory(images, ec)) {
    std::vector<fs::path> all;
    for (const auto& e : fs::directory_iterator(images))
      if (e.is_regular_file() && is_image_file(e.path())) all.push_back(e.path());
    std::sort(all.begin(), all.end());
    if (all.empty()) throw InputError(images.string() + ": no image files (.png .jpg .jpeg .bmp .tif .tiff .pgm .ppm)");
    if (!m.times.image.empty()) {
      std::map<std::string, fs::path> by_name;
      for (const auto& p : all) by_name[p.filename().string()] = p;
      std::map<std::string, int> used;
      for (std::size_t i = 0; i < rows; ++i) {
        const auto it = by_name.find(m.times.image[i]);
        if (it == by_name.end())
          throw InputError(where(m.times_name, m.times.line[i]) + ": image: no file \"" + m.times.image[i] +
                           "\" in " + images.string());
        if (!used.emplace(m.times.image[i], m.times.line[i]).second)
          throw InputError(where(m.times_name, m.times.line[i]) + ": image: \"" + m.times.image[i] +
                           "\" already timed at line " + std::to_string(used[m.times.image[i]]));
        m.files.push_back(it->second);
      }
      for (const auto& p : all)
        if (!used.count(p.filename().string()))
          throw InputError(p.string() + ": no timestamp in " + m.times_name);
    } else {
      if (all.size() > rows)
        throw InputError(all[rows].string() + ": no timestamp in " + m.times_name + " (" +
                         std::to_string(all.size()) + " images, " + std::to_string(rows) + " rows)");
      if (rows > all.size())
        throw InputError(where(m.times_name, m.times.line[all.size()]) + ": t_s: no image for this row (" +
                         std::to_string(rows) + " rows, " + std::to_string(all.size()) + " images in " +
                         images.string() + ")");
      m.files = all;
    }
  } else {
    if (!m.times.image.empty())
      throw InputError(m.times_name + ": column image given, but " + images.string() + " is a video");
    m.video = true;
    m.video_name = images.string();
    if (!m.cap.open(m.video_name)) throw InputError(m.video_name + ": cannot open as a video");
  }
}

ImageSequence::~ImageSequence() = default;
ImageSequence::ImageSequence(ImageSequence&&) noexcept = default;
ImageSequence& ImageSequence::operator=(ImageSequence&&) noexcept = default;

std::size_t ImageSequence::size() const { return impl_->times.t_s.size(); }
const FrameTimes& ImageSequence::times() const { return impl_->times; }

bool ImageSequence::next(cv::Mat& gray, double& t_s, std::string& name) {
  Impl& m = *impl_;
  const std::size_t rows = m.times.t_s.size();
  if (m.next >= rows) {
    if (m.video && m.cap.read(m.frame))
      throw InputError(m.video_name + "#" + std::to_string(rows) + ": no timestamp in " + m.times_name +
                       " (it has " + std::to_string(rows) + " rows)");
    return false;
  }
  const std::size_t i = m.next++;
  t_s = m.times.t_s[i];
  if (m.video) {
    name = m.video_name + "#" + std::to_string(i);
    if (!m.cap.read(m.frame) || m.frame.empty())
      throw InputError(where(m.times_name, m.times.line[i]) + ": t_s: no frame for this row (" + m.video_name +
                       " ends after " + std::to_string(i) + " frames)");
    if (m.frame.channels() == 1) {
      m.frame.copyTo(gray);
    } else {
      cv::cvtColor(m.frame, gray, m.frame.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    }
    if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
  } else {
    name = m.files[i].string();
    gray = cv::imread(name, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw InputError(name + ": cannot read as an image");
  }
  if (m.width > 0 && (gray.cols != m.width || gray.rows != m.height))
    throw InputError(name + ": image " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
                     " px, expected " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                     " px (camera.width_px x camera.height_px)");
  return true;
}

std::vector<LoggedFrame> detect_sequence(ImageSequence& seq, const pad::PadLayout& pad,
                                         const DetectorParams& params, bool full_frame, double latency_s,
                                         const OnDetectedFrame& on_frame) {
  TrackingDetector det(pad, params);
  std::vector<LoggedFrame> out;
  out.reserve(seq.size());
  const FrameTimes& times = seq.times();
  cv::Mat img;
  double t = 0;
  std::string name;
  while (seq.next(img, t, name)) {
    const std::size_t i = out.size();
    LoggedFrame f;
    f.t_rx_s = times.t_rx_s.empty() ? t + latency_s : times.t_rx_s[i];
    DetectStats st;
    if (full_frame) {
      det.detector().detect_full(img, t, f.frame);
      st.regions = 1;
      st.pixels = static_cast<double>(img.total());
    } else {
      st = det.detect(img, t, f.frame);
    }
    if (on_frame) on_frame(name, f, st);
    out.push_back(f);
  }
  return out;
}

std::vector<LoggedFrame> detect_images(const fs::path& images, const fs::path& times, const pad::PadLayout& pad,
                                       const camera::PinholeParams& cam, const DetectorParams& params,
                                       bool full_frame, double latency_s) {
  ImageSequence seq(images, times, cam.width_px, cam.height_px);
  return detect_sequence(seq, pad, params, full_frame, latency_s);
}

std::string detections_csv(const std::vector<LoggedFrame>& frames) {
  std::string s = detections_header() + "\n";
  char buf[320];
  for (const LoggedFrame& lf : frames) {
    const pad::CameraFrame& f = lf.frame;
    if (f.count == 0) {
      std::snprintf(buf, sizeof buf, "%.6f,%.6f,-1,,,,,,,,\n", f.t_s, lf.t_rx_s);
      s += buf;
    }
    for (int i = 0; i < f.count; ++i) {
      const pad::Detection& d = f.detections[static_cast<std::size_t>(i)];
      const auto& c = d.corners_px;
      std::snprintf(buf, sizeof buf, "%.6f,%.6f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", f.t_s, lf.t_rx_s,
                    d.id, c[0].x(), c[0].y(), c[1].x(), c[1].y(), c[2].x(), c[2].y(), c[3].x(), c[3].y());
      s += buf;
    }
  }
  return s;
}

void write_file_atomic(const fs::path& file, const std::string& bytes) {
  const fs::path tmp = file.string() + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError(tmp.string() + ": cannot open for writing");
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!f.flush()) throw InputError(tmp.string() + ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw InputError(file.string() + ": cannot rename " + tmp.string() + " to it: " + ec.message());
}

void write_detections_csv(const fs::path& file, const std::vector<LoggedFrame>& frames) {
  write_file_atomic(file, detections_csv(frames));
}

std::vector<LoggedFrame> parse_detections_csv(const std::string& text, const std::string& src) {
  const auto lines = data_lines(text);
  const std::string header = detections_header();
  if (lines.empty() || trim(lines[0].second) != header)
    throw InputError(src + (lines.empty() ? "" : ":" + std::to_string(lines[0].first)) +
                     ": expected the header \"" + header + "\"");
  const auto name = [](std::size_t j) { return std::string(logfmt::kDetectionsColumns[j]); };
  std::vector<LoggedFrame> out;
  bool open = false;  // the last frame may still receive rows
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const int ln = lines[k].first;
    const auto f = split(lines[k].second);
    if (f.size() != kCols)
      throw InputError(where(src, ln) + ": " + std::to_string(f.size()) + " fields, expected " +
                       std::to_string(kCols) + " (" + header + ")");
    const double t = parse_number(f[0], src, ln, "t_s");
    const double t_rx = parse_number(f[1], src, ln, "t_rx_s");
    const int id = parse_int(f[2], src, ln, "tag_id");
    if (id < -1) throw InputError(where(src, ln) + ": tag_id: " + f[2] + ": allowed -1 (no tag) or >= 0");
    if (!out.empty() && t < out.back().frame.t_s)
      throw InputError(where(src, ln) + ": t_s: " + f[0] + " is before the previous frame's " +
                       check::fmt(out.back().frame.t_s));
    const bool same = !out.empty() && t == out.back().frame.t_s;
    if (same && (!open || id < 0))
      throw InputError(where(src, ln) + ": tag_id: " + f[2] + ": a frame with tag_id -1 has no other rows (t_s " +
                       f[0] + ")");
    if (same && t_rx != out.back().t_rx_s)
      throw InputError(where(src, ln) + ": t_rx_s: " + f[1] + " differs from the frame's " +
                       check::fmt(out.back().t_rx_s) + " (rows of a frame share t_s and t_rx_s)");
    if (!same) {
      out.emplace_back();
      out.back().frame.t_s = t;
      out.back().t_rx_s = t_rx;
    }
    pad::CameraFrame& fr = out.back().frame;
    open = id >= 0;
    if (id < 0) {
      for (std::size_t j = 3; j < kCols; ++j)
        if (!f[j].empty()) throw InputError(where(src, ln) + ": " + name(j) + ": must be empty when tag_id is -1");
      continue;
    }
    pad::Detection d;
    d.id = id;
    for (std::size_t j = 0; j < 4; ++j)
      d.corners_px[j] = Vec2(parse_number(f[3 + 2 * j], src, ln, name(3 + 2 * j)),
                             parse_number(f[4 + 2 * j], src, ln, name(4 + 2 * j)));
    for (int i = 0; i < fr.count; ++i)
      if (fr.detections[static_cast<std::size_t>(i)].id == id)
        throw InputError(where(src, ln) + ": tag_id: " + f[2] + " appears twice in the frame at t_s " + f[0]);
    if (fr.count >= pad::kMaxTags)
      throw InputError(where(src, ln) + ": tag_id: more than " + std::to_string(pad::kMaxTags) +
                       " tags in the frame at t_s " + f[0]);
    fr.add(d);
  }
  return out;
}

std::vector<LoggedFrame> read_detections_csv(const fs::path& file) {
  return parse_detections_csv(read_text(file, "detections file"), file.string());
}

}  // namespace ffibvs::vision
