// Tests of wave spectra, the WMO table and the irregular wave field against closed forms and
// independent numerical references (quadrature, periodograms, earth-fixed wave kinematics).
#include "sim/waves.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace ffibvs::sim {
namespace {

/// Simpson integral of f on [a, b] with n (even) intervals.
double simpson(const std::function<double(double)>& f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return s * h / 3.0;
}

/// Spectral moment m_n = int w^n S(w) dw (n < 4): Simpson over [0.05, 60] wp plus the tail
/// beyond W = 60 wp, where S -> C (5/16) Hs^2 wp^4 w^-5 (exp(-1.25 (wp/w)^4) = 1 - 2e-7 there,
/// gamma^r = 1): tail = C (5/16) Hs^2 wp^4 W^(n-4) / (4 - n).
double moment(const WaveSpectrum& S, int n) {
  const double wp = S.peak_frequency_radps(), W = 60.0 * wp;
  const double body = simpson([&](double w) { return std::pow(w, n) * S(w); }, 0.05 * wp, W, 400000);
  const double tail = S.normalisation() * (5.0 / 16.0) * S.hs_m() * S.hs_m() * std::pow(wp, 4) *
                      std::pow(W, n - 4) / (4 - n);
  return body + tail;
}

/// Maximiser of S by golden-section search on [a, b].
double argmax(const WaveSpectrum& S, double a, double b) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - g * (b - a), d = a + g * (b - a);
  while (b - a > 1e-12) {
    if (S(c) > S(d)) b = d;
    else a = c;
    c = b - g * (b - a);
    d = a + g * (b - a);
  }
  return 0.5 * (a + b);
}

TEST(WaveSpectrum, IttcIntegratesToHsSquaredOver16ForEveryPeriodKind) {
  for (PeriodKind kind : {PeriodKind::Peak, PeriodKind::Mean, PeriodKind::ZeroCrossing}) {
    const WaveSpectrum S = WaveSpectrum::ittc(2.3, 7.0, kind);
    EXPECT_NEAR(moment(S, 0), 2.3 * 2.3 / 16.0, 1e-5 * 2.3 * 2.3 / 16.0);
  }
}

TEST(WaveSpectrum, IttcPeriodsAreTheConfiguredOnes) {
  const double T = 7.0;
  const WaveSpectrum mean = WaveSpectrum::ittc(2.0, T, PeriodKind::Mean);
  EXPECT_NEAR(2.0 * kPi * moment(mean, 0) / moment(mean, 1), T, 1e-4);
  const WaveSpectrum tz = WaveSpectrum::ittc(2.0, T, PeriodKind::ZeroCrossing);
  EXPECT_NEAR(2.0 * kPi * std::sqrt(moment(tz, 0) / moment(tz, 2)), T, 1e-4);
  const WaveSpectrum tp = WaveSpectrum::ittc(2.0, T, PeriodKind::Peak);
  EXPECT_NEAR(2.0 * kPi / argmax(tp, 0.1, 5.0), T, 1e-6);
  // The ITTC's published (rounded) form in T1: S = 173 Hs^2 T1^-4 w^-5 exp(-691 T1^-4 w^-4).
  for (double w : {0.6, 0.9, 1.2, 2.0}) {
    const double published = 173.0 * 4.0 / std::pow(T, 4) * std::pow(w, -5) *
                             std::exp(-691.0 / std::pow(T, 4) * std::pow(w, -4));
    EXPECT_NEAR(mean(w) / published, 1.0, 6e-3) << "w = " << w;
  }
  // Known ratios of the PM shape: Tz / Tp = 0.710, T1 / Tp = 0.772.
  EXPECT_NEAR(tz.peak_period_s() * 0.710, T, 2e-3 * T);
  EXPECT_NEAR(mean.peak_period_s() * 0.772, T, 2e-3 * T);
}

