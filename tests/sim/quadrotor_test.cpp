// Quadrotor model (lib/sim/quadrotor.hpp) against closed forms: hover equilibrium, the vertical
// integrator absorbing a thrust model error, velocity steps (PI: no steady-state error; P only:
// the predicted drag error), tilt limit, drag terminal velocity, steady tilt in wind, trim
// equilibria, the gust process's stationary std, validate() keys.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "sim/cvode_integrator.hpp"
#include "sim/quadrotor.hpp"

using namespace ffibvs;
using namespace ffibvs::sim;

namespace {

using S = QuadrotorState;

/// The quadrotor under a held input, as a CVODE system.
struct QuadSystem {
  static constexpr int kStates = S::kStates;
  Quadrotor q;
  QuadrotorInput u;
  void rhs(double, const double* y, double* ydot) const { q.rhs(y, u, ydot); }
};

WindParams still_air() {
  WindParams w;
  w.gust_sigma_horizontal_mps = 0.0;
  w.gust_sigma_vertical_mps = 0.0;
  return w;
}

CvodeOptions tight() {
  CvodeOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  o.max_step_s = 0.02;
  o.max_steps = 1000000;
  return o;
}

/// Integrates from s0 under command cmd for T seconds; calls `each` every 10 ms.
S fly(const QuadrotorParams& p, const WindParams& w, const S& s0, const Vec4& cmd, double T,
      const std::function<void(double, const S&)>& each = {}) {
  std::vector<double> y0(S::kStates);
  s0.pack(y0.data());
  QuadrotorInput u;
  u.command_W = cmd;
  Cvode<QuadSystem> ode(QuadSystem{Quadrotor(p, w), u}, y0, 0.0, tight());
  const int n = static_cast<int>(std::round(T / 0.01));
  for (int k = 1; k <= n; ++k) {
    ode.advance_to(0.01 * k);
    if (each) each(0.01 * k, S::unpack(ode.y().data()));
  }
  return S::unpack(ode.y().data());
}

double tilt(const Euler& e) { return std::acos(std::cos(e.roll) * std::cos(e.pitch)); }

}  // namespace

TEST(Quadrotor, HoverIsAnEquilibriumWithThrustEqualToWeight) {
  const QuadrotorParams p;
  const Quadrotor q(p, still_air());
  for (double yaw : {0.0, 1.0, -2.5}) {
    const S s = S::hover(Vec3(3, -4, -20), yaw);
    double y[S::kStates], ydot[S::kStates];
    s.pack(y);
    q.rhs(y, QuadrotorInput{}, ydot);
    for (int i = 0; i < S::kStates; ++i) EXPECT_NEAR(ydot[i], 0.0, 1e-12) << "state " << i;
    const QuadrotorControl c = q.control(y, QuadrotorInput{});
    EXPECT_NEAR(c.thrust_sp_mps2 * p.mass_kg, p.mass_kg * kGravity, 1e-12);  // T = m g
    EXPECT_NEAR(c.roll_sp_rad, 0.0, 1e-15);
    EXPECT_NEAR(c.pitch_sp_rad, 0.0, 1e-15);
  }
  // A thrust 10 % too strong is not an equilibrium: the vehicle climbs at first.
  QuadrotorParams strong = p;
  strong.thrust_error_fraction = 0.1;
  const Quadrotor qs(strong, still_air());
  double y[S::kStates], ydot[S::kStates];
  S::hover(Vec3::Zero(), 0.0).pack(y);
  qs.rhs(y, QuadrotorInput{}, ydot);
  EXPECT_NEAR(ydot[S::kV + 2], -0.1 * kGravity, 1e-12);
}

TEST(Quadrotor, VerticalIntegratorAbsorbsThrustErrorClosedForm) {
  QuadrotorParams p;
  p.thrust_error_fraction = 0.1;
  const S end = fly(p, still_air(), S::hover(Vec3(0, 0, -10), 0.0), Vec4::Zero(), 40.0);
  // Actual thrust (1 + e) f_T = g, and f_T = g - i_z: i_z = g e / (1 + e).
  EXPECT_NEAR(end.vel_integral_mps2.z(), kGravity * 0.1 / 1.1, 1e-6);
  EXPECT_NEAR(end.v_W_mps.z(), 0.0, 1e-6);
  EXPECT_NEAR(end.specific_thrust_mps2 * 1.1, kGravity, 1e-6);
}

