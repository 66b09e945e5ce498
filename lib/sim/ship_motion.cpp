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

DeckState deck_from_ship(const ShipState& s, const Vec3& p_S_pad_m) {
  DeckState d;
  d.R_W_D = rotation_from_euler(s.attitude_rad);
  d.attitude_rad = s.attitude_rad;
  d.p_W_pad_m = s.p_W_m + d.R_W_D * p_S_pad_m;
  const Vec3 omega_S = body_rates_from_euler_rates(s.attitude_rad, s.euler_rates_radps);
  d.v_W_pad_mps = s.v_W_mps + d.R_W_D * omega_S.cross(p_S_pad_m);
  return d;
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

TableShipMotion::TableShipMotion(const TableMotionParams& p) : p_(p) { p_.validate("ship"); }

void TableShipMotion::dof(double t, std::array<double, kDofs>& x, std::array<double, kDofs>& xd) const {
  for (std::size_t d = 0; d < kDofs; ++d) {
    double xs = 0.0, xds = 0.0;  // locals: x and xd could alias p_, which would keep GCC from
    for (const Sinusoid& s : p_.dof[d]) {  // merging sin and cos of one angle into one sincos
      const double w = 2.0 * kPi / s.period_s;
      const double angle = w * t + s.phase_rad;
      xs += s.amplitude * std::sin(angle);
      xds += s.amplitude * w * std::cos(angle);
    }
    x[d] = xs;
    xd[d] = xds;
  }
}

ShipState TableShipMotion::state(double t) const {
  std::array<double, kDofs> x{}, xd{};
  dof(t, x, xd);
  const double c = std::cos(p_.heading_rad), s = std::sin(p_.heading_rad);
  const Vec3 along(c, s, 0), across(-s, c, 0), down(0, 0, 1);
  ShipState st;
  st.p_W_m = p_.p0_W_m + (p_.speed_mps * t + x[kSurge]) * along + x[kSway] * across + x[kHeave] * down;
  st.v_W_mps = (p_.speed_mps + xd[kSurge]) * along + xd[kSway] * across + xd[kHeave] * down;
  st.attitude_rad = Euler{x[kRoll], x[kPitch], p_.heading_rad + x[kYaw]};
  st.euler_rates_radps = Vec3(xd[kRoll], xd[kPitch], xd[kYaw]);
  return st;
}

}  // namespace ffibvs::sim
