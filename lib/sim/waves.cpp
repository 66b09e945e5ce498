#include "sim/waves.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/error.hpp"

namespace ffibvs::sim {

namespace {

/// Peak enhancement exponent r(x) of JONSWAP at x = omega / omega_p.
double jonswap_r(double x) {
  const double sigma = x <= 1.0 ? 0.07 : 0.09;
  const double d = x - 1.0;
  return std::exp(-d * d / (2.0 * sigma * sigma));
}

/// integral_0^inf (5/4) e^(-5u/4) gamma^r(u^(-1/4)) du: the m0 of the un-normalised JONSWAP in
/// units of Hs^2/16 (substitution u = (omega_p/omega)^4, which maps the ITTC part exactly).
double jonswap_m0_ratio(double gamma) {
  if (gamma == 1.0) return 1.0;
  const double u_max = 40.0;  // e^(-50): negligible
  const int n = 40000;        // Simpson, even
  const double h = u_max / n;
  auto f = [gamma](double u) {
    const double r = u > 0.0 ? jonswap_r(std::pow(u, -0.25)) : 0.0;
    return 1.25 * std::exp(-1.25 * u) * std::pow(gamma, r);
  };
  double sum = f(0.0) + f(u_max);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(i * h);
  return sum * h / 3.0;
}

/// Simpson integral of S over [a, b] with m (even) sub-intervals.
double integrate(const WaveSpectrum& S, double a, double b, int m) {
  const double h = (b - a) / m;
  double sum = S(a) + S(b);
  for (int i = 1; i < m; ++i) sum += (i % 2 ? 4.0 : 2.0) * S(a + i * h);
  return sum * h / 3.0;
}

constexpr SeaStateRow kWmo[] = {
    // code, Hs range [m], representative Hs [m], Tp [s] (see docs/ship-model.md)
    {0, 0.0, 0.0, 0.0, 3.3},
    {1, 0.0, 0.1, 0.05, 3.3},
    {2, 0.1, 0.5, 0.3, 7.5},
    {3, 0.5, 1.25, 0.88, 7.5},
    {4, 1.25, 2.5, 1.88, 8.8},
    {5, 2.5, 4.0, 3.25, 9.7},
    {6, 4.0, 6.0, 5.0, 12.4},
    {7, 6.0, 9.0, 7.5, 15.0},
};

}  // namespace

const SeaStateRow& wmo_sea_state(int code) {
  if (code < 0 || code > 7)
    throw InvalidParameter("sea_state", std::to_string(code), "an integer in [0, 7]");
  return kWmo[code];
}

SeaParams SeaParams::from_sea_state(int code, SpectrumKind spectrum) {
  const SeaStateRow& row = wmo_sea_state(code);
  SeaParams p;
  p.spectrum = spectrum;
  p.hs_m = row.hs_m;
  p.period_s = row.tp_s;
  p.period_kind = PeriodKind::Peak;
  return p;
}

void SeaParams::validate(std::string_view prefix) const {
  if (spectrum != SpectrumKind::Ittc && spectrum != SpectrumKind::Jonswap)
    throw InvalidParameter(check::join_key(prefix, "spectrum"),
                           std::to_string(static_cast<int>(spectrum)), "Ittc or Jonswap");
  check::non_negative(prefix, "hs_m", hs_m);
  check::positive(prefix, "period_s", period_s);
  if (period_kind != PeriodKind::Peak && period_kind != PeriodKind::Mean &&
      period_kind != PeriodKind::ZeroCrossing)
    throw InvalidParameter(check::join_key(prefix, "period_kind"),
                           std::to_string(static_cast<int>(period_kind)), "Peak, Mean or ZeroCrossing");
  if (spectrum == SpectrumKind::Jonswap && period_kind != PeriodKind::Peak)
    throw InvalidParameter(check::join_key(prefix, "period_kind"),
                           std::to_string(static_cast<int>(period_kind)), "Peak for a JONSWAP sea");
  check::closed(prefix, "gamma", gamma, 1.0, 20.0);
}

WaveSpectrum::WaveSpectrum(SpectrumKind kind, double hs_m, double wp, double gamma)
    : kind_(kind), hs_m_(hs_m), wp_(wp), gamma_(gamma),
      norm_(1.0 / jonswap_m0_ratio(gamma)) {}

WaveSpectrum::WaveSpectrum(const SeaParams& sea) : WaveSpectrum(SpectrumKind::Ittc, 0.0, 1.0, 1.0) {
  sea.validate("sea");
  *this = sea.spectrum == SpectrumKind::Jonswap ? jonswap(sea.hs_m, sea.period_s, sea.gamma)
                                                : ittc(sea.hs_m, sea.period_s, sea.period_kind);
}

WaveSpectrum WaveSpectrum::ittc(double hs_m, double period_s, PeriodKind kind) {
  check::non_negative("sea", "hs_m", hs_m);
  check::positive("sea", "period_s", period_s);
  // S = A w^-5 exp(-B w^-4) peaks at w_p = (4B/5)^(1/4); m0 = A/(4B), m1 = (A/4) B^(-3/4) G(3/4),
  // m2 = (A/4) sqrt(pi/B)  =>  T1: B = (2 pi / (T1 G(3/4)))^4,  Tz: B = 16 pi^3 / Tz^4.
  double B = 0.0;
  switch (kind) {
    case PeriodKind::Peak: B = 1.25 * std::pow(2.0 * kPi / period_s, 4); break;
    case PeriodKind::Mean: B = std::pow(2.0 * kPi / (period_s * std::tgamma(0.75)), 4); break;
    case PeriodKind::ZeroCrossing: B = 16.0 * kPi * kPi * kPi / std::pow(period_s, 4); break;
    default:
      throw InvalidParameter("sea.period_kind", std::to_string(static_cast<int>(kind)),
                             "Peak, Mean or ZeroCrossing");
  }
  return WaveSpectrum(SpectrumKind::Ittc, hs_m, std::pow(0.8 * B, 0.25), 1.0);
}

WaveSpectrum WaveSpectrum::jonswap(double hs_m, double tp_s, double gamma) {
  check::non_negative("sea", "hs_m", hs_m);
  check::positive("sea", "period_s", tp_s);
  check::closed("sea", "gamma", gamma, 1.0, 20.0);
  return WaveSpectrum(SpectrumKind::Jonswap, hs_m, 2.0 * kPi / tp_s, gamma);
}

double WaveSpectrum::density(double w) const {
  if (!(w > 0.0)) return 0.0;
  const double x = wp_ / w;  // omega_p / omega
  const double x4 = x * x * x * x;
  const double ittc = (5.0 / 16.0) * hs_m_ * hs_m_ / wp_ * x4 * x * std::exp(-1.25 * x4);
  if (gamma_ == 1.0) return ittc;
  return norm_ * ittc * std::pow(gamma_, jonswap_r(w / wp_));
}

void WaveFieldParams::validate(std::string_view prefix) const {
  if (n_components < 1 || n_components > 100000)
    throw InvalidParameter(check::join_key(prefix, "n_components"), std::to_string(n_components),
                           "an integer in [1, 100000]");
  if (discretisation != Discretisation::EqualFrequency &&
      discretisation != Discretisation::EqualEnergy)
    throw InvalidParameter(check::join_key(prefix, "discretisation"),
                           std::to_string(static_cast<int>(discretisation)),
                           "EqualFrequency or EqualEnergy");
  check::open(prefix, "omega_min_factor", omega_min_factor, 0.0, 20.0);
  if (!(omega_max_factor > omega_min_factor && omega_max_factor <= 20.0))
    throw InvalidParameter(check::join_key(prefix, "omega_max_factor"), check::fmt(omega_max_factor),
                           "(omega_min_factor = " + check::fmt(omega_min_factor) + ", 20]");
  check::closed(prefix, "frequency_jitter", frequency_jitter, 0.0, 1.0);
  check::finite(prefix, "wave_heading_rad", wave_heading_rad);
  check::closed(prefix, "spreading_s", spreading_s, 0.0, 1000.0);
}

WaveField::WaveField(const WaveSpectrum& S, const WaveFieldParams& p, double speed_mps)
    : speed_mps_(speed_mps) {
  p.validate("waves");
  check::non_negative("", "speed_mps", speed_mps);
  const int n = p.n_components;
  const double lo = p.omega_min_factor * S.peak_frequency_radps();
  const double hi = p.omega_max_factor * S.peak_frequency_radps();
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);

