#pragma once
/// \file derivative_chain_kf.hpp
/// Kalman filter for a chain of derivatives along one axis: state [p, p', ..., p^(Order)],
/// driven by continuous white noise on the derivative of the highest state (Order = 5 is the
/// paper's "constant crackle" model, Eq. (7) per axis).  Fixed-size Eigen, no heap allocation.
///
/// Model (one axis, N = Order + 1 states, units: p [m], p^(k) [m/s^k]):
///   d/dt x = A x + G w,  A = upper shift (A_{i,i+1} = 1),  G = e_{N-1},
///   w continuous white noise with power spectral density q [m^2 / s^(2*Order+1)].
/// Discretised over dt (exact):
///   F_ij = dt^(j-i) / (j-i)!                                                 (j >= i, else 0)
///   Q_ij = q dt^(2N-1-i-j) / ((N-1-i)! (N-1-j)! (2N-1-i-j))                   (all i, j)
/// Q is the integral over s in [0, dt] of e^{A s} G q G^T e^{A^T s}; (e^{A s} G)_i =
/// s^(N-1-i) / (N-1-i)!, so the integrand is q s^(2N-2-i-j) / ((N-1-i)! (N-1-j)!).
/// docs/estimation.md derives both and tests/estimation checks them numerically.
///
/// Axes > 1 runs that many independent axes with the same model and the same measurement
/// schedule (north and east of one source): their covariances obey the same recursion (it
/// depends on F, Q, H, R only, not on the data), so one covariance is kept and each step's
/// covariance work is done once.  The state is then N x Axes (column a = axis a) and the
/// result is identical to Axes independent one-axis filters (tests/estimation checks it).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

#include "estimation/small_linalg.hpp"

