#pragma once
/// \file kinematic_loop.hpp
/// A kinematic closed loop: the landing stack flying an idealised multirotor (first-order velocity
/// response, tilt from acceleration) toward the paper's Table-1 ship, with the simulator's GPS/INS
/// (ShipNavSensor, UavNavSensor, CommonGpsError) and feature-level camera, without latencies. It
/// checks the whole pipeline end to end; the quadrotor dynamics and the CVODE-integrated world
/// are the simulator's job (docs/simulator.md).

#include <cstdint>
#include <vector>

#include "sim/sensors.hpp"
#include "sim/ship_motion.hpp"
#include "stack/landing_stack.hpp"

namespace ffibvs::sim {

/// The idealised vehicle: velocity follows the command with a first-order lag, limited by the
/// acceleration a tilt limit allows; roll and pitch are those that produce that acceleration.
struct KinematicUavParams {
  double velocity_tau_s = 0.3;       ///< Velocity time constant [s].
  double max_tilt_rad = 0.61;        ///< ~35 deg: caps horizontal acceleration at g tan(tilt).
  double max_vertical_accel_mps2 = 4.0;
  void validate(std::string_view prefix) const;
};

/// Everything about one kinematic landing but the landing stack's own settings.
struct KinematicScenario {
  TableMotionParams ship = TableMotionParams::paper_table1();
  Vec3 p_S_pad_m{-20.0, 0.0, -3.0};  ///< Pad on the stern, 3 m above the motion centre [m].
  /// Extent of the landing deck around the pad in D (half length along x, half width along y):
  /// only a crossing of the deck plane inside it is a touchdown [m].
  Vec2 deck_half_size_m{6.0, 5.0};
  /// UAV start relative to the pad in W: the paper's 67.9 m horizontal, 16.2 m above the deck.
  Vec3 p_start_from_pad_W_m{-48.0, -48.0, -16.2};
  double start_yaw_rad = 0.0;
  KinematicUavParams uav;
  GpsErrorParams ship_gps;
  GpsErrorParams uav_gps;
  /// Share of the position-error variance common to both receivers (same satellites, same
  /// atmosphere), as WorldParams::gps_common_mode_fraction: each receiver's error is
  /// sqrt(f) * common + sqrt(1 - f) * its own (GpsReceiver, CommonGpsError with uav_gps's
  /// parameters). 0 = independent receivers.
  double gps_common_mode_fraction = 0.0;
  double uav_attitude_noise_rad = 0.005;
  FeatureCameraParams camera;
  double control_rate_hz = 10.0;     ///< Landing-stack rate (the paper's 10 Hz).
  double integration_step_s = 0.01;  ///< Kinematic integration step [s].
  double timeout_s = 300.0;
  /// Ship phases and every sensor draw, on the world's streams of this run seed (stream_seed).
  std::uint64_t seed = 1;
  void validate(std::string_view prefix) const;
};

/// The outcome of one landing.
struct LandingResult {
  std::uint64_t seed = 0;
  bool landed = false;            ///< Touched the deck before the timeout.
  bool in_landing_state = false;  ///< The stack was in Landing at touchdown.
  double t_touchdown_s = 0.0;
  Vec2 touchdown_D_m = Vec2::Zero();  ///< UAV position in the deck plane relative to the pad [m].
  double touchdown_error_m = 0.0;     ///< |touchdown_D_m| (paper-notes item 11).
  double vz_rel_mps = 0.0;            ///< UAV minus deck vertical speed at contact (down +) [m/s].
  std::vector<mission::TransitionRecord> transitions;
};

/// One control tick: what the stack decided and the truth it faced.
struct KinematicSample {
  stack::StackStep step;
  Vec3 p_W_uav_m = Vec3::Zero();   ///< True UAV position [m].
  Vec3 v_W_uav_mps = Vec3::Zero(); ///< True UAV velocity [m/s].
  DeckState deck;                  ///< True deck state.
};

/// Runs one landing; `trace`, if given, receives every control tick.
LandingResult run_kinematic_landing(const stack::StackParams& stack_params,
                                    const KinematicScenario& scenario,
                                    std::vector<KinematicSample>* trace = nullptr);

}  // namespace ffibvs::sim
