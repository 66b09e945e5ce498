#pragma once
/// \file fusion.hpp
/// Track-to-track fusion of two estimates (x1, P1), (x2, P2) of the same N-dimensional state
/// (one axis of the ship estimator: N = Order + 1), returning the fused estimate of the first
/// K states (K = N for the full state; the estimator asks for K = 2: position and velocity).
/// The marginal over the first K states is exact: it is the top block of the full fusion.
/// x1, x2 may hold several axes as columns (N x Axes) that share P1, P2 (and P12): the
/// factorisations are then done once for all axes.
///
/// Rules (FusionRule):
///  - Paper: P = (P1^-1 + P2^-1)^-1, x = P (P1^-1 x1 + P2^-1 x2) (assumes independent errors).
///    Computed in the equivalent, inverse-free form
///      x = x1 + P1 (P1 + P2)^-1 (x2 - x1),   P = P1 - P1 (P1 + P2)^-1 P1,
///    (P1 (P1+P2)^-1 P2 = (P1^-1 + P2^-1)^-1), which needs one Cholesky factorisation of
///    P1 + P2 and stays accurate when P1 or P2 is ill-conditioned.
///  - BarShalomCampo: with the cross-covariance P12 = E[e1 e2^T]
///      U = P1 + P2 - P12 - P12^T,  x = x1 + (P1 - P12) U^-1 (x2 - x1),
///      P = P1 - (P1 - P12) U^-1 (P1 - P12)^T
///    (the best linear unbiased combination of x1 and x2 given the joint error covariance;
///    P12 = 0 gives the paper's rule).
///  - CovarianceIntersection: P^-1 = w P1^-1 + (1-w) P2^-1, x = P (w P1^-1 x1 + (1-w) P2^-1 x2),
///    w in [0, 1] minimising det P (the determinant is invariant to the units of the state
///    components, the trace of a [m, m/s, ..., m/s^5] covariance is not).  Consistent for any
///    unknown cross-covariance.  Computed in the basis that diagonalises both covariances
///    (P2 = T T^T, P1 = T diag(mu) T^T), where everything is elementwise and w solves a
///    scalar concave maximisation exactly (safeguarded Newton).
/// All fixed-size, no heap allocation.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string_view>

#include "estimation/small_linalg.hpp"

