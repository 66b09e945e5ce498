#include "sim/ship_dynamics.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "core/error.hpp"

namespace ffibvs::sim {

namespace {

/// sin(x)/x, series near 0.
double sinc(double x) {
  const double x2 = x * x;
  if (std::abs(x) < 1e-3) return 1.0 - x2 / 6.0 + x2 * x2 / 120.0;
  return std::sin(x) / x;
}

/// 3 (sin x - x cos x) / x^3: the first-moment (pitch/roll) attenuation of a uniform strip.
double first_moment_factor(double x) {
  const double x2 = x * x;
  if (std::abs(x) < 1e-3) return 1.0 - x2 / 10.0 + x2 * x2 / 280.0;
  return 3.0 * (std::sin(x) - x * std::cos(x)) / (x2 * x);
}

void check_sinusoids(std::string_view prefix, const char* name, const std::array<Sinusoid, 3>& s) {
  for (std::size_t k = 0; k < s.size(); ++k) {
    const std::string key = check::join_key(prefix, std::string(name) + "[" + std::to_string(k) + "]");
    check::non_negative(key, "amplitude", s[k].amplitude);
    check::positive(key, "period_s", s[k].period_s);
    check::finite(key, "phase_rad", s[k].phase_rad);
  }
}

}  // namespace

void VesselParams::validate(std::string_view prefix) const {
  check::positive(prefix, "length_m", length_m);
  check::positive(prefix, "beam_m", beam_m);
  check::positive(prefix, "draft_m", draft_m);
  check::closed(prefix, "block_coefficient", block_coefficient, 1e-3, 1.0);
  check::closed(prefix, "waterplane_coefficient", waterplane_coefficient, 1e-3, 1.0);
  check::positive(prefix, "gm_t_m", gm_t_m);
  check::positive(prefix, "gm_l_m", gm_l_m);
  check::open(prefix, "roll_gyradius_ratio", roll_gyradius_ratio, 0.0, 1.0);
  check::open(prefix, "pitch_gyradius_ratio", pitch_gyradius_ratio, 0.0, 1.0);
  check::non_negative(prefix, "heave_added_mass_ratio", heave_added_mass_ratio);
  check::non_negative(prefix, "roll_added_inertia_ratio", roll_added_inertia_ratio);
  check::non_negative(prefix, "pitch_added_inertia_ratio", pitch_added_inertia_ratio);
  check::closed(prefix, "heave_damping_ratio", heave_damping_ratio, 0.0, 2.0);
  check::closed(prefix, "roll_damping_ratio", roll_damping_ratio, 0.0, 2.0);
  check::closed(prefix, "pitch_damping_ratio", pitch_damping_ratio, 0.0, 2.0);
  check::non_negative(prefix, "heave_quadratic_damping", heave_quadratic_damping);
  check::non_negative(prefix, "roll_quadratic_damping", roll_quadratic_damping);
  check::non_negative(prefix, "pitch_quadratic_damping", pitch_quadratic_damping);
  check::positive(prefix, "water_density_kgpm3", water_density_kgpm3);
}

std::array<DofCoefficients, ShipDynamics::kDofs> ShipDynamics::coefficients(const VesselParams& v) {
  const double rho_g = v.water_density_kgpm3 * kGravity;
  const double m = v.mass_kg();
  const double kxx = v.roll_gyradius_ratio * v.beam_m;
  const double kyy = v.pitch_gyradius_ratio * v.length_m;
  std::array<DofCoefficients, kDofs> c{};
  auto fill = [](DofCoefficients& d, double inertia, double added_ratio, double stiffness,
                 double zeta, double quadratic) {
    d.inertia = inertia;
    d.added = added_ratio * inertia;
    d.stiffness = stiffness;
    d.damping = 2.0 * zeta * std::sqrt((d.inertia + d.added) * stiffness);
    d.quadratic_damping = quadratic * (d.inertia + d.added);
  };
  fill(c[kZ], m, v.heave_added_mass_ratio, rho_g * v.waterplane_area_m2(), v.heave_damping_ratio,
       v.heave_quadratic_damping);
  fill(c[kPhi], m * kxx * kxx, v.roll_added_inertia_ratio, rho_g * v.volume_m3() * v.gm_t_m,
       v.roll_damping_ratio, v.roll_quadratic_damping);
  fill(c[kTheta], m * kyy * kyy, v.pitch_added_inertia_ratio, rho_g * v.volume_m3() * v.gm_l_m,
       v.pitch_damping_ratio, v.pitch_quadratic_damping);
  return c;
}

std::array<std::complex<double>, ShipDynamics::kDofs> ShipDynamics::froude_krylov_gain(
    const WaveComponent& w, const VesselParams& v) {
  const double rho_g = v.water_density_kgpm3 * kGravity;
  const double cb = std::cos(w.beta_rad), sb = std::sin(w.beta_rad);
  const double u = 0.5 * w.k_radpm * v.length_m * cb;  // half the phase change along the length
  const double q = 0.5 * w.k_radpm * v.beam_m * sb;    // ... across the beam
  // Dynamic pressure decays as exp(-k z): take it at the bottom of the equivalent box (same
  // volume and waterplane), depth vol / A_wp (the "Smith effect").
  const double depth = std::exp(-w.k_radpm * v.volume_m3() / v.waterplane_area_m2());
  const double c44 = rho_g * v.volume_m3() * v.gm_t_m;
  const double c55 = rho_g * v.volume_m3() * v.gm_l_m;
  using C = std::complex<double>;
  return {C(-rho_g * v.waterplane_area_m2() * depth * sinc(u) * sinc(q), 0.0),
          C(0.0, c44 * w.k_radpm * sb * depth * first_moment_factor(q) * sinc(u)),
          C(0.0, -c55 * w.k_radpm * cb * depth * first_moment_factor(u) * sinc(q))};
}

ShipDynamics ShipDynamics::make(const VesselParams& v, const WaveField& waves) {
  v.validate("vessel");
  ShipDynamics d;
  d.dof = coefficients(v);
  d.excitation = waves.excitation<kDofs>([&v](const WaveComponent& w) { return froude_krylov_gain(w, v); });
  return d;
}

void ShipDynamics::linear_steady_state(double t, double* y) const {
  for (int i = 0; i < kStates; ++i) y[i] = 0.0;
  const auto& terms = excitation.terms();
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const double we = terms[i].omega_e_radps;
    const std::complex<double> e = std::polar(1.0, we * t + terms[i].phase_rad);
    for (int j = 0; j < kDofs; ++j) {
      const std::complex<double> x = dof[static_cast<std::size_t>(j)].transfer(we) *
                                     excitation.complex_amplitude(i, j) * e;
      y[j] += x.real();
      y[kDofs + j] += (std::complex<double>(0.0, we) * x).real();
    }
  }
}

