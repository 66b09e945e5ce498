#pragma once
/// \file quadrotor.hpp
/// A quadrotor for the closed-loop simulator: rigid body with thrust along -z_B, linear drag
/// against the air, wind with Gauss-Markov gusts, first-order attitude, yaw-rate and thrust
/// responses, flown by a PX4-like velocity cascade (velocity PI with anti-windup ->
/// acceleration setpoint -> tilt + collective thrust). Written as a continuous-time right-hand
/// side for CVODE; the velocity / yaw-rate command and the gust input are held constant between
/// control ticks (the world re-initialises the integrator when they change).
/// Model, defaults and sources: docs/simulator.md.
///
/// State (QuadrotorState::kStates = 17 doubles, in this order):
///   p_W [m] (3), v_W [m/s] (3), roll, pitch, yaw [rad] (ZYX Euler of B in W) (3),
///   yaw rate [rad/s] (1, d(yaw)/dt), specific thrust f_T [m/s^2] (1, thrust / mass),
///   velocity-PI integral i_W [m/s^2] (3, acceleration units), gust g_W [m/s] (3).
///
/// Dynamics (NED, e3 = down):
///   p' = v
///   v' = g e3 - (1 + thrust_error_fraction) f_T R_W_B e3 - D (v - w),  w = wind mean + g
///   roll' = (roll_sp - roll) / attitude_tau,  pitch' likewise
///   yaw' = r,  r' = (r_sp - r) / yaw_rate_tau
///   f_T' = (f_T_sp - f_T) / thrust_tau
///   i' = K_i (e - anti-windup),  e = v_sp - v
///   g' = (u - g) / gust_tau     (u: white gust input held between gust updates, WindParams)
/// Controller (continuous, evaluated inside the right-hand side):
///   a_sp = K_p e + i;  vertical first: f_z = clamp(a_sp_z - g, -f_max, -f_min);
///   horizontal: f_xy = a_sp_xy saturated to min(|f_z| tan(max_tilt), sqrt(f_max^2 - f_z^2));
///   f_T_sp = |f|, z_B_sp = -f / |f|; roll_sp, pitch_sp: the ZYX angles of z_B_sp at the current
///   yaw. Anti-windup: horizontal tracking (PX4: e_xy -= (2 / K_p,xy) (a_sp_xy - f_xy)),
///   vertical conditional integration (no integration further into a thrust limit).

#include <array>
#include <cstddef>
#include <random>
#include <string_view>

#include "core/frames.hpp"

namespace ffibvs::sim {

/// Wind: a constant mean plus a gust per axis, a first-order Gauss-Markov process
/// g' = (u - g) / tau driven by a white input u drawn every 1 / gust_update_rate_hz and held in
/// between (so the right-hand side stays smooth between updates). The held input's standard
/// deviation is chosen so that the stationary standard deviation of g sampled at the updates is
/// exactly sigma: sigma_u = sigma sqrt((1 + phi) / (1 - phi)), phi = exp(-dt / tau).
/// Defaults: calm mean air, light turbulence (0.5 m/s horizontal, 0.25 m/s vertical, 3 s) --
/// ours; the paper's Gazebo runs give no wind.
struct WindParams {
  Vec3 mean_W_mps = Vec3::Zero();           ///< Mean wind, the velocity of the air in W [m/s].
  double gust_sigma_horizontal_mps = 0.5;   ///< Stationary gust std, north and east [m/s].
  double gust_sigma_vertical_mps = 0.25;    ///< Stationary gust std, down [m/s].
  double gust_tau_s = 3.0;                  ///< Gust correlation time [s].
  double gust_update_rate_hz = 10.0;        ///< Rate at which a new gust input is drawn [Hz].