namespace ffibvs::estimation {

/// Outcome of one measurement update.
struct UpdateResult {
  /// Normalised innovation squared y^T S^-1 y [-] (chi-square with `dof` degrees of freedom
  /// for a consistent filter), summed over the axes; NaN when S was not positive definite.
  double nis = std::numeric_limits<double>::quiet_NaN();
  /// true when the state was updated; false when gated out, S not positive definite, or the
  /// NIS not finite (e.g. a NaN in z).  A rejected update leaves x and P untouched.
  bool accepted = false;
  /// Degrees of freedom of `nis`: the gated measurement rows G (default all M) x axes.
  int dof = 0;
};

namespace detail {

/// n! as a double (exact for the small n used here).
constexpr double factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= static_cast<double>(i);
  return f;
}

/// True when `gate_nis` asks for a chi-square gate (0 or +inf mean "no gate").
inline bool gate_enabled(double gate_nis) { return gate_nis > 0.0 && std::isfinite(gate_nis); }

/// Kalman measurement update of (X, P) in place, X = N x Axes (axes sharing P), with the
/// Joseph form
///   K = P H^T S^-1,  X += K (Z - H X),  P = (I - K H) P (I - K H)^T + K R K^T,
/// for any R (joint: all M rows at once).  Evaluated without forming I - K H: with
/// B = P - K (H P) (= (I - K H) P),
///   P = B - (B H^T) K^T + K R K^T = B + (K R - B H^T) K^T   (then symmetrised),
/// which is the Joseph expression for any K (first-order insensitive to errors in K) at
/// O(N^2 M) instead of O(N^3).  NIS / gate / cross: see joseph_update.
template <int N, int Axes, int M, int G>
UpdateResult joseph_update_joint(Eigen::Matrix<double, N, Axes>& X,
                                 Eigen::Matrix<double, N, N>& P,
                                 const Eigen::Matrix<double, M, Axes>& Z,
                                 const Eigen::Matrix<double, M, N>& H,
                                 const Eigen::Matrix<double, M, M>& R, double gate_nis,
                                 Eigen::Matrix<double, N, N>* cross) {
  using MatN = Eigen::Matrix<double, N, N>;
  UpdateResult r;
  r.dof = G * Axes;
  const Eigen::Matrix<double, N, M> PHt = P * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + R;
  Eigen::Matrix<double, M, M> L;
  const bool pd = cholesky<M>(S, L);
  const Eigen::Matrix<double, M, Axes> Y = Z - H * X;
  if (pd) {
    Eigen::Matrix<double, G, Axes> W = Y.template topRows<G>();
    const Eigen::Matrix<double, G, G> LG = L.template topLeftCorner<G, G>();
    solve_lower<G>(LG, W);  // the leading block of L is the Cholesky factor of S's block
    r.nis = W.squaredNorm();
    r.accepted = std::isfinite(r.nis) && !(gate_enabled(gate_nis) && r.nis > gate_nis);
  }
  if (!r.accepted) return r;
  // K^T = S^-1 (P H^T)^T, solved with the Cholesky factor of S (no explicit inverse).
  using RowMajorMN = std::conditional_t<M == 1, Eigen::Matrix<double, M, N>,
                                        Eigen::Matrix<double, M, N, Eigen::RowMajor>>;
  RowMajorMN Kt = PHt.transpose();
  cholesky_solve<M>(L, Kt);
  const Eigen::Matrix<double, N, M> K = Kt.transpose();
  X.noalias() += K * Y;
  MatN B = P;
  B.noalias() -= K * PHt.transpose();
  Eigen::Matrix<double, N, M> W = K * R;
  W.noalias() -= B * H.transpose();
  B.noalias() += W * K.transpose();
  P = 0.5 * (B + B.transpose());
  if (cross) {
    const Eigen::Matrix<double, M, N> HC = H * (*cross);
    cross->noalias() -= K * HC;
  }
  return r;
}

/// The same update for a diagonal R, as M sequential scalar Joseph updates (exactly the joint
/// update: the rows' noises are independent).  Row m, h = H.row(m), r = R(m, m):
///   b = P h^T,  s = h b + r,  k = b / s,  X += k (z_m - h X),
///   P = (I - k h) P (I - k h)^T + r k k^T = P - b k^T + k (s k - b)^T,
/// (the Joseph expression for any k) -- rank-one operations, no factorisation.  The NIS of
/// the leading G rows is the sum of the rows' y^2 / s (chain rule), I - K H the product of
/// the rows' I - k h (applied to `cross` row by row).  A gated update restores X and P (non-finite z is rejected up front).
template <int N, int Axes, int M, int G>
UpdateResult joseph_update_sequential(Eigen::Matrix<double, N, Axes>& X,
                                      Eigen::Matrix<double, N, N>& P,
                                      const Eigen::Matrix<double, M, Axes>& Z,
                                      const Eigen::Matrix<double, M, N>& H,
                                      const Eigen::Matrix<double, M, M>& R, double gate_nis,
                                      Eigen::Matrix<double, N, N>* cross) {
  using VecN = Eigen::Matrix<double, N, 1>;
  UpdateResult res;
  res.dof = G * Axes;
  if (!Z.allFinite()) return res;
  // The gate is decided after row G-1, when rows 0..G-2 are applied: keep a backup then.
  const bool gate = gate_enabled(gate_nis);
  struct Backup {
    Eigen::Matrix<double, N, Axes> X;
    Eigen::Matrix<double, N, N> P;
  };
  std::optional<Backup> backup;  // (no heap: std::optional stores in place)
  if (gate && G > 1) backup.emplace(Backup{X, P});
  auto reject = [&]() {
    if (backup) {
      X = backup->X;
      P = backup->P;
    }
    res.accepted = false;
    return res;
  };
  // The rows' gains, applied to `cross` once the update is known to be accepted.
  std::array<VecN, M> ks;
  std::array<int, M> units;
  double nis = 0.0;
  FFIBVS_UNROLL
  for (int m = 0; m < M; ++m) {
    const Eigen::Matrix<double, 1, N> h = H.row(m);
    // Unit rows (a measured / pseudo-measured state): b is a column of P.
    int unit = -1;
    FFIBVS_UNROLL
    for (int j = 0; j < N; ++j)
      if (h[j] != 0.0) unit = (h[j] == 1.0 && unit == -1) ? j : -2;
    VecN b;
    double s;
    Eigen::Matrix<double, 1, Axes> y;
    if (unit >= 0) {
      b = P.col(unit);
      s = b[unit] + R(m, m);
      y = Z.row(m) - X.row(unit);
    } else {
      b.noalias() = P * h.transpose();
      s = h.dot(b) + R(m, m);
      y = Z.row(m) - h * X;
    }
    // s >= R(m, m) > 0 for a PSD P: failing here means P is already corrupt (not finite /
    // not PSD); rows applied before are then kept unless a backup exists.
    if (!(s > 0.0) || !std::isfinite(s)) return reject();
    const double inv_s = 1.0 / s;
    if (m < G) nis += y.squaredNorm() * inv_s;
    if (m == G - 1) {
      res.nis = nis;
      if (gate && nis > gate_nis) return reject();
    }
    const VecN k = b * inv_s;
    X.noalias() += k * y;
    const VecN w = s * k - b;  // rounding-level: the Joseph correction of b k^T
    FFIBVS_UNROLL
    for (int j = 0; j < N; ++j) P.col(j) += w[j] * k - k[j] * b;  // P - b k^T + k w^T
    ks[m] = k;
    units[m] = unit;
  }
  if (cross) {  // cross <- (I - k_M h_M) ... (I - k_1 h_1) cross
    FFIBVS_UNROLL
    for (int m = 0; m < M; ++m) {
      Eigen::Matrix<double, 1, N> hC;
      if (units[m] >= 0)
        hC = cross->row(units[m]);
      else
        hC.noalias() = H.row(m) * (*cross);
      cross->noalias() -= ks[m] * hC;
    }
  }
  P = 0.5 * (P + P.transpose()).eval();
  res.accepted = true;
  return res;
}

/// True when R is diagonal with positive finite diagonal (the sequential update applies).
template <int M>
bool positive_diagonal(const Eigen::Matrix<double, M, M>& R) {
  for (int j = 0; j < M; ++j)
    for (int i = 0; i < M; ++i)
      if (i == j ? !(R(i, i) > 0.0 && std::isfinite(R(i, i))) : R(i, j) != 0.0) return false;
  return true;
}

/// Kalman measurement update of (X, P) in place, X = N x Axes (axes sharing P), Joseph form:
/// sequential scalar updates when R is diagonal (positive), else the joint update (both
/// above; identical results).  The NIS, summed over the axes, and the gate use the leading G
/// rows only (the rest: pseudo-measurements).  gate_nis 0 or inf = no gate.  `cross`, if given,
/// is a cross-covariance E[e e_o^T] of this filter's error e with another estimate's error e_o
/// whose errors are independent of this measurement's noise: it is replaced by (I - K H) cross
/// (left unchanged when nothing is applied) -- the Bar-Shalom-Campo recursion's factor.
template <int N, int Axes, int M, int G>
UpdateResult joseph_update(Eigen::Matrix<double, N, Axes>& X, Eigen::Matrix<double, N, N>& P,
                           const Eigen::Matrix<double, M, Axes>& Z,
                           const Eigen::Matrix<double, M, N>& H,
                           const Eigen::Matrix<double, M, M>& R, double gate_nis,
                           Eigen::Matrix<double, N, N>* cross) {
  static_assert(G >= 1 && G <= M, "joseph_update: G must be in [1, M]");
  if (positive_diagonal<M>(R))
    return joseph_update_sequential<N, Axes, M, G>(X, P, Z, H, R, gate_nis, cross);
  return joseph_update_joint<N, Axes, M, G>(X, P, Z, H, R, gate_nis, cross);
}

}  // namespace detail

