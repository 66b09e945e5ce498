// Tests of ship motion model B: vessel coefficients, Froude-Krylov excitation, the integrated
// response against closed-form transfer functions and an independent RK4, and WaveShipMotion.
#include "sim/ship_dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace ffibvs::sim {
namespace {

using cd = std::complex<double>;

VesselParams linear_vessel() {
  VesselParams v;
  v.roll_quadratic_damping = 0.0;
  return v;
}

TEST(VesselParams, DefaultVesselHasDocumentedNaturalPeriodsAndDamping) {
  const VesselParams v;
  const auto c = ShipDynamics::coefficients(v);
  // Independent evaluation of the documented formulas.
  const double rho = v.water_density_kgpm3, g = kGravity;
  const double vol = v.block_coefficient * v.length_m * v.beam_m * v.draft_m;
  const double T3 = 2 * kPi * std::sqrt((1 + v.heave_added_mass_ratio) * rho * vol /
                                        (rho * g * v.waterplane_coefficient * v.length_m * v.beam_m));
  const double kxx = v.roll_gyradius_ratio * v.beam_m, kyy = v.pitch_gyradius_ratio * v.length_m;
  const double T4 = 2 * kPi * kxx * std::sqrt((1 + v.roll_added_inertia_ratio) / (g * v.gm_t_m));
  const double T5 = 2 * kPi * kyy * std::sqrt((1 + v.pitch_added_inertia_ratio) / (g * v.gm_l_m));
  EXPECT_NEAR(c[ShipDynamics::kZ].natural_period_s(), T3, 1e-12);
  EXPECT_NEAR(c[ShipDynamics::kPhi].natural_period_s(), T4, 1e-12);
  EXPECT_NEAR(c[ShipDynamics::kTheta].natural_period_s(), T5, 1e-12);
  // The brief's ranges for a 40-60 m ship.
  EXPECT_GE(T3, 5.0);
  EXPECT_LE(T3, 7.0);
  EXPECT_GE(T4, 7.0);
  EXPECT_LE(T4, 9.0);
  EXPECT_GE(T5, 5.0);
  EXPECT_LE(T5, 6.0);
  // IMO 2008 IS Code weather criterion: T = 2 C B / sqrt(GM), C = 0.373 + 0.023 B/d - 0.043 L/100.
  const double C = 0.373 + 0.023 * v.beam_m / v.draft_m - 0.043 * v.length_m / 100.0;
  EXPECT_NEAR(T4, 2 * C * v.beam_m / std::sqrt(v.gm_t_m), 0.05 * T4);
  EXPECT_NEAR(c[ShipDynamics::kZ].damping_ratio(), v.heave_damping_ratio, 1e-12);
  EXPECT_NEAR(c[ShipDynamics::kPhi].damping_ratio(), v.roll_damping_ratio, 1e-12);
  EXPECT_NEAR(c[ShipDynamics::kTheta].damping_ratio(), v.pitch_damping_ratio, 1e-12);
  EXPECT_NEAR(c[ShipDynamics::kPhi].quadratic_damping,
              v.roll_quadratic_damping * (1 + v.roll_added_inertia_ratio) * rho * vol * kxx * kxx, 1e-6);
  EXPECT_NEAR(v.mass_kg() / 1000.0, 1979.0, 1.0);  // ~1980 t
}

TEST(VesselParams, ValidateNamesTheKey) {
  auto k = [](auto mutate) {
    VesselParams v;
    mutate(v);
    try {
      v.validate("ship.vessel");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("no throw");
  };
  EXPECT_EQ(k([](VesselParams&) {}), "no throw");
  EXPECT_EQ(k([](VesselParams& v) { v.length_m = 0; }), "ship.vessel.length_m");
  EXPECT_EQ(k([](VesselParams& v) { v.beam_m = -1; }), "ship.vessel.beam_m");
  EXPECT_EQ(k([](VesselParams& v) { v.draft_m = NAN; }), "ship.vessel.draft_m");
  EXPECT_EQ(k([](VesselParams& v) { v.block_coefficient = 1.2; }), "ship.vessel.block_coefficient");
  EXPECT_EQ(k([](VesselParams& v) { v.waterplane_coefficient = 0; }), "ship.vessel.waterplane_coefficient");
  EXPECT_EQ(k([](VesselParams& v) { v.gm_t_m = 0; }), "ship.vessel.gm_t_m");
  EXPECT_EQ(k([](VesselParams& v) { v.gm_l_m = -3; }), "ship.vessel.gm_l_m");
  EXPECT_EQ(k([](VesselParams& v) { v.roll_gyradius_ratio = 1; }), "ship.vessel.roll_gyradius_ratio");
  EXPECT_EQ(k([](VesselParams& v) { v.pitch_gyradius_ratio = 0; }), "ship.vessel.pitch_gyradius_ratio");
  EXPECT_EQ(k([](VesselParams& v) { v.heave_added_mass_ratio = -0.1; }), "ship.vessel.heave_added_mass_ratio");
  EXPECT_EQ(k([](VesselParams& v) { v.roll_added_inertia_ratio = -1; }), "ship.vessel.roll_added_inertia_ratio");
  EXPECT_EQ(k([](VesselParams& v) { v.pitch_added_inertia_ratio = INFINITY; }),
            "ship.vessel.pitch_added_inertia_ratio");
  EXPECT_EQ(k([](VesselParams& v) { v.heave_damping_ratio = -0.1; }), "ship.vessel.heave_damping_ratio");
  EXPECT_EQ(k([](VesselParams& v) { v.roll_damping_ratio = 3; }), "ship.vessel.roll_damping_ratio");
  EXPECT_EQ(k([](VesselParams& v) { v.pitch_damping_ratio = NAN; }), "ship.vessel.pitch_damping_ratio");
  EXPECT_EQ(k([](VesselParams& v) { v.heave_quadratic_damping = -1; }), "ship.vessel.heave_quadratic_damping");
  EXPECT_EQ(k([](VesselParams& v) { v.roll_quadratic_damping = -1; }), "ship.vessel.roll_quadratic_damping");
  EXPECT_EQ(k([](VesselParams& v) { v.pitch_quadratic_damping = -1; }), "ship.vessel.pitch_quadratic_damping");
  EXPECT_EQ(k([](VesselParams& v) { v.water_density_kgpm3 = 0; }), "ship.vessel.water_density_kgpm3");
}

/// Froude-Krylov force and moments on the bottom (depth d) of a box L x B by direct 2-D
/// quadrature of the undisturbed dynamic pressure rho g zeta e^{-k d}: per unit amplitude, complex
/// (F = Re(G a e^{i theta})), in the model's signs: heave (down) -int p, roll (starboard down)
/// -int y p, pitch (bow up) +int x p.
std::array<cd, 3> box_quadrature(const WaveComponent& w, double L, double B, double d, double rho) {
  const int n = 400;
  const double kx = w.k_radpm * std::cos(w.beta_rad), ky = w.k_radpm * std::sin(w.beta_rad);
  cd F{}, K{}, M{};
  const double dx = L / n, dy = B / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = -0.5 * L + (i + 0.5) * dx, y = -0.5 * B + (j + 0.5) * dy;
      const cd z = std::polar(1.0, -(kx * x + ky * y)) * (dx * dy);  // zeta(x, y) / (a e^{i theta})
      F -= z;
      K -= y * z;
      M += x * z;
    }
  const double rg = rho * kGravity * std::exp(-w.k_radpm * d);
  return {rg * F, rg * K, rg * M};
}

TEST(ShipDynamics, FroudeKrylovGainMatchesBoxPressureQuadrature) {
  VesselParams v;
  const double L = v.length_m, B = v.beam_m;
  // The model scales the box integrals to the ship: A_wp = C_WP L B, and the moments by
  // vol GM / I_box (so that long waves give C44 * slope, C55 * slope).
  const double I_T = L * B * B * B / 12.0, I_L = B * L * L * L / 12.0;
  const double heave_scale = v.waterplane_coefficient;
  const double roll_scale = v.volume_m3() * v.gm_t_m / I_T;
  const double pitch_scale = v.volume_m3() * v.gm_l_m / I_L;
  for (double omega : {0.3, 0.7, 1.2, 2.0})
    for (double beta : {kPi, 0.75 * kPi, 0.5 * kPi, 0.2, -2.0}) {
      WaveComponent w;
      w.omega_radps = omega;
      w.k_radpm = omega * omega / kGravity;
      w.beta_rad = beta;
      const auto G = ShipDynamics::froude_krylov_gain(w, v);
      const auto Q = box_quadrature(w, L, B, v.volume_m3() / v.waterplane_area_m2(), v.water_density_kgpm3);
      // Midpoint-rule error ~ (k h)^2 / 24 < 1e-4 of the natural scales rho g L B (x arm).
      const double tol_F = 2e-4 * v.water_density_kgpm3 * kGravity * L * B;
      EXPECT_LT(std::abs(G[0] - heave_scale * Q[0]), tol_F) << omega << " " << beta;
      EXPECT_LT(std::abs(G[1] - roll_scale * Q[1]), tol_F * B / 2) << omega << " " << beta;
      EXPECT_LT(std::abs(G[2] - pitch_scale * Q[2]), tol_F * L / 2) << omega << " " << beta;
      // Not vacuous: the quadrature is far from zero in some DOF for every case.
      EXPECT_GT(std::abs(Q[0]) + std::abs(Q[1]) / B + std::abs(Q[2]) / L, 50 * tol_F);
    }
  // Long waves: heave force -> -rho g A_wp (crest under the ship pushes it up, z is down),
  // roll/pitch moments -> C44, C55 times the wave slope.
  WaveComponent lw;
  lw.omega_radps = 0.005;
  lw.k_radpm = 0.005 * 0.005 / kGravity;
  lw.beta_rad = 0.75 * kPi;
  const auto G = ShipDynamics::froude_krylov_gain(lw, v);
  const auto c = ShipDynamics::coefficients(v);
  EXPECT_NEAR(G[0].real() / -c[0].stiffness, 1.0, 1e-5);
  EXPECT_NEAR(G[1].imag() / (c[1].stiffness * lw.k_radpm * std::sin(lw.beta_rad)), 1.0, 1e-5);
  EXPECT_NEAR(G[2].imag() / (-c[2].stiffness * lw.k_radpm * std::cos(lw.beta_rad)), 1.0, 1e-5);
}

/// Least-squares fit of a cos(w t) + b sin(w t) + c to samples; returns a - i b, i.e. the
/// complex amplitude X with x(t) = Re(X e^{i w t}).
cd fit_sinusoid(const std::vector<double>& t, const std::vector<double>& x, double w) {
  // Normal equations of the 3-parameter model.
  double A[3][3] = {}, r[3] = {};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double f[3] = {std::cos(w * t[i]), std::sin(w * t[i]), 1.0};
    for (int p = 0; p < 3; ++p) {
      r[p] += f[p] * x[i];
      for (int q = 0; q < 3; ++q) A[p][q] += f[p] * f[q];
    }
  }
  Eigen::Matrix3d M;
  Eigen::Vector3d rhs;
  for (int p = 0; p < 3; ++p) {
    rhs(p) = r[p];
    for (int q = 0; q < 3; ++q) M(p, q) = A[p][q];
  }
  const Eigen::Vector3d s = M.ldlt().solve(rhs);
  return {s(0), -s(1)};
}

