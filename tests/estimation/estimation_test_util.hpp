#pragma once
// Shared helpers of the estimation tests: chi-square bands, Gaussian sampling, random SPD
// matrices, the Table-1 ship track.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <array>
#include <cmath>
#include <random>

#include "core/frames.hpp"

namespace ffibvs::estimation::test {

/// Standard normal quantile for p in {0.025, 0.975, 0.005, 0.995} (the bands used here).
inline double normal_quantile(double p) {
  if (p == 0.975) return 1.959963984540054;
  if (p == 0.025) return -1.959963984540054;
  if (p == 0.995) return 2.575829303549;
  if (p == 0.005) return -2.575829303549;
  return std::nan("");
}

/// Chi-square quantile, Wilson-Hilferty (relative error < 1e-3 for dof >= 100, which is
/// where it is used: sums over Monte-Carlo runs).
inline double chi2_quantile(double p, double dof) {
  const double z = normal_quantile(p);
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

/// Two-sided 95 % band of the mean of `runs` independent chi-square(dof) values.
struct Band {
  double lo, hi;
  bool contains(double v) const { return v >= lo && v <= hi; }
};
inline Band mean_chi2_band95(int runs, int dof) {
  const double n = double(runs) * dof;
  return {chi2_quantile(0.025, n) / runs, chi2_quantile(0.975, n) / runs};
}

/// Draws from N(0, C) with the Cholesky factor of C (C PSD; zero rows allowed via LDLT).
template <int N>
Eigen::Matrix<double, N, 1> gaussian(std::mt19937_64& g, const Eigen::Matrix<double, N, N>& C) {
  std::normal_distribution<double> nd;
  Eigen::Matrix<double, N, 1> w;
  for (int i = 0; i < N; ++i) w[i] = nd(g);
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(C);
  Eigen::Matrix<double, N, 1> d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
  Eigen::Matrix<double, N, 1> y = ldlt.matrixL() * (d.asDiagonal() * w);
  return ldlt.transpositionsP().transpose() * y;
}

/// Random symmetric positive definite N x N matrix with eigenvalues in [lo, hi].
inline Eigen::MatrixXd random_spd_dyn(std::mt19937_64& g, int n, double lo, double hi) {
  std::normal_distribution<double> nd;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = nd(g);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Qm = qr.householderQ();
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  Eigen::VectorXd ev(n);
  for (int i = 0; i < n; ++i) ev[i] = std::exp(u(g));
  return Qm * ev.asDiagonal() * Qm.transpose();
}
template <int N>
Eigen::Matrix<double, N, N> random_spd(std::mt19937_64& g, double lo = 0.1, double hi = 10.0) {
  return random_spd_dyn(g, N, lo, hi);
}

/// Smallest eigenvalue of a symmetric matrix.
inline double min_eig_dyn(const Eigen::MatrixXd& A) {
  const Eigen::MatrixXd S = 0.5 * (A + A.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S).eigenvalues().minCoeff();
}
template <class M>
double min_eig(const M& A) {
  return min_eig_dyn(A);
}

/// The paper's Table-1 ship (sea state 4): 5.14 m/s along heading psi, plus surge (along the
/// heading) and sway (across) as three sinusoids each, phases drawn from `seed`.
struct Table1Ship {
  double psi_rad = 0.6;
  double speed_mps = 5.14;
  std::array<double, 3> surge_amp{1.0, 0.36, 0.096}, surge_period{12.0, 8.75, 3.75};
  std::array<double, 3> sway_amp{0.9, 0.32, 0.112}, sway_period{16.3, 5.0, 2.5};
  std::array<double, 3> surge_phase{}, sway_phase{};

  explicit Table1Ship(std::uint64_t seed) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(0.0, 2.0 * kPi);
    for (double& p : surge_phase) p = u(g);
    for (double& p : sway_phase) p = u(g);
  }
  /// Pad position [m] and velocity [m/s] in W (north, east) at t [s].
  void eval(double t, Vec2& p_NE, Vec2& v_NE) const {
    double s = speed_mps * t, sd = speed_mps, w = 0.0, wd = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double a = 2.0 * kPi / surge_period[i], b = 2.0 * kPi / sway_period[i];
      s += surge_amp[i] * std::sin(a * t + surge_phase[i]);
      sd += surge_amp[i] * a * std::cos(a * t + surge_phase[i]);
      w += sway_amp[i] * std::sin(b * t + sway_phase[i]);
      wd += sway_amp[i] * b * std::cos(b * t + sway_phase[i]);
    }
    const Vec2 fwd(std::cos(psi_rad), std::sin(psi_rad)), right(-std::sin(psi_rad),
                                                                 std::cos(psi_rad));
    p_NE = s * fwd + w * right;
    v_NE = sd * fwd + wd * right;
  }
};

}  // namespace ffibvs::estimation::test