/// Kalman filter on [p, p', ..., p^(Order)] for `Axes` independent axes with the same model
/// (see the file comment).  Order is a compile-time constant (>= 1); the paper's is 5
/// (CrackleKF = one axis).  The filter holds no time: predict() takes the interval.
/// Default-constructed: x = 0, P = 0 (call reset()).
template <int Order, int Axes = 1>
class DerivativeChainKF {
  static_assert(Order >= 1 && Order <= 12, "DerivativeChainKF: Order must be in [1, 12]");
  static_assert(Axes >= 1, "DerivativeChainKF: Axes must be >= 1");

 public:
  static constexpr int kOrder = Order;  ///< highest derivative in the state
  static constexpr int N = Order + 1;   ///< state dimension per axis
  static constexpr int kAxes = Axes;    ///< number of axes sharing the covariance
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  /// State of all axes: column a = [p, p', ..., p^(Order)] of axis a (= Vec for one axis).
  using State = Eigen::Matrix<double, N, Axes>;

  DerivativeChainKF() = default;
  /// Starts from state x0 [m, m/s, ..., m/s^Order] with covariance P0 (symmetric PSD).
  DerivativeChainKF(const State& x0, const Mat& P0) : x_(x0), P_(P0) {}

  /// Replaces the state and covariance (initialisation from a first measurement: the caller,
  /// SourceFilter, builds x0 from the measurement and P0 from its documented prior).
  void reset(const State& x0, const Mat& P0) {
    x_ = x0;
    P_ = P0;
  }

  /// c[m] = dt^m / m!, m = 0..N-1: the first row of F(dt) (F is Toeplitz).
  static std::array<double, N> transition_coefficients(double dt_s) {
    std::array<double, N> c{};
    c[0] = 1.0;
    for (int m = 1; m < N; ++m) c[m] = c[m - 1] * dt_s * kInverse[m];
    return c;
  }

  /// Transition matrix over dt [s] (any sign): F_ij = dt^(j-i)/(j-i)! for j >= i, else 0.
  static Mat transition(double dt_s) {
    const std::array<double, N> c = transition_coefficients(dt_s);
    Mat F = Mat::Zero();
    for (int i = 0; i < N; ++i)
      for (int j = i; j < N; ++j) F(i, j) = c[j - i];
    return F;
  }