/// Earth-frame wave frequency with encounter frequency we for heading beta (|cos beta| > 0,
/// waves from ahead): we = w + w^2 U |cos beta| / g.
double omega_for_encounter(double we, double U, double beta) {
  const double c = -U * std::cos(beta) / kGravity;
  return (-1.0 + std::sqrt(1.0 + 4.0 * c * we)) / (2.0 * c);
}

TEST(ShipDynamics, SteadyStateResponseToOneWaveMatchesTheTransferFunction) {
  const VesselParams v = linear_vessel();
  const auto coeffs = ShipDynamics::coefficients(v);
  const double U = 5.14, beta = 0.75 * kPi;
  // Encounter frequency at each DOF's resonance (where damping errors show most) and off it.
  const double targets[] = {coeffs[0].natural_frequency_radps(), coeffs[1].natural_frequency_radps(),
                            coeffs[2].natural_frequency_radps(), 0.6 * coeffs[1].natural_frequency_radps(),
                            1.6 * coeffs[0].natural_frequency_radps()};
  for (double we : targets) {
    WaveComponent w;
    w.omega_radps = omega_for_encounter(we, U, beta);
    w.amplitude_m = 0.5;
    w.phase_rad = 0.4;
    w.beta_rad = beta;
    const WaveField field(std::vector<WaveComponent>{w}, U);
    ASSERT_NEAR(field.components()[0].omega_e_radps, we, 1e-12);
    Cvode<ShipDynamics> ode(ShipDynamics::make(v, field), std::array<double, 6>{}, 0.0);  // at rest
    // Transients decay as exp(-zeta wn t); the slowest (roll, zeta 0.05) is < 1e-6 after 400 s.
    const double period = 2.0 * kPi / we, t_end = 400.0 + 6.0 * period;
    std::vector<double> ts;
    std::vector<std::vector<double>> xs(3);
    for (int k = 0;; ++k) {
      const double t = 400.0 + k * period / 50.0;
      if (t > t_end) break;
      ode.advance_to(t);
      ts.push_back(t);
      for (int j = 0; j < 3; ++j) xs[static_cast<std::size_t>(j)].push_back(ode.y()[j]);
    }
    const auto G = ShipDynamics::froude_krylov_gain(field.components()[0], v);
    for (int j = 0; j < 3; ++j) {
      const cd X_ref = coeffs[static_cast<std::size_t>(j)].transfer(we) * G[static_cast<std::size_t>(j)] *
                       w.amplitude_m * std::polar(1.0, w.phase_rad);
      const cd X = fit_sinusoid(ts, xs[static_cast<std::size_t>(j)], we);
      EXPECT_NEAR(std::abs(X) / std::abs(X_ref), 1.0, 0.01) << "dof " << j << " we " << we;
      EXPECT_NEAR(std::arg(X / X_ref), 0.0, 0.01) << "dof " << j << " we " << we;
    }
  }
}

