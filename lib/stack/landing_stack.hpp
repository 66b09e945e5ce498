#pragma once
/// \file landing_stack.hpp
/// The landing stack: estimator + FF-IBVS + state machine behind one step() call. It is the one
/// online pipeline shared by the simulator and by replay: both push timestamped measurements
/// with add() and call step(t) at the control rate; neither re-implements any part of it.

#include <array>
#include <limits>
#include <string_view>

#include "camera/pinhole.hpp"
#include "estimation/deck/deck_estimator.hpp"
#include "estimation/ship_estimator.hpp"
#include "ibvs/ibvs.hpp"
#include "mission/guidance.hpp"
#include "mission/landing_state_machine.hpp"
#include "mission/terminal_phase.hpp"
#include "pad/pad.hpp"
#include "pad/pad_pose.hpp"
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

/// Which estimator the stack flies by.
enum class EstimatorModel {
  Paper,  ///< the paper's GPS and camera filters, fused track to track (ship_estimator.hpp)
  Deck,   ///< ours: the pad's 6-DOF motion relative to the UAV and its forecast (deck_estimator.hpp)
};

/// Ours: the deck estimator and what feeds it (selected by estimator = Deck).
struct DeckStackParams {
  estimation::DeckEstimatorParams estimator{};
  pad::PadPoseOptions pose{};        ///< the camera's pad pose from any visible tags
  /// Standard deviation of the UAV navigation's roll, pitch and yaw [rad] >= 0: turns the camera's
  /// pose into W, so it enters the fix's covariance (sim: world.uav_nav.attitude_noise_rad).
  double uav_attitude_sigma_rad = 0.005;
  void validate(std::string_view prefix) const;
};

/// Every setting of the landing stack. Level square sides come from the pad layout (one home for
/// each number; the levels' completion thresholds are the state machine's, in `mission`).
struct StackParams {
  camera::PinholeParams camera = camera::pinhole_from_hfov(1.79, 2048, 1536);
  CameraMount mount = CameraMount::BodyDown;
  Vec3 p_B_cam_m = Vec3::Zero();  ///< Camera position in the body frame [m].
  ibvs::IbvsParams ibvs;
  std::array<ibvs::LevelParams, pad::kLevels> levels = default_levels();
  estimation::EstimatorParams estimator;
  mission::MissionParams mission;
  pad::PadLayout pad = pad::PadLayout::paper_default();
  /// A frame's features stand for this long; after it the markers count as lost [s].
  double frame_timeout_s = 0.25;
  /// Heading alignment with the ship during Rendezvous: yaw rate = gain * heading error [1/s].
  double rendezvous_yaw_gain_per_s = 0.5;
  ShipVelocitySource hold_velocity = ShipVelocitySource::Gps;     ///< paper: "estimated by GPS"
  ShipVelocitySource landing_velocity = ShipVelocitySource::Fused;  ///< paper: "feed-forward"
  /// The paper's estimator (default) or ours (estimator.model = "deck").
  EstimatorModel estimator_model = EstimatorModel::Paper;
  DeckStackParams deck{};
  /// Ours: the deck-synchronised terminal phase in place of the paper's Landing (needs the deck
  /// estimator). Off: the paper's constant-rate Landing.
  bool terminal_enabled = false;
  mission::TerminalParams terminal{};

  /// The paper gives no per-level lambda, target altitude or threshold: ours, see configs/.
  static std::array<ibvs::LevelParams, pad::kLevels> default_levels();
  void validate(std::string_view prefix) const;
};

/// What the camera showed of one level, moved to the virtual image plane.
struct LevelObservation {
  /// All four features seen, finite, and their square fit plausible (ibvs::square_fit_plausible).
  bool complete = false;
  std::array<Vec2, 4> s_VC_px{{Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()}};
  /// ibvs::fit_square_isotropic of s_VC_px (offsets from the principal point, isotropic pixels).
  ibvs::SquareFit fit{};
};

/// Everything one step decided, for logs, scores and plots.
struct StackStep {
  double t_s = 0.0;
  Vec4 command_W = Vec4::Zero();  ///< (v_north, v_east, v_down) [m/s], yaw rate [rad/s].
  mission::MissionOutput mission{};
  estimation::EstimatorOutput estimate{};
  std::array<bool, pad::kLevels> level_visible{false, false, false};
  std::array<double, pad::kLevels> side_error_px{};  ///< NaN where the level is not visible.
  bool ibvs_active = false;
  ibvs::IbvsOutput ibvs{};                ///< Valid when ibvs_active.
  int camera_measurement_level = 0;       ///< Level whose square gave the camera fix (0: none).
  bool nav_valid = false;                 ///< A UAV navigation sample has arrived.
  /// A ship-estimate source (GPS or camera) was live at this step and the estimate valid. False
  /// once every source has timed out (or the estimate's covariance passed its bound,
  /// estimator.valid_sigma_m): the stack then holds altitude on the last live ship velocity and
  /// the machine does not step (the estimator's pure prediction is not flown).
  bool estimate_live = false;
  /// Ours (estimator = Deck): the deck estimate of this step (`estimate` then carries its
  /// horizontal part in the paper's fields, for the logs).
  bool deck_active = false;
  estimation::DeckEstimate deck{};
  /// The camera's pad pose of the last frame (deck estimator only).
  bool pose_valid = false;
  /// Ours: the terminal phase ran at this step (Landing with terminal_enabled).
  bool terminal_active = false;
  mission::TerminalInput terminal_input{};  ///< What it was given (valid when terminal_active).
  mission::TerminalOutput terminal{};
};