  components_.resize(static_cast<std::size_t>(n));
  // Frequencies and amplitudes.
  const double dw = (hi - lo) / n;
  bool equal_energy = p.discretisation == Discretisation::EqualEnergy;
  std::vector<double> w_grid, e_cum;  // fine grid and cumulative variance (EqualEnergy)
  double e_band = 0.0;
  if (equal_energy) {
    const int m = std::max(4000, 40 * n);
    const double h = (hi - lo) / m;
    w_grid.resize(static_cast<std::size_t>(m) + 1);
    e_cum.resize(static_cast<std::size_t>(m) + 1);
    w_grid[0] = lo;
    e_cum[0] = 0.0;
    for (int j = 0; j < m; ++j) {
      const double a = lo + j * h, b = a + h;
      w_grid[static_cast<std::size_t>(j) + 1] = b;
      e_cum[static_cast<std::size_t>(j) + 1] =
          e_cum[static_cast<std::size_t>(j)] + h / 6.0 * (S(a) + 4.0 * S(0.5 * (a + b)) + S(b));
    }
    e_band = e_cum.back();
    if (!(e_band > 0.0)) equal_energy = false;  // calm sea: no energy to share out
  }
  // Inverse of the cumulative variance (linear within a fine cell).
  auto quantile = [&](double e) {
    const auto it = std::upper_bound(e_cum.begin(), e_cum.end(), e);
    const std::size_t j = std::clamp<std::size_t>(static_cast<std::size_t>(it - e_cum.begin()), 1,
                                                  e_cum.size() - 1);
    const double e0 = e_cum[j - 1], e1 = e_cum[j];
    const double f = e1 > e0 ? (e - e0) / (e1 - e0) : 0.5;
    return w_grid[j - 1] + std::clamp(f, 0.0, 1.0) * (w_grid[j] - w_grid[j - 1]);
  };

