#include "sim/sensors.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"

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

namespace {

const GpsErrorParams& validated(const GpsErrorParams& p, double common_mode_fraction) {
  p.validate("sensors.gps");
  check::closed("sensors", "gps_common_mode_fraction", common_mode_fraction, 0.0, 1.0);
  return p;
}

}  // namespace

GpsReceiver::GpsReceiver(const GpsErrorParams& p, double common_mode_fraction, std::uint64_t seed)
    : p_(validated(p, common_mode_fraction)),
      w_own_(std::sqrt(1.0 - common_mode_fraction)),
      w_common_(std::sqrt(common_mode_fraction)),
      rng_(seed),
      own_(p_, 1.0 / p_.rate_hz, rng_) {}

Vec3 GpsReceiver::standard_normal3() {
  // Sequenced z, y, x: the order in which GCC evaluated the arguments of the former
  // Vec3(n(), n(), n()) (unspecified in C++), kept so that the simulator's outputs did not move
  // and are now the same under any compiler.
  const double z = n01_(rng_);
  const double y = n01_(rng_);
  const double x = n01_(rng_);
  return Vec3(x, y, z);
}

void GpsReceiver::measure(double t, const Vec3& p_W_m, const Vec3& v_W_mps, CommonGpsError& common,
                          Vec3& p_meas_W_m, Vec3& v_meas_W_mps) {
  const Vec3 own = own_.next(rng_);
  const Vec3 dv = standard_normal3();
  p_meas_W_m = p_W_m + w_own_ * own + w_common_ * common.at(t);
  v_meas_W_mps = v_W_mps + p_.sigma_vel_mps * dv;
}

ShipNavSensor::ShipNavSensor(const GpsErrorParams& gps, double heading_noise_rad,
                             double common_mode_fraction, std::uint64_t seed)
    : gps_(gps, common_mode_fraction, seed), heading_noise_rad_(heading_noise_rad) {
  check::non_negative("sensors.ship_nav", "heading_noise_rad", heading_noise_rad);
}

ShipNavSensor::ShipNavSensor(const GpsErrorParams& gps, double heading_noise_rad,
                             double common_mode_fraction, std::uint64_t seed, const DeckInsParams& ins,
                             std::uint64_t ins_seed)
    : ShipNavSensor(gps, heading_noise_rad, common_mode_fraction, seed) {
  if (ins.enabled) ins_.emplace(ins, 1.0 / gps.rate_hz, ins_seed);
}

stack::ShipNavSample ShipNavSensor::sample(double t, const DeckState& d, CommonGpsError& common) {
  stack::ShipNavSample s;
  s.t_s = t;
  gps_.measure(t, d.p_W_pad_m, d.v_W_pad_mps, common, s.p_W_m, s.v_W_mps);
  s.heading_rad = wrap_pi(d.attitude_rad.yaw + heading_noise_rad_ * gps_.standard_normal());
  if (ins_) std::tie(s.roll_rad, s.pitch_rad) = ins_->sample(d.attitude_rad);
  return s;
}

void DeckInsParams::validate(std::string_view prefix) const {
  check::non_negative(prefix, "noise_rad", noise_rad);
  check::non_negative(prefix, "bias_sigma_rad", bias_sigma_rad);
  check::positive(prefix, "bias_tau_s", bias_tau_s);
}

DeckInsSensor::DeckInsSensor(const DeckInsParams& p, double sample_period_s, std::uint64_t seed)
    : p_(p), rng_(seed) {
  p_.validate("sensors.ship_ins");
  phi_ = std::exp(-sample_period_s / p_.bias_tau_s);
  sigma_step_ = p_.bias_sigma_rad * std::sqrt(1.0 - phi_ * phi_);
  bias_roll_ = p_.bias_sigma_rad * n01_(rng_);  // stationary start
  bias_pitch_ = p_.bias_sigma_rad * n01_(rng_);
}

std::pair<double, double> DeckInsSensor::sample(const Euler& deck) {
  const double br = n01_(rng_);  // one draw per statement: a fixed order
  const double bp = n01_(rng_);
  const double nr = n01_(rng_);
  const double np = n01_(rng_);
  bias_roll_ = phi_ * bias_roll_ + sigma_step_ * br;
  bias_pitch_ = phi_ * bias_pitch_ + sigma_step_ * bp;
  return {deck.roll + bias_roll_ + p_.noise_rad * nr, deck.pitch + bias_pitch_ + p_.noise_rad * np};
}

UavNavSensor::UavNavSensor(const GpsErrorParams& gps, double attitude_noise_rad,
                           double common_mode_fraction, std::uint64_t seed)
    : gps_(gps, common_mode_fraction, seed), attitude_noise_rad_(attitude_noise_rad) {
  check::non_negative("sensors.uav_nav", "attitude_noise_rad", attitude_noise_rad);
}

stack::UavNavSample UavNavSensor::sample(double t, const Vec3& p_W_m, const Vec3& v_W_mps,
                                         const Euler& a, CommonGpsError& common) {
  stack::UavNavSample u;
  u.t_s = t;
  gps_.measure(t, p_W_m, v_W_mps, common, u.p_W_m, u.v_W_mps);
  const Vec3 da = gps_.standard_normal3();
  const double s = attitude_noise_rad_;
  u.attitude_rad = Euler{a.roll + s * da.x(), a.pitch + s * da.y(), wrap_pi(a.yaw + s * da.z())};
  return u;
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
      for (auto& c : det.corners_px) {
        // Sequenced y, x: GCC's evaluation order of the former Vec2(n(), n()) (unspecified in
        // C++), so the outputs did not move and no longer depend on the compiler.
        const double dy = n(rng);
        const double dx = n(rng);
        c += p_.pixel_noise_px * Vec2(dx, dy);
      }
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
  s.roll_rad = s.pitch_rad = nan;
}

void poison_first_corner(pad::CameraFrame& f) {
  if (f.count <= 0) return;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  f.detections[0].corners_px[0] = Vec2(nan, nan);
}

}  // namespace ffibvs::sim
