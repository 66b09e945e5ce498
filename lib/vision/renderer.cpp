#include "vision/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "vision/aruco.hpp"
#include "vision/pad_print.hpp"

namespace ffibvs::vision {

namespace {
constexpr int kTagMips = 8;  // 1 .. 128 pixels per cell

cv::Matx33d to_matx(const Mat3& M) {
  cv::Matx33d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = M(r, c);
  return m;
}

/// Maps texel indices (j = column, i = row) of a texture whose top-left texel edge is at D point
/// (x0, y0), texel side s [m], rows toward -x (stern), columns toward +y (starboard), to D (x, y, 1).
cv::Matx33d texture_to_D(double x0, double y0, double s) {
  return cv::Matx33d(0.0, -s, x0 - 0.5 * s, s, 0.0, y0 + 0.5 * s, 0.0, 0.0, 1.0);
}

/// Clips the convex polygon `poly` to the half plane a x + b y + c <= 0.
std::vector<cv::Point2d> clip_half_plane(const std::vector<cv::Point2d>& poly, double a, double b,
                                         double c) {
  std::vector<cv::Point2d> out;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Point2d& p = poly[i];
    const cv::Point2d& q = poly[(i + 1) % n];
    const double fp = a * p.x + b * p.y + c, fq = a * q.x + b * q.y + c;
    if (fp <= 0) out.push_back(p);
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) out.push_back(p + (q - p) * (fp / (fp - fq)));
  }
  return out;
}
}  // namespace

void RenderParams::validate(std::string_view prefix) const {
  check::open(prefix, "exposure", exposure, 0.0, 100.0);
  check::closed(prefix, "white_level", white_level, 1.0, 255.0);
  check::closed(prefix, "ink_reflectance", ink_reflectance, 0.0, 1.0);
  check::closed(prefix, "deck_reflectance", deck_reflectance, 0.0, 1.0);
  check::closed(prefix, "deck_contrast", deck_contrast, 0.0, 1.0);
  check::closed(prefix, "sea_reflectance", sea_reflectance, 0.0, 1.0);
  check::closed(prefix, "sky_reflectance", sky_reflectance, 0.0, 1.0);
  check::open(prefix, "deck_half_size_m", deck_half_size_m, 0.0, 500.0);
  check::open(prefix, "deck_texel_m", deck_texel_m, 1e-4, 1.0);
  if (deck_half_size_m / deck_texel_m > 8192.0)
    throw InvalidParameter(check::join_key(prefix, "deck_texel_m"), check::fmt(deck_texel_m),
                           "a texel giving at most 16384 texels across the deck (>= " +
                               check::fmt(deck_half_size_m / 8192.0) + " m)");
  check::non_negative(prefix, "board_margin_m", board_margin_m);
  check::closed(prefix, "blur_sigma_px", blur_sigma_px, 0.0, 20.0);
  check::closed(prefix, "noise_sigma", noise_sigma, 0.0, 100.0);
  check::closed(prefix, "supersample", supersample, 1, 4);
}

PadRenderer::PadRenderer(const pad::PadLayout& pad, const camera::PinholeParams& cam,
                         const RenderParams& p, std::string_view prefix)
    : pad_(pad), cam_(cam), p_(p) {
  validate_pad_for_aruco(pad_, "pad");
  p_.validate(prefix);
  const BoardExtent b = board_extent(pad_, p_.board_margin_m);
  const double reach = std::max({-b.x_min_m, b.x_max_m, -b.y_min_m, b.y_max_m});
  if (!(p_.deck_half_size_m > reach))
    throw InvalidParameter(check::join_key(prefix, "deck_half_size_m"), check::fmt(p_.deck_half_size_m),
                           "more than the pad board's half extent " + check::fmt(reach) + " m");
  // The ideal canvas: where every distorted pixel comes from.
  ideal_w_ = cam_.width();
  ideal_h_ = cam_.height();
  if (!cam_.params().distortion.is_zero()) {
    cv::Mat mx(cam_.height(), cam_.width(), CV_32FC1), my(cam_.height(), cam_.width(), CV_32FC1);
    double u0 = 0, u1 = cam_.width(), v0 = 0, v1 = cam_.height();
    for (int y = 0; y < cam_.height(); ++y)
      for (int x = 0; x < cam_.width(); ++x) {
        const Vec2 xn = cam_.normalized_from_pixel(Vec2(x + 0.5, y + 0.5));
        const Vec2 e = cam_.ideal_pixel_from_normalized(xn);  // edge convention
        mx.at<float>(y, x) = static_cast<float>(e.x());
        my.at<float>(y, x) = static_cast<float>(e.y());
        u0 = std::min(u0, e.x()); u1 = std::max(u1, e.x());
        v0 = std::min(v0, e.y()); v1 = std::max(v1, e.y());
      }
    // Keep the canvas within 3x the image a side (a wilder lens gets sea at its rim).
    u0 = std::max(u0, -1.0 * cam_.width()); u1 = std::min(u1, 2.0 * cam_.width());
    v0 = std::max(v0, -1.0 * cam_.height()); v1 = std::min(v1, 2.0 * cam_.height());
    ideal_off_x_ = std::ceil(-u0) + 2;
    ideal_off_y_ = std::ceil(-v0) + 2;
    ideal_w_ = static_cast<int>(std::ceil(u1 + ideal_off_x_)) + 2;
    ideal_h_ = static_cast<int>(std::ceil(v1 + ideal_off_y_)) + 2;
    // Edge coordinates -> canvas OpenCV indices.
    mx += cv::Scalar(ideal_off_x_ - 0.5);
    my += cv::Scalar(ideal_off_y_ - 0.5);
    cv::convertMaps(mx, my, map1_, map2_, CV_16SC2);
  }
  build_deck();
  build_tags();
}