TEST(Quadrotor, VelocityStepSettlesWithoutSteadyStateErrorAndRespectsTiltLimit) {
  const QuadrotorParams p;
  double max_tilt = 0.0, max_overshoot = 0.0;
  const S end = fly(p, still_air(), S::hover(Vec3(0, 0, -10), 0.0), Vec4(5, 0, 0, 0), 60.0,
                    [&](double, const S& s) {
                      max_tilt = std::max(max_tilt, tilt(s.attitude_rad));
                      max_overshoot = std::max(max_overshoot, s.v_W_mps.x() - 5.0);
                    });
  EXPECT_NEAR(end.v_W_mps.x(), 5.0, 1e-4);  // the integral removes the drag error
  EXPECT_NEAR(end.v_W_mps.y(), 0.0, 1e-9);
  EXPECT_NEAR(end.v_W_mps.z(), 0.0, 1e-4);
  EXPECT_NEAR(end.vel_integral_mps2.x(), p.drag_per_s.x() * 5.0, 1e-4);  // it holds the drag
  EXPECT_LE(max_tilt, p.max_tilt_rad + 1e-6);
  EXPECT_LT(max_overshoot, 1.0);
  // Nose-down pitch, heading kept.
  EXPECT_LT(end.attitude_rad.pitch, 0.0);
  EXPECT_NEAR(end.attitude_rad.yaw, 0.0, 1e-12);

  // Without the integral the drag leaves the P-loop error k v_sp / (K_p + k).
  QuadrotorParams p_only = p;
  p_only.vel_i_per_s2 = Vec3::Zero();
  const S end_p = fly(p_only, still_air(), S::hover(Vec3(0, 0, -10), 0.0), Vec4(5, 0, 0, 0), 40.0);
  const double k = p.drag_per_s.x(), kp = p.vel_p_per_s.x();
  EXPECT_NEAR(5.0 - end_p.v_W_mps.x(), k * 5.0 / (kp + k), 1e-4);
}

TEST(Quadrotor, LargeStepIsTiltLimitedAndReachesDragTerminalVelocity) {
  QuadrotorParams p;
  p.max_horizontal_speed_mps = 100.0;  // let the drag, not the speed limit, stop it
  double max_tilt = 0.0, max_abs_vz = 0.0;
  const S end = fly(p, still_air(), S::hover(Vec3(0, 0, -50), 0.0), Vec4(40, 0, 0, 0), 60.0,
                    [&](double t, const S& s) {
                      max_tilt = std::max(max_tilt, tilt(s.attitude_rad));
                      if (t > 5.0) max_abs_vz = std::max(max_abs_vz, std::abs(s.v_W_mps.z()));
                    });
  EXPECT_LE(max_tilt, p.max_tilt_rad + 1e-6);
  EXPECT_NEAR(max_tilt, p.max_tilt_rad, 1e-3);  // it does use the full tilt
  // Altitude held at the tilt limit: horizontal specific force g tan(tilt) = drag k v.
  const double v_term = kGravity * std::tan(p.max_tilt_rad) / p.drag_per_s.x();
  EXPECT_NEAR(end.v_W_mps.x(), v_term, 1e-3);
  EXPECT_LT(max_abs_vz, 0.05);
  // Tracking anti-windup: the integral settles where e - (2 / K_p) (a_sp - f_xy) = 0 with
  // a_sp = K_p e + i, i.e. i = f_xy - K_p e / 2 (finite, instead of growing without bound).
  const double e = 40.0 - v_term, f_xy = kGravity * std::tan(p.max_tilt_rad);
  EXPECT_NEAR(end.vel_integral_mps2.x(), f_xy - p.vel_p_per_s.x() * e / 2.0, 1e-3);
}

