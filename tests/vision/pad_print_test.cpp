// The printable pad: board extent, raster drawing detected back, the vector PDF's structure, the
// layout file read back by the config reader, and the aruco-specific layout checks.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "io/params_io.hpp"
#include "vision/aruco.hpp"
#include "vision/detector.hpp"
#include "vision/pad_print.hpp"

using namespace ffibvs;
using namespace ffibvs::vision;

namespace {
template <class F>
std::string key_of(F&& f) {
  try {
    f();
  } catch (const InvalidParameter& e) {
    return e.key();
  }
  return "(no throw)";
}
}  // namespace

TEST(BoardExtent, IsTheTagsBoundingBoxPlusTheMargin) {
  const BoardExtent b = board_extent(pad::PadLayout::paper_default(), 0.1);
  // Level-1 tags at +-1.1 m, 0.5 m wide: outer edges at +-1.35 m, plus 0.1 m.
  EXPECT_NEAR(b.x_min_m, -1.45, 1e-12);
  EXPECT_NEAR(b.x_max_m, 1.45, 1e-12);
  EXPECT_NEAR(b.y_min_m, -1.45, 1e-12);
  EXPECT_NEAR(b.y_max_m, 1.45, 1e-12);
  EXPECT_NEAR(b.width_m(), 2.9, 1e-12);
}

TEST(ScaledPad, ScalesCentresAndSizesOnly) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  const pad::PadLayout q = scaled_pad(p, 0.25);
  ASSERT_EQ(q.tags.size(), p.tags.size());
  for (std::size_t i = 0; i < p.tags.size(); ++i) {
    EXPECT_EQ(q.tags[i].id, p.tags[i].id);
    EXPECT_EQ(q.tags[i].slot, p.tags[i].slot);
    EXPECT_DOUBLE_EQ(q.tags[i].size_m, 0.25 * p.tags[i].size_m);
    EXPECT_DOUBLE_EQ(q.tags[i].centre_D_m.x(), 0.25 * p.tags[i].centre_D_m.x());
  }
  EXPECT_NO_THROW(q.validate("pad"));
}

TEST(DrawPad, IsDetectedBackWithTheRightIdsCornersAndScale) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  PrintParams pp;
  pp.dpi = 25.0;
  const cv::Mat img = draw_pad(p, pp);
  const double ppm = pp.dpi / 0.0254;  // pixels per metre
  ASSERT_EQ(img.cols, static_cast<int>(std::round(2.9 * ppm)));
  ASSERT_EQ(img.rows, img.cols);
  PadDetector det(p);
  pad::CameraFrame f;
  det.detect_full(img, 0.0, f);
  ASSERT_EQ(f.count, 9);
  const BoardExtent b = board_extent(p, pp.margin_m);
  for (int i = 0; i < f.count; ++i) {
    const pad::Detection& d = f.detections[static_cast<std::size_t>(i)];
    const int k = p.find(d.id);
    ASSERT_GE(k, 0);
    const pad::Tag& t = p.tags[static_cast<std::size_t>(k)];
    // Corner j of the tag in D -> image: u = (y - y_min) ppm, v = (x_max - x) ppm (top = bow).
    const double h = 0.5 * t.size_m;
    const std::array<Vec2, 4> c_D{Vec2(h, -h), Vec2(h, h), Vec2(-h, h), Vec2(-h, -h)};
    for (std::size_t j = 0; j < 4; ++j) {
      const Vec2 p_D = t.centre_D_m + c_D[j];
      const Vec2 expect((p_D.y() - b.y_min_m) * ppm, (b.x_max_m - p_D.x()) * ppm);
      EXPECT_NEAR(d.corners_px[j].x(), expect.x(), 1.0) << "id " << d.id << " corner " << j;
      EXPECT_NEAR(d.corners_px[j].y(), expect.y(), 1.0) << "id " << d.id << " corner " << j;
    }
    const double side = 0.5 * ((d.corners_px[1] - d.corners_px[0]).norm() + (d.corners_px[2] - d.corners_px[1]).norm());
    EXPECT_NEAR(side, t.size_m * ppm, 1.0) << "id " << d.id;
  }
}

TEST(DrawPad, RejectsAnImageTooLargeToWrite) {
  PrintParams pp;
  pp.dpi = 400.0;  // 2.9 m at 400 dpi = 45669 px
  EXPECT_EQ(key_of([&] { draw_pad(pad::PadLayout::paper_default(), pp); }), "print.dpi");
}