/// Ours (TerminalParams::pad_hold_after_s): the terminal phase's input while nothing has measured
/// the pad for a while. The pad moves on from `measured` (the deck estimate at the last step whose
/// pad position was measured) at that step's velocity, north-east and down, with no acceleration;
/// the UAV's position is the one its navigation gives `now` (the dead reckoning, which the free
/// prediction leaves untouched): pad_from_uav = p_m + (t - t_m) v_m - (p_now - pad_from_uav_now),
/// height = d_m + (t - t_m) vd_m - (d_now - height_now). Sets in.pad_from_uav_NE_m, height_m,
/// v_pad_NE_mps, a_pad_NE_mps2 (0) and vd_pad_mps; nothing else.
void extrapolate_measured_pad(mission::TerminalInput& in, const estimation::DeckEstimate& now,
                              const estimation::DeckEstimate& measured);

/// The online pipeline. Pure: time is an argument, no I/O, no allocation per step.
class LandingStack {
 public:
  explicit LandingStack(const StackParams& params);

  /// A UAV navigation sample with any non-finite field is rejected whole (the last good one
  /// stays). A ship sample is rejected only when its time or north/east position or velocity is
  /// not finite; a NaN down position, down velocity or heading means "not available": the
  /// estimators take the rest, and the stack's height and heading of the ship keep their last
  /// finite values. A frame's non-finite features make their level incomplete for that frame
  /// (observe()).
  void add(const ShipNavSample& s);
  void add(const UavNavSample& s);
  void add(const CameraFrame& f);

  /// Runs the estimator, the state machine and the controller at time t [s].
  StackStep step(double t_s);

  /// Starts the state machine in `state` at t (e.g. IBVS 2, as the paper's flight (a) starts).
  void start_in(double t_s, mission::State state) { machine_.reset(t_s, state); }

  const StackParams& params() const { return p_; }
  /// Ours: the deck estimator (meaningful when params().estimator_model == Deck; replay asks
  /// it for forecasts after step(), lib/replay). Read-only.
  const estimation::DeckEstimator& deck_estimator() const { return deck_; }
  /// Desired square side of a level in the virtual image [px].
  double desired_side_px(int level) const { return desired_side_px_[static_cast<std::size_t>(level - 1)]; }

 private:
  void observe(const CameraFrame& f);
  void observe_pose(const CameraFrame& f, const Mat3& R_W_C);
  mission::DeckOutlook outlook() const;
  void step_deck(StackStep& out, double t_s);

  StackParams p_;
  camera::PinholeCamera cam_;
  Mat3 R_B_C_;
  std::array<double, pad::kLevels> desired_side_px_{};
  estimation::ShipEstimator est_;
  mission::LandingStateMachine machine_;

  bool have_nav_ = false, have_frame_ = false;
  bool have_ship_height_ = false, have_ship_heading_ = false;  ///< a finite d_m / heading arrived
  UavNavSample nav_{};
  ShipNavSample ship_{};
  double t_frame_s_ = 0.0;
  int frame_measurement_level_ = 0;
  std::array<LevelObservation, pad::kLevels> obs_{};
  Vec2 v_live_NE_ = Vec2::Zero();  ///< fused ship velocity at the last step with a live source
  // Ours.
  estimation::DeckEstimator deck_;
  mission::TerminalPhase terminal_;
  bool in_terminal_ = false;
  /// The deck estimate at the last step that applied a measurement of the pad's position (a
  /// camera fix or a ship GPS/INS sample): the terminal phase's constant-velocity extrapolation
  /// starts there once TerminalParams::pad_hold_after_s has passed without one.
  estimation::DeckEstimate deck_measured_{};
  bool have_deck_measured_ = false;
  bool pose_valid_ = false;
  pad::PadPoseTracker pose_tracker_;  ///< the camera's pad pose, warm-started frame to frame
  double t_pose_s_ = -std::numeric_limits<double>::infinity();  ///< exposure of the last valid pose
};

}  // namespace ffibvs::stack
