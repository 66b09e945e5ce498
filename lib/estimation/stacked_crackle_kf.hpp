#pragma once
/// \file stacked_crackle_kf.hpp
/// The paper's 12-state constant-crackle filter written exactly as the paper does: state
/// X = [x, y, x', y', x'', y'', x^(3), y^(3), x^(4), y^(4), x^(5), y^(5)] (north = x, east = y,
/// [m, m/s, ..., m/s^5]), F of Eq. (7) with 2x2 identity blocks, H_vel / H_pos with 2x2
/// blocks, dense 12x12 algebra.  It is the reference the per-axis filters (DerivativeChainKF)
/// are tested against, and the baseline of bench/estimation.  Not used by ShipEstimator.
///
/// Index map: stacked index 2 k + a  <->  derivative k of axis a (a = 0 north, 1 east).

#include <Eigen/Core>
#include <Eigen/LU>

#include "estimation/derivative_chain_kf.hpp"

namespace ffibvs::estimation {

/// Dense 12-state constant-crackle Kalman filter (both horizontal axes stacked).
class StackedCrackleKF {
 public:
  static constexpr int kOrder = 5;
  static constexpr int N = 12;
  using Vec = Eigen::Matrix<double, 12, 1>;
  using Mat = Eigen::Matrix<double, 12, 12>;
  using AxisKF = DerivativeChainKF<5>;

  StackedCrackleKF() = default;
  StackedCrackleKF(const Vec& x0, const Mat& P0) : x_(x0), P_(P0) {}
  void reset(const Vec& x0, const Mat& P0) {
    x_ = x0;
    P_ = P0;
  }

  /// Eq. (7): the 6x6 block matrix of T^(j-i)/(j-i)! I_2 blocks [dt in s].
  static Mat transition(double dt_s) { return kron_i2(AxisKF::transition(dt_s)); }

  /// Process noise: the per-axis Q (same q on both axes) in 2x2 identity blocks
  /// [q in m^2/s^11].
  static Mat process_noise(double dt_s, double q) {
    return kron_i2(AxisKF::process_noise(dt_s, q));
  }

  /// H_vel (GPS/INS): rows [x, y, x', y', x^(5), y^(5)] -- position, velocity and the
  /// crackle pseudo-measurement.
  static Eigen::Matrix<double, 6, 12> H_vel() {
    Eigen::Matrix<double, 6, 12> H = Eigen::Matrix<double, 6, 12>::Zero();
    H.block<2, 2>(0, 0).setIdentity();
    H.block<2, 2>(2, 2).setIdentity();
    H.block<2, 2>(4, 10).setIdentity();
    return H;
  }

  /// H_pos (camera): rows [x, y, x^(5), y^(5)] -- position and the crackle pseudo-measurement.
  static Eigen::Matrix<double, 4, 12> H_pos() {
    Eigen::Matrix<double, 4, 12> H = Eigen::Matrix<double, 4, 12>::Zero();
    H.block<2, 2>(0, 0).setIdentity();
    H.block<2, 2>(2, 10).setIdentity();
    return H;
  }

  /// 2x2-block ("kron with I_2") expansion of a per-axis 6x6 matrix.
  static Mat kron_i2(const AxisKF::Mat& A) {
    Mat B = Mat::Zero();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        B(2 * i, 2 * j) = A(i, j);
        B(2 * i + 1, 2 * j + 1) = A(i, j);
      }
    return B;
  }

  /// x = F x, P = F P F^T + Q (dense 12x12).
  void predict(double dt_s, double q) { predict(transition(dt_s), process_noise(dt_s, q)); }
  void predict(const Mat& F, const Mat& Q) {
    x_ = F * x_;
    P_ = F * P_ * F.transpose() + Q;
  }

  /// Dense Joseph-form update (same maths as DerivativeChainKF::update).
  template <int M>
  UpdateResult update(const std::type_identity_t<Eigen::Matrix<double, M, 1>>& z,
                      const Eigen::Matrix<double, M, 12>& H,
                      const std::type_identity_t<Eigen::Matrix<double, M, M>>& R,
                      double gate_nis = 0.0) {
    return detail::joseph_update<12, 1, M, M>(x_, P_, z, H, R, gate_nis, nullptr);
  }

  const Vec& x() const { return x_; }
  const Mat& P() const { return P_; }

  /// The paper's track-to-track fusion, literally: P_T = (P1^-1 + P2^-1)^-1,
  /// X_T = P_T (P1^-1 X1 + P2^-1 X2), with explicit 12x12 inverses (baseline only: the
  /// per-axis fusion in fusion.hpp uses an equivalent form that inverts nothing).
  static void fuse_paper(const Vec& x1, const Mat& P1, const Vec& x2, const Mat& P2, Vec& x,
                         Mat& P) {
    const Mat Y1 = P1.inverse(), Y2 = P2.inverse();
    P = (Y1 + Y2).inverse();
    x = P * (Y1 * x1 + Y2 * x2);
  }

 private:
  Vec x_ = Vec::Zero();
  Mat P_ = Mat::Zero();
};

}  // namespace ffibvs::estimation
