#pragma once
/// \file small_linalg.hpp
/// Cholesky factorisation and triangular solves for small fixed-size matrices (M <= ~12),
/// written as plain compile-time-bounded loops.  Eigen's LLT routes multi-column solves
/// through its blocked large-matrix kernels, which dominate the estimator's step time at
/// these sizes; these do the same arithmetic (the textbook algorithms) without that overhead.

#include <Eigen/Core>
#include <cmath>

// Small fixed trip counts: ask GCC to unroll fully (the loops are latency-bound otherwise).
#if defined(__GNUC__) && !defined(__clang__)
#define FFIBVS_UNROLL _Pragma("GCC unroll 16")
#else
#define FFIBVS_UNROLL
#endif

namespace ffibvs::estimation::detail {

/// Lower Cholesky factor L of a symmetric positive definite S (S = L L^T; only the lower
/// triangle of S is read).  Returns false, leaving L unspecified, if S is not (numerically)
/// positive definite or has a non-finite entry.
template <int M>
bool cholesky(const Eigen::Matrix<double, M, M>& S, Eigen::Matrix<double, M, M>& L) {
  L.setZero();
  FFIBVS_UNROLL
  for (int j = 0; j < M; ++j) {
    double d = S(j, j);
    FFIBVS_UNROLL
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double ljj = std::sqrt(d);
    L(j, j) = ljj;
    const double inv = 1.0 / ljj;
    FFIBVS_UNROLL
    for (int i = j + 1; i < M; ++i) {
      double s = S(i, j);
      FFIBVS_UNROLL
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s * inv;
    }
  }
  return true;
}

/// B <- L^-1 B for lower-triangular L (forward substitution on every column of B).  B is any
/// fixed-size M x C matrix; a row-major B makes the row operations contiguous.
template <int M, class Derived>
void solve_lower(const Eigen::Matrix<double, M, M>& L, Eigen::MatrixBase<Derived>& B) {
  static_assert(Derived::RowsAtCompileTime == M, "solve_lower: size mismatch");
  FFIBVS_UNROLL
  for (int i = 0; i < M; ++i) {
    FFIBVS_UNROLL
    for (int k = 0; k < i; ++k) B.row(i) -= L(i, k) * B.row(k);
    B.row(i) *= 1.0 / L(i, i);
  }
}

/// B <- L^-T B for lower-triangular L (backward substitution with L^T on every column).
template <int M, class Derived>
void solve_lower_transpose(const Eigen::Matrix<double, M, M>& L, Eigen::MatrixBase<Derived>& B) {
  static_assert(Derived::RowsAtCompileTime == M, "solve_lower_transpose: size mismatch");
  FFIBVS_UNROLL
  for (int i = M - 1; i >= 0; --i) {
    FFIBVS_UNROLL
    for (int k = i + 1; k < M; ++k) B.row(i) -= L(k, i) * B.row(k);
    B.row(i) *= 1.0 / L(i, i);
  }
}

/// B <- S^-1 B with S = L L^T.
template <int M, class Derived>
void cholesky_solve(const Eigen::Matrix<double, M, M>& L, Eigen::MatrixBase<Derived>& B) {
  solve_lower<M>(L, B);
  solve_lower_transpose<M>(L, B);
}

/// Right-looking LDL^T factorisation of a symmetric positive definite S: S = L D L^T with L
/// unit lower triangular (returned with its unit diagonal) and D diagonal; `inv_d` receives
/// 1 / D.  No square roots, one division per column.  Returns false if a pivot is not
/// positive and finite (S not numerically positive definite).
template <int M>
bool ldlt(const Eigen::Matrix<double, M, M>& S, Eigen::Matrix<double, M, M>& L,
          Eigen::Matrix<double, M, 1>& inv_d) {
  Eigen::Matrix<double, M, M> A = S;  // lower triangle: trailing Schur complements
  L.setIdentity();
  FFIBVS_UNROLL
  for (int j = 0; j < M; ++j) {
    const double d = A(j, j);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double inv = 1.0 / d;
    inv_d[j] = inv;
    FFIBVS_UNROLL
    for (int i = j + 1; i < M; ++i) L(i, j) = A(i, j) * inv;
    FFIBVS_UNROLL
    for (int k = j + 1; k < M; ++k) {
      const double akj = A(k, j);  // = L(k, j) d
      FFIBVS_UNROLL
      for (int i = k; i < M; ++i) A(i, k) -= L(i, j) * akj;
    }
  }
  return true;
}

/// B <- L^-1 B for unit lower-triangular L (forward substitution, no divisions).
template <int M, class Derived>
void solve_unit_lower(const Eigen::Matrix<double, M, M>& L, Eigen::MatrixBase<Derived>& B) {
  static_assert(Derived::RowsAtCompileTime == M, "solve_unit_lower: size mismatch");
  FFIBVS_UNROLL
  for (int i = 1; i < M; ++i)
    FFIBVS_UNROLL
    for (int k = 0; k < i; ++k) B.row(i) -= L(i, k) * B.row(k);
}

}  // namespace ffibvs::estimation::detail
