#pragma once
/// \file ship_dynamics.hpp
/// Ship motion model B: heave, roll and pitch as uncoupled second-order systems driven by an
/// irregular sea (waves.hpp), integrated by CVODE; surge, sway and yaw as Table-1 sinusoids.
/// Equations, default vessel and sources: docs/ship-model.md.
///
/// Per DOF j in {heave, roll, pitch}:
///     (M_j + A_j) x_j'' + B_j x_j' + Bq_j x_j' |x_j'| + C_j x_j = F_j(t),
/// heave z [m] positive DOWN (as in ShipState), roll phi [rad] positive starboard down, pitch
/// theta [rad] positive bow up (ZYX Euler angles of S in W); F_j [N or N m] is the Froude-Krylov
/// excitation of a box-shaped waterplane (ShipDynamics::froude_krylov_gain).

#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <string_view>

#include "sim/cvode_integrator.hpp"
#include "sim/ship_motion.hpp"
#include "sim/waves.hpp"

namespace ffibvs::sim {

/// Hull and hydrodynamic parameters of one vessel. The default is a generic 55 m offshore
/// supply / patrol vessel (~1980 t); docs/ship-model.md gives the source of every number.
struct VesselParams {
  double length_m = 55.0;               ///< Length between perpendiculars L [m].
  double beam_m = 12.0;                 ///< Waterline beam B [m].
  double draft_m = 4.5;                 ///< Draft T [m].
  double block_coefficient = 0.65;      ///< C_B = volume / (L B T) [-].
  double waterplane_coefficient = 0.767; ///< C_WP = A_wp / (L B) [-] (~ (1 + 2 C_B) / 3).
  double gm_t_m = 1.5;                  ///< Transverse metacentric height GM_T [m].
  double gm_l_m = 44.0;                 ///< Longitudinal metacentric height GM_L [m].
  double roll_gyradius_ratio = 0.37;    ///< k_xx / B [-].
  double pitch_gyradius_ratio = 0.25;   ///< k_yy / L [-].
  double heave_added_mass_ratio = 1.0;  ///< A33 / M [-].
  double roll_added_inertia_ratio = 0.2;   ///< A44 / I44 [-].
  double pitch_added_inertia_ratio = 1.0;  ///< A55 / I55 [-].
  double heave_damping_ratio = 0.2;     ///< zeta_3 = B33 / (2 sqrt((M+A33) C33)) [-].
  double roll_damping_ratio = 0.05;     ///< zeta_4, linear part [-].
  double pitch_damping_ratio = 0.2;     ///< zeta_5 [-].
  /// Quadratic damping per unit total inertia, Bq_j / (M_j + A_j): heave [1/m], roll and
  /// pitch [1/rad]. Roll 0.7: at 10 deg amplitude the quadratic term adds ~0.05 to zeta_4.
  double heave_quadratic_damping = 0.0;
  double roll_quadratic_damping = 0.7;
  double pitch_quadratic_damping = 0.0;
  double water_density_kgpm3 = 1025.0;  ///< rho [kg/m^3].

  double volume_m3() const { return block_coefficient * length_m * beam_m * draft_m; }
  double mass_kg() const { return water_density_kgpm3 * volume_m3(); }
  double waterplane_area_m2() const { return waterplane_coefficient * length_m * beam_m; }

  /// Throws InvalidParameter: lengths, GMs, density positive; coefficients in (0, 1];
  /// gyradius ratios in (0, 1); added-mass ratios, quadratic damping >= 0; damping ratios in [0, 2].
  void validate(std::string_view prefix) const;
};

/// Coefficients of one DOF: (inertia + added) x'' + damping x' + quadratic x'|x'| + stiffness x = F.
struct DofCoefficients {
  double inertia = 1.0;            ///< M or I [kg or kg m^2].
  double added = 0.0;              ///< A [kg or kg m^2].
  double damping = 0.0;            ///< B [N s/m or N m s/rad].
  double quadratic_damping = 0.0;  ///< Bq [N s^2/m^2 or N m s^2/rad^2].
  double stiffness = 1.0;          ///< C [N/m or N m/rad].

