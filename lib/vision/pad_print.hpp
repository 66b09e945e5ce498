#pragma once
/// \file pad_print.hpp
/// The printable pad: the white board that carries the tags, drawn as a raster image at a DPI or
/// as a vector PDF, and the layout file (TOML, the [pad] section of a config) that goes with it.
/// Nothing here touches a file: the caller writes the bytes.
///
/// Orientation: the board is drawn as seen from above with its top edge toward the bow (+x of
/// the pad frame D) and its right edge toward starboard (+y), so a tag's drawn top-left corner is
/// its (+x,-y) corner, ArUco corner 0 (docs/frames.md).

#include <opencv2/core.hpp>
#include <string>

#include "pad/pad.hpp"

namespace ffibvs::vision {

/// The rectangle of the white board in D [m]: the bounding box of every tag grown by a margin.
struct BoardExtent {
  double x_min_m = 0.0, x_max_m = 0.0;  ///< aft and bow edges [m]
  double y_min_m = 0.0, y_max_m = 0.0;  ///< port and starboard edges [m]
  double width_m() const { return y_max_m - y_min_m; }   ///< port-starboard extent [m]
  double height_m() const { return x_max_m - x_min_m; } ///< aft-bow extent [m]
};

/// Board of a pad: tags' bounding box plus `margin_m` on every side (the margin is the tags'
/// white quiet zone at the board edge; keep it >= one cell of the largest tag).
BoardExtent board_extent(const pad::PadLayout& pad, double margin_m);

/// The pad scaled by `factor` about its centre: every centre and size times factor (a
/// small desk copy of the pad, say). Ids, levels and slots unchanged.
pad::PadLayout scaled_pad(const pad::PadLayout& pad, double factor);

/// How to print a pad.
struct PrintParams {
  double margin_m = 0.10;  ///< White board around the outermost tag edges [m].
  double dpi = 100.0;      ///< Raster resolution [dots per inch] (PNG only; the PDF is vector).
  /// margin_m >= 0; dpi in (0, 2400]. Keys prefix + ".margin_m", ".dpi".
  void validate(std::string_view prefix) const;
};

/// The board as an 8-bit grayscale image (white 255, ink 0), width_m * dpi / 0.0254 pixels wide.
/// Each cell is the pixel rectangle between its rounded edges, so cells differ by at most one
/// pixel. Throws InvalidParameter("print.dpi") when the image would exceed 32767 px a side.
cv::Mat draw_pad(const pad::PadLayout& pad, const PrintParams& p);

/// The board as a one-page vector PDF (PDF 1.4), page size = board size (1 pt = 1/72 in), black
/// cells as filled rectangles, a hairline cut outline and a caption in the bottom margin.
/// Throws InvalidParameter("print.margin_m") when the board exceeds the PDF page limit (200 in).
std::string pad_pdf(const pad::PadLayout& pad, const PrintParams& p);

/// The [pad] section of a config describing `pad` ([pad] dictionary + one [[pad.tags]] per tag),
/// readable by io::read_stack_params.
std::string pad_layout_toml(const pad::PadLayout& pad, const std::string& comment);

}  // namespace ffibvs::vision