  /// mean finite; sigmas >= 0; tau > 0; rate in (0, 1000).
  void validate(std::string_view prefix) const;
  /// Std of the held white input per axis that gives stationary std sigma [m/s].
  Vec3 held_input_sigma_mps() const;
};

/// Airframe and flight-controller parameters. Defaults: a Tarot-650-class quadrotor (650 mm,
/// ~3 kg) under PX4's default multicopter velocity-controller gains; docs/simulator.md gives the
/// source or the reasoning of every number.
struct QuadrotorParams {
  double mass_kg = 3.0;                       ///< Take-off mass [kg] (only scales forces in records).
  double thrust_to_weight = 2.0;              ///< Max total thrust / weight [-].
  double min_thrust_fraction = 0.06;          ///< Min thrust as a fraction of the max [-].
  double max_tilt_rad = deg2rad(35.0);        ///< Tilt limit of the controller [rad].
  double attitude_tau_s = 0.15;               ///< Roll/pitch first-order response to the setpoint [s].
  double yaw_rate_tau_s = 0.15;               ///< Yaw-rate first-order response [s].
  double thrust_tau_s = 0.05;                 ///< Motor / collective thrust response [s].
  double max_yaw_rate_radps = deg2rad(45.0);  ///< Yaw-rate command limit [rad/s] (PX4 MPC_YAWRAUTO_MAX).
  double max_horizontal_speed_mps = 12.0;     ///< |v_sp,xy| limit [m/s] (PX4 MPC_XY_VEL_MAX).
  double max_climb_speed_mps = 3.0;           ///< Up speed limit [m/s] (PX4 MPC_Z_VEL_MAX_UP).
  double max_descent_speed_mps = 1.5;         ///< Down speed limit [m/s] (PX4 MPC_Z_VEL_MAX_DN).
  /// Linear drag per unit mass on the air-relative velocity, world axes (N, E, D) [1/s].
  Vec3 drag_per_s{0.35, 0.35, 0.25};
  Vec3 vel_p_per_s{1.8, 1.8, 4.0};            ///< Velocity P gain [1/s] (MPC_XY/Z_VEL_P_ACC).
  Vec3 vel_i_per_s2{0.4, 0.4, 2.0};           ///< Velocity I gain [1/s^2] (MPC_XY/Z_VEL_I_ACC).
  /// Actual thrust = (1 + this) x the controller's thrust: a hover-thrust model error the
  /// vertical integrator must absorb (0: the controller knows the hover thrust).
  double thrust_error_fraction = 0.0;
  /// Landing-leg contact points in B [m] (below the centre of mass: +z).
  std::array<Vec3, 4> legs_B_m{{Vec3(0.25, 0.25, 0.2), Vec3(0.25, -0.25, 0.2),
                                Vec3(-0.25, -0.25, 0.2), Vec3(-0.25, 0.25, 0.2)}};

  /// Max specific thrust f_max = thrust_to_weight g [m/s^2].
  double max_specific_thrust() const { return thrust_to_weight * kGravity; }
  /// Min specific thrust [m/s^2].
  double min_specific_thrust() const { return min_thrust_fraction * max_specific_thrust(); }

  /// mass, taus, limits, gains positive; thrust_to_weight > 1 / cos(max_tilt) (it can hold
  /// altitude at the tilt limit); max_tilt in (0, 80 deg); min_thrust_fraction in [0, 0.5);
  /// drag, I gains >= 0; thrust_error_fraction in (-0.5, 0.5); legs finite.
  void validate(std::string_view prefix) const;
};

/// Named view of the 17 quadrotor states (see the file comment for the layout).
struct QuadrotorState {
  static constexpr int kStates = 17;
  enum Index : int { kP = 0, kV = 3, kRoll = 6, kPitch = 7, kYaw = 8, kYawRate = 9,
                     kThrust = 10, kInt = 11, kGust = 14 };

  Vec3 p_W_m = Vec3::Zero();            ///< Centre-of-mass position [m].
  Vec3 v_W_mps = Vec3::Zero();          ///< Velocity [m/s].
  Euler attitude_rad;                   ///< Roll, pitch, yaw of B in W [rad].
  double yaw_rate_radps = 0.0;          ///< d(yaw)/dt [rad/s].
  double specific_thrust_mps2 = kGravity;  ///< Thrust / mass [m/s^2].
  Vec3 vel_integral_mps2 = Vec3::Zero();   ///< Velocity-PI integral, acceleration units [m/s^2].
  Vec3 gust_W_mps = Vec3::Zero();       ///< Gust velocity of the air [m/s].