TEST(ShipDynamics, LinearSteadyStateStartHasNoTransient) {
  WaveMotionParams p;
  p.vessel = linear_vessel();
  p.waves.n_components = 30;
  WaveShipMotion m(p);
  std::array<double, 6> y{};
  double max_err[3] = {0, 0, 0}, max_val[3] = {0, 0, 0};
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.1 * k;
    std::array<double, kDofs> x{}, xd{};
    m.dof(t, x, xd);
    m.dynamics().linear_steady_state(t, y.data());
    const double got[3] = {x[kHeave], x[kRoll], x[kPitch]};
    for (int j = 0; j < 3; ++j) {
      max_err[j] = std::max(max_err[j], std::abs(got[j] - y[static_cast<std::size_t>(j)]));
      max_val[j] = std::max(max_val[j], std::abs(y[static_cast<std::size_t>(j)]));
    }
    EXPECT_NEAR(xd[kHeave], y[3], 1e-5);
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_GT(max_val[j], 1e-3) << j;  // the motion is not trivially small
    EXPECT_LT(max_err[j], 1e-5 * std::max(1.0, max_val[j])) << j;
  }
}

/// Roll-only free decay reference: RK4, step 1e-3 s, on phi'' = -(B phi' + Bq phi'|phi'| + C phi)/(I+A).
std::vector<double> rk4_roll_decay(const DofCoefficients& c, double phi0, double t_end, double out_dt) {
  const double h = 1e-3;
  const double I = c.inertia + c.added;
  auto f = [&](double phi, double r, double& dphi, double& dr) {
    dphi = r;
    dr = -(c.damping * r + c.quadratic_damping * r * std::abs(r) + c.stiffness * phi) / I;
  };
  std::vector<double> out{phi0};
  double phi = phi0, r = 0.0;
  const int per_out = static_cast<int>(std::lround(out_dt / h));
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int i = 1; i <= n; ++i) {
    double k1p, k1r, k2p, k2r, k3p, k3r, k4p, k4r;
    f(phi, r, k1p, k1r);
    f(phi + 0.5 * h * k1p, r + 0.5 * h * k1r, k2p, k2r);
    f(phi + 0.5 * h * k2p, r + 0.5 * h * k2r, k3p, k3r);
    f(phi + h * k3p, r + h * k3r, k4p, k4r);
    phi += h / 6.0 * (k1p + 2 * k2p + 2 * k3p + k4p);
    r += h / 6.0 * (k1r + 2 * k2r + 2 * k3r + k4r);
    if (i % per_out == 0) out.push_back(phi);
  }
  return out;
}

