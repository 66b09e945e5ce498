#pragma once
/// \file ship_motion.hpp
/// Ship motion: the state of the ship and of its deck (pad) at a time, the one rule that turns
/// the six degrees of freedom into that state (ShipMeanPath), and model A, the paper's Table 1
/// (three sinusoids per degree of freedom, evaluated in closed form).
///
/// Surge, sway and heave are displacements [m] of the ship's motion centre along the mean
/// heading, across it (starboard) and down, about a mean path moving at speed U on heading psi0;
/// roll, pitch and yaw [rad] are the ship's Euler angles (yaw about psi0). See docs/frames.md,
/// "Ship motion".

#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "core/frames.hpp"

namespace ffibvs::sim {

/// Degrees of freedom, in Table 1's order.
enum Dof : int { kSurge = 0, kSway, kHeave, kRoll, kPitch, kYaw, kDofs };

/// One value per degree of freedom, in Dof order: surge, sway, heave [m], roll, pitch, yaw [rad]
/// (or their rates [m/s, rad/s]).
using DofValues = std::array<double, kDofs>;

/// The ship's rigid-body state in W at one time.
struct ShipState {
  Vec3 p_W_m = Vec3::Zero();        ///< Motion centre position [m].
  Vec3 v_W_mps = Vec3::Zero();      ///< Motion centre velocity [m/s].
  Euler attitude_rad;               ///< Roll, pitch, yaw of S in W [rad].
  Vec3 euler_rates_radps = Vec3::Zero();  ///< d/dt of (roll, pitch, yaw) [rad/s].
};

/// The pad's pose and velocity in W, lever-arm effects of roll, pitch and yaw included.
struct DeckState {
  Vec3 p_W_pad_m = Vec3::Zero();    ///< Pad centre [m].
  Vec3 v_W_pad_mps = Vec3::Zero();  ///< Pad centre velocity [m/s].
  Mat3 R_W_D = Mat3::Identity();    ///< Deck attitude (D parallel to S).
  Euler attitude_rad;               ///< Same attitude as Euler angles [rad].
};

/// Body angular velocity in S [rad/s] from ZYX Euler angles and their rates.
Vec3 body_rates_from_euler_rates(const Euler& e, const Vec3& euler_rates_radps);

/// Deck state of a pad at p_S_pad_m (ship frame, from the motion centre) on a ship in state s.
DeckState deck_from_ship(const ShipState& s, const Vec3& p_S_pad_m);

/// The pose part of deck_from_ship, bit for bit: R_W_D = R(attitude_rad), p_W_pad_m =
/// p_W_m + R_W_D p_S_pad_m, for a ship whose motion centre is at p_W_m.
void deck_pose_from_ship(const Vec3& p_W_m, const Euler& attitude_rad, const Vec3& p_S_pad_m,
                         Vec3& p_W_pad_m, Mat3& R_W_D);

/// The mean path of a ship's motion centre, and the one rule that turns the six degrees of
/// freedom into a ShipState (docs/frames.md, "Ship motion"). With e_a = (cos psi0, sin psi0, 0)
/// along the mean heading psi0, e_c = (-sin psi0, cos psi0, 0) across it (to starboard) and
/// e_d = (0, 0, 1) down:
///   p_W = p0_W + (U t + surge) e_a + sway e_c + heave e_d,
///   v_W = (U + surge') e_a + sway' e_c + heave' e_d,
///   attitude of S in W = (roll, pitch, psi0 + yaw),  Euler rates = (roll', pitch', yaw').
/// Models A (TableShipMotion) and B (WaveShipKinematics) both go through it.
class ShipMeanPath {
 public:
  /// U = speed_mps [m/s] >= 0, psi0 = heading_rad [rad], p0_W_m: motion centre at t = 0 with
  /// every DOF zero [m].
  ShipMeanPath(double speed_mps, double heading_rad, const Vec3& p0_W_m);
  /// The ship state at t_s [s] of DOF values x and their rates xdot.
  ShipState state(double t_s, const DofValues& x, const DofValues& xdot) const;
  /// The position and attitude of state(t_s, x, ...), bit for bit, from the DOF values alone.
  void pose(double t_s, const DofValues& x, Vec3& p_W_m, Euler& attitude_rad) const;

