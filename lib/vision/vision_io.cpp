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
      det.detector().detect_full(img, t, f.m);
      st.regions = 1;
      st.pixels = static_cast<double>(img.total());
    } else {
      st = det.detect(img, t, f.m);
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

}  // namespace ffibvs::vision
