#include "vision/bands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vision/scene.hpp"

namespace ffibvs::vision {

void BandParams::validate(std::string_view prefix) const {
  check::positive(prefix, "min_tag_px", min_tag_px);
  check::non_negative(prefix, "border_px", border_px);
  check::non_negative(prefix, "quiet_cells", quiet_cells);
  check::closed(prefix, "cells", cells, 3, 20);
}

double height_for_tag_px(const camera::PinholeParams& cam, double size_m, double side_px) {
  return std::min(cam.fx_px, cam.fy_px) * size_m / side_px;
}

namespace {

/// Camera h above the pad centre looking straight down, the pad turned by yaw in the image.
ViewPose nadir(double h, double yaw) {
  ViewPose v;
  v.R_W_D = rot_z(yaw);
  v.p_W_cam_m = Vec3(0, 0, -h);
  v.R_W_C = R_body_cam_down();
  return v;
}

bool level_in_view(const camera::PinholeCamera& cam, const pad::PadLayout& pad, int level,
                   const BandParams& p, double h, double yaw) {
  const ViewPose v = nadir(h, yaw);
  const double b = p.border_px;
  for (const pad::Tag& t : pad.tags) {
    if (t.level != level) continue;
    for (const Vec2& c : pad::tag_corners_D_m(t, p.quiet_cells * t.size_m / p.cells)) {
      Vec2 px;
      if (!cam.project(v.p_C(c), px)) return false;
      if (px.x() < b || px.y() < b || px.x() > cam.width() - b || px.y() > cam.height() - b)
        return false;
    }
  }
  return true;
}

bool level_large_enough(const camera::PinholeCamera& cam, const pad::PadLayout& pad, int level,
                        const BandParams& p, double h) {
  const ViewPose v = nadir(h, 0.0);
  for (const pad::Tag& t : pad.tags) {
    if (t.level != level) continue;
    std::array<Vec2, 4> px;
    const auto c = pad::tag_corners_D_m(t);
    for (std::size_t k = 0; k < 4; ++k)
      if (!cam.project(v.p_C(c[k]), px[k])) return false;
    if (min_side_px(px) < p.min_tag_px) return false;
  }
  return true;
}

/// Smallest h in [lo, hi] with pred(h) true, assuming pred is false below and true above it.
template <class Pred>
double lowest_true(double lo, double hi, Pred pred) {
  if (pred(lo)) return lo;
  if (!pred(hi)) return hi;
  while (hi - lo > 1e-4) {
    const double m = 0.5 * (lo + hi);
    (pred(m) ? hi : lo) = m;
  }
  return hi;
}

}  // namespace

std::array<AltitudeBand, pad::kLevels> altitude_bands(const pad::PadLayout& pad,
                                                      const camera::PinholeParams& cp,
                                                      const BandParams& p) {
  p.validate("bands");
  const camera::PinholeCamera cam(cp);
  std::array<AltitudeBand, pad::kLevels> out{};
  constexpr double kLo = 1e-3, kHi = 1e4;
  for (int l = 1; l <= pad::kLevels; ++l) {
    AltitudeBand& b = out[static_cast<std::size_t>(l - 1)];
    b.level = l;
    b.tag_size_m = 0.0;
    for (const pad::Tag& t : pad.tags)
      if (t.level == l) b.tag_size_m = b.tag_size_m > 0 ? std::min(b.tag_size_m, t.size_m) : t.size_m;
    b.min_aligned_m = lowest_true(kLo, kHi, [&](double h) { return level_in_view(cam, pad, l, p, h, 0.0); });
    b.min_any_yaw_m = b.min_aligned_m;
    for (int k = 1; k < 1440; ++k) {  // 0.25 deg steps over the full turn
      const double yaw = 0.25 * k * kPi / 180.0;
      b.min_any_yaw_m = std::max(
          b.min_any_yaw_m, lowest_true(kLo, kHi, [&](double h) { return level_in_view(cam, pad, l, p, h, yaw); }));
    }
    // Highest h with the tags still large enough: sizes shrink as h grows.
    b.max_m = lowest_true(kLo, kHi, [&](double h) { return !level_large_enough(cam, pad, l, p, h); });
  }
  return out;
}

std::array<LevelUse, pad::kLevels> mission_level_use(double rendezvous_height_m, double rendezvous_zone_height_m,
                                                     const std::array<double, pad::kLevels>& desired_altitude_m) {
  std::array<LevelUse, pad::kLevels> use;
  for (std::size_t l = 0; l < use.size(); ++l) {
    use[l].from_m = l == 0 ? rendezvous_height_m + 0.5 * rendezvous_zone_height_m : desired_altitude_m[l - 1];
    use[l].to_m = desired_altitude_m[l];
  }
  return use;
}

std::string bands_text(const pad::PadLayout& pad, const camera::PinholeParams& cam, const BandParams& p,
                       const std::array<LevelUse, pad::kLevels>& use) {
  const auto bands = altitude_bands(pad, cam, p);
  std::string s;
  char line[512];
  std::snprintf(line, sizeof line,
                "\naltitude bands (camera %dx%d px, fx %.1f px; tag side >= %.1f px, %g px from the border, "
                "%g quiet cell; camera looking straight down at the pad centre)\n",
                cam.width_px, cam.height_px, cam.fx_px, p.min_tag_px, p.border_px, p.quiet_cells);
  s += line;
  s += "  level  tag [m]  lowest, bow up [m]  lowest, any yaw [m]  highest [m]\n";
  for (const auto& b : bands) {
    std::snprintf(line, sizeof line, "  %5d  %7.3f  %18.2f  %19.2f  %11.2f%s\n", b.level, b.tag_size_m,
                  b.min_aligned_m, b.min_any_yaw_m, b.max_m, b.usable() ? "" : "  (empty band)");
    s += line;
  }
  s += "  mission use (any yaw):\n";
  for (std::size_t l = 0; l < use.size(); ++l) {
    const auto& b = bands[l];
    const bool ok = b.min_any_yaw_m <= use[l].to_m && b.max_m >= use[l].from_m;
    std::snprintf(line, sizeof line, "    level %zu from %.2f m down to %.2f m: %s", l + 1, use[l].from_m, use[l].to_m,
                  ok ? "covered" : "NOT covered");
    s += line;
    if (!ok) {
      std::snprintf(line, sizeof line, " (band %.2f .. %.2f m)", b.min_any_yaw_m, b.max_m);
      s += line;
    }
    s += "\n";
  }
  return s;
}

}  // namespace ffibvs::vision