 private:
  Vec3 position(double t_s, const DofValues& x) const;
  Euler attitude(const DofValues& x) const;
  double speed_mps_, heading_rad_;
  Vec3 p0_W_m_, along_, across_;
};

/// One sinusoid: amplitude [m or rad], period [s], phase [rad].
struct Sinusoid {
  double amplitude = 0.0;
  double period_s = 1.0;
  double phase_rad = 0.0;
};

/// A sinusoid ready for evaluation: amplitude sin(omega t + phase).
struct Harmonic {
  double amplitude = 0.0;    ///< [m or rad]
  double omega_radps = 0.0;  ///< 2 pi / period [rad/s]
  double phase_rad = 0.0;    ///< [rad]
};

/// Three sinusoids as harmonics, amplitudes multiplied by scale [-] (exact for scale = 1).
std::array<Harmonic, 3> harmonics(const std::array<Sinusoid, 3>& s, double scale = 1.0);

/// Sum of three harmonics at t_s [s] [m or rad], and into rate its time derivative [per s]: the
/// one evaluation of Table 1's sinusoids (model A, and model B's surge, sway and yaw).
inline double harmonic_sum(const std::array<Harmonic, 3>& h, double t_s, double& rate) {
  double x = 0.0, r = 0.0;  // locals, so that GCC merges the sin and cos of one angle (sincos)
  for (const Harmonic& c : h) {
    const double angle = c.omega_radps * t_s + c.phase_rad;
    x += c.amplitude * std::sin(angle);
    r += c.amplitude * c.omega_radps * std::cos(angle);
  }
  rate = r;
  return x;
}

/// The value of harmonic_sum alone, bit for bit (no cosines).
inline double harmonic_sum(const std::array<Harmonic, 3>& h, double t_s) {
  double x = 0.0;
  for (const Harmonic& c : h) x += c.amplitude * std::sin(c.omega_radps * t_s + c.phase_rad);
  return x;
}

/// Model A parameters: speed, heading, three sinusoids per DOF.
struct TableMotionParams {
  double speed_mps = 5.14;          ///< Forward speed U [m/s] (10 kn).
  double heading_rad = 0.0;         ///< Mean heading psi0 [rad].
  Vec3 p0_W_m = Vec3::Zero();       ///< Motion centre mean position at t = 0 [m].
  std::array<std::array<Sinusoid, 3>, kDofs> dof{};  ///< Amplitudes in m (surge, sway, heave), rad (angles).

  /// The paper's Table 1 (sea state 4), phases zero: draw them with randomize_phases().
  static TableMotionParams paper_table1();
  /// Draws every phase uniformly in [0, 2 pi) from the seed (std::mt19937_64).
  void randomize_phases(std::uint64_t seed);
  void validate(std::string_view prefix) const;
};

/// Model A: closed-form evaluation of the sinusoids at any time.
class TableShipMotion {
 public:
  /// Validates p (prefix "ship"; throws InvalidParameter).
  explicit TableShipMotion(const TableMotionParams& p);
  ShipState state(double t_s) const;
  /// The position and attitude of state(t_s), bit for bit, without the rates: no cosines (the
  /// world's contact root functions evaluate it at every CVODE step).
  void pose(double t_s, Vec3& p_W_m, Euler& attitude_rad) const;
  /// DOF values and their first derivatives at t.
  void dof(double t_s, DofValues& x, DofValues& xdot) const;
  const TableMotionParams& params() const { return p_; }

 private:
  TableMotionParams p_;
  std::array<std::array<Harmonic, 3>, kDofs> h_{};  ///< p_.dof as harmonics.
  ShipMeanPath path_;
};

}  // namespace ffibvs::sim
