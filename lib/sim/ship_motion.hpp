#pragma once
/// \file ship_motion.hpp
/// Ship motion: the state of the ship and of its deck (pad) at a time, and model A, the paper's
/// Table 1 (three sinusoids per degree of freedom, evaluated in closed form).
///
/// Surge, sway and heave are displacements [m] of the ship's motion centre along the mean
/// heading, across it (starboard) and down, about a mean path moving at speed U on heading psi0;
/// roll, pitch and yaw [rad] are the ship's Euler angles (yaw about psi0). See docs/frames.md.

#include <array>
#include <cstdint>
#include <string_view>

#include "core/frames.hpp"

namespace ffibvs::sim {

/// Degrees of freedom, in Table 1's order.
enum Dof : int { kSurge = 0, kSway, kHeave, kRoll, kPitch, kYaw, kDofs };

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

/// One sinusoid: amplitude [m or rad], period [s], phase [rad].
struct Sinusoid {
  double amplitude = 0.0;
  double period_s = 1.0;
  double phase_rad = 0.0;
};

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
  explicit TableShipMotion(const TableMotionParams& p);
  ShipState state(double t_s) const;
  /// DOF value and its first derivative at t.
  void dof(double t_s, std::array<double, kDofs>& x, std::array<double, kDofs>& xdot) const;
  const TableMotionParams& params() const { return p_; }

 private:
  TableMotionParams p_;
};

}  // namespace ffibvs::sim