  /// Discrete process noise over dt [s] >= 0 for white noise of power spectral density
  /// q [m^2 / s^(2*Order+1)] on d/dt p^(Order):
  ///   Q_ij = q dt^(2N-1-i-j) / ((N-1-i)! (N-1-j)! (2N-1-i-j)).
  static Mat process_noise(double dt_s, double q) {
    std::array<double, 2 * N> pw{};  // pw[k] = q dt^k
    pw[0] = q;
    for (int k = 1; k < 2 * N; ++k) pw[k] = pw[k - 1] * dt_s;
    Mat Q;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) Q(i, j) = pw[2 * N - 1 - i - j] * kQCoeff[i][j];
    return Q;
  }

  /// F(dt) A F(dt)^T for any N x N matrix A, using the triangular Toeplitz structure of F
  /// (O(N^3 / 2) instead of two dense products).  Used for P and for cross-covariances.
  static Mat propagate(double dt_s, const Mat& A) {
    return propagate(transition_coefficients(dt_s), A);
  }
  static Mat propagate(const std::array<double, N>& c, const Mat& A) {
    Mat T;
    FFIBVS_UNROLL
    for (int i = 0; i < N; ++i) {  // T = A F^T: column i = sum_{k>=i} c[k-i] A.col(k)
      T.col(i) = A.col(i);
      FFIBVS_UNROLL
      for (int k = i + 1; k < N; ++k) T.col(i) += c[k - i] * A.col(k);
    }
    Eigen::Matrix<double, N, N, Eigen::RowMajor> Tr = T;  // F T: row operations, contiguous
    FFIBVS_UNROLL
    for (int i = 0; i < N; ++i)  // top-down: row i uses rows k > i, not yet modified
      FFIBVS_UNROLL
      for (int k = i + 1; k < N; ++k) Tr.row(i) += c[k - i] * Tr.row(k);
    return Tr;
  }

  /// Time update over dt [s] >= 0 with spectral density q [m^2/s^(2*Order+1)].
  void predict(double dt_s, double q) { predict(dt_s, process_noise(dt_s, q)); }

  /// Time update over dt [s] with a precomputed Q = process_noise(dt, q) (lets several
  /// filters share one Q): x = F x, P = F P F^T + Q.
  void predict(double dt_s, const Mat& Q) {
    const std::array<double, N> c = transition_coefficients(dt_s);
    FFIBVS_UNROLL
    for (int i = 0; i < N; ++i)  // x <- F x in place, top-down
      FFIBVS_UNROLL
      for (int k = i + 1; k < N; ++k) x_.row(i) += c[k - i] * x_.row(k);
    P_ = propagate(c, P_);
    P_ += Q;
  }

  /// Measurement update with z = H x + v, v ~ N(0, R) per axis (M rows; z is M x Axes, column
  /// a for axis a; units of each row are those of H x), Joseph form.  The NIS (summed over the
  /// axes) and the gate use the leading G rows (default all; put pseudo-measurements last and
  /// set G to the number of real ones).  gate_nis: reject the update when the NIS exceeds it
  /// (0 or +inf = no gate).  cross: optional cross-covariance E[e e_other^T] of this filter's
  /// error with another estimate's, replaced by (I - K H) cross (unchanged if rejected); pass
  /// the identity to obtain I - K H.
  /// M is deduced from H, so z and R may be any Eigen expressions of the right size.
  template <int M, int G = M>
  UpdateResult update(const std::type_identity_t<Eigen::Matrix<double, M, Axes>>& z,
                      const Eigen::Matrix<double, M, N>& H,
                      const std::type_identity_t<Eigen::Matrix<double, M, M>>& R,
                      double gate_nis = 0.0, Mat* cross = nullptr) {
    return detail::joseph_update<N, Axes, M, G>(x_, P_, z, H, R, gate_nis, cross);
  }

  /// State estimate, column a = axis a: [p m, p' m/s, ..., p^(Order) m/s^Order].
  const State& x() const { return x_; }
  /// State of axis a.
  Vec x(int a) const { return x_.col(a); }
  /// Error covariance of each axis' state (units: products of the state units).
  const Mat& P() const { return P_; }

 private:
  static constexpr std::array<double, N> make_inverses() {
    std::array<double, N> v{};
    v[0] = 1.0;
    for (int m = 1; m < N; ++m) v[m] = 1.0 / m;
    return v;
  }
  // kQCoeff[i][j] = 1 / ((N-1-i)! (N-1-j)! (2N-1-i-j))
  static constexpr std::array<std::array<double, N>, N> make_q_coefficients() {
    std::array<std::array<double, N>, N> c{};
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        const int a = N - 1 - i, b = N - 1 - j;
        c[i][j] = 1.0 / (detail::factorial(a) * detail::factorial(b) * (a + b + 1));
      }
    return c;
  }
  static constexpr std::array<double, N> kInverse = make_inverses();
  static constexpr std::array<std::array<double, N>, N> kQCoeff = make_q_coefficients();

  State x_ = State::Zero();
  Mat P_ = Mat::Zero();
};

/// The paper's model on one axis: position and its first five derivatives (constant crackle).
using CrackleKF = DerivativeChainKF<5>;

}  // namespace ffibvs::estimation