void PadRenderer::build_deck() {
  // Side a multiple of 64 texels, so every mip level halves exactly.
  const int n = 64 * static_cast<int>(std::ceil(2.0 * p_.deck_half_size_m / p_.deck_texel_m / 64.0));
  p_.deck_half_size_m = 0.5 * n * p_.deck_texel_m;
  cv::RNG rng(p_.texture_seed);
  cv::Mat acc(n, n, CV_32FC1, cv::Scalar(0)), up;
  for (int scale = 2; scale <= n / 4; scale *= 4) {  // octaves of smooth noise
    cv::Mat small(n / scale + 3, n / scale + 3, CV_32FC1);
    rng.fill(small, cv::RNG::NORMAL, 0.0, 1.0);
    cv::resize(small, up, cv::Size(n + 3 * scale, n + 3 * scale), 0, 0, cv::INTER_CUBIC);
    acc += up(cv::Rect(scale, scale, n, n)) * std::pow(static_cast<double>(scale), 0.25);
  }
  cv::Scalar mean, sd;
  cv::meanStdDev(acc, mean, sd);
  cv::Mat deck;
  acc.convertTo(deck, CV_32FC1, p_.deck_contrast / std::max(sd[0], 1e-9),
                p_.deck_reflectance - p_.deck_contrast * mean[0] / std::max(sd[0], 1e-9));
  // D (x, y) -> texel (column, row) on level 0.
  const double t = p_.deck_texel_m, H = p_.deck_half_size_m;
  auto texel = [&](double x, double y) { return cv::Point2d((y + H) / t - 0.5, (H - x) / t - 0.5); };
  const BoardExtent b = board_extent(pad_, p_.board_margin_m);
  // Deck markings: a painted ring around the pad and two lines along the ship.
  const double ring = 1.4 * std::max(b.width_m(), b.height_m()) / 2.0 + 0.3;
  const int sh = 4;  // fractional bits for the anti-aliased drawing
  auto fix = [&](cv::Point2d p) { return cv::Point(cv::saturate_cast<int>(p.x * (1 << sh)), cv::saturate_cast<int>(p.y * (1 << sh))); };
  if (ring < H)
    cv::circle(deck, fix(texel(0, 0)), cv::saturate_cast<int>(ring / t * (1 << sh)), cv::Scalar(0.8),
               std::max(1, static_cast<int>(0.12 / t)), cv::LINE_AA, sh);
  for (double y : {-1.6 * ring, 1.6 * ring})
    if (std::abs(y) < H)
      cv::line(deck, fix(texel(H, y)), fix(texel(-H, y)), cv::Scalar(0.75),
               std::max(1, static_cast<int>(0.15 / t)), cv::LINE_AA, sh);
  // Tie-down points: dark dots on a 1.5 m grid.
  for (double x = -H; x <= H; x += 1.5)
    for (double y = -H; y <= H; y += 1.5)
      cv::circle(deck, fix(texel(x, y)), static_cast<int>(0.05 / t * (1 << sh)), cv::Scalar(0.08), cv::FILLED,
                 cv::LINE_AA, sh);
  // The white board: every texel whose centre lies on it.
  const cv::Point2d a = texel(b.x_max_m, b.y_min_m), c = texel(b.x_min_m, b.y_max_m);
  const cv::Rect board(cv::Point(static_cast<int>(std::ceil(a.x)), static_cast<int>(std::ceil(a.y))),
                       cv::Point(static_cast<int>(std::floor(c.x)) + 1, static_cast<int>(std::floor(c.y)) + 1));
  deck(board & cv::Rect(0, 0, n, n)).setTo(cv::Scalar(1.0));
  cv::Mat deck8;
  deck.convertTo(deck8, CV_8UC1, 255.0);
  deck_mips_.clear();
  deck_mips_.push_back(deck8);
  while (deck_mips_.back().cols >= 32) {
    cv::Mat half;
    cv::resize(deck_mips_.back(), half, cv::Size(deck_mips_.back().cols / 2, deck_mips_.back().rows / 2), 0, 0,
               cv::INTER_AREA);
    deck_mips_.push_back(half);
  }
}

