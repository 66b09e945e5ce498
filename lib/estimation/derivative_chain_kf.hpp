#pragma once
/// \file derivative_chain_kf.hpp
/// One-axis Kalman filter for a chain of derivatives: state [p, p', ..., p^(Order)], driven by
/// continuous white noise on the derivative of the highest state (Order = 5 is the paper's
/// "constant crackle" model, Eq. (7) per axis).  Fixed-size Eigen, no heap allocation.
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

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

namespace ffibvs::estimation {

/// Outcome of one measurement update.
struct UpdateResult {
  /// Normalised innovation squared y^T S^-1 y [-] (chi-square with `dof` degrees of freedom
  /// for a consistent filter); NaN when S was not positive definite.
  double nis = std::numeric_limits<double>::quiet_NaN();
  /// true when the state was updated; false when gated out, S not positive definite, or the
  /// NIS not finite (e.g. a NaN in z).  A rejected update leaves x and P untouched.
  bool accepted = false;
  /// Degrees of freedom of `nis`: the measurement dimension M.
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

/// NIS of z = H x + v, v ~ N(0, R), against the prior (x, P), without changing anything.
/// NaN when S = H P H^T + R is not positive definite.
template <int N, int M>
double innovation_nis(const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, N, N>& P,
                      const Eigen::Matrix<double, M, 1>& z, const Eigen::Matrix<double, M, N>& H,
                      const Eigen::Matrix<double, M, M>& R) {
  const Eigen::Matrix<double, N, M> PHt = P * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix<double, M, 1> y = z - H * x;
  return y.dot(llt.solve(y));
}

/// Kalman measurement update of (x, P) in place with the Joseph form
///   K = P H^T S^-1,  x += K y,  P = (I - K H) P (I - K H)^T + K R K^T  (then symmetrised),
/// optionally gated on the NIS (update skipped when nis > gate_nis; gate_nis 0 or inf = no gate).
/// If `I_minus_KH` is given it receives I - K H of this update (I when nothing was applied):
/// the factor the Bar-Shalom-Campo cross-covariance recursion needs.
template <int N, int M>
UpdateResult joseph_update(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& P,
                           const Eigen::Matrix<double, M, 1>& z,
                           const Eigen::Matrix<double, M, N>& H,
                           const Eigen::Matrix<double, M, M>& R, double gate_nis,
                           Eigen::Matrix<double, N, N>* I_minus_KH) {
  using MatN = Eigen::Matrix<double, N, N>;
  UpdateResult r;
  r.dof = M;
  const Eigen::Matrix<double, N, M> PHt = P * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  const Eigen::Matrix<double, M, 1> y = z - H * x;
  if (llt.info() == Eigen::Success) {
    r.nis = y.dot(llt.solve(y));
    r.accepted = std::isfinite(r.nis) && !(gate_enabled(gate_nis) && r.nis > gate_nis);
  }
  if (!r.accepted) {
    if (I_minus_KH) I_minus_KH->setIdentity();
    return r;
  }
  // K^T = S^-1 (P H^T)^T, solved with the Cholesky factor of S (no explicit inverse).
  const Eigen::Matrix<double, N, M> K = llt.solve(PHt.transpose()).transpose();
  x.noalias() += K * y;
  MatN A = -K * H;
  A.diagonal().array() += 1.0;
  const MatN AP = A * P;
  const Eigen::Matrix<double, N, M> KR = K * R;
  MatN Pn = AP * A.transpose();
  Pn.noalias() += KR * K.transpose();
  P = 0.5 * (Pn + Pn.transpose());
  if (I_minus_KH) *I_minus_KH = A;
  return r;
}

}  // namespace detail

/// One-axis Kalman filter on [p, p', ..., p^(Order)] (see the file comment for the model).
/// Order is a compile-time constant (>= 1); the paper's is 5 (CrackleKF).  The filter holds no
/// time: predict() takes the interval.  Default-constructed: x = 0, P = 0 (call reset()).
template <int Order>
class DerivativeChainKF {
  static_assert(Order >= 1 && Order <= 12, "DerivativeChainKF: Order must be in [1, 12]");

 public:
  static constexpr int kOrder = Order;  ///< highest derivative in the state
  static constexpr int N = Order + 1;   ///< state dimension
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;