TEST(PadPdf, IsAWellFormedOnePagePdfOfTheBoardSize) {
  const pad::PadLayout p = pad::PadLayout::paper_default();
  const PrintParams pp;
  const std::string pdf = pad_pdf(p, pp);
  ASSERT_EQ(pdf.rfind("%PDF-1.4\n", 0), 0u);
  // startxref -> "xref", and each xref entry -> "<n> 0 obj".
  const std::size_t sx = pdf.rfind("startxref\n");
  ASSERT_NE(sx, std::string::npos);
  const std::size_t xref = std::stoul(pdf.substr(sx + 10));
  ASSERT_EQ(pdf.compare(xref, 5, "xref\n"), 0);
  std::size_t pos = pdf.find('\n', pdf.find('\n', xref) + 1) + 1;  // skip "xref", "0 6", free entry
  pos = pdf.find('\n', pos) + 1;
  for (int obj = 1; obj <= 5; ++obj) {
    const std::size_t off = std::stoul(pdf.substr(pos, 10));
    EXPECT_EQ(pdf.compare(off, std::to_string(obj).size() + 6, std::to_string(obj) + " 0 obj"), 0) << obj;
    ASSERT_EQ(pdf.compare(pos + 10, 9, " 00000 n "), 0);
    pos += 20;
  }
  // Page size = board size in points.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(pdf, m, std::regex("/MediaBox \\[0 0 ([0-9.]+) ([0-9.]+)\\]")));
  EXPECT_NEAR(std::stod(m[1]), 2.9 / 0.0254 * 72.0, 1e-3);
  EXPECT_NEAR(std::stod(m[2]), 2.9 / 0.0254 * 72.0, 1e-3);
  // The content stream's declared length is its length.
  ASSERT_TRUE(std::regex_search(pdf, m, std::regex("/Length ([0-9]+) >>\nstream\n")));
  const std::size_t len = std::stoul(m[1]);
  const std::size_t start = static_cast<std::size_t>(m.position(0) + m.length(0));
  EXPECT_EQ(pdf.compare(start + len, 9, "endstream"), 0);
  // Ink area: the filled rectangles cover exactly the black cells of all markers.
  const std::string content = pdf.substr(start, len);
  double ink_pt2 = 0;
  const std::regex re("([0-9.-]+) ([0-9.-]+) ([0-9.]+) ([0-9.]+) re\n");
  // (the cut outline is "... re S", stroked, and does not match)
  for (auto it = std::sregex_iterator(content.begin(), content.end(), re); it != std::sregex_iterator(); ++it) {
    ink_pt2 += std::stod((*it)[3]) * std::stod((*it)[4]);
  }
  const auto dict = dictionary_from_name(p.dictionary);
  double ink_m2 = 0;
  for (const pad::Tag& t : p.tags) {
    cv::Mat bits;
    dict->drawMarker(t.id, 6, bits, 1);
    ink_m2 += (bits.total() - static_cast<std::size_t>(cv::countNonZero(bits))) * std::pow(t.size_m / 6, 2);
  }
  EXPECT_NEAR(ink_pt2, ink_m2 * std::pow(72.0 / 0.0254, 2), 1e-6 * ink_pt2);
}

TEST(PadLayoutToml, IsReadBackByTheConfigReader) {
  pad::PadLayout p = scaled_pad(pad::PadLayout::paper_default(), 0.3);
  p.dictionary = "DICT_5X5_100";
  p.tags[8].id = 42;
  const std::string text = pad_layout_toml(p, "test layout\nsecond line");
  const io::Config c = io::Config::parse(text, "layout.toml");
  const stack::StackParams s = io::read_stack_params(c);
  EXPECT_NO_THROW(c.reject_unknown());
  EXPECT_EQ(s.pad.dictionary, "DICT_5X5_100");
  ASSERT_EQ(s.pad.tags.size(), p.tags.size());
  for (std::size_t i = 0; i < p.tags.size(); ++i) {
    EXPECT_EQ(s.pad.tags[i].id, p.tags[i].id);
    EXPECT_EQ(s.pad.tags[i].level, p.tags[i].level);
    EXPECT_EQ(s.pad.tags[i].slot, p.tags[i].slot);
    EXPECT_NEAR(s.pad.tags[i].centre_D_m.x(), p.tags[i].centre_D_m.x(), 1e-9);
    EXPECT_NEAR(s.pad.tags[i].centre_D_m.y(), p.tags[i].centre_D_m.y(), 1e-9);
    EXPECT_NEAR(s.pad.tags[i].size_m, p.tags[i].size_m, 1e-9);
  }
}

TEST(PrintParams, ValidateNamesTheKey) {
  PrintParams p;
  p.margin_m = -0.1;
  EXPECT_EQ(key_of([&] { p.validate("vision.print"); }), "vision.print.margin_m");
  p = PrintParams{};
  p.dpi = 0.0;
  EXPECT_EQ(key_of([&] { p.validate("vision.print"); }), "vision.print.dpi");
}

TEST(ValidatePadForAruco, NamesTheDictionaryOrTheTag) {
  pad::PadLayout p = pad::PadLayout::paper_default();
  EXPECT_NO_THROW(validate_pad_for_aruco(p));
  p.dictionary = "DICT_4X4_51";
  EXPECT_EQ(key_of([&] { validate_pad_for_aruco(p); }), "pad.dictionary");
  p = pad::PadLayout::paper_default();
  p.tags[5].id = 50;  // DICT_4X4_50 has ids 0..49
  EXPECT_EQ(key_of([&] { validate_pad_for_aruco(p); }), "pad.tags[5].id");
  p.dictionary = "DICT_4X4_100";
  EXPECT_NO_THROW(validate_pad_for_aruco(p));
  p = pad::PadLayout::paper_default();
  p.tags[3].id = p.tags[1].id;  // duplicate
  EXPECT_EQ(key_of([&] { validate_pad_for_aruco(p); }), "pad.tags[3].id");
  p = pad::PadLayout::paper_default();
  p.tags[8].size_m = 0.6;  // overlaps the level-2 tags
  EXPECT_EQ(key_of([&] { validate_pad_for_aruco(p); }), "pad.tags[8].centre_D_m");
}

TEST(DictionaryFromName, KnowsEveryPredefinedDictionary) {
  EXPECT_EQ(dictionary_from_name("DICT_4X4_50")->markerSize, 4);
  EXPECT_EQ(dictionary_from_name("DICT_6X6_250")->bytesList.rows, 250);
  EXPECT_EQ(dictionary_from_name("DICT_APRILTAG_36h11")->markerSize, 6);
  EXPECT_EQ(marker_cells(*dictionary_from_name("DICT_5X5_50")), 7);
  EXPECT_EQ(key_of([] { dictionary_from_name("DICT_4x4_50", "x.dictionary"); }), "x.dictionary");
}
