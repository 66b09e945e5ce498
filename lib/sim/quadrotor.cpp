#include "sim/quadrotor.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace ffibvs::sim {

void WindParams::validate(std::string_view prefix) const {
  check::finite(prefix, "mean_W_mps", mean_W_mps.norm());
  check::non_negative(prefix, "gust_sigma_horizontal_mps", gust_sigma_horizontal_mps);
  check::non_negative(prefix, "gust_sigma_vertical_mps", gust_sigma_vertical_mps);
  check::positive(prefix, "gust_tau_s", gust_tau_s);
  check::open(prefix, "gust_update_rate_hz", gust_update_rate_hz, 0.0, 1000.0);
}

Vec3 WindParams::held_input_sigma_mps() const {
  const double phi = std::exp(-1.0 / (gust_update_rate_hz * gust_tau_s));
  const double s = std::sqrt((1.0 + phi) / (1.0 - phi));
  return Vec3(gust_sigma_horizontal_mps, gust_sigma_horizontal_mps, gust_sigma_vertical_mps) * s;
}

void QuadrotorParams::validate(std::string_view prefix) const {
  check::positive(prefix, "mass_kg", mass_kg);
  check::open(prefix, "max_tilt_rad", max_tilt_rad, 0.0, deg2rad(80.0));
  check::open(prefix, "thrust_to_weight", thrust_to_weight, 1.0 / std::cos(max_tilt_rad), 20.0);
  if (!(min_thrust_fraction >= 0.0 && min_thrust_fraction < 0.5))
    throw InvalidParameter(check::join_key(prefix, "min_thrust_fraction"),
                           check::fmt(min_thrust_fraction), "[0, 0.5)");
  check::positive(prefix, "attitude_tau_s", attitude_tau_s);
  check::positive(prefix, "yaw_rate_tau_s", yaw_rate_tau_s);
  check::positive(prefix, "thrust_tau_s", thrust_tau_s);
  check::positive(prefix, "max_yaw_rate_radps", max_yaw_rate_radps);
  check::positive(prefix, "max_horizontal_speed_mps", max_horizontal_speed_mps);
  check::positive(prefix, "max_climb_speed_mps", max_climb_speed_mps);
  check::positive(prefix, "max_descent_speed_mps", max_descent_speed_mps);
  static constexpr const char* axis[3] = {"[0]", "[1]", "[2]"};
  for (int i = 0; i < 3; ++i) {
    check::non_negative(prefix, std::string("drag_per_s") + axis[i], drag_per_s[i]);
    check::positive(prefix, std::string("vel_p_per_s") + axis[i], vel_p_per_s[i]);
    check::non_negative(prefix, std::string("vel_i_per_s2") + axis[i], vel_i_per_s2[i]);
  }
  check::open(prefix, "thrust_error_fraction", thrust_error_fraction, -0.5, 0.5);
  for (std::size_t i = 0; i < legs_B_m.size(); ++i)
    check::finite(prefix, "legs_B_m[" + std::to_string(i) + "]", legs_B_m[i].norm());
}

void QuadrotorState::pack(double* y) const {
  for (int i = 0; i < 3; ++i) {
    y[kP + i] = p_W_m[i];
    y[kV + i] = v_W_mps[i];
    y[kInt + i] = vel_integral_mps2[i];
    y[kGust + i] = gust_W_mps[i];
  }
  y[kRoll] = attitude_rad.roll;
  y[kPitch] = attitude_rad.pitch;
  y[kYaw] = attitude_rad.yaw;
  y[kYawRate] = yaw_rate_radps;
  y[kThrust] = specific_thrust_mps2;
}

QuadrotorState QuadrotorState::unpack(const double* y) {
  QuadrotorState s;
  s.p_W_m = Vec3(y[kP], y[kP + 1], y[kP + 2]);
  s.v_W_mps = Vec3(y[kV], y[kV + 1], y[kV + 2]);
  s.attitude_rad = Euler{y[kRoll], y[kPitch], y[kYaw]};
  s.yaw_rate_radps = y[kYawRate];
  s.specific_thrust_mps2 = y[kThrust];
  s.vel_integral_mps2 = Vec3(y[kInt], y[kInt + 1], y[kInt + 2]);
  s.gust_W_mps = Vec3(y[kGust], y[kGust + 1], y[kGust + 2]);
  return s;
}