TEST(Quadrotor, SteadyTiltInConstantWindMatchesDrag) {
  const QuadrotorParams p;
  WindParams w = still_air();
  w.mean_W_mps = Vec3(0.0, 5.0, 0.0);  // air moving east
  const S end = fly(p, w, S::hover(Vec3(0, 0, -10), 0.0), Vec4::Zero(), 60.0);
  EXPECT_NEAR(end.v_W_mps.norm(), 0.0, 1e-5);
  // Drag pushes east with k w; thrust must lean west: roll = -atan(k w / g).
  EXPECT_NEAR(end.attitude_rad.roll, -std::atan(p.drag_per_s.y() * 5.0 / kGravity), 1e-6);
  EXPECT_NEAR(end.attitude_rad.pitch, 0.0, 1e-6);
}

TEST(Quadrotor, TrimIsAnExactEquilibrium) {
  QuadrotorParams p;
  p.thrust_error_fraction = -0.05;
  WindParams w = still_air();
  w.mean_W_mps = Vec3(2.0, -1.0, 0.0);
  const Quadrotor q(p, w);
  for (const Vec3& v : {Vec3(5.14, 0, 0), Vec3(0, 0, 0.5), Vec3(-3, 4, -1)}) {
    const S s = q.trim(Vec3(1, 2, -3), v, 0.7);
    double y[S::kStates], ydot[S::kStates];
    s.pack(y);
    QuadrotorInput u;
    u.command_W.head<3>() = v;
    q.rhs(y, u, ydot);
    for (int i = 0; i < S::kStates; ++i) {
      const double expected = i < 3 ? v[i] : 0.0;  // p' = v, everything else at rest
      EXPECT_NEAR(ydot[i], expected, 1e-12) << "state " << i << " v " << v.transpose();
    }
  }
}

TEST(Quadrotor, YawRateFollowsFirstOrderResponseAndLimit) {
  const QuadrotorParams p;
  const double r_cmd = 0.3;
  const S end = fly(p, still_air(), S::hover(Vec3::Zero(), 0.0), Vec4(0, 0, 0, r_cmd), 0.3);
  EXPECT_NEAR(end.yaw_rate_radps, r_cmd * (1.0 - std::exp(-0.3 / p.yaw_rate_tau_s)), 1e-8);
  const double tau = p.yaw_rate_tau_s;  // yaw = r (t - tau (1 - e^(-t/tau)))
  EXPECT_NEAR(end.attitude_rad.yaw, r_cmd * (0.3 - tau * (1.0 - std::exp(-0.3 / tau))), 1e-8);
  const S lim = fly(p, still_air(), S::hover(Vec3::Zero(), 0.0), Vec4(0, 0, 0, 10.0), 3.0);
  EXPECT_NEAR(lim.yaw_rate_radps, p.max_yaw_rate_radps, 1e-6);
}

TEST(Quadrotor, GustHeldInputGivesTheStationaryStd) {
  WindParams w;
  w.gust_sigma_horizontal_mps = 1.2;
  w.gust_sigma_vertical_mps = 0.4;
  w.gust_tau_s = 2.0;
  w.gust_update_rate_hz = 10.0;
  const Quadrotor q(QuadrotorParams{}, w);
  // The right-hand side of the gust states is (u - g) / tau.
  double y[S::kStates], ydot[S::kStates];
  S s = S::hover(Vec3::Zero(), 0.0);
  s.gust_W_mps = Vec3(0.3, -0.2, 0.1);
  s.pack(y);
  QuadrotorInput u;
  u.gust_input_W_mps = Vec3(1.0, 2.0, -1.0);
  q.rhs(y, u, ydot);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(ydot[S::kGust + i], (u.gust_input_W_mps[i] - s.gust_W_mps[i]) / w.gust_tau_s, 1e-15);
  // Its exact solution over one update interval, driven by draw_gust_input(): stationary std.
  const double phi = std::exp(-0.1 / w.gust_tau_s);
  std::mt19937_64 rng(5);
  Vec3 g = q.draw_stationary_gust(rng);
  Vec3 sum2 = Vec3::Zero();
  const int n = 400000;
  for (int k = 0; k < n; ++k) {
    g = phi * g + (1.0 - phi) * q.draw_gust_input(rng);
    sum2 += g.cwiseProduct(g);
  }
  const Vec3 sd = (sum2 / n).cwiseSqrt();
  // n / (2 tau rate) ~ 10000 independent samples: 2 % is > 2 sigma of the estimate.
  EXPECT_NEAR(sd.x(), 1.2, 0.03 * 1.2);
  EXPECT_NEAR(sd.y(), 1.2, 0.03 * 1.2);
  EXPECT_NEAR(sd.z(), 0.4, 0.03 * 0.4);
}