  DerivativeChainKF() = default;
  /// Starts from state x0 [m, m/s, ..., m/s^Order] with covariance P0 (symmetric PSD).
  DerivativeChainKF(const Vec& x0, const Mat& P0) : x_(x0), P_(P0) {}

  /// Replaces the state and covariance (initialisation from a first measurement: the caller,
  /// SourceFilter, builds x0 from the measurement and P0 from its documented prior).
  void reset(const Vec& x0, const Mat& P0) {
    x_ = x0;
    P_ = P0;
  }

  /// Transition matrix over dt [s] (any sign): F_ij = dt^(j-i)/(j-i)! for j >= i, else 0.
  static Mat transition(double dt_s) {
    std::array<double, N> c{};  // c[m] = dt^m / m!
    c[0] = 1.0;
    for (int m = 1; m < N; ++m) c[m] = c[m - 1] * dt_s / static_cast<double>(m);
    Mat F = Mat::Zero();
    for (int i = 0; i < N; ++i)
      for (int j = i; j < N; ++j) F(i, j) = c[j - i];
    return F;
  }

  /// Discrete process noise over dt [s] >= 0 for white noise of power spectral density
  /// q [m^2 / s^(2*Order+1)] on d/dt p^(Order):
  ///   Q_ij = q dt^(2N-1-i-j) / ((N-1-i)! (N-1-j)! (2N-1-i-j)).
  static Mat process_noise(double dt_s, double q) {
    std::array<double, 2 * N> pw{};  // pw[k] = dt^k
    pw[0] = 1.0;
    for (int k = 1; k < 2 * N; ++k) pw[k] = pw[k - 1] * dt_s;
    Mat Q;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        const int a = N - 1 - i, b = N - 1 - j;
        Q(i, j) = q * pw[a + b + 1] / (kFactorial[a] * kFactorial[b] * (a + b + 1));
      }
    return Q;
  }

  /// Time update over dt [s] >= 0 with spectral density q [m^2/s^(2*Order+1)].
  void predict(double dt_s, double q) { predict(transition(dt_s), process_noise(dt_s, q)); }

  /// Time update with a precomputed transition F = transition(dt) and noise Q =
  /// process_noise(dt, q): x = F x, P = F P F^T + Q.  (Lets several filters share one F.)
  void predict(const Mat& F, const Mat& Q) {
    x_ = F * x_;
    const Mat FP = F * P_;
    P_.noalias() = FP * F.transpose();
    P_ += Q;
  }

  /// Measurement update with z = H x + v, v ~ N(0, R) (M measurements; units of each row of z
  /// are those of H x), Joseph form.  gate_nis: reject the update when the NIS exceeds it
  /// (0 or +inf = no gate).  I_minus_KH: optional output of I - K H (I if rejected).
  /// M is deduced from H, so z and R may be any Eigen expressions of the right size.
  template <int M>
  UpdateResult update(const std::type_identity_t<Eigen::Matrix<double, M, 1>>& z,
                      const Eigen::Matrix<double, M, N>& H,
                      const std::type_identity_t<Eigen::Matrix<double, M, M>>& R,
                      double gate_nis = 0.0, Mat* I_minus_KH = nullptr) {
    return detail::joseph_update<N, M>(x_, P_, z, H, R, gate_nis, I_minus_KH);
  }

  /// NIS the update (z, H, R) would have, without applying it (NaN if S is not PD).
  template <int M>
  double nis(const std::type_identity_t<Eigen::Matrix<double, M, 1>>& z,
             const Eigen::Matrix<double, M, N>& H,
             const std::type_identity_t<Eigen::Matrix<double, M, M>>& R) const {
    return detail::innovation_nis<N, M>(x_, P_, z, H, R);
  }

  /// State estimate [p m, p' m/s, ..., p^(Order) m/s^Order].
  const Vec& x() const { return x_; }
  /// Error covariance of x() (units: products of the state units).
  const Mat& P() const { return P_; }

 private:
  static constexpr std::array<double, N> make_factorials() {
    std::array<double, N> f{};
    for (int k = 0; k < N; ++k) f[k] = detail::factorial(k);
    return f;
  }
  static constexpr std::array<double, N> kFactorial = make_factorials();

  Vec x_ = Vec::Zero();
  Mat P_ = Mat::Zero();
};

/// The paper's model: position and its first five derivatives (constant crackle).
using CrackleKF = DerivativeChainKF<5>;

}  // namespace ffibvs::estimation