  void pack(double* y) const;
  static QuadrotorState unpack(const double* y);
  /// Hover at p_W with heading yaw: level, at rest, thrust = weight, zero integral and gust.
  static QuadrotorState hover(const Vec3& p_W_m, double yaw_rad);
};

/// The inputs held constant between control ticks.
struct QuadrotorInput {
  Vec4 command_W = Vec4::Zero();  ///< (v_north, v_east, v_down) [m/s], yaw rate [rad/s].
  Vec3 gust_input_W_mps = Vec3::Zero();  ///< Held white gust input u [m/s].
};

/// What the flight controller computes from a state and an input (for records and tests).
struct QuadrotorControl {
  Vec3 v_sp_W_mps = Vec3::Zero();        ///< Velocity setpoint after the speed limits [m/s].
  Vec3 a_sp_W_mps2 = Vec3::Zero();       ///< PI acceleration setpoint before saturation [m/s^2].
  Vec3 f_sp_W_mps2 = Vec3::Zero();       ///< Specific thrust vector after saturation (NED) [m/s^2].
  double thrust_sp_mps2 = kGravity;      ///< |f_sp| [m/s^2].
  double roll_sp_rad = 0.0, pitch_sp_rad = 0.0;  ///< Attitude setpoint [rad].
  double yaw_rate_sp_radps = 0.0;        ///< Clamped yaw-rate command [rad/s].
  Vec3 integral_rate_mps3 = Vec3::Zero();  ///< d(i)/dt after anti-windup [m/s^3].
  bool saturated_horizontal = false, saturated_vertical = false;
};

/// The quadrotor model: right-hand side, controller, leg positions. Stateless apart from its
/// parameters (the state lives in the integrator's vector).
class Quadrotor {
 public:
  static constexpr int kStates = QuadrotorState::kStates;

  /// Validates both parameter sets (prefixes "uav", "wind").
  Quadrotor(const QuadrotorParams& p, const WindParams& wind);

  /// The flight controller at state y (kStates doubles) under input u.
  QuadrotorControl control(const double* y, const QuadrotorInput& u) const;
  /// dy/dt at state y under input u (time-invariant: the input carries all time dependence).
  void rhs(const double* y, const QuadrotorInput& u, double* ydot) const;
  /// The state flying steadily at v_W_mps in the mean wind (no gust) with heading yaw: the
  /// integral holds the drag, attitude and thrust are their setpoints. An exact equilibrium of
  /// rhs() under the command (v_W_mps, 0) when no limit is active.
  QuadrotorState trim(const Vec3& p_W_m, const Vec3& v_W_mps, double yaw_rad) const;
  /// Air velocity at the vehicle (mean wind + gust state) [m/s].
  Vec3 wind_W_mps(const double* y) const;
  /// Position of leg i's contact point in W [m].
  Vec3 leg_W_m(const double* y, std::size_t i) const;

  /// Draws the next held gust input (3 standard normals from rng).
  template <class Rng>
  Vec3 draw_gust_input(Rng& rng) const {
    std::normal_distribution<double> n(0.0, 1.0);
    const double a = n(rng), b = n(rng), c = n(rng);
    return Vec3(gust_u_sigma_.x() * a, gust_u_sigma_.y() * b, gust_u_sigma_.z() * c);
  }
  /// Draws a gust from its stationary distribution (3 standard normals from rng).
  template <class Rng>
  Vec3 draw_stationary_gust(Rng& rng) const {
    std::normal_distribution<double> n(0.0, 1.0);
    const double a = n(rng), b = n(rng), c = n(rng);
    return Vec3(wind_.gust_sigma_horizontal_mps * a, wind_.gust_sigma_horizontal_mps * b,
                wind_.gust_sigma_vertical_mps * c);
  }

  const QuadrotorParams& params() const { return p_; }
  const WindParams& wind() const { return wind_; }

 private:
  QuadrotorParams p_;
  WindParams wind_;
  Vec3 gust_u_sigma_ = Vec3::Zero();
  double arw_gain_ = 0.0;  // 2 / K_p,xy  [s]
};

}  // namespace ffibvs::sim