QuadrotorState QuadrotorState::hover(const Vec3& p_W_m, double yaw_rad) {
  QuadrotorState s;
  s.p_W_m = p_W_m;
  s.attitude_rad = Euler{0.0, 0.0, yaw_rad};
  return s;
}

Quadrotor::Quadrotor(const QuadrotorParams& p, const WindParams& wind) : p_(p), wind_(wind) {
  p_.validate("uav");
  wind_.validate("wind");
  gust_u_sigma_ = wind_.held_input_sigma_mps();
  arw_gain_ = 2.0 / p_.vel_p_per_s.x();
}

QuadrotorControl Quadrotor::control(const double* y, const QuadrotorInput& u) const {
  using S = QuadrotorState;
  QuadrotorControl c;
  // Velocity setpoint limits (PX4 applies MPC_XY_VEL_MAX and MPC_Z_VEL_MAX_UP/DN in every mode).
  Vec3 v_sp = u.command_W.head<3>();
  const double vh = v_sp.head<2>().norm();
  if (vh > p_.max_horizontal_speed_mps) v_sp.head<2>() *= p_.max_horizontal_speed_mps / vh;
  v_sp.z() = std::clamp(v_sp.z(), -p_.max_climb_speed_mps, p_.max_descent_speed_mps);
  c.v_sp_W_mps = v_sp;

  const Vec3 v(y[S::kV], y[S::kV + 1], y[S::kV + 2]);
  const Vec3 integral(y[S::kInt], y[S::kInt + 1], y[S::kInt + 2]);
  const Vec3 e = v_sp - v;
  const Vec3 a_sp = p_.vel_p_per_s.cwiseProduct(e) + integral;
  c.a_sp_W_mps2 = a_sp;

  // Vertical first: the specific force along down is a_z - g, within the thrust range.
  const double f_max = p_.max_specific_thrust(), f_min = p_.min_specific_thrust();
  const double fz_wanted = a_sp.z() - kGravity;
  const double fz = std::clamp(fz_wanted, -f_max, -f_min);
  c.saturated_vertical = fz != fz_wanted;
  // Horizontal: what the tilt limit and the remaining thrust allow.
  const double fxy_max = std::min(-fz * std::tan(p_.max_tilt_rad), std::sqrt(std::max(0.0, f_max * f_max - fz * fz)));
  Vec2 fxy = a_sp.head<2>();
  const double fxy_norm = fxy.norm();
  if (fxy_norm > fxy_max) {
    fxy *= fxy_max / fxy_norm;
    c.saturated_horizontal = true;
  }
  c.f_sp_W_mps2 = Vec3(fxy.x(), fxy.y(), fz);
  c.thrust_sp_mps2 = c.f_sp_W_mps2.norm();

  // Anti-windup. Horizontal: tracking (back-calculation), PX4's 2 / K_p gain. Vertical: no
  // integration further into a thrust limit.
  Vec3 e_aw = e;
  e_aw.head<2>() -= arw_gain_ * (a_sp.head<2>() - fxy);
  if ((fz_wanted < -f_max && e.z() < 0.0) || (fz_wanted > -f_min && e.z() > 0.0)) e_aw.z() = 0.0;
  c.integral_rate_mps3 = p_.vel_i_per_s2.cwiseProduct(e_aw);

  // Attitude setpoint: body z opposite to the thrust vector, at the current yaw.
  const Vec3 z_B_sp_W = -c.f_sp_W_mps2 / c.thrust_sp_mps2;
  const double yaw = y[S::kYaw];
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const Vec3 z_V1(cy * z_B_sp_W.x() + sy * z_B_sp_W.y(), -sy * z_B_sp_W.x() + cy * z_B_sp_W.y(),
                  z_B_sp_W.z());
  // R_V1_B e3 = (cos(roll) sin(pitch), -sin(roll), cos(roll) cos(pitch)).
  c.roll_sp_rad = std::asin(std::clamp(-z_V1.y(), -1.0, 1.0));
  c.pitch_sp_rad = std::atan2(z_V1.x(), z_V1.z());
  c.yaw_rate_sp_radps = std::clamp(u.command_W[3], -p_.max_yaw_rate_radps, p_.max_yaw_rate_radps);
  return c;
}