  double natural_frequency_radps() const { return std::sqrt(stiffness / (inertia + added)); }
  double natural_period_s() const { return 2.0 * kPi / natural_frequency_radps(); }
  double damping_ratio() const {
    return damping / (2.0 * std::sqrt((inertia + added) * stiffness));
  }
  /// Linear transfer function H(w) = 1 / (C - (M+A) w^2 + i B w) [m/N or rad/(N m)].
  std::complex<double> transfer(double omega_radps) const {
    return 1.0 / std::complex<double>(stiffness - (inertia + added) * omega_radps * omega_radps,
                                      damping * omega_radps);
  }
};

/// The right-hand side of model B's heave/roll/pitch ODE, as a plain struct a "world" integrator
/// can embed: y = [z, phi, theta, z', phi', theta'] (SI, z down).
struct ShipDynamics {
  static constexpr int kDofs = 3;    ///< heave, roll, pitch
  static constexpr int kStates = 6;
  enum Index : int { kZ = 0, kPhi = 1, kTheta = 2 };

  std::array<DofCoefficients, kDofs> dof{};
  WaveExcitation<kDofs> excitation;  ///< F(t) per DOF [N, N m, N m].

  /// The coefficients of a vessel (M, A, B, Bq, C per DOF; see docs/ship-model.md).
  static std::array<DofCoefficients, kDofs> coefficients(const VesselParams& v);
  /// Froude-Krylov force per unit wave amplitude for one component, complex per DOF such that
  /// F_j(t) = Re(G_j a exp(i theta)), theta = omega_e t + phase (box waterplane L x B, pressure
  /// taken at the equivalent box's bottom, depth d = vol / A_wp):
  ///   G_heave = -rho g A_wp e^(-k d) sinc(u) sinc(v)
  ///   G_roll  = +i rho g vol GM_T k sin(beta) e^(-k d) f(v) sinc(u)
  ///   G_pitch = -i rho g vol GM_L k cos(beta) e^(-k d) f(u) sinc(v)
  /// with u = k L cos(beta)/2, v = k B sin(beta)/2, sinc(x) = sin x / x,
  /// f(x) = 3 (sin x - x cos x) / x^3 (all factors -> 1 for long waves).
  static std::array<std::complex<double>, kDofs> froude_krylov_gain(const WaveComponent& w,
                                                                    const VesselParams& v);
  /// Dynamics of vessel v in the sea `waves`.
  static ShipDynamics make(const VesselParams& v, const WaveField& waves);

  /// dy/dt at time t [s].
  void rhs(double t_s, const double* y, double* ydot) const {
    double F[kDofs];
    excitation.force(t_s, F);
    for (int j = 0; j < kDofs; ++j) {
      const DofCoefficients& c = dof[static_cast<std::size_t>(j)];
      const double x = y[j], v = y[kDofs + j];
      ydot[j] = v;
      ydot[kDofs + j] =
          (F[j] - c.damping * v - c.quadratic_damping * v * std::abs(v) - c.stiffness * x) /
          (c.inertia + c.added);
    }
  }
  /// Steady-state response of the LINEAR system (quadratic damping ignored) at t [s]:
  /// sum over components of H_j(omega_e) F_j, into y[kStates]. Zero transient when Bq = 0.
  void linear_steady_state(double t_s, double* y) const;
};

/// Parameters of model B. Keys: prefix.sea.*, prefix.waves.*, prefix.vessel.*, prefix.cvode.*.
struct WaveMotionParams {
  SeaParams sea{};                  ///< Spectrum, Hs, period (default: WMO sea state 4, ITTC).
  WaveFieldParams waves{};          ///< Discretisation, wave heading, spreading, seed.
  VesselParams vessel{};
  double speed_mps = 5.14;          ///< Forward speed U [m/s] (10 kn, the paper's).
  double heading_rad = 0.0;         ///< Mean heading psi0 [rad].
  Vec3 p0_W_m = Vec3::Zero();       ///< Motion centre mean position at t = 0 [m].
  /// Surge, sway, yaw: Table 1's sinusoids (sin form, metres and radians), amplitudes scaled by
  /// sea.hs_m / horizontal_reference_hs_m (linear response); phases drawn from waves.seed.
  std::array<Sinusoid, 3> surge{}, sway{}, yaw{};
  double horizontal_reference_hs_m = 1.875;  ///< Hs of Table 1 (middle of sea state 4) [m].
  /// true: start heave/roll/pitch on the linear steady state (no start-up transient);
  /// false: start at rest.
  bool start_in_steady_state = true;
  CvodeOptions cvode{};