TEST(WaveSpectrum, JonswapIntegratesToHsSquaredOver16AndPeaksAtTp) {
  for (double gamma : {1.0, 2.0, 3.3, 7.0}) {
    const WaveSpectrum S = WaveSpectrum::jonswap(3.0, 9.0, gamma);
    EXPECT_NEAR(moment(S, 0), 9.0 / 16.0, 1e-5 * 9.0 / 16.0) << "gamma = " << gamma;
    EXPECT_NEAR(2.0 * kPi / argmax(S, 0.2, 3.0), 9.0, 1e-6) << "gamma = " << gamma;
    // Peak value: C(gamma) gamma times the ITTC peak; C close to DNV's 1 - 0.287 ln(gamma).
    const WaveSpectrum pm = WaveSpectrum::ittc(3.0, 9.0, PeriodKind::Peak);
    const double wp = 2.0 * kPi / 9.0;
    EXPECT_NEAR(S(wp) / pm(wp), S.normalisation() * gamma, 1e-12);
    EXPECT_NEAR(S.normalisation(), 1.0 - 0.287 * std::log(gamma), 0.015) << "gamma = " << gamma;
  }
  // The enhancement's width: sigma = 0.07 below the peak, 0.09 above (Hasselmann et al. 1973).
  const double gamma = 3.3, wp = 2.0 * kPi / 9.0;
  const WaveSpectrum js = WaveSpectrum::jonswap(3.0, 9.0, gamma);
  const WaveSpectrum base = WaveSpectrum::ittc(3.0, 9.0, PeriodKind::Peak);
  for (double x : {0.9, 0.95, 1.05, 1.1, 1.2}) {
    const double sigma = x <= 1.0 ? 0.07 : 0.09;
    const double r = std::exp(-(x - 1.0) * (x - 1.0) / (2.0 * sigma * sigma));
    EXPECT_NEAR(js(x * wp) / base(x * wp), js.normalisation() * std::pow(gamma, r), 1e-12) << "x = " << x;
  }
  // gamma = 1 is the ITTC spectrum.
  const WaveSpectrum j1 = WaveSpectrum::jonswap(3.0, 9.0, 1.0), pm = WaveSpectrum::ittc(3.0, 9.0, PeriodKind::Peak);
  for (double w : {0.3, 0.7, 1.5}) EXPECT_DOUBLE_EQ(j1(w), pm(w));
}

TEST(WaveSpectrum, ZeroForNonPositiveFrequencyAndCalmSea) {
  const WaveSpectrum S = WaveSpectrum::ittc(2.0, 8.0, PeriodKind::Peak);
  EXPECT_EQ(S(0.0), 0.0);
  EXPECT_EQ(S(-1.0), 0.0);
  EXPECT_EQ(WaveSpectrum::ittc(0.0, 8.0, PeriodKind::Peak)(0.8), 0.0);
}

TEST(SeaState, WmoTableIsContiguousWithRepresentativesInRange) {
  for (int c = 0; c <= 7; ++c) {
    const SeaStateRow& r = wmo_sea_state(c);
    EXPECT_EQ(r.code, c);
    EXPECT_GE(r.hs_m, r.hs_min_m);
    EXPECT_LE(r.hs_m, r.hs_max_m);
    EXPECT_GT(r.tp_s, 0.0);
    if (c > 0) {
      EXPECT_EQ(r.hs_min_m, wmo_sea_state(c - 1).hs_max_m);
    }
  }
  EXPECT_EQ(wmo_sea_state(4).hs_min_m, 1.25);  // the paper's sea state 4: 1.25 - 2.5 m
  EXPECT_EQ(wmo_sea_state(4).hs_max_m, 2.5);
  EXPECT_EQ(wmo_sea_state(7).hs_max_m, 9.0);
  EXPECT_EQ(wmo_sea_state(0).hs_m, 0.0);
  for (int bad : {-1, 8}) {
    try {
      wmo_sea_state(bad);
      FAIL() << bad;
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.key(), "sea_state");
    }
  }
  const SeaParams s5 = SeaParams::from_sea_state(5, SpectrumKind::Jonswap);
  EXPECT_EQ(s5.hs_m, wmo_sea_state(5).hs_m);
  EXPECT_EQ(s5.period_s, wmo_sea_state(5).tp_s);
  EXPECT_EQ(s5.period_kind, PeriodKind::Peak);
  EXPECT_NO_THROW(s5.validate("sea"));
}

