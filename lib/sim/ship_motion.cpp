#include "sim/ship_motion.hpp"

#include <random>
#include <string>

#include "core/error.hpp"

namespace ffibvs::sim {

Vec3 body_rates_from_euler_rates(const Euler& e, const Vec3& r) {
  // omega_S = [droll - dyaw sin(pitch); dpitch cos(roll) + dyaw sin(roll) cos(pitch);
  //            -dpitch sin(roll) + dyaw cos(roll) cos(pitch)]
  const double sr = std::sin(e.roll), cr = std::cos(e.roll);
  const double sp = std::sin(e.pitch), cp = std::cos(e.pitch);
  return Vec3(r.x() - r.z() * sp, r.y() * cr + r.z() * sr * cp, -r.y() * sr + r.z() * cr * cp);
}

void deck_pose_from_ship(const Vec3& p_W_m, const Euler& attitude_rad, const Vec3& p_S_pad_m,
                         Vec3& p_W_pad_m, Mat3& R_W_D) {
  R_W_D = rotation_from_euler(attitude_rad);
  p_W_pad_m = p_W_m + R_W_D * p_S_pad_m;
}

DeckState deck_from_ship(const ShipState& s, const Vec3& p_S_pad_m) {
  DeckState d;
  deck_pose_from_ship(s.p_W_m, s.attitude_rad, p_S_pad_m, d.p_W_pad_m, d.R_W_D);
  d.attitude_rad = s.attitude_rad;
  const Vec3 omega_S = body_rates_from_euler_rates(s.attitude_rad, s.euler_rates_radps);
  d.v_W_pad_mps = s.v_W_mps + d.R_W_D * omega_S.cross(p_S_pad_m);
  return d;
}

ShipMeanPath::ShipMeanPath(double speed_mps, double heading_rad, const Vec3& p0_W_m)
    : speed_mps_(speed_mps),
      heading_rad_(heading_rad),
      p0_W_m_(p0_W_m),
      along_(std::cos(heading_rad), std::sin(heading_rad), 0.0),
      across_(-std::sin(heading_rad), std::cos(heading_rad), 0.0) {}

Vec3 ShipMeanPath::position(double t, const DofValues& x) const {
  const Vec3 down(0.0, 0.0, 1.0);
  return p0_W_m_ + (speed_mps_ * t + x[kSurge]) * along_ + x[kSway] * across_ + x[kHeave] * down;
}

Euler ShipMeanPath::attitude(const DofValues& x) const {
  return Euler{x[kRoll], x[kPitch], heading_rad_ + x[kYaw]};
}

ShipState ShipMeanPath::state(double t, const DofValues& x, const DofValues& xd) const {
  const Vec3 down(0.0, 0.0, 1.0);
  ShipState st;
  st.p_W_m = position(t, x);
  st.v_W_mps = (speed_mps_ + xd[kSurge]) * along_ + xd[kSway] * across_ + xd[kHeave] * down;
  st.attitude_rad = attitude(x);
  st.euler_rates_radps = Vec3(xd[kRoll], xd[kPitch], xd[kYaw]);
  return st;
}

void ShipMeanPath::pose(double t, const DofValues& x, Vec3& p_W_m, Euler& attitude_rad) const {
  p_W_m = position(t, x);
  attitude_rad = attitude(x);
}

std::array<Harmonic, 3> harmonics(const std::array<Sinusoid, 3>& s, double scale) {
  std::array<Harmonic, 3> h{};
  for (std::size_t k = 0; k < s.size(); ++k)
    h[k] = Harmonic{scale * s[k].amplitude, 2.0 * kPi / s[k].period_s, s[k].phase_rad};
  return h;
}

TableMotionParams TableMotionParams::paper_table1() {
  // Table 1: amplitude [m or deg] / period [s], 1st, 2nd, 3rd order.
  constexpr double t[kDofs][3][2] = {
      {{1, 12}, {0.36, 8.75}, {0.096, 3.75}},    // surge
      {{0.9, 16.3}, {0.32, 5}, {0.112, 2.5}},    // sway
      {{1, 11.3}, {0.33, 6.25}, {0.12, 3.75}},   // heave
      {{11, 7.5}, {3.97, 3.75}, {1.28, 1}},      // roll [deg]
      {{3.1, 6.3}, {1.54, 3.75}, {0.5, 2.28}},   // pitch [deg]
      {{2.14, 12.5}, {0.69, 6.25}, {0.24, 3.75}},  // yaw [deg]
  };
  TableMotionParams p;
  for (int d = 0; d < kDofs; ++d)
    for (int k = 0; k < 3; ++k) {
      Sinusoid& s = p.dof[static_cast<std::size_t>(d)][static_cast<std::size_t>(k)];
      s.amplitude = d >= kRoll ? deg2rad(t[d][k][0]) : t[d][k][0];
      s.period_s = t[d][k][1];
    }
  return p;
}

void TableMotionParams::randomize_phases(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 2.0 * kPi);
  for (auto& d : dof)
    for (auto& s : d) s.phase_rad = u(rng);
}

void TableMotionParams::validate(std::string_view prefix) const {
  check::non_negative(prefix, "speed_mps", speed_mps);
  check::finite(prefix, "heading_rad", heading_rad);
  static constexpr const char* names[kDofs] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
  for (int d = 0; d < kDofs; ++d)
    for (int k = 0; k < 3; ++k) {
      const Sinusoid& s = dof[static_cast<std::size_t>(d)][static_cast<std::size_t>(k)];
      const std::string key = check::join_key(prefix, std::string(names[d]) + "[" + std::to_string(k) + "]");
      check::non_negative(key, "amplitude", s.amplitude);
      check::positive(key, "period_s", s.period_s);
      check::finite(key, "phase_rad", s.phase_rad);
    }
}

namespace {
const TableMotionParams& validated(const TableMotionParams& p) {
  p.validate("ship");
  return p;
}
}  // namespace

TableShipMotion::TableShipMotion(const TableMotionParams& p)
    : p_(validated(p)), path_(p_.speed_mps, p_.heading_rad, p_.p0_W_m) {
  for (std::size_t d = 0; d < kDofs; ++d) h_[d] = harmonics(p_.dof[d]);
}

void TableShipMotion::dof(double t, DofValues& x, DofValues& xd) const {
  for (std::size_t d = 0; d < kDofs; ++d) {
    double rate = 0.0;
    x[d] = harmonic_sum(h_[d], t, rate);
    xd[d] = rate;
  }
}

ShipState TableShipMotion::state(double t) const {
  DofValues x{}, xd{};
  dof(t, x, xd);
  return path_.state(t, x, xd);
}

void TableShipMotion::pose(double t, Vec3& p_W_m, Euler& attitude_rad) const {
  DofValues x{};
  for (std::size_t d = 0; d < kDofs; ++d) x[d] = harmonic_sum(h_[d], t);
  path_.pose(t, x, p_W_m, attitude_rad);
}

}  // namespace ffibvs::sim
