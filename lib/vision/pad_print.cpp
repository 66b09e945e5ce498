#include "vision/pad_print.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "vision/aruco.hpp"

namespace ffibvs::vision {

namespace {
constexpr double kMetresPerInch = 0.0254;

/// One marker's cells: 0 = ink, 255 = paper, cells x cells, row 0 = bow side.
cv::Mat marker_bits(const cv::aruco::Dictionary& dict, int id) {
  cv::Mat bits;
  dict.drawMarker(id, marker_cells(dict), bits, 1);
  return bits;
}

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4f", v);
  std::string s(b);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string toml_num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  std::string s(b);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}
}  // namespace

void PrintParams::validate(std::string_view prefix) const {
  check::non_negative(prefix, "margin_m", margin_m);
  check::open(prefix, "dpi", dpi, 0.0, 2400.0 + 1e-9);
}

BoardExtent board_extent(const pad::PadLayout& pad, double margin_m) {
  BoardExtent b;
  b.x_min_m = b.y_min_m = std::numeric_limits<double>::infinity();
  b.x_max_m = b.y_max_m = -std::numeric_limits<double>::infinity();
  for (const pad::Tag& t : pad.tags) {
    const double h = 0.5 * t.size_m + margin_m;
    b.x_min_m = std::min(b.x_min_m, t.centre_D_m.x() - h);
    b.x_max_m = std::max(b.x_max_m, t.centre_D_m.x() + h);
    b.y_min_m = std::min(b.y_min_m, t.centre_D_m.y() - h);
    b.y_max_m = std::max(b.y_max_m, t.centre_D_m.y() + h);
  }
  if (pad.tags.empty()) b = BoardExtent{};
  return b;
}

pad::PadLayout scaled_pad(const pad::PadLayout& pad, double factor) {
  pad::PadLayout p = pad;
  for (pad::Tag& t : p.tags) {
    t.centre_D_m *= factor;
    t.size_m *= factor;
  }
  return p;
}

cv::Mat draw_pad(const pad::PadLayout& pad, const PrintParams& p) {
  p.validate("print");
  const auto dict = dictionary_from_name(pad.dictionary);
  const BoardExtent b = board_extent(pad, p.margin_m);
  const double px_per_m = p.dpi / kMetresPerInch;
  const double w = std::round(b.width_m() * px_per_m), h = std::round(b.height_m() * px_per_m);
  if (!(w <= 32767 && h <= 32767))
    throw InvalidParameter("print.dpi", check::fmt(p.dpi),
                           "a value giving at most 32767 px a side (board " +
                               check::fmt(b.width_m()) + " x " + check::fmt(b.height_m()) + " m)");
  cv::Mat img(static_cast<int>(h), static_cast<int>(w), CV_8UC1, cv::Scalar(255));
  for (const pad::Tag& t : pad.tags) {
    const cv::Mat bits = marker_bits(*dict, t.id);
    const int n = bits.rows;
    const double cell = t.size_m / n;
    // Column edge j (port to starboard) and row edge i (bow to stern) in pixels.
    auto col = [&](int j) {
      return static_cast<int>(std::lround((t.centre_D_m.y() - 0.5 * t.size_m + j * cell - b.y_min_m) * px_per_m));
    };
    auto row = [&](int i) {
      return static_cast<int>(std::lround((b.x_max_m - (t.centre_D_m.x() + 0.5 * t.size_m - i * cell)) * px_per_m));
    };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (bits.at<std::uint8_t>(i, j) == 0) {
          const cv::Rect r(cv::Point(col(j), row(i)), cv::Point(col(j + 1), row(i + 1)));
          img(r & cv::Rect(0, 0, img.cols, img.rows)).setTo(0);
        }
  }
  return img;
}