template <class P, class M>
std::string key_of(M mutate, const char* prefix) {
  P p;
  mutate(p);
  try {
    p.validate(prefix);
  } catch (const InvalidParameter& e) {
    return e.key();
  }
  return "no throw";
}

TEST(SeaParams, ValidateNamesTheKey) {
  auto k = [](auto m) { return key_of<SeaParams>(m, "ship.sea"); };
  EXPECT_EQ(k([](SeaParams&) {}), "no throw");
  EXPECT_EQ(k([](SeaParams& p) { p.hs_m = -0.1; }), "ship.sea.hs_m");
  EXPECT_EQ(k([](SeaParams& p) { p.period_s = 0.0; }), "ship.sea.period_s");
  EXPECT_EQ(k([](SeaParams& p) { p.gamma = 0.9; }), "ship.sea.gamma");
  EXPECT_EQ(k([](SeaParams& p) { p.gamma = 21.0; }), "ship.sea.gamma");
  EXPECT_EQ(k([](SeaParams& p) { p.spectrum = static_cast<SpectrumKind>(5); }), "ship.sea.spectrum");
  EXPECT_EQ(k([](SeaParams& p) { p.period_kind = static_cast<PeriodKind>(5); }), "ship.sea.period_kind");
  EXPECT_EQ(k([](SeaParams& p) {
              p.spectrum = SpectrumKind::Jonswap;
              p.period_kind = PeriodKind::Mean;
            }),
            "ship.sea.period_kind");
  SeaParams bad;
  bad.hs_m = -1.0;
  EXPECT_THROW(WaveSpectrum{bad}, InvalidParameter);
}

TEST(WaveFieldParams, ValidateNamesTheKey) {
  auto k = [](auto m) { return key_of<WaveFieldParams>(m, "ship.waves"); };
  EXPECT_EQ(k([](WaveFieldParams&) {}), "no throw");
  EXPECT_EQ(k([](WaveFieldParams& p) { p.n_components = 0; }), "ship.waves.n_components");
  EXPECT_EQ(k([](WaveFieldParams& p) { p.discretisation = static_cast<Discretisation>(3); }),
            "ship.waves.discretisation");
  EXPECT_EQ(k([](WaveFieldParams& p) { p.omega_min_factor = 0.0; }), "ship.waves.omega_min_factor");
  EXPECT_EQ(k([](WaveFieldParams& p) { p.omega_max_factor = 0.4; }), "ship.waves.omega_max_factor");
  EXPECT_EQ(k([](WaveFieldParams& p) { p.omega_max_factor = 25.0; }), "ship.waves.omega_max_factor");
  EXPECT_EQ(k([](WaveFieldParams& p) { p.frequency_jitter = 1.5; }), "ship.waves.frequency_jitter");
  EXPECT_EQ(k([](WaveFieldParams& p) { p.wave_heading_rad = INFINITY; }), "ship.waves.wave_heading_rad");
  EXPECT_EQ(k([](WaveFieldParams& p) { p.spreading_s = -1.0; }), "ship.waves.spreading_s");
}

TEST(WaveField, EqualEnergyComponentsShareTheBandVarianceEqually) {
  const WaveSpectrum S = WaveSpectrum::jonswap(2.0, 8.0, 3.3);
  WaveFieldParams p;
  p.n_components = 150;
  const WaveField f(S, p, 5.0);
  const double wp = S.peak_frequency_radps();
  const double band = simpson([&](double w) { return S(w); }, 0.5 * wp, 4.0 * wp, 200000);
  EXPECT_NEAR(f.variance_m2(), band, 1e-4 * band);
  EXPECT_NEAR(f.variance_m2(), 4.0 / 16.0, 0.01 * 4.0 / 16.0);  // the band holds > 99 % of m0
  const auto& c = f.components();
  ASSERT_EQ(c.size(), 150u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_DOUBLE_EQ(c[i].amplitude_m, c[0].amplitude_m);
    EXPECT_GE(c[i].omega_radps, 0.5 * wp);
    EXPECT_LE(c[i].omega_radps, 4.0 * wp);
    if (i > 0) {
      EXPECT_GE(c[i].omega_radps, c[i - 1].omega_radps);  // one per energy bin
    }
    EXPECT_GE(c[i].phase_rad, 0.0);
    EXPECT_LT(c[i].phase_rad, 2.0 * kPi);
  }
  // Each component lies inside its own equal-energy bin: i/N <= F(w_i)/F(band) <= (i+1)/N.
  for (std::size_t i = 0; i < c.size(); i += 10) {
    const double frac = simpson([&](double w) { return S(w); }, 0.5 * wp, c[i].omega_radps, 20000) / band;
    EXPECT_GE(frac, (i - 1e-3) / 150.0);
    EXPECT_LE(frac, (i + 1 + 1e-3) / 150.0);
  }
}

