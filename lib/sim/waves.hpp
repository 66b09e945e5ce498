#pragma once
/// \file waves.hpp
/// Wave spectra and irregular long- or short-crested seas (linear, deep water), for ship motion
/// model B. Everything is documented with its sources in docs/ship-model.md.
///
/// Units and conventions:
///  - omega [rad/s] is the wave's circular frequency seen from the earth, k = omega^2 / g [rad/m]
///    its wave number (deep water), S(omega) [m^2 s / rad] the one-sided elevation spectrum, so
///    that m0 = int S domega is the elevation variance and Hs = 4 sqrt(m0).
///  - The elevation zeta [m] is positive UP (the only up-positive quantity in ffibvs).
///  - Wave heading beta [rad]: the angle from the ship's bow (x_S, along the mean heading) to the
///    direction in which the waves TRAVEL, positive clockwise seen from above (toward starboard,
///    like yaw in NED). beta = pi: head seas (waves come from ahead), beta = 0: following seas,
///    beta = +pi/2: waves travel toward starboard, i.e. come from port.
///  - A ship on its mean path at speed U sees a component (omega, beta) at the encounter
///    frequency omega_e = omega - omega^2 U cos(beta) / g (signed; the spectral literature quotes
///    |omega_e|). Elevation at the motion centre's mean position: sum a_i cos(omega_e,i t + phase_i).

#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "core/frames.hpp"

namespace ffibvs::sim {

/// Spectrum family.
enum class SpectrumKind {
  Ittc,     ///< Modified Pierson-Moskowitz / ITTC two-parameter (Bretschneider) spectrum.
  Jonswap,  ///< JONSWAP: the ITTC shape times a peak enhancement gamma^r, renormalised.
};

/// Which characteristic period period_s is.
enum class PeriodKind {
  Peak,          ///< Tp = 2 pi / omega_p, the modal (peak) period.
  Mean,          ///< T1 = 2 pi m0 / m1, the mean (centroid) period (ITTC's choice).
  ZeroCrossing,  ///< Tz = 2 pi sqrt(m0 / m2), the mean zero up-crossing period.
};

/// A sea: spectrum family, significant wave height and a period.
struct SeaParams {
  SpectrumKind spectrum = SpectrumKind::Ittc;
  double hs_m = 1.88;       ///< Significant wave height Hs = 4 sqrt(m0) [m]; 0 = calm.
  double period_s = 8.8;    ///< Characteristic period [s], of kind period_kind.
  PeriodKind period_kind = PeriodKind::Peak;
  /// JONSWAP peak enhancement factor [-] (1 = ITTC; North Sea mean 3.3). Ignored for Ittc.
  double gamma = 3.3;

  /// Hs and Tp of a WMO sea state (wmo_sea_state), as an ITTC or JONSWAP sea.
  static SeaParams from_sea_state(int code, SpectrumKind spectrum = SpectrumKind::Ittc);
  /// Throws InvalidParameter: hs_m >= 0, period_s > 0, gamma in [1, 20], period_kind Peak for
  /// JONSWAP (its Tp-to-T1/Tz ratios depend on gamma; give Tp), enums in range.
  void validate(std::string_view prefix) const;
};

/// One row of the WMO sea state code (WMO code table 3700) with a representative Hs and
/// modal period (Lee & Bales 1984 open-ocean North Atlantic table; see docs/ship-model.md).
struct SeaStateRow {
  int code = 0;
  double hs_min_m = 0.0;  ///< Hs range lower end [m].
  double hs_max_m = 0.0;  ///< Hs range upper end [m].
  double hs_m = 0.0;      ///< Representative Hs [m] (inside the range).
  double tp_s = 0.0;      ///< Representative modal period Tp [s].
};

/// The row of WMO sea state `code` in 0..7; throws InvalidParameter("sea_state", ...) otherwise.
const SeaStateRow& wmo_sea_state(int code);

/// A one-sided wave elevation spectrum S(omega) [m^2 s/rad].
///
/// ITTC (Bretschneider form, exact in Tp):  S(w) = (5/16) Hs^2 wp^4 w^-5 exp(-(5/4)(wp/w)^4).
/// Equivalent ITTC forms S = A w^-5 exp(-B w^-4):  in T1: A = 172.8 Hs^2/T1^4, B = 691.2/T1^4;
/// in Tz: A = 4 pi^3 Hs^2/Tz^4, B = 16 pi^3/Tz^4 (Fossen 2011, sec. 8.2; the constants here are
/// the exact ones, ITTC rounds them to 173 and 691).
/// JONSWAP: S_J(w) = C(gamma) S_ITTC(w; Hs, Tp) gamma^exp(-(w-wp)^2 / (2 sigma^2 wp^2)),
/// sigma = 0.07 for w <= wp, 0.09 above; C(gamma) is computed by quadrature so that m0 = Hs^2/16
/// exactly (DNV-RP-C205's closed form 1 - 0.287 ln(gamma) is within 2 % of it for gamma <= 7).
class WaveSpectrum {
 public:
  /// Builds the spectrum of a validated SeaParams (throws InvalidParameter otherwise).
  explicit WaveSpectrum(const SeaParams& sea);
  /// ITTC spectrum from Hs [m] and a period [s] of the given kind.
  static WaveSpectrum ittc(double hs_m, double period_s, PeriodKind kind);
  /// JONSWAP spectrum from Hs [m], Tp [s] and gamma [-].
  static WaveSpectrum jonswap(double hs_m, double tp_s, double gamma);