namespace ffibvs::estimation {

/// Track-to-track fusion rule (config key "estimator.fusion"; names as in to_string()).
enum class FusionRule {
  Paper,                  ///< (P1^-1 + P2^-1)^-1, ignores the cross-covariance (default)
  BarShalomCampo,         ///< uses the cross-covariance recursion (ShipEstimator maintains it)
  CovarianceIntersection  ///< omega minimising det P; consistent for unknown correlation
};

/// "Paper", "BarShalomCampo" or "CovarianceIntersection".
inline const char* to_string(FusionRule r) {
  switch (r) {
    case FusionRule::Paper: return "Paper";
    case FusionRule::BarShalomCampo: return "BarShalomCampo";
    case FusionRule::CovarianceIntersection: return "CovarianceIntersection";
  }
  return "?";
}

/// Parses to_string()'s names; returns false (and leaves `out`) on anything else.
inline bool fusion_rule_from_string(std::string_view s, FusionRule& out) {
  for (FusionRule r : {FusionRule::Paper, FusionRule::BarShalomCampo,
                       FusionRule::CovarianceIntersection})
    if (s == to_string(r)) {
      out = r;
      return true;
    }
  return false;
}

/// Fused estimate of the first K states (of each of `Axes` axes sharing the covariance).
template <int K, int Axes = 1>
struct FusedEstimate {
  /// Fused state, column a = axis a.
  Eigen::Matrix<double, K, Axes> x = Eigen::Matrix<double, K, Axes>::Zero();
  Eigen::Matrix<double, K, K> P = Eigen::Matrix<double, K, K>::Zero();  ///< its covariance
  /// CI weight of track 1 in [0, 1]; NaN for the other rules.
  double omega = std::numeric_limits<double>::quiet_NaN();
  /// false when the fusion was impossible (a covariance not positive definite); x, P are then
  /// track 1's.
  bool ok = false;
};

namespace detail {

template <int K, int N, int Axes>
FusedEstimate<K, Axes> track1_only(const Eigen::Matrix<double, N, Axes>& x1,
                                   const Eigen::Matrix<double, N, N>& P1) {
  FusedEstimate<K, Axes> f;
  f.x = x1.template topRows<K>();
  f.P = P1.template topLeftCorner<K, K>();
  return f;
}

}  // namespace detail

/// Bar-Shalom-Campo fusion with cross-covariance P12 = E[(x1 - x)(x2 - x)^T] (see file comment).
template <int K, int N, int Axes>
FusedEstimate<K, Axes> fuse_bar_shalom_campo(const Eigen::Matrix<double, N, Axes>& x1,
                                       const Eigen::Matrix<double, N, N>& P1,
                                       const Eigen::Matrix<double, N, Axes>& x2,
                                       const Eigen::Matrix<double, N, N>& P2,
                                       const Eigen::Matrix<double, N, N>& P12) {
  static_assert(K >= 1 && K <= N, "fuse: K must be in [1, N]");
  using MatN = Eigen::Matrix<double, N, N>;
  const MatN D = P1 - P12;
  const MatN U = P1 + P2 - P12 - P12.transpose();
  // U = L diag(d) L^T.  With V = L^-1 [D_K^T, x2 - x1] (forward substitution only):
  //   D_K U^-1 (x2 - x1) = V_D^T diag(1/d) V_x,   D_K U^-1 D_K^T = V_D^T diag(1/d) V_D.
  MatN L;
  Eigen::Matrix<double, N, 1> inv_d;
  if (!detail::ldlt<N>(U, L, inv_d)) return detail::track1_only<K, N, Axes>(x1, P1);
  Eigen::Matrix<double, N, K + Axes> V;
  V.template leftCols<K>() = D.template topRows<K>().transpose();
  V.template rightCols<Axes>() = x2 - x1;
  detail::solve_unit_lower<N>(L, V);
  const Eigen::Matrix<double, K, N> VDt_Dinv =
      V.template leftCols<K>().transpose() * inv_d.asDiagonal();
  FusedEstimate<K, Axes> f;
  f.x = x1.template topRows<K>() + VDt_Dinv * V.template rightCols<Axes>();
  const Eigen::Matrix<double, K, K> Pk =
      P1.template topLeftCorner<K, K>() - VDt_Dinv * V.template leftCols<K>();
  f.P = 0.5 * (Pk + Pk.transpose());
  f.ok = true;
  return f;
}

/// The paper's rule (independent tracks): Bar-Shalom-Campo with P12 = 0.
template <int K, int N, int Axes>
FusedEstimate<K, Axes> fuse_paper(const Eigen::Matrix<double, N, Axes>& x1,
                            const Eigen::Matrix<double, N, N>& P1,
                            const Eigen::Matrix<double, N, Axes>& x2,
                            const Eigen::Matrix<double, N, N>& P2) {
  return fuse_bar_shalom_campo<K, N, Axes>(x1, P1, x2, P2, Eigen::Matrix<double, N, N>::Zero());
}

/// Covariance intersection, omega minimising det P (see file comment).
template <int K, int N, int Axes>
FusedEstimate<K, Axes> fuse_covariance_intersection(const Eigen::Matrix<double, N, Axes>& x1,
                                              const Eigen::Matrix<double, N, N>& P1,
                                              const Eigen::Matrix<double, N, Axes>& x2,
                                              const Eigen::Matrix<double, N, N>& P2) {
  static_assert(K >= 1 && K <= N, "fuse: K must be in [1, N]");
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  MatN L;
  if (!detail::cholesky<N>(P2, L)) return detail::track1_only<K, N, Axes>(x1, P1);
  // M = L^-1 P1 L^-T (symmetric); its eigenvalues mu are those of P1 relative to P2.
  const MatN X = L.template triangularView<Eigen::Lower>().solve(P1);  // L^-1 P1
  MatN M = L.template triangularView<Eigen::Lower>().solve(X.transpose());
  M = 0.5 * (M + M.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<MatN> eig(M);
  if (eig.info() != Eigen::Success) return detail::track1_only<K, N, Axes>(x1, P1);
  const VecN mu = eig.eigenvalues();
  if (!(mu.minCoeff() > 0.0)) return detail::track1_only<K, N, Axes>(x1, P1);
  const MatN T = L * eig.eigenvectors();  // P2 = T T^T, P1 = T diag(mu) T^T
  // In the u = T^-1 x basis: P1 -> diag(mu), P2 -> I, and
  //   det P(w) ~ prod_i mu_i / (w + (1-w) mu_i):  maximise g(w) = sum_i log(w + (1-w) mu_i),
  //   g'(w) = sum_i (1 - mu_i) / (w + (1-w) mu_i),  g'' <= 0 (concave).
  auto dg = [&](double w) {
    double s = 0.0;
    for (int i = 0; i < N; ++i) s += (1.0 - mu[i]) / (w + (1.0 - w) * mu[i]);
    return s;
  };
  double w;
  if (dg(0.0) <= 0.0) {
    w = 0.0;
  } else if (dg(1.0) >= 0.0) {
    w = 1.0;
  } else {
    double lo = 0.0, hi = 1.0;
    w = 0.5;
    for (int it = 0; it < 100; ++it) {
      const double d = dg(w);
      if (d > 0.0) lo = w; else hi = w;
      double d2 = 0.0;
      for (int i = 0; i < N; ++i) {
        const double a = (1.0 - mu[i]) / (w + (1.0 - w) * mu[i]);
        d2 -= a * a;
      }
      double wn = (d2 < 0.0) ? w - d / d2 : 0.5 * (lo + hi);
      if (!(wn > lo && wn < hi)) wn = 0.5 * (lo + hi);  // Newton left the bracket: bisect
      if (std::abs(wn - w) < 1e-14 || hi - lo < 1e-14) {
        w = wn;
        break;
      }
      w = wn;
    }
  }
  // Lower-triangular solves give T^-1 x = V^T L^-1 x.
  using State = Eigen::Matrix<double, N, Axes>;
  const State u1 =
      eig.eigenvectors().transpose() * L.template triangularView<Eigen::Lower>().solve(x1);
  const State u2 =
      eig.eigenvectors().transpose() * L.template triangularView<Eigen::Lower>().solve(x2);
  VecN d;
  State uf;
  for (int i = 0; i < N; ++i) {
    const double den = w + (1.0 - w) * mu[i];
    d[i] = mu[i] / den;
    uf.row(i) = (w * u1.row(i) + ((1.0 - w) * mu[i]) * u2.row(i)) / den;
  }
  const Eigen::Matrix<double, K, N> TK = T.template topRows<K>();
  FusedEstimate<K, Axes> f;
  f.x = TK * uf;
  const Eigen::Matrix<double, K, K> Pk = TK * d.asDiagonal() * TK.transpose();
  f.P = 0.5 * (Pk + Pk.transpose());
  f.omega = w;
  f.ok = true;
  return f;
}

/// Dispatch on the rule; P12 is used only by BarShalomCampo.
template <int K, int N, int Axes>
FusedEstimate<K, Axes> fuse_tracks(FusionRule rule, const Eigen::Matrix<double, N, Axes>& x1,
                             const Eigen::Matrix<double, N, N>& P1,
                             const Eigen::Matrix<double, N, Axes>& x2,
                             const Eigen::Matrix<double, N, N>& P2,
                             const Eigen::Matrix<double, N, N>& P12) {
  switch (rule) {
    case FusionRule::BarShalomCampo:
      return fuse_bar_shalom_campo<K, N, Axes>(x1, P1, x2, P2, P12);
    case FusionRule::CovarianceIntersection:
      return fuse_covariance_intersection<K, N, Axes>(x1, P1, x2, P2);
    case FusionRule::Paper: break;
  }
  return fuse_paper<K, N, Axes>(x1, P1, x2, P2);
}

}  // namespace ffibvs::estimation