TEST(WaveField, EqualFrequencyBinsCarryTheBinIntegral) {
  const WaveSpectrum S = WaveSpectrum::ittc(1.5, 7.0, PeriodKind::Peak);
  WaveFieldParams p;
  p.discretisation = Discretisation::EqualFrequency;
  p.n_components = 60;
  p.frequency_jitter = 0.0;
  const WaveField f(S, p, 0.0);
  const double wp = S.peak_frequency_radps(), lo = 0.5 * wp, dw = 3.5 * wp / 60.0;
  for (std::size_t i = 0; i < 60; ++i) {
    const auto& c = f.components()[i];
    EXPECT_NEAR(c.omega_radps, lo + (i + 0.5) * dw, 1e-12);
    const double e = simpson([&](double w) { return S(w); }, lo + i * dw, lo + (i + 1) * dw, 2000);
    EXPECT_NEAR(0.5 * c.amplitude_m * c.amplitude_m, e, 1e-9 + 1e-7 * e);
    EXPECT_EQ(c.omega_e_radps, c.omega_radps);  // U = 0: no Doppler shift
  }
  // With jitter, each frequency stays inside its bin and differs from the centre.
  p.frequency_jitter = 1.0;
  const WaveField g(S, p, 0.0);
  int off_centre = 0;
  for (std::size_t i = 0; i < 60; ++i) {
    const double w = g.components()[i].omega_radps;
    EXPECT_GE(w, lo + i * dw);
    EXPECT_LE(w, lo + (i + 1) * dw);
    off_centre += std::abs(w - (lo + (i + 0.5) * dw)) > 1e-3 * dw;
  }
  EXPECT_GT(off_centre, 50);
}

TEST(WaveField, SeedDeterminesTheRealisation) {
  const WaveSpectrum S = WaveSpectrum::ittc(2.0, 8.0, PeriodKind::Peak);
  WaveFieldParams p;
  const WaveField a(S, p, 5.0), b(S, p, 5.0);
  p.seed = 2;
  const WaveField c(S, p, 5.0);
  EXPECT_EQ(a.elevation(12.3), b.elevation(12.3));
  EXPECT_NE(a.components()[0].phase_rad, c.components()[0].phase_rad);
}

TEST(WaveField, EncounterFrequencyFollowsTheHeadingConvention) {
  const double w = 0.7, U = 5.0, k = w * w / kGravity;
  EXPECT_NEAR(encounter_frequency(w, U, kPi), w + k * U, 1e-15);        // head seas: faster
  EXPECT_NEAR(encounter_frequency(w, U, 0.0), w - k * U, 1e-15);        // following: slower
  EXPECT_NEAR(encounter_frequency(w, U, 0.5 * kPi), w, 1e-15);          // beam seas
  EXPECT_LT(encounter_frequency(2.5, 10.0, 0.0), 0.0);                  // overtaken waves: signed
}