  /// S(omega) [m^2 s/rad]; 0 for omega <= 0.
  double density(double omega_radps) const;
  double operator()(double omega_radps) const { return density(omega_radps); }

  double hs_m() const { return hs_m_; }                    ///< Configured Hs [m].
  double peak_frequency_radps() const { return wp_; }      ///< omega_p [rad/s].
  double peak_period_s() const { return 2.0 * kPi / wp_; } ///< Tp [s].
  double gamma() const { return gamma_; }                  ///< 1 for ITTC.
  /// C(gamma) (1 for ITTC).
  double normalisation() const { return norm_; }
  SpectrumKind kind() const { return kind_; }

 private:
  WaveSpectrum(SpectrumKind kind, double hs_m, double wp, double gamma);
  SpectrumKind kind_;
  double hs_m_, wp_, gamma_, norm_;
};

/// How the spectrum's band is cut into components.
enum class Discretisation {
  EqualFrequency,  ///< N equal-width bins of [omega_min, omega_max].
  EqualEnergy,     ///< N bins holding equal shares of the band's variance (equal amplitudes).
};

/// How to turn a spectrum into a sum of N regular components.
struct WaveFieldParams {
  int n_components = 100;                              ///< N [-].
  Discretisation discretisation = Discretisation::EqualEnergy;
  double omega_min_factor = 0.5;   ///< Band lower end omega_min = factor * omega_p [-].
  double omega_max_factor = 4.0;   ///< Band upper end omega_max = factor * omega_p [-].
  /// Random frequency offset within each bin, as a fraction of the bin [0, 1]: 0 puts every
  /// component at its bin's centre (equal bins then repeat after 2 pi / domega), 1 draws it
  /// uniformly over the whole bin (in frequency for EqualFrequency, in energy for EqualEnergy).
  double frequency_jitter = 1.0;
  double wave_heading_rad = deg2rad(135.0);  ///< Mean wave heading beta [rad] (see file comment).
  /// Directional spreading D(dbeta) ~ cos^(2s)(dbeta/2) of each component's heading about the
  /// mean (random per component); 0 = long-crested (every component at wave_heading_rad).
  double spreading_s = 0.0;
  std::uint64_t seed = 1;          ///< Seeds phases, jitter and directions (std::mt19937_64).

  /// Throws InvalidParameter: n_components in [1, 100000], 0 < omega_min_factor <
  /// omega_max_factor <= 20, frequency_jitter in [0, 1], wave_heading_rad finite,
  /// spreading_s in [0, 1000], discretisation in range.
  void validate(std::string_view prefix) const;
};

/// One regular wave component.
struct WaveComponent {
  double omega_radps = 0.0;    ///< Earth-frame circular frequency [rad/s].
  double k_radpm = 0.0;        ///< Wave number omega^2/g [rad/m].
  double beta_rad = 0.0;       ///< Wave heading relative to the ship [rad].
  double amplitude_m = 0.0;    ///< Amplitude a [m].
  double phase_rad = 0.0;      ///< Phase at t = 0 at the motion centre [rad].
  double omega_e_radps = 0.0;  ///< Signed encounter frequency omega - k U cos(beta) [rad/s].
};

/// Signed encounter frequency omega - omega^2 U cos(beta) / g [rad/s] (take |.| for spectra).
inline double encounter_frequency(double omega_radps, double speed_mps, double beta_rad) {
  return omega_radps - omega_radps * omega_radps * speed_mps * std::cos(beta_rad) / kGravity;
}

/// Wave excitation of D degrees of freedom as a sum of harmonics:
/// F_d(t) = sum_i c_d,i cos(theta_i) + s_d,i sin(theta_i),  theta_i = omega_e,i t + phase_i.
/// One sin/cos pair per component per evaluation, shared by all D degrees of freedom.
template <int D>
class WaveExcitation {
 public:
  struct Term {
    double omega_e_radps = 0.0;
    double phase_rad = 0.0;
    std::array<double, D> c{};  ///< Cosine coefficient per DOF [N or N m].
    std::array<double, D> s{};  ///< Sine coefficient per DOF [N or N m].
  };

