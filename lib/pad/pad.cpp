#include "pad/pad.hpp"

#include <cmath>
#include <string>

namespace ffibvs::pad {

namespace {
// Sign pattern of the template square in D, slot order (+x,-y), (+x,+y), (-x,+y), (-x,-y).
constexpr std::array<std::array<double, 2>, 4> kSlotSigns{{{1, -1}, {1, 1}, {-1, 1}, {-1, -1}}};

std::string tag_key(std::string_view prefix, std::size_t i) {
  return check::join_key(prefix, "tags[" + std::to_string(i) + "]");
}
}  // namespace

int PadLayout::find(int id) const {
  for (std::size_t i = 0; i < tags.size(); ++i)
    if (tags[i].id == id) return static_cast<int>(i);
  return -1;
}

double PadLayout::feature_side_m(int level) const {
  for (const Tag& t : tags) {
    if (t.level != level) continue;
    if (level == 3) return t.size_m;
    return 2.0 * std::abs(t.centre_D_m.x());
  }
  return 0.0;
}

std::array<Vec2, 4> PadLayout::features_D_m(int level) const {
  std::array<Vec2, 4> out{{Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()}};
  for (const Tag& t : tags) {
    if (t.level != level) continue;
    if (level == 3) {
      for (std::size_t s = 0; s < 4; ++s)
        out[s] = t.centre_D_m + 0.5 * t.size_m * Vec2(kSlotSigns[s][0], kSlotSigns[s][1]);
      return out;
    }
    out[static_cast<std::size_t>(t.slot)] = t.centre_D_m;
  }
  return out;
}

void PadLayout::validate(std::string_view prefix) const {
  std::array<std::array<int, 4>, kLevels> seen{};
  for (std::size_t i = 0; i < tags.size(); ++i) {
    const Tag& t = tags[i];
    const std::string key = tag_key(prefix, i);
    check::closed(key, "level", t.level, 1, 3);
    check::closed(key, "slot", t.slot, 0, t.level == 3 ? 0 : 3);
    check::positive(key, "size_m", t.size_m);
    check::finite(key, "centre_D_m[0]", t.centre_D_m.x());
    check::finite(key, "centre_D_m[1]", t.centre_D_m.y());
    check::closed(key, "id", t.id, 0, 999);
    for (std::size_t j = 0; j < i; ++j) {
      if (tags[j].id == t.id)
        throw InvalidParameter(check::join_key(key, "id"), std::to_string(t.id),
                               "an id not used by " + tag_key(prefix, j));
      const Tag& u = tags[j];
      const double gap = 0.5 * (t.size_m + u.size_m);
      if (std::abs(t.centre_D_m.x() - u.centre_D_m.x()) < gap &&
          std::abs(t.centre_D_m.y() - u.centre_D_m.y()) < gap)
        throw InvalidParameter(check::join_key(key, "centre_D_m"),
                               "(" + check::fmt(t.centre_D_m.x()) + ", " +
                                   check::fmt(t.centre_D_m.y()) + ")",
                               "a place not overlapping " + tag_key(prefix, j));
    }
    int& n = seen[static_cast<std::size_t>(t.level - 1)][static_cast<std::size_t>(t.slot)];
    if (++n > 1)
      throw InvalidParameter(check::join_key(key, "slot"), std::to_string(t.slot),
                             "a slot not yet taken at level " + std::to_string(t.level));
    if (t.level != 3) {
      const auto& sg = kSlotSigns[static_cast<std::size_t>(t.slot)];
      if (!(t.centre_D_m.x() * sg[0] > 0 && t.centre_D_m.y() * sg[1] > 0))
        throw InvalidParameter(check::join_key(key, "centre_D_m"),
                               "(" + check::fmt(t.centre_D_m.x()) + ", " +
                                   check::fmt(t.centre_D_m.y()) + ")",
                               "the quadrant of slot " + std::to_string(t.slot) +
                                   " (0:(+x,-y) 1:(+x,+y) 2:(-x,+y) 3:(-x,-y))");
    }
  }
  for (int l = 1; l <= kLevels; ++l) {
    const int need = l == 3 ? 1 : 4;
    int have = 0;
    for (int n : seen[static_cast<std::size_t>(l - 1)]) have += n;
    if (have != need)
      throw InvalidParameter(check::join_key(prefix, "tags"), std::to_string(have) +
                             " tags at level " + std::to_string(l),
                             std::to_string(need) + " tags at level " + std::to_string(l));
  }
  // Levels 1 and 2 must form squares centred on the pad.
  for (int l = 1; l <= 2; ++l) {
    const double h = 0.5 * feature_side_m(l);
    for (std::size_t i = 0; i < tags.size(); ++i) {
      const Tag& t = tags[i];
      if (t.level != l) continue;
      if (std::abs(std::abs(t.centre_D_m.x()) - h) > 1e-9 ||
          std::abs(std::abs(t.centre_D_m.y()) - h) > 1e-9)
        throw InvalidParameter(check::join_key(tag_key(prefix, i), "centre_D_m"),
                               "(" + check::fmt(t.centre_D_m.x()) + ", " +
                                   check::fmt(t.centre_D_m.y()) + ")",
                               "a corner of a square centred on the pad, half side " +
                                   check::fmt(h) + " m");
    }
  }
}

PadLayout PadLayout::paper_default() {
  PadLayout p;
  int id = 0;
  const std::array<double, 2> half{1.1, 0.34};
  const std::array<double, 2> size{0.50, 0.20};
  for (int l = 1; l <= 2; ++l)
    for (int s = 0; s < 4; ++s) {
      const auto& sg = kSlotSigns[static_cast<std::size_t>(s)];
      const double h = half[static_cast<std::size_t>(l - 1)];
      p.tags.push_back(Tag{id++, l, s, Vec2(sg[0] * h, sg[1] * h),
                           size[static_cast<std::size_t>(l - 1)]});
    }
  p.tags.push_back(Tag{id, 3, 0, Vec2(0, 0), 0.20});
  return p;
}

std::array<Vec2, 4> tag_corners_D_m(const Tag& t, double grow_m) {
  const double h = 0.5 * t.size_m + grow_m;
  const Vec2& c = t.centre_D_m;
  return {Vec2(c.x() + h, c.y() - h), Vec2(c.x() + h, c.y() + h), Vec2(c.x() - h, c.y() + h),
          Vec2(c.x() - h, c.y() - h)};
}

Vec2 tag_centre_px(const std::array<Vec2, 4>& c) {
  // Intersection of the lines c0-c2 and c1-c3.
  const Vec2 d1 = c[2] - c[0], d2 = c[3] - c[1], r = c[1] - c[0];
  const double den = d1.x() * d2.y() - d1.y() * d2.x();
  if (std::abs(den) < 1e-12) return 0.25 * (c[0] + c[1] + c[2] + c[3]);
  const double a = (r.x() * d2.y() - r.y() * d2.x()) / den;
  return c[0] + a * d1;
}

std::array<LevelFeatures, kLevels> extract_features(const PadLayout& pad, const CameraFrame& f) {
  std::array<LevelFeatures, kLevels> out{};
  std::array<unsigned, kLevels> slots_seen{};  // bit s set when slot s has a detection
  for (int k = 0; k < f.count; ++k) {
    const Detection& d = f.detections[static_cast<std::size_t>(k)];
    const int i = pad.find(d.id);
    if (i < 0) continue;
    const Tag& t = pad.tags[static_cast<std::size_t>(i)];
    const auto l = static_cast<std::size_t>(t.level - 1);
    if (t.level == 3) {
      out[l].points_px = d.corners_px;
      slots_seen[l] = 0xF;
    } else {
      out[l].points_px[static_cast<std::size_t>(t.slot)] = tag_centre_px(d.corners_px);
      slots_seen[l] |= 1u << t.slot;
    }
  }
  for (std::size_t l = 0; l < kLevels; ++l) out[l].complete = slots_seen[l] == 0xF;
  return out;
}

}  // namespace ffibvs::pad