  for (int i = 0; i < n; ++i) {
    WaveComponent& c = components_[static_cast<std::size_t>(i)];
    c.phase_rad = 2.0 * kPi * u01(rng);
    const double jitter = p.frequency_jitter * (u01(rng) - 0.5);  // in (-1/2, 1/2) of a bin
    if (equal_energy) {
      c.omega_radps = quantile((i + 0.5 + jitter) / n * e_band);
      c.amplitude_m = std::sqrt(2.0 * e_band / n);
    } else {
      const double a = lo + i * dw;
      c.omega_radps = a + (0.5 + jitter) * dw;
      c.amplitude_m = std::sqrt(2.0 * std::max(0.0, integrate(S, a, a + dw, 32)));
    }
    double dbeta = 0.0;
    if (p.spreading_s > 0.0) {
      for (;;) {  // rejection sampling of cos^(2s)(dbeta/2) on (-pi, pi]
        dbeta = kPi * (2.0 * u01(rng) - 1.0);
        if (u01(rng) <= std::pow(std::cos(0.5 * dbeta), 2.0 * p.spreading_s)) break;
      }
    }
    c.beta_rad = p.wave_heading_rad + dbeta;
    c.k_radpm = c.omega_radps * c.omega_radps / kGravity;
    c.omega_e_radps = encounter_frequency(c.omega_radps, speed_mps, c.beta_rad);
  }
}

WaveField::WaveField(std::vector<WaveComponent> components, double speed_mps)
    : components_(std::move(components)), speed_mps_(speed_mps) {
  check::non_negative("", "speed_mps", speed_mps);
  for (std::size_t i = 0; i < components_.size(); ++i) {
    WaveComponent& c = components_[i];
    const std::string key = "components[" + std::to_string(i) + "]";
    check::positive(key, "omega_radps", c.omega_radps);
    check::non_negative(key, "amplitude_m", c.amplitude_m);
    check::finite(key, "phase_rad", c.phase_rad);
    check::finite(key, "beta_rad", c.beta_rad);
    c.k_radpm = c.omega_radps * c.omega_radps / kGravity;
    c.omega_e_radps = encounter_frequency(c.omega_radps, speed_mps, c.beta_rad);
  }
}

double WaveField::elevation(double t) const {
  double z = 0.0;
  for (const WaveComponent& c : components_) z += c.amplitude_m * std::cos(c.omega_e_radps * t + c.phase_rad);
  return z;
}

double WaveField::elevation(double t, double x, double y) const {
  double z = 0.0;
  for (const WaveComponent& c : components_)
    z += c.amplitude_m * std::cos(c.omega_e_radps * t -
                                  c.k_radpm * (x * std::cos(c.beta_rad) + y * std::sin(c.beta_rad)) +
                                  c.phase_rad);
  return z;
}

double WaveField::variance_m2() const {
  double v = 0.0;
  for (const WaveComponent& c : components_) v += 0.5 * c.amplitude_m * c.amplitude_m;
  return v;
}

double WaveField::hs_m() const { return 4.0 * std::sqrt(variance_m2()); }

}  // namespace ffibvs::sim