TEST(WaveField, ElevationMatchesTheEarthFixedWaveAtTheMovingShip) {
  // Earth-fixed, NED: zeta(p, t) = sum a cos(w t - k (p_N cos chi + p_E sin chi) + phase),
  // waves travelling toward chi = psi0 + beta (clockwise from north); the ship's motion centre
  // moves at U along psi0 from the origin.
  std::vector<WaveComponent> comps(5);
  const double betas[] = {kPi, 0.3, -1.2, 2.0, 0.5 * kPi};
  for (std::size_t i = 0; i < comps.size(); ++i) {
    comps[i].omega_radps = 0.4 + 0.25 * i;
    comps[i].amplitude_m = 0.2 + 0.1 * i;
    comps[i].phase_rad = 1.1 * i;
    comps[i].beta_rad = betas[i];
  }
  const double U = 6.0, psi0 = 0.7;
  const WaveField f(comps, U);
  auto earth = [&](const Vec2& p_NE, double t) {
    double z = 0.0;
    for (const auto& c : comps) {
      const double chi = psi0 + c.beta_rad, k = c.omega_radps * c.omega_radps / kGravity;
      z += c.amplitude_m *
           std::cos(c.omega_radps * t - k * (p_NE.x() * std::cos(chi) + p_NE.y() * std::sin(chi)) + c.phase_rad);
    }
    return z;
  };
  const Vec2 along(std::cos(psi0), std::sin(psi0)), starboard(-std::sin(psi0), std::cos(psi0));
  for (double t : {0.0, 3.7, 41.2, 300.0}) {
    const Vec2 p_ship = U * t * along;
    EXPECT_NEAR(f.elevation(t), earth(p_ship, t), 1e-9);
    EXPECT_NEAR(f.elevation(t, 12.0, -4.0), earth(p_ship + 12.0 * along - 4.0 * starboard, t), 1e-9);
  }
}