  /// Defaults, with Table 1's surge/sway/yaw sinusoids.
  WaveMotionParams();
  /// Defaults with Hs and Tp of WMO sea state `code` (0..7).
  static WaveMotionParams from_sea_state(int code, SpectrumKind spectrum = SpectrumKind::Ittc);
  /// Factor on Table 1's surge, sway and yaw amplitudes: sea.hs_m / horizontal_reference_hs_m [-].
  double horizontal_scale() const { return sea.hs_m / horizontal_reference_hs_m; }
  /// Draws the surge, sway and yaw phases uniformly in [0, 2 pi) from waves.seed, on a stream of
  /// their own (std::mt19937_64 of waves.seed ^ 0x9E3779B97F4A7C15): WaveShipMotion does it to
  /// its copy of the params, so a run's phases follow from its wave seed.
  void draw_horizontal_phases();
  void validate(std::string_view prefix) const;
};

/// Model B's closed-form part and the assembly of its ShipState: the mean path (speed, heading,
/// p0) and surge, sway and yaw as Table-1 sinusoids with amplitudes x horizontal_scale() and the
/// params' phases; heave, roll and pitch are read from ShipDynamics' integrated state y
/// (ShipDynamics::kStates, SI). WaveShipMotion integrates y on its own; the world integrates it
/// with the UAV (world.cpp); both turn it into the ship through this one class.
class WaveShipKinematics {
 public:
  explicit WaveShipKinematics(const WaveMotionParams& p);
  /// DOF values (Dof order) and their rates at t_s [s] of the integrated state y.
  void dof(double t_s, const double* y, DofValues& x, DofValues& xdot) const;
  /// The ship state at t_s [s] of the integrated state y (ShipMeanPath::state of dof()).
  ShipState state(double t_s, const double* y) const;

 private:
  std::array<Harmonic, 3> surge_{}, sway_{}, yaw_{};  ///< Amplitudes scaled.
  ShipMeanPath path_;
};

/// Model B: an irregular sea, the vessel's heave/roll/pitch integrated by CVODE, surge/sway/yaw
/// in closed form. Times must be requested in non-decreasing order (the ODE is only integrated
/// forward). state() returns CVODE's interpolant at the requested time (StopMode::Interpolate:
/// the ship's right-hand side is a fixed function of time, so dense sampling costs no extra
/// steps); a world integrator that couples the ship to other states embeds ShipDynamics instead.
class WaveShipMotion {
 public:
  explicit WaveShipMotion(const WaveMotionParams& p);

  /// Ship state at t_s [s] >= the last requested time (throws std::invalid_argument otherwise).
  ShipState state(double t_s);
  /// DOF values (Dof order: surge, sway, heave [m], roll, pitch, yaw [rad]) and their rates.
  void dof(double t_s, DofValues& x, DofValues& xdot);
  /// Wave elevation (up) [m] at the motion centre's mean position at t_s [s].
  double wave_elevation(double t_s) const { return waves_.elevation(t_s); }

  double time_s() const { return ode_.t_s(); }
  const WaveField& waves() const { return waves_; }
  const ShipDynamics& dynamics() const { return ode_.system(); }
  const Cvode<ShipDynamics>& integrator() const { return ode_; }
  /// The closed-form part (what the world embeds beside dynamics()).
  const WaveShipKinematics& kinematics() const { return kinematics_; }
  /// The params, surge/sway/yaw phases as drawn.
  const WaveMotionParams& params() const { return p_; }

 private:
  static std::array<double, ShipDynamics::kStates> initial_state(const WaveMotionParams& p,
                                                                 const ShipDynamics& d);
  /// Integrates to t_s (throws std::invalid_argument before the last requested time).
  void advance(double t_s);
  WaveMotionParams p_;
  WaveField waves_;
  Cvode<ShipDynamics> ode_;
  WaveShipKinematics kinematics_;
};

}  // namespace ffibvs::sim