std::string pad_pdf(const pad::PadLayout& pad, const PrintParams& p) {
  p.validate("print");
  const auto dict = dictionary_from_name(pad.dictionary);
  const BoardExtent b = board_extent(pad, p.margin_m);
  const double pt_per_m = 72.0 / kMetresPerInch;
  const double W = b.width_m() * pt_per_m, H = b.height_m() * pt_per_m;
  if (!(W <= 14400.0 && H <= 14400.0))
    throw InvalidParameter("print.margin_m", check::fmt(p.margin_m),
                           "a board within the PDF page limit of 200 in (board " +
                               check::fmt(b.width_m()) + " x " + check::fmt(b.height_m()) + " m)");
  // Content: PDF user space has its origin at the bottom-left, y up. x_pdf = (y_D - y_min),
  // y_pdf = (x_D - x_min), both in points.
  std::string c;
  c += "0.5 G 0.25 w 0 0 " + num(W) + " " + num(H) + " re S\n";  // cut outline
  c += "0 g\n";
  for (const pad::Tag& t : pad.tags) {
    const cv::Mat bits = marker_bits(*dict, t.id);
    const int n = bits.rows;
    const double cell = t.size_m / n * pt_per_m;
    const double left = (t.centre_D_m.y() - 0.5 * t.size_m - b.y_min_m) * pt_per_m;
    const double top = (t.centre_D_m.x() + 0.5 * t.size_m - b.x_min_m) * pt_per_m;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n;) {  // runs of black cells along a row
        if (bits.at<std::uint8_t>(i, j) != 0) {
          ++j;
          continue;
        }
        int k = j;
        while (k < n && bits.at<std::uint8_t>(i, k) == 0) ++k;
        c += num(left + j * cell) + " " + num(top - (i + 1) * cell) + " " + num((k - j) * cell) +
             " " + num(cell) + " re\n";
        j = k;
      }
    c += "f\n";
  }
  const double font = std::clamp(0.25 * p.margin_m * pt_per_m, 4.0, 24.0);
  if (p.margin_m > 0.0) {
    const std::string caption = "ffibvs landing pad, " + pad.dictionary + ", board " +
                                num(b.width_m()) + " x " + num(b.height_m()) +
                                " m, print at 100 %; top edge = bow";
    c += "0.4 g BT /F1 " + num(font) + " Tf " + num(0.5 * font) + " " + num(0.35 * font) +
         " Td (" + caption + ") Tj ET\n";
  }
  std::vector<std::string> objs;
  objs.push_back("<< /Type /Catalog /Pages 2 0 R >>");
  objs.push_back("<< /Type /Pages /Kids [3 0 R] /Count 1 >>");
  objs.push_back("<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " + num(W) + " " + num(H) +
                 "] /Resources << /Font << /F1 5 0 R >> >> /Contents 4 0 R >>");
  objs.push_back("<< /Length " + std::to_string(c.size()) + " >>\nstream\n" + c + "endstream");
  objs.push_back("<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>");
  std::string pdf = "%PDF-1.4\n%\xE2\xE3\xCF\xD3\n";
  std::vector<std::size_t> offsets;
  for (std::size_t i = 0; i < objs.size(); ++i) {
    offsets.push_back(pdf.size());
    pdf += std::to_string(i + 1) + " 0 obj\n" + objs[i] + "\nendobj\n";
  }
  const std::size_t xref = pdf.size();
  pdf += "xref\n0 " + std::to_string(objs.size() + 1) + "\n0000000000 65535 f \n";
  for (std::size_t o : offsets) {
    char line[32];
    std::snprintf(line, sizeof line, "%010zu 00000 n \n", o);
    pdf += line;
  }
  pdf += "trailer\n<< /Size " + std::to_string(objs.size() + 1) + " /Root 1 0 R >>\nstartxref\n" +
         std::to_string(xref) + "\n%%EOF\n";
  return pdf;
}

std::string pad_layout_toml(const pad::PadLayout& pad, const std::string& comment) {
  std::string s;
  if (!comment.empty()) {
    std::size_t a = 0;
    while (a <= comment.size()) {
      const std::size_t e = std::min(comment.find('\n', a), comment.size());
      s += "# " + comment.substr(a, e - a) + "\n";
      a = e + 1;
    }
  }
  s += "[pad]\ndictionary = \"" + pad.dictionary + "\"\n";
  for (const pad::Tag& t : pad.tags) {
    s += "\n[[pad.tags]]\nid = " + std::to_string(t.id) + "\nlevel = " + std::to_string(t.level) +
         "\nslot = " + std::to_string(t.slot) + "\ncentre_D_m = [" + toml_num(t.centre_D_m.x()) +
         ", " + toml_num(t.centre_D_m.y()) + "]\nsize_m = " + toml_num(t.size_m) + "\n";
  }
  return s;
}

}  // namespace ffibvs::vision