QuadrotorState Quadrotor::trim(const Vec3& p_W_m, const Vec3& v_W_mps, double yaw_rad) const {
  QuadrotorState s = QuadrotorState::hover(p_W_m, yaw_rad);
  s.v_W_mps = v_W_mps;
  // The actual specific force must be f_act = (d_x, d_y, d_z - g), d = D (v - w); the
  // controller's own is f_act / (1 + thrust_error_fraction), with a_sp = integral at zero error.
  const Vec3 d = p_.drag_per_s.cwiseProduct(v_W_mps - wind_.mean_W_mps);
  const double k = 1.0 / (1.0 + p_.thrust_error_fraction);
  s.vel_integral_mps2 = Vec3(k * d.x(), k * d.y(), kGravity + k * (d.z() - kGravity));
  double y[kStates];
  s.pack(y);
  QuadrotorInput u;
  u.command_W.head<3>() = v_W_mps;
  const QuadrotorControl c = control(y, u);
  s.attitude_rad.roll = c.roll_sp_rad;
  s.attitude_rad.pitch = c.pitch_sp_rad;
  s.specific_thrust_mps2 = c.thrust_sp_mps2;
  return s;
}

Vec3 Quadrotor::wind_W_mps(const double* y) const {
  using S = QuadrotorState;
  return wind_.mean_W_mps + Vec3(y[S::kGust], y[S::kGust + 1], y[S::kGust + 2]);
}

void Quadrotor::rhs(const double* y, const QuadrotorInput& u, double* ydot) const {
  using S = QuadrotorState;
  const QuadrotorControl c = control(y, u);
  const double roll = y[S::kRoll], pitch = y[S::kPitch], yaw = y[S::kYaw];
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  const double sy = std::sin(yaw), cy = std::cos(yaw);
  // R_W_B e3 = Rz(yaw) (cos(roll) sin(pitch), -sin(roll), cos(roll) cos(pitch)).
  const Vec3 z_B_V1(cr * sp, -sr, cr * cp);
  const Vec3 z_B_W(cy * z_B_V1.x() - sy * z_B_V1.y(), sy * z_B_V1.x() + cy * z_B_V1.y(), z_B_V1.z());
  const Vec3 v(y[S::kV], y[S::kV + 1], y[S::kV + 2]);
  const Vec3 air = v - wind_W_mps(y);
  const double f_T = (1.0 + p_.thrust_error_fraction) * y[S::kThrust];
  const Vec3 a = Vec3(0.0, 0.0, kGravity) - f_T * z_B_W - p_.drag_per_s.cwiseProduct(air);
  for (int i = 0; i < 3; ++i) {
    ydot[S::kP + i] = v[i];
    ydot[S::kV + i] = a[i];
    ydot[S::kInt + i] = c.integral_rate_mps3[i];
    ydot[S::kGust + i] = (u.gust_input_W_mps[i] - y[S::kGust + i]) / wind_.gust_tau_s;
  }
  ydot[S::kRoll] = (c.roll_sp_rad - roll) / p_.attitude_tau_s;
  ydot[S::kPitch] = (c.pitch_sp_rad - pitch) / p_.attitude_tau_s;
  ydot[S::kYaw] = y[S::kYawRate];
  ydot[S::kYawRate] = (c.yaw_rate_sp_radps - y[S::kYawRate]) / p_.yaw_rate_tau_s;
  ydot[S::kThrust] = (c.thrust_sp_mps2 - y[S::kThrust]) / p_.thrust_tau_s;
}

Vec3 Quadrotor::leg_W_m(const double* y, std::size_t i) const {
  using S = QuadrotorState;
  const Mat3 R_W_B = rotation_from_euler(Euler{y[S::kRoll], y[S::kPitch], y[S::kYaw]});
  return Vec3(y[S::kP], y[S::kP + 1], y[S::kP + 2]) + R_W_B * p_.legs_B_m[i];
}

}  // namespace ffibvs::sim