TEST(Quadrotor, LegsAreWhereTheBodyFrameSays) {
  const Quadrotor q(QuadrotorParams{}, still_air());
  S s = S::hover(Vec3(1, 2, -3), kPi / 2);  // nose east
  double y[S::kStates];
  s.pack(y);
  // Leg 0 at (+0.25 forward, +0.25 right, +0.2 down): forward = east, right = south.
  const Vec3 l = q.leg_W_m(y, 0);
  EXPECT_NEAR(l.x(), 1.0 - 0.25, 1e-12);
  EXPECT_NEAR(l.y(), 2.0 + 0.25, 1e-12);
  EXPECT_NEAR(l.z(), -3.0 + 0.2, 1e-12);
}

TEST(QuadrotorParams, ValidateNamesTheKey) {
  const auto expect_key = [](const std::function<void(QuadrotorParams&)>& f, const std::string& key) {
    QuadrotorParams p;
    f(p);
    try {
      p.validate("uav");
      ADD_FAILURE() << "no throw for " << key;
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.key(), key);
    }
  };
  QuadrotorParams{}.validate("uav");
  expect_key([](auto& p) { p.mass_kg = 0; }, "uav.mass_kg");
  expect_key([](auto& p) { p.max_tilt_rad = 1.5; }, "uav.max_tilt_rad");
  expect_key([](auto& p) { p.thrust_to_weight = 1.1; }, "uav.thrust_to_weight");  // < 1/cos(35 deg)
  expect_key([](auto& p) { p.min_thrust_fraction = 0.5; }, "uav.min_thrust_fraction");
  expect_key([](auto& p) { p.min_thrust_fraction = -0.1; }, "uav.min_thrust_fraction");
  expect_key([](auto& p) { p.attitude_tau_s = 0; }, "uav.attitude_tau_s");
  expect_key([](auto& p) { p.yaw_rate_tau_s = -1; }, "uav.yaw_rate_tau_s");
  expect_key([](auto& p) { p.thrust_tau_s = NAN; }, "uav.thrust_tau_s");
  expect_key([](auto& p) { p.max_yaw_rate_radps = 0; }, "uav.max_yaw_rate_radps");
  expect_key([](auto& p) { p.max_horizontal_speed_mps = 0; }, "uav.max_horizontal_speed_mps");
  expect_key([](auto& p) { p.max_climb_speed_mps = 0; }, "uav.max_climb_speed_mps");
  expect_key([](auto& p) { p.max_descent_speed_mps = 0; }, "uav.max_descent_speed_mps");
  expect_key([](auto& p) { p.drag_per_s.y() = -0.1; }, "uav.drag_per_s[1]");
  expect_key([](auto& p) { p.vel_p_per_s.z() = 0; }, "uav.vel_p_per_s[2]");
  expect_key([](auto& p) { p.vel_i_per_s2.x() = -1; }, "uav.vel_i_per_s2[0]");
  expect_key([](auto& p) { p.thrust_error_fraction = 0.5; }, "uav.thrust_error_fraction");
  expect_key([](auto& p) { p.legs_B_m[2].x() = NAN; }, "uav.legs_B_m[2]");
}

TEST(WindParams, ValidateNamesTheKey) {
  const auto expect_key = [](const std::function<void(WindParams&)>& f, const std::string& key) {
    WindParams p;
    f(p);
    try {
      p.validate("wind");
      ADD_FAILURE() << "no throw for " << key;
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.key(), key);
    }
  };
  WindParams{}.validate("wind");
  expect_key([](auto& p) { p.mean_W_mps.x() = NAN; }, "wind.mean_W_mps");
  expect_key([](auto& p) { p.gust_sigma_horizontal_mps = -1; }, "wind.gust_sigma_horizontal_mps");
  expect_key([](auto& p) { p.gust_sigma_vertical_mps = -1; }, "wind.gust_sigma_vertical_mps");
  expect_key([](auto& p) { p.gust_tau_s = 0; }, "wind.gust_tau_s");
  expect_key([](auto& p) { p.gust_update_rate_hz = 0; }, "wind.gust_update_rate_hz");
}