void PadRenderer::build_tags() {
  const auto dict = dictionary_from_name(pad_.dictionary);
  const int cells = marker_cells(*dict);
  tags_.clear();
  for (const pad::Tag& tag : pad_.tags) {
    TagTexture t;
    const double cell_m = tag.size_m / cells;
    t.cells = cells + 2;  // one quiet-zone cell on each side
    t.side_m = tag.size_m + 2.0 * cell_m;
    t.x0_m = tag.centre_D_m.x() + 0.5 * t.side_m;
    t.y0_m = tag.centre_D_m.y() - 0.5 * t.side_m;
    for (int k = 0; k < kTagMips; ++k) {
      const int c = 1 << k;
      cv::Mat m, padded;
      dict->drawMarker(tag.id, cells * c, m, 1);
      cv::copyMakeBorder(m, padded, c, c, c, c, cv::BORDER_CONSTANT, cv::Scalar(255));
      t.mips.push_back(255 - padded);
    }
    tags_.push_back(std::move(t));
  }
}

void PadRenderer::draw_tag(const TagTexture& t, const cv::Matx33d& H_idx_D, const ViewPose& view) {
  // The texture's outline (quiet zone included) must be entirely in front of the camera: then its
  // image is the convex quadrilateral of its projected corners.
  const std::array<Vec2, 4> q{Vec2(t.x0_m, t.y0_m), Vec2(t.x0_m, t.y0_m + t.side_m),
                              Vec2(t.x0_m - t.side_m, t.y0_m + t.side_m), Vec2(t.x0_m - t.side_m, t.y0_m)};
  std::array<cv::Point2d, 4> px;
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  for (std::size_t k = 0; k < 4; ++k) {
    if (!(view.p_C(q[k]).z() > 1e-6)) return;
    const cv::Vec3d h = H_idx_D * cv::Vec3d(q[k].x(), q[k].y(), 1.0);
    px[k] = cv::Point2d(h[0] / h[2], h[1] / h[2]);
    x_lo = std::min(x_lo, px[k].x); x_hi = std::max(x_hi, px[k].x);
    y_lo = std::min(y_lo, px[k].y); y_hi = std::max(y_hi, px[k].y);
  }
  const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(std::floor(std::max(x_lo, -1.0))) - 1,
                                          static_cast<int>(std::floor(std::max(y_lo, -1.0))) - 1),
                                cv::Point(static_cast<int>(std::ceil(std::min(x_hi, 1e6))) + 2,
                                          static_cast<int>(std::ceil(std::min(y_hi, 1e6))) + 2)) &
                       cv::Rect(0, 0, ideal_w_, ideal_h_);
  if (roi.area() <= 0) return;
  // Mip level: at least `supersample` texels per pixel along the longest side.
  double longest = 0;
  for (std::size_t k = 0; k < 4; ++k) longest = std::max(longest, cv::norm(px[(k + 1) % 4] - px[k]));
  const int S = p_.supersample;
  const double px_per_cell = longest / t.cells;
  int k = 0;
  while (k + 1 < kTagMips && (1 << k) < S * px_per_cell) ++k;
  const double texel_m = t.side_m / t.mips[static_cast<std::size_t>(k)].cols;
  const cv::Matx33d A = texture_to_D(t.x0_m, t.y0_m, texel_m);
  const cv::Matx33d B(S, 0, S * (0.5 - roi.x) - 0.5, 0, S, S * (0.5 - roi.y) - 0.5, 0, 0, 1);
  const cv::Matx33d M = B * H_idx_D * A;
  if (S == 1) {
    cv::warpPerspective(t.mips[static_cast<std::size_t>(k)], tag_1x_, M, roi.size(), cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(0));
  } else {
    cv::warpPerspective(t.mips[static_cast<std::size_t>(k)], tag_ss_, M, cv::Size(S * roi.width, S * roi.height),
                        cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::resize(tag_ss_, tag_1x_, roi.size(), 0, 0, cv::INTER_AREA);
  }
  // radiance *= 1 - (1 - ink) * darkness / 255
  cv::Mat factor;
  tag_1x_.convertTo(factor, CV_32FC1, -(1.0 - p_.ink_reflectance) / 255.0, 1.0);
  cv::Mat r = radiance_(roi);
  cv::multiply(r, factor, r);
}

