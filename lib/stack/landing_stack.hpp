#pragma once
/// \file landing_stack.hpp
/// The landing stack: estimator + FF-IBVS + state machine behind one step() call. It is the one
/// online pipeline shared by the simulator and by replay: both push timestamped measurements
/// with add() and call step(t) at the control rate; neither re-implements any part of it.

#include <array>
#include <string_view>

#include "camera/pinhole.hpp"
#include "estimation/ship_estimator.hpp"
#include "ibvs/ibvs.hpp"
#include "mission/guidance.hpp"
#include "mission/landing_state_machine.hpp"
#include "pad/pad.hpp"
#include "stack/measurements.hpp"

namespace ffibvs::stack {

/// How the camera is carried. BodyDown: fixed to the body looking down (features are moved to the
/// virtual image plane with the UAV's roll and pitch). GimbalLevel: a gimbal keeps it level (the
/// paper's flights (a), (b)); the virtual plane transform is then the identity.
enum class CameraMount { BodyDown, GimbalLevel };

/// Which ship-velocity estimate a state uses as feed-forward.
enum class ShipVelocitySource {
  Fused,  ///< the track-to-track fused estimate
  Gps,    ///< the GPS/INS filter alone
};

/// Every setting of the landing stack. Level square sides come from the pad layout and the
/// completion thresholds of the state machine from `levels` (one home for each number).
struct StackParams {
  camera::PinholeParams camera = camera::pinhole_from_hfov(1.79, 2048, 1536);
  CameraMount mount = CameraMount::BodyDown;
  Vec3 p_B_cam_m = Vec3::Zero();  ///< Camera position in the body frame [m].
  ibvs::IbvsParams ibvs;
  std::array<ibvs::LevelParams, 3> levels = default_levels();
  estimation::EstimatorParams estimator;
  mission::MissionParams mission;
  pad::PadLayout pad = pad::PadLayout::paper_default();
  /// A frame's features stand for this long; after it the markers count as lost [s].
  double frame_timeout_s = 0.25;
  /// Heading alignment with the ship during Rendezvous: yaw rate = gain * heading error [1/s].
  double rendezvous_yaw_gain_per_s = 0.5;
  ShipVelocitySource hold_velocity = ShipVelocitySource::Gps;     ///< paper: "estimated by GPS"
  ShipVelocitySource landing_velocity = ShipVelocitySource::Fused;  ///< paper: "feed-forward"

  /// The paper gives no per-level lambda, target altitude or threshold: ours, see configs/.
  static std::array<ibvs::LevelParams, 3> default_levels();
  void validate(std::string_view prefix) const;
};

/// What the camera showed of one level, moved to the virtual image plane.
struct LevelObservation {
  bool complete = false;
  std::array<Vec2, 4> s_VC_px{{Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()}};
  ibvs::SquareFit fit{};   ///< Square fit of s_VC_px (offsets from the principal point).
};

/// Everything one step decided, for logs, scores and plots.
struct StackStep {
  double t_s = 0.0;
  Vec4 command_W = Vec4::Zero();  ///< (v_north, v_east, v_down) [m/s], yaw rate [rad/s].
  mission::MissionOutput mission{};
  estimation::EstimatorOutput estimate{};
  std::array<bool, 3> level_visible{false, false, false};
  std::array<double, 3> side_error_px{};  ///< NaN where the level is not visible.
  bool ibvs_active = false;
  ibvs::IbvsOutput ibvs{};                ///< Valid when ibvs_active.
  int camera_measurement_level = 0;       ///< Level whose square gave the camera fix (0: none).
  bool nav_valid = false;                 ///< A UAV navigation sample has arrived.
  /// A ship-estimate source (GPS or camera) was live at this step. False once every source has
  /// timed out: the stack then holds altitude on the last live ship velocity and the machine
  /// does not step (the estimator's pure prediction is not flown).
  bool estimate_live = false;
};

/// The online pipeline. Pure: time is an argument, no I/O, no allocation per step.
class LandingStack {
 public:
  explicit LandingStack(const StackParams& params);

  /// Navigation samples with any non-finite field are rejected whole (the last good one stays);
  /// a frame's non-finite features make their level incomplete for that frame (observe()).
  void add(const ShipNavSample& s);
  void add(const UavNavSample& s);
  void add(const CameraFrame& f);

  /// Runs the estimator, the state machine and the controller at time t [s].
  StackStep step(double t_s);

  /// Starts the state machine in `state` at t (e.g. IBVS 2, as the paper's flight (a) starts).
  void start_in(double t_s, mission::State state) { machine_.reset(t_s, state); }

  const StackParams& params() const { return p_; }
  /// Desired square side of a level in the virtual image [px].
  double desired_side_px(int level) const { return desired_side_px_[static_cast<std::size_t>(level - 1)]; }

 private:
  void observe(const CameraFrame& f);

  StackParams p_;
  camera::PinholeCamera cam_;
  Mat3 R_B_C_;
  std::array<double, 3> desired_side_px_{};
  estimation::ShipEstimator est_;
  mission::LandingStateMachine machine_;

  bool have_nav_ = false, have_ship_ = false, have_frame_ = false;
  UavNavSample nav_{};
  ShipNavSample ship_{};
  double t_frame_s_ = 0.0;
  int frame_measurement_level_ = 0;
  std::array<LevelObservation, 3> obs_{};
  Vec2 v_live_NE_ = Vec2::Zero();  ///< fused ship velocity at the last step with a live source
};

}  // namespace ffibvs::stack
