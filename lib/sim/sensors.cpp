#include "sim/sensors.hpp"

#include <cmath>
#include <limits>

namespace ffibvs::sim {

void GpsErrorParams::validate(std::string_view prefix) const {
  check::positive(prefix, "k_per_s", k_per_s);
  check::non_negative(prefix, "sigma_ne_m", sigma_ne_m);
  check::non_negative(prefix, "sigma_d_m", sigma_d_m);
  check::positive(prefix, "ts_ref_s", ts_ref_s);
  check::non_negative(prefix, "sigma_vel_mps", sigma_vel_mps);
  check::open(prefix, "rate_hz", rate_hz, 0.0, 1000.0);
  check::closed(prefix, "latency_s", latency_s, 0.0, 10.0);
}

double GpsErrorParams::stationary_sigma_ne_m() const {
  return sigma_ne_m / std::sqrt(1.0 - std::exp(-2.0 * k_per_s * ts_ref_s));
}
double GpsErrorParams::stationary_sigma_d_m() const {
  return sigma_d_m / std::sqrt(1.0 - std::exp(-2.0 * k_per_s * ts_ref_s));
}

GaussMarkov3::GaussMarkov3(const GpsErrorParams& p, double ts_s, std::mt19937_64& rng)
    : phi_(std::exp(-p.k_per_s * ts_s)) {
  const double scale = std::sqrt(1.0 - phi_ * phi_);  // keeps the stationary variance
  const Vec3 stat(p.stationary_sigma_ne_m(), p.stationary_sigma_ne_m(), p.stationary_sigma_d_m());
  sigma_eta_ = stat * scale;
  for (int i = 0; i < 3; ++i) v_[i] = stat[i] * n_(rng);
}

const Vec3& GaussMarkov3::next(std::mt19937_64& rng) {
  for (int i = 0; i < 3; ++i) v_[i] = phi_ * v_[i] + sigma_eta_[i] * n_(rng);
  return v_;
}

void FeatureCameraParams::validate(std::string_view prefix) const {
  check::open(prefix, "rate_hz", rate_hz, 0.0, 1000.0);
  check::closed(prefix, "latency_s", latency_s, 0.0, 10.0);
  check::non_negative(prefix, "pixel_noise_px", pixel_noise_px);
  check::non_negative(prefix, "min_tag_px", min_tag_px);
  check::closed(prefix, "frame_drop_probability", frame_drop_probability, 0.0, 1.0);
}

FeatureCamera::FeatureCamera(const camera::PinholeParams& cam, const Mat3& R_B_C,
                             const Vec3& p_B_cam_m, const FeatureCameraParams& p)
    : cam_(cam), R_B_C_(R_B_C), p_B_cam_(p_B_cam_m), p_(p) {
  p_.validate("sensors.camera");
}

bool FeatureCamera::capture(double t_s, const pad::PadLayout& pad, const DeckState& d,
                            const Vec3& p_W_uav_m, const Mat3& R_W_B, std::mt19937_64& rng,
                            pad::CameraFrame& out) const {
  out.t_s = t_s;
  out.count = 0;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (p_.frame_drop_probability > 0.0 && u(rng) < p_.frame_drop_probability) return false;
  std::normal_distribution<double> n(0.0, 1.0);
  const Mat3 R_C_W = (R_W_B * R_B_C_).transpose();
  const Vec3 p_W_cam = p_W_uav_m + R_W_B * p_B_cam_;
  for (const pad::Tag& tag : pad.tags) {
    pad::Detection det;
    det.id = tag.id;
    bool ok = true;
    double side_px = 1e300;
    const std::array<Vec2, 4> c_D = pad::tag_corners_D_m(tag);  // TL, TR, BR, BL
    for (int k = 0; k < 4 && ok; ++k) {
      const Vec3 p_D(c_D[static_cast<std::size_t>(k)].x(), c_D[static_cast<std::size_t>(k)].y(), 0.0);
      const Vec3 p_C = R_C_W * (d.p_W_pad_m + d.R_W_D * p_D - p_W_cam);
      Vec2 px = Vec2::Zero();
      ok = cam_.project(p_C, px) && cam_.in_image(px);
      det.corners_px[static_cast<std::size_t>(k)] = px;
    }
    if (!ok) continue;
    for (int k = 0; k < 4; ++k)
      side_px = std::min(side_px, (det.corners_px[static_cast<std::size_t>((k + 1) % 4)] -
                                   det.corners_px[static_cast<std::size_t>(k)]).norm());
    if (side_px < p_.min_tag_px) continue;
    if (p_.pixel_noise_px > 0.0)
      for (auto& c : det.corners_px) c += p_.pixel_noise_px * Vec2(n(rng), n(rng));
    out.add(det);
  }
  return true;
}

CommonGpsError::CommonGpsError(const GpsErrorParams& p, std::uint64_t seed)
    : rng_(seed),
      phi_(std::exp(-p.k_per_s * kGrid_s)),
      sigma_(p.stationary_sigma_ne_m(), p.stationary_sigma_ne_m(), p.stationary_sigma_d_m()) {
  for (int i = 0; i < 3; ++i) a_[i] = sigma_[i] * n_(rng_);
  b_ = next(a_);
}

Vec3 CommonGpsError::at(double t) {
  while (t > static_cast<double>(k_ + 1) * kGrid_s) {
    a_ = b_;
    b_ = next(a_);
    ++k_;
  }
  const double f = t / kGrid_s - static_cast<double>(k_);
  return a_ + f * (b_ - a_);
}

Vec3 CommonGpsError::next(const Vec3& v) {
  const double s = std::sqrt(1.0 - phi_ * phi_);
  Vec3 r;
  for (int i = 0; i < 3; ++i) r[i] = phi_ * v[i] + s * sigma_[i] * n_(rng_);
  return r;
}

void poison(stack::ShipNavSample& s) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.p_W_m.setConstant(nan);
  s.v_W_mps.setConstant(nan);
  s.heading_rad = nan;
}

void poison_first_corner(pad::CameraFrame& f) {
  if (f.count <= 0) return;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  f.detections[0].corners_px[0] = Vec2(nan, nan);
}

}  // namespace ffibvs::sim