WaveMotionParams::WaveMotionParams() {
  const TableMotionParams t = TableMotionParams::paper_table1();
  surge = t.dof[kSurge];
  sway = t.dof[kSway];
  yaw = t.dof[kYaw];
}

WaveMotionParams WaveMotionParams::from_sea_state(int code, SpectrumKind spectrum) {
  WaveMotionParams p;
  p.sea = SeaParams::from_sea_state(code, spectrum);
  return p;
}

void WaveMotionParams::draw_horizontal_phases() {
  std::mt19937_64 rng(waves.seed ^ 0x9E3779B97F4A7C15ull);
  std::uniform_real_distribution<double> u(0.0, 2.0 * kPi);
  for (auto* s : {&surge, &sway, &yaw})
    for (Sinusoid& c : *s) c.phase_rad = u(rng);
}

void WaveMotionParams::validate(std::string_view prefix) const {
  sea.validate(check::join_key(prefix, "sea"));
  waves.validate(check::join_key(prefix, "waves"));
  vessel.validate(check::join_key(prefix, "vessel"));
  check::non_negative(prefix, "speed_mps", speed_mps);
  check::finite(prefix, "heading_rad", heading_rad);
  check::finite(prefix, "p0_W_m.x", p0_W_m.x());
  check::finite(prefix, "p0_W_m.y", p0_W_m.y());
  check::finite(prefix, "p0_W_m.z", p0_W_m.z());
  check_sinusoids(prefix, "surge", surge);
  check_sinusoids(prefix, "sway", sway);
  check_sinusoids(prefix, "yaw", yaw);
  check::positive(prefix, "horizontal_reference_hs_m", horizontal_reference_hs_m);
  cvode.validate(check::join_key(prefix, "cvode"));
}