  WaveExcitation() = default;
  explicit WaveExcitation(std::vector<Term> terms) : terms_(std::move(terms)) {}

  /// F_d(t) for d < D into F [N or N m].
  void force(double t_s, double* F) const {
    for (int d = 0; d < D; ++d) F[d] = 0.0;
    for (const Term& term : terms_) {
      const double th = term.omega_e_radps * t_s + term.phase_rad;
      const double c = std::cos(th), s = std::sin(th);
      for (int d = 0; d < D; ++d) F[d] += term.c[d] * c + term.s[d] * s;
    }
  }
  /// Complex amplitude of term i for DOF d: F_d,i(t) = Re(hat * exp(i theta_i)).
  std::complex<double> complex_amplitude(std::size_t i, int d) const {
    return {terms_[i].c[static_cast<std::size_t>(d)], -terms_[i].s[static_cast<std::size_t>(d)]};
  }
  const std::vector<Term>& terms() const { return terms_; }

 private:
  std::vector<Term> terms_;
};

/// An irregular sea as N regular components, seen by a ship moving at speed U on its mean path.
class WaveField {
 public:
  /// Discretises `spectrum` (validated params; throws InvalidParameter otherwise).
  /// Amplitudes a_i = sqrt(2 * integral of S over bin i) (= sqrt(2 S(w_i) dw_i) to first order,
  /// exact in total variance); phases uniform in [0, 2 pi).
  WaveField(const WaveSpectrum& spectrum, const WaveFieldParams& params, double speed_mps);
  /// Explicit components (regular waves, tests): k and omega_e are recomputed from omega,
  /// beta and speed_mps; amplitude, phase, omega and beta are kept.
  WaveField(std::vector<WaveComponent> components, double speed_mps);

  /// Elevation zeta (up) [m] at the motion centre's mean position at time t [s].
  double elevation(double t_s) const;
  /// Elevation [m] at (x_m ahead, y_m to starboard) of the motion centre's mean position,
  /// in the frame moving with it along the mean heading.
  double elevation(double t_s, double x_m, double y_m) const;
  /// Sum of a_i^2 / 2: the variance of the elevation over a long time [m^2].
  double variance_m2() const;
  /// 4 sqrt(variance_m2()) [m].
  double hs_m() const;
  double speed_mps() const { return speed_mps_; }
  const std::vector<WaveComponent>& components() const { return components_; }

  /// Wave excitation of D DOFs: gain(component) returns, per DOF, the complex force per unit
  /// amplitude G_d such that F_d,i(t) = Re(G_d a_i exp(i (omega_e,i t + phase_i))).
  template <int D, class Gain>
  WaveExcitation<D> excitation(Gain&& gain) const {
    std::vector<typename WaveExcitation<D>::Term> terms;
    terms.reserve(components_.size());
    for (const WaveComponent& w : components_) {
      typename WaveExcitation<D>::Term t;
      t.omega_e_radps = w.omega_e_radps;
      t.phase_rad = w.phase_rad;
      const std::array<std::complex<double>, D> g = gain(w);
      for (std::size_t d = 0; d < static_cast<std::size_t>(D); ++d) {
        t.c[d] = w.amplitude_m * g[d].real();
        t.s[d] = -w.amplitude_m * g[d].imag();
      }
      terms.push_back(t);
    }
    return WaveExcitation<D>(std::move(terms));
  }

 private:
  std::vector<WaveComponent> components_;
  double speed_mps_ = 0.0;
};

}  // namespace ffibvs::sim