/// Successive positive peaks of a sampled signal.
std::vector<double> peaks(const std::vector<double>& x) {
  std::vector<double> p;
  for (std::size_t i = 1; i + 1 < x.size(); ++i)
    if (x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0) p.push_back(x[i]);
  return p;
}

TEST(ShipDynamics, RollFreeDecayWithQuadraticDampingMatchesRk4AndDecaysFaster) {
  const double phi0 = deg2rad(15.0), t_end = 60.0, dt = 0.05;
  std::vector<std::vector<double>> runs;
  for (double bq : {0.7, 0.0}) {
    VesselParams v;
    v.roll_quadratic_damping = bq;
    ShipDynamics d;
    d.dof = ShipDynamics::coefficients(v);  // no excitation: free decay
    std::array<double, 6> y0{};
    y0[ShipDynamics::kPhi] = phi0;
    Cvode<ShipDynamics> ode(d, y0, 0.0);
    const std::vector<double> ref = rk4_roll_decay(d.dof[ShipDynamics::kPhi], phi0, t_end, dt);
    std::vector<double> phi{phi0};
    double max_err = 0.0;
    for (std::size_t k = 1; k < ref.size(); ++k) {
      ode.advance_to(k * dt);
      phi.push_back(ode.y()[ShipDynamics::kPhi]);
      max_err = std::max(max_err, std::abs(phi.back() - ref[k]));
      EXPECT_EQ(ode.y()[ShipDynamics::kZ], 0.0);  // uncoupled: heave stays at rest
    }
    EXPECT_LT(max_err, 1e-6) << "bq = " << bq;
    runs.push_back(phi);
  }
  const std::vector<double> pq = peaks(runs[0]), pl = peaks(runs[1]);
  ASSERT_GE(pq.size(), 4u);
  ASSERT_GE(pl.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_LT(pq[i], pl[i]) << "peak " << i;
  // Linear decay: peak ratio exp(-2 pi zeta / sqrt(1 - zeta^2)) per cycle.
  const double zeta = VesselParams{}.roll_damping_ratio;
  EXPECT_NEAR(pl[1] / pl[0], std::exp(-2 * kPi * zeta / std::sqrt(1 - zeta * zeta)), 2e-3);
  // Quadratic damping is strongest at large amplitude: the per-cycle ratio rises toward linear.
  EXPECT_LT(pq[1] / pq[0], pq[3] / pq[2]);
  EXPECT_LT(pq[0] / phi0, 0.8 * pl[0] / phi0);
}

TEST(ShipDynamics, RollQuadraticDampingMatchesTheEnergyBalance) {
  // Pure quadratic damping, small: energy lost per cycle Bq phi_a^3 w^2 (8/3) gives the amplitude
  // decrement (8/3) (Bq / (I + A)) phi_a^2 per cycle -- the relation behind the documented
  // "roll_quadratic_damping = 0.7 adds ~0.05 to zeta at 10 deg" (zeta_q = 4 bq phi_a / (3 pi)).
  VesselParams v;
  ShipDynamics d;
  d.dof = ShipDynamics::coefficients(v);
  DofCoefficients& roll = d.dof[ShipDynamics::kPhi];
  const double bq = 0.05, phi0 = deg2rad(10.0);
  roll.damping = 0.0;
  roll.quadratic_damping = bq * (roll.inertia + roll.added);
  std::array<double, 6> y0{};
  y0[ShipDynamics::kPhi] = phi0;
  CvodeOptions o;
  o.rtol = 1e-11;
  o.atol = 1e-13;
  Cvode<ShipDynamics> ode(d, y0, 0.0, o);
  const double T = roll.natural_period_s(), dt = 1e-3;
  double best = 0.0;
  for (double t = 0.75 * T; t < 1.25 * T; t += dt) {  // the first peak after one cycle
    ode.advance_to(t);
    best = std::max(best, ode.y()[ShipDynamics::kPhi]);
  }
  const double predicted = (8.0 / 3.0) * bq * phi0 * phi0;
  EXPECT_NEAR(phi0 - best, predicted, 0.05 * predicted);
  EXPECT_NEAR(4.0 * 0.7 * deg2rad(10.0) / (3.0 * kPi), 0.05, 0.005);  // the documented figure
}

TEST(WaveShipMotion, ResponseVarianceMatchesLinearSpectralTheory) {
  // Linear system: variance of DOF j = sum_i |H_j(w_e,i) F_j,i|^2 / 2 over the components.
  WaveMotionParams p;
  p.vessel = linear_vessel();
  p.waves.n_components = 120;
  p.waves.seed = 3;
  WaveShipMotion m(p);
  const auto& d = m.dynamics();
  double var_ref[3] = {0, 0, 0};
  for (std::size_t i = 0; i < d.excitation.terms().size(); ++i)
    for (int j = 0; j < 3; ++j)
      var_ref[j] += 0.5 * std::norm(d.dof[static_cast<std::size_t>(j)].transfer(d.excitation.terms()[i].omega_e_radps) *
                                    d.excitation.complex_amplitude(i, j));
  double s[3] = {0, 0, 0}, s2[3] = {0, 0, 0};
  const int n = 18000;  // 30 min at 0.1 s
  for (int k = 0; k < n; ++k) {
    std::array<double, kDofs> x{}, xd{};
    m.dof(0.1 * k, x, xd);
    const double v3[3] = {x[kHeave], x[kRoll], x[kPitch]};
    for (int j = 0; j < 3; ++j) {
      s[j] += v3[j];
      s2[j] += v3[j] * v3[j];
    }
  }
  for (int j = 0; j < 3; ++j) {
    const double var = s2[j] / n - (s[j] / n) * (s[j] / n);
    EXPECT_NEAR(var / var_ref[j], 1.0, 0.1) << "dof " << j;
  }
  // Plausibility at sea state 4, bow-quartering seas: significant amplitudes 2 sigma.
  EXPECT_GT(2.0 * std::sqrt(var_ref[1]), deg2rad(1.0));   // roll
  EXPECT_LT(2.0 * std::sqrt(var_ref[1]), deg2rad(15.0));
  EXPECT_GT(2.0 * std::sqrt(var_ref[0]), 0.2);            // heave [m]
  EXPECT_LT(2.0 * std::sqrt(var_ref[0]), 1.5);
}

TEST(WaveShipMotion, QuadraticRollDampingLowersRollVariance) {
  WaveMotionParams p;
  p.waves.n_components = 80;
  p.waves.wave_heading_rad = deg2rad(100.0);  // near beam seas: large roll
  double var[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    p.vessel.roll_quadratic_damping = run == 0 ? 0.7 : 0.0;
    WaveShipMotion m(p);
    double s = 0, s2 = 0;
    for (int k = 0; k < 6000; ++k) {
      std::array<double, kDofs> x{}, xd{};
      m.dof(0.1 * k, x, xd);
      s += x[kRoll];
      s2 += x[kRoll] * x[kRoll];
    }
    var[run] = s2 / 6000 - (s / 6000) * (s / 6000);
  }
  EXPECT_LT(var[0], 0.8 * var[1]);
}

TEST(WaveShipMotion, StateVelocitiesAreDerivativesOfPositions) {
  WaveMotionParams p;
  p.heading_rad = 0.6;
  p.p0_W_m = Vec3(10.0, -5.0, 0.0);
  WaveShipMotion m(p);
  const double h = 5e-3;
  for (double t : {5.0, 17.3, 42.0}) {
    const ShipState a = m.state(t - h), b = m.state(t), c = m.state(t + h);
    const Vec3 v_fd = (c.p_W_m - a.p_W_m) / (2 * h);
    EXPECT_LT((v_fd - b.v_W_mps).norm(), 1e-4) << t;
    const Vec3 r_fd((c.attitude_rad.roll - a.attitude_rad.roll) / (2 * h),
                    (c.attitude_rad.pitch - a.attitude_rad.pitch) / (2 * h),
                    (c.attitude_rad.yaw - a.attitude_rad.yaw) / (2 * h));
    EXPECT_LT((r_fd - b.euler_rates_radps).norm(), 1e-4) << t;
    // Mean path: along the heading at U.
    const Vec3 along(std::cos(0.6), std::sin(0.6), 0.0);
    EXPECT_NEAR((b.p_W_m - p.p0_W_m).dot(along), p.speed_mps * t, 3.0);
  }
  EXPECT_THROW(m.state(1.0), std::invalid_argument);  // backwards in time
  EXPECT_EQ(m.time_s(), 42.0 + h);
}

TEST(WaveShipMotion, CalmSeaIsAStraightLine) {
  WaveMotionParams p = WaveMotionParams::from_sea_state(0);
  WaveShipMotion m(p);
  for (double t : {0.0, 10.0, 100.0}) {
    const ShipState s = m.state(t);
    EXPECT_NEAR(s.p_W_m.x(), p.speed_mps * t, 1e-12);
    EXPECT_EQ(s.p_W_m.y(), 0.0);
    EXPECT_EQ(s.p_W_m.z(), 0.0);
    EXPECT_EQ(s.attitude_rad.roll, 0.0);
    EXPECT_EQ(s.attitude_rad.pitch, 0.0);
    EXPECT_EQ(s.attitude_rad.yaw, 0.0);
  }
}

/// A "world" system: the ship's states followed by one more (a clock).
struct World {
  static constexpr int kStates = ShipDynamics::kStates + 1;
  ShipDynamics ship;
  void rhs(double t, const double* y, double* yd) const {
    ship.rhs(t, y, yd);
    yd[ShipDynamics::kStates] = 1.0;
  }
};

TEST(WaveShipMotion, DynamicsCanBeStackedInAnotherIntegrator) {
  // A "world" system embedding ShipDynamics next to another state reproduces WaveShipMotion.
  WaveMotionParams p;
  p.waves.n_components = 40;
  WaveShipMotion m(p);
  std::array<double, World::kStates> y0{};
  m.dynamics().linear_steady_state(0.0, y0.data());
  Cvode<World> world(World{m.dynamics()}, y0, 0.0, p.cvode);
  for (double t : {1.0, 20.0, 60.0}) {
    world.advance_to(t);
    std::array<double, kDofs> x{}, xd{};
    m.dof(t, x, xd);
    EXPECT_NEAR(world.y()[ShipDynamics::kZ], x[kHeave], 1e-6);
    EXPECT_NEAR(world.y()[ShipDynamics::kPhi], x[kRoll], 1e-6);
    EXPECT_NEAR(world.y()[ShipDynamics::kTheta], x[kPitch], 1e-6);
    EXPECT_NEAR(world.y()[ShipDynamics::kStates], t, 1e-9);
  }
}

TEST(WaveMotionParams, ValidateNamesTheKey) {
  auto k = [](auto mutate) {
    WaveMotionParams p;
    mutate(p);
    try {
      p.validate("ship");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("no throw");
  };
  EXPECT_EQ(k([](WaveMotionParams&) {}), "no throw");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.sea.hs_m = -1; }), "ship.sea.hs_m");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.waves.n_components = 0; }), "ship.waves.n_components");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.vessel.gm_t_m = 0; }), "ship.vessel.gm_t_m");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.speed_mps = -1; }), "ship.speed_mps");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.heading_rad = NAN; }), "ship.heading_rad");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.p0_W_m.y() = INFINITY; }), "ship.p0_W_m.y");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.surge[1].period_s = 0; }), "ship.surge[1].period_s");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.sway[0].amplitude = -1; }), "ship.sway[0].amplitude");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.yaw[2].phase_rad = NAN; }), "ship.yaw[2].phase_rad");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.horizontal_reference_hs_m = 0; }),
            "ship.horizontal_reference_hs_m");
  EXPECT_EQ(k([](WaveMotionParams& p) { p.cvode.rtol = 0; }), "ship.cvode.rtol");
  WaveMotionParams bad;
  bad.vessel.beam_m = -1;
  EXPECT_THROW(WaveShipMotion{bad}, InvalidParameter);
}

}  // namespace
}  // namespace ffibvs::sim