/// In-place radix-2 FFT.
void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> wl = std::polar(1.0, -2.0 * kPi / static_cast<double>(len));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0);
      for (std::size_t j = 0; j < len / 2; ++j) {
        const std::complex<double> u = a[i + j], v = a[i + j + len / 2] * w;
        a[i + j] = u + v;
        a[i + j + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

/// Welch PSD (Hann, 50 % overlap) of x sampled at dt: one-sided density per rad/s at bins
/// omega_j = 2 pi j / (nseg dt).
std::vector<double> welch(const std::vector<double>& x, double dt, std::size_t nseg) {
  std::vector<double> psd(nseg / 2 + 1, 0.0), win(nseg);
  double wsum = 0.0;
  for (std::size_t i = 0; i < nseg; ++i) {
    win[i] = 0.5 - 0.5 * std::cos(2.0 * kPi * i / nseg);
    wsum += win[i] * win[i];
  }
  int segments = 0;
  for (std::size_t s = 0; s + nseg <= x.size(); s += nseg / 2, ++segments) {
    std::vector<std::complex<double>> a(nseg);
    for (std::size_t i = 0; i < nseg; ++i) a[i] = win[i] * x[s + i];
    fft(a);
    for (std::size_t j = 0; j < psd.size(); ++j) psd[j] += std::norm(a[j]);
  }
  // One-sided density in rad/s: |X|^2 dt / (sum w^2) / (2 pi) * 2.
  for (double& v : psd) v *= 2.0 * dt / (wsum * segments * 2.0 * kPi);
  return psd;
}

TEST(WaveField, ThirtyMinutesOfElevationHaveTheConfiguredHsAndEncounterPeak) {
  const SeaParams sea = SeaParams::from_sea_state(4);  // Hs 1.88 m, Tp 8.8 s, ITTC
  const WaveSpectrum S(sea);
  for (double U : {0.0, 5.14}) {
    WaveFieldParams p;
    p.n_components = 200;
    p.wave_heading_rad = kPi;  // head seas
    p.seed = 7;
    const WaveField f(S, p, U);
    const double dt = 0.1;
    std::vector<double> z(18000);
    double sum = 0.0, sum2 = 0.0;
    for (std::size_t i = 0; i < z.size(); ++i) {
      z[i] = f.elevation(i * dt);
      sum += z[i];
      sum2 += z[i] * z[i];
    }
    const double mean = sum / z.size(), var = sum2 / z.size() - mean * mean;
    EXPECT_NEAR(4.0 * std::sqrt(var), sea.hs_m, 0.1 * sea.hs_m) << "U = " << U;

    const std::size_t nseg = 2048;
    const std::vector<double> psd = welch(z, dt, nseg);
    const double dw_bin = 2.0 * kPi / (nseg * dt);
    const std::size_t j_peak = static_cast<std::size_t>(std::max_element(psd.begin(), psd.end()) - psd.begin());
    const double w_peak_measured = j_peak * dw_bin;
    // Expected: the peak of the encounter spectrum S_e(w_e) = S(w) / |d w_e / d w|.
    double best = 0.0, w_e_peak = 0.0;
    for (double w = 0.2; w < 3.0; w += 1e-5) {
      const double we = std::abs(encounter_frequency(w, U, kPi));
      const double se = S(w) / std::abs(1.0 + 2.0 * w * U / kGravity);
      if (se > best) {
        best = se;
        w_e_peak = we;
      }
    }
    EXPECT_LE(std::abs(w_peak_measured - w_e_peak), 2.0 * dw_bin) << "U = " << U;
    if (U > 0.0) {  // the shift is real: far more than two bins from the earth-frame peak
      EXPECT_GT(w_e_peak - S.peak_frequency_radps(), 6.0 * dw_bin);
    }
    // Parseval: the PSD integrates to the variance.
    double area = 0.0;
    for (double v : psd) area += v * dw_bin;
    EXPECT_NEAR(area, var, 0.05 * var);
  }
}

TEST(WaveField, DirectionalSpreadingHasTheCos2sMoment) {
  // D(dbeta) ~ cos^(2s)(dbeta / 2)  =>  E[cos dbeta] = s / (s + 1),
  // E[cos 2 dbeta] = s (s - 1) / ((s + 1) (s + 2)): the Monte-Carlo band is 4 standard errors.
  const WaveSpectrum S = WaveSpectrum::ittc(2.0, 8.0, PeriodKind::Peak);
  for (double s : {1.0, 5.0, 20.0}) {
    WaveFieldParams p;
    p.n_components = 4000;
    p.spreading_s = s;
    p.wave_heading_rad = 2.0;
    const WaveField f(S, p, 5.0);
    double m = 0.0, m_sin = 0.0;
    for (const auto& c : f.components()) {
      m += std::cos(c.beta_rad - 2.0);
      m_sin += std::sin(c.beta_rad - 2.0);
    }
    m /= 4000.0;
    m_sin /= 4000.0;
    const double m1 = s / (s + 1.0), m2 = s * (s - 1.0) / ((s + 1.0) * (s + 2.0));
    const double var_cos = 0.5 * (1.0 + m2) - m1 * m1, var_sin = 0.5 * (1.0 - m2);
    EXPECT_NEAR(m, m1, 4.0 * std::sqrt(var_cos / 4000.0)) << "s = " << s;
    EXPECT_NEAR(m_sin, 0.0, 4.0 * std::sqrt(var_sin / 4000.0)) << "s = " << s;  // symmetric
  }
  WaveFieldParams p;  // s = 0: long-crested
  const WaveField f(S, p, 5.0);
  for (const auto& c : f.components()) EXPECT_EQ(c.beta_rad, p.wave_heading_rad);
}

TEST(WaveField, ExcitationSumsGainTimesAmplitudeTimesCos) {
  std::vector<WaveComponent> comps(2);
  comps[0] = {0.8, 0.0, kPi, 0.5, 0.3, 0.0};
  comps[1] = {1.1, 0.0, 2.0, 0.25, -1.0, 0.0};
  const WaveField f(comps, 4.0);
  auto gain = [](const WaveComponent& w) {
    return std::array<std::complex<double>, 2>{std::complex<double>(2.0, 0.0),
                                               std::complex<double>(0.0, w.omega_radps)};
  };
  const WaveExcitation<2> ex = f.excitation<2>(gain);
  for (double t : {0.0, 1.3, 17.0}) {
    double F[2];
    ex.force(t, F);
    double ref0 = 0.0, ref1 = 0.0;
    for (const auto& c : f.components()) {
      const std::complex<double> e = std::polar(c.amplitude_m, c.omega_e_radps * t + c.phase_rad);
      ref0 += (gain(c)[0] * e).real();
      ref1 += (gain(c)[1] * e).real();
    }
    EXPECT_NEAR(F[0], ref0, 1e-12);
    EXPECT_NEAR(F[1], ref1, 1e-12);
  }
}

}  // namespace
}  // namespace ffibvs::sim