void PadRenderer::render(const ViewPose& view, std::mt19937_64& rng, cv::Mat& out) {
  const double h = view.height_above_deck_m();
  const bool distorted = !map1_.empty();
  if (!(h > 1e-6)) {
    radiance_.create(ideal_h_, ideal_w_, CV_32FC1);
    radiance_.setTo(cv::Scalar(p_.sea_reflectance));
  } else {
    const Mat3 R_C_D = view.R_C_D();
    const Vec3 t_C = view.p_C_pad_m();
    const cv::Matx33d K(cam_.fx(), 0, cam_.cx() + ideal_off_x_ - 0.5, 0, cam_.fy(), cam_.cy() + ideal_off_y_ - 0.5,
                        0, 0, 1);
    Mat3 Rt;
    Rt << R_C_D.col(0), R_C_D.col(1), t_C;
    const cv::Matx33d H_idx_D = K * to_matx(Rt);
    // Deck: the mip whose texel is just below the finest ground sample distance.
    const double gsd = h / std::max(cam_.fx(), cam_.fy());
    int l = 0;
    while (l + 1 < static_cast<int>(deck_mips_.size()) && p_.deck_texel_m * (1 << (l + 1)) <= gsd) ++l;
    const double t = p_.deck_texel_m * (1 << l), H = p_.deck_half_size_m;
    cv::warpPerspective(deck_mips_[static_cast<std::size_t>(l)], base8_, H_idx_D * texture_to_D(H, -H, t),
                        cv::Size(ideal_w_, ideal_h_), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                        cv::Scalar(255.0 * p_.sea_reflectance));
    base8_.convertTo(radiance_, CV_32FC1, 1.0 / 255.0);
    // Sky: pixels whose ray does not go down into the deck, r_D.z = n . K^-1 (x, y, 1) <= 0.
    const Vec3 n = R_C_D.col(2);  // z_D in C: r_D.z = z_D . r_C
    const cv::Matx33d Ki = K.inv();
    const double a = n.x() * Ki(0, 0) + n.y() * Ki(1, 0) + n.z() * Ki(2, 0);
    const double b = n.x() * Ki(0, 1) + n.y() * Ki(1, 1) + n.z() * Ki(2, 1);
    const double c = n.x() * Ki(0, 2) + n.y() * Ki(1, 2) + n.z() * Ki(2, 2);
    const double W = ideal_w_, Hh = ideal_h_;
    const auto sky = clip_half_plane({{-1, -1}, {W, -1}, {W, Hh}, {-1, Hh}}, a, b, c);
    if (sky.size() >= 3) {
      std::vector<cv::Point> poly;
      for (const auto& p : sky) poly.emplace_back(cvRound(p.x), cvRound(p.y));
      cv::fillConvexPoly(radiance_, poly, cv::Scalar(p_.sky_reflectance));
    }
    for (const TagTexture& tex : tags_) draw_tag(tex, H_idx_D, view);
  }
  cv::Mat* img = &radiance_;
  if (distorted) {
    cv::remap(radiance_, distorted_, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar(p_.sea_reflectance));
    img = &distorted_;
  }
  *img *= p_.exposure * p_.white_level;
  if (p_.blur_sigma_px > 0.0) cv::GaussianBlur(*img, *img, cv::Size(0, 0), p_.blur_sigma_px);
  if (p_.noise_sigma > 0.0) {
    cv::RNG cvrng(rng());
    noise_.create(img->size(), CV_32FC1);
    cvrng.fill(noise_, cv::RNG::NORMAL, 0.0, p_.noise_sigma);
    *img += noise_;
  }
  img->convertTo(out, CV_8UC1);
}

cv::Mat PadRenderer::render(const ViewPose& view, std::mt19937_64& rng) {
  cv::Mat out;
  render(view, rng, out);
  return out;
}

}  // namespace ffibvs::vision