WaveShipKinematics::WaveShipKinematics(const WaveMotionParams& p)
    : surge_(harmonics(p.surge, p.horizontal_scale())),
      sway_(harmonics(p.sway, p.horizontal_scale())),
      yaw_(harmonics(p.yaw, p.horizontal_scale())),
      path_(p.speed_mps, p.heading_rad, p.p0_W_m) {}

void WaveShipKinematics::dof(double t, const double* y, DofValues& x, DofValues& xd) const {
  constexpr int D = ShipDynamics::kDofs;
  x[kHeave] = y[ShipDynamics::kZ];
  x[kRoll] = y[ShipDynamics::kPhi];
  x[kPitch] = y[ShipDynamics::kTheta];
  xd[kHeave] = y[D + ShipDynamics::kZ];
  xd[kRoll] = y[D + ShipDynamics::kPhi];
  xd[kPitch] = y[D + ShipDynamics::kTheta];
  x[kSurge] = harmonic_sum(surge_, t, xd[kSurge]);
  x[kSway] = harmonic_sum(sway_, t, xd[kSway]);
  x[kYaw] = harmonic_sum(yaw_, t, xd[kYaw]);
}

ShipState WaveShipKinematics::state(double t, const double* y) const {
  DofValues x{}, xd{};
  dof(t, y, x, xd);
  return path_.state(t, x, xd);
}

namespace {
/// The params a WaveShipMotion runs with: validated (prefix "ship"), phases drawn.
WaveMotionParams run_params(const WaveMotionParams& p) {
  p.validate("ship");
  WaveMotionParams r = p;
  r.draw_horizontal_phases();
  return r;
}
}  // namespace

std::array<double, ShipDynamics::kStates> WaveShipMotion::initial_state(const WaveMotionParams& p,
                                                                        const ShipDynamics& d) {
  std::array<double, ShipDynamics::kStates> y{};
  if (p.start_in_steady_state) d.linear_steady_state(0.0, y.data());
  return y;
}

WaveShipMotion::WaveShipMotion(const WaveMotionParams& p)
    : p_(run_params(p)),
      waves_(WaveSpectrum(p_.sea), p_.waves, p_.speed_mps),
      ode_([this] {
        ShipDynamics d = ShipDynamics::make(p_.vessel, waves_);
        const auto y0 = initial_state(p_, d);
        return Cvode<ShipDynamics>(std::move(d), y0, 0.0, p_.cvode);
      }()),
      kinematics_(p_) {}

void WaveShipMotion::advance(double t) {
  if (t < ode_.t_s())
    throw std::invalid_argument("WaveShipMotion: time " + check::fmt(t) +
                                " s is before the last requested time " + check::fmt(ode_.t_s()) +
                                " s (model B only integrates forward)");
  ode_.advance_to(t, StopMode::Interpolate);  // the ship's RHS depends on t and y only
}

void WaveShipMotion::dof(double t, DofValues& x, DofValues& xd) {
  advance(t);
  kinematics_.dof(t, ode_.y().data(), x, xd);
}

ShipState WaveShipMotion::state(double t) {
  advance(t);
  return kinematics_.state(t, ode_.y().data());
}

}  // namespace ffibvs::sim
