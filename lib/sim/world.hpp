#pragma once
/// \file world.hpp
/// The closed-loop simulator: the landing stack flying a quadrotor (quadrotor.hpp) toward a ship
/// (model A: Table 1 in closed form; model B: waves + heave/roll/pitch dynamics), through
/// simulated ship GPS/INS, a ship->UAV link, UAV GPS/INS and a feature-level camera.
///
/// Two layers:
///  - WorldPlant: the physics. UAV (and, under model B, the ship's ShipDynamics states) in one
///    CVODE state vector; touchdown and sea contact are CVODE roots, so their time and place are
///    exact to the integration tolerance. It is driven by a held QuadrotorInput.
///  - run_world(): the closed loop. Stops the plant exactly at every control tick, sensor sample
///    and gust update, samples the sensors, delivers measurements after their latency, steps the
///    landing stack at the control rate and applies its command. Event order, latency rule,
///    touchdown and success definitions, determinism rules: docs/simulator.md.
///
/// Nothing here reads a clock, prints or writes files; the step loop allocates nothing (record
/// buffers are reserved before it starts).

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "mission/landing_state_machine.hpp"
#include "sim/cvode_integrator.hpp"
#include "sim/kinematic_loop.hpp"
#include "sim/quadrotor.hpp"
#include "sim/recorded_motion.hpp"
#include "sim/sensors.hpp"
#include "sim/ship_dynamics.hpp"
#include "sim/ship_motion.hpp"
#include "stack/landing_stack.hpp"

namespace ffibvs::sim {

/// Which ship motion model the world uses.
enum class ShipModel {
  TableA,  ///< Model A: the paper's Table 1 sinusoids, closed form, phases from the run's seed.
  WavesB,  ///< Model B: irregular sea and heave/roll/pitch dynamics integrated with the UAV.
  RecordedC,  ///< Model C: a recorded ship track, interpolated (recorded_motion.hpp).
};

/// Time of the landing stack's first entry into each mission::State in one run (+inf until it
/// happens; the start state at 0). Fault windows with a trigger state count from it.
using StateEntryTimes = std::array<double, mission::kAllStates.size()>;

/// A closed time interval [t0_s, t1_s] [s]. With `after` set, t0_s and t1_s count from the
/// stack's first entry into that state, and the window is inactive until then (a fault that
/// hits when it matters, e.g. 1 s after the first entry into Ibvs1; docs/config.md).
struct TimeWindow {
  double t0_s = 0.0;
  double t1_s = 0.0;
  std::optional<mission::State> after{};
  /// Absolute windows only: a window with a trigger state never contains t here (synth, which
  /// has no landing stack, uses this).
  bool contains(double t_s) const { return !after && t_s >= t0_s && t_s <= t1_s; }
  /// With the run's first-entry times (the closed loop).
  bool contains(double t_s, const StateEntryTimes& entry) const {
    return t_s >= start_s(entry) && t_s <= end_s(entry);
  }
  /// When the window opens and closes in a run with these first-entry times [s] (+inf when the
  /// trigger state is never entered).
  double start_s(const StateEntryTimes& entry) const { return reference_s(entry) + t0_s; }
  double end_s(const StateEntryTimes& entry) const { return reference_s(entry) + t1_s; }

 private:
  double reference_s(const StateEntryTimes& entry) const {
    return after ? entry[static_cast<std::size_t>(*after)] : 0.0;
  }
};

/// Tag `tag_id` (or every tag when tag_id < 0) is hidden from the camera during the window.
struct TagOcclusion {
  int tag_id = -1;
  double t0_s = 0.0;
  double t1_s = 0.0;
  std::optional<mission::State> after{};  ///< Trigger state, as TimeWindow::after.
  TimeWindow window() const { return TimeWindow{t0_s, t1_s, after}; }
};

/// The ship's GPS/INS at the pad centre (ShipNavSample, sampled by ShipNavSensor, sensors.hpp):
/// Gauss-Markov position error (rate and latency in gps), white velocity error, white heading
/// error; no sample inside a dropout window.
struct ShipNavParams {
  GpsErrorParams gps{};                ///< Position/velocity errors, rate, latency.
  double heading_noise_rad = 0.002;    ///< White heading error std [rad].
  DeckInsParams ins{};                 ///< The INS/MRU's deck roll and pitch ([world.ship_nav.ins]).
  std::vector<TimeWindow> dropouts;    ///< No sample is produced inside these windows.
  /// Fault injection: samples inside these windows carry NaN in every field but the time (a
  /// receiver emitting garbage); the landing stack must reject them.
  std::vector<TimeWindow> nan_windows;
  void validate(std::string_view prefix) const;
};

/// The radio link that carries ShipNavSamples to the UAV.
struct LinkParams {
  double latency_s = 0.05;             ///< Transport delay added to the GPS latency [s].
  double loss_probability = 0.02;      ///< Probability that a sample is lost [-].
  void validate(std::string_view prefix) const;
};

/// The UAV's GPS/INS (UavNavSample, sampled by UavNavSensor): the same error model plus white
/// attitude noise.
struct UavNavParams {
  GpsErrorParams gps{};
  double attitude_noise_rad = 0.005;   ///< White roll/pitch/yaw error std [rad].
  std::vector<TimeWindow> dropouts;
  void validate(std::string_view prefix) const;
};

/// What the camera sees at one frame: exposure time, true camera pose, deck (pad) state.
struct CameraView {
  double t_s = 0.0;               ///< Exposure time [s].
  Vec3 p_W_cam_m = Vec3::Zero();  ///< Optical centre in W [m].
  Mat3 R_W_C = Mat3::Identity();  ///< Camera attitude (OpenCV optical frame C) in W.
  DeckState deck;                 ///< Pad centre and deck attitude.
};

/// Optional replacement of the feature-level camera's output (the image-level loop renders the
/// view and detects the tags in it, lib/vision). Called once per camera frame FeatureCamera did
/// not drop (10 Hz, not a hot path), before occlusions, with `frame` holding FeatureCamera's
/// detections; it overwrites them (frame.t_s stays the exposure time). `rng` is the run's camera
/// stream. run_monte_carlo with threads > 1 calls one hook from several threads.
using CameraFrameHook = std::function<void(const CameraView& view, std::mt19937_64& rng, pad::CameraFrame& frame)>;

/// The feature-level camera (FeatureCamera) plus occlusions.
struct CameraSensorParams {
  FeatureCameraParams camera{};        ///< Rate, latency, pixel noise, min tag size, frame drops.
  std::vector<TagOcclusion> occlusions;
  CameraFrameHook frame_hook;          ///< Empty: the feature-level camera (see CameraFrameHook).
  /// Camera lost: no frame at all is delivered inside these windows (the frame is still
  /// captured, so the camera's random stream does not shift).
  std::vector<TimeWindow> dropouts;
  /// Fault injection: inside these windows one corner of the first detection of each frame is
  /// NaN (sensors.hpp, poison_first_corner); the landing stack must reject it.
  std::vector<TimeWindow> nan_corner_windows;
  void validate(std::string_view prefix) const;
};

/// When a landing counts as a success: touched down on the deck with the UAV's centre within
/// max_error_m of the pad centre (in the deck plane) and |vz_rel| <= max_vz_rel_mps, and, when
/// require_landing_state, with the stack in its Landing state.
struct SuccessCriteria {
  /// Default 1.35 m: the outer edge of the paper pad's level-1 tags (1.1 m + half a 0.5 m tag).
  double max_error_m = 1.35;
  /// Default 1.5 m/s: an ordinary multicopter landing gear's limit (ours).
  double max_vz_rel_mps = 1.5;
  bool require_landing_state = false;
  void validate(std::string_view prefix) const;
};

/// Everything about one simulated landing but the landing stack's own settings.
struct WorldParams {
  ShipModel ship_model = ShipModel::TableA;
  /// Model A (phases are redrawn from the run's seed).
  TableMotionParams ship_a = TableMotionParams::paper_table1();
  /// Model B (waves.seed is redrawn from the run's seed), default WMO sea state 4.
  WaveMotionParams ship_b = WaveMotionParams::from_sea_state(4);
  /// Model C: the interpolated track (shared, immutable; required when ship_model is RecordedC,
  /// and must cover [0, timeout_s]).
  std::shared_ptr<const RecordedShipMotion> ship_c;
  /// Pad centre in the ship frame, from the motion centre [m]: on the stern, 3 m above it.
  Vec3 p_S_pad_m{-20.0, 0.0, -3.0};
  /// Deck area around the pad in D (half length along x_D, half width along y_D) [m]: only a
  /// crossing of the deck plane inside it is a touchdown.
  Vec2 deck_half_size_m{6.0, 5.0};
  /// Mean sea surface this far below the pad's mean height [m] (a crash into the sea).
  double freeboard_m = 3.0;

  QuadrotorParams uav{};
  WindParams wind{};
  /// UAV start relative to the pad at t = 0, W: the paper's 67.9 m horizontal, 16.2 m above.
  Vec3 p_start_from_pad_W_m{-48.0, -48.0, -16.2};
  double start_yaw_rad = 0.0;
  /// Start velocity [m/s]; the vehicle starts trimmed for it (an exact equilibrium under the
  /// command v_start with the mean wind and no gust).
  Vec3 v_start_W_mps = Vec3::Zero();
  /// State the landing stack starts in (Rendezvous, or Ibvs1..3 / Landing as flight (a)).
  mission::State start_state = mission::State::Rendezvous;

  ShipNavParams ship_nav{};
  LinkParams link{};
  UavNavParams uav_nav{};
  /// Share of the GPS position-error variance common to both receivers: each error is
  /// sqrt(f) common + sqrt(1 - f) own (GpsReceiver; own: the receiver's Gauss-Markov at its
  /// rate; common: CommonGpsError with the UAV receiver's parameters).
  double gps_common_mode_fraction = 0.95;
  /// 10 Hz, 0.05 s detection latency (ours), 0.5 px, 15 px minimum tag, no frame drops.
  CameraSensorParams camera{FeatureCameraParams{10.0, 0.05, 0.5, 15.0, 0.0}, {}, {}, {}, {}};

  double control_rate_hz = 10.0;   ///< Landing-stack rate (paper: 10 Hz).
  /// Delay between the stack's step and the vehicle receiving its command [s] (0: same tick).
  double command_latency_s = 0.0;
  double timeout_s = 300.0;        ///< Stop after this simulated time [s].
  /// Integrator settings. CVODE sees the state in scaled units (UAV angles x 10, ship heave and
  /// its rate x 100, ship angles and their rates x 1000), so atol = 1e-3 holds, per step,
  /// positions to ~1 mm, velocities to 1 mm/s, UAV angles to 1e-4 rad, ship heave to 0.01 mm
  /// and ship angles to 1e-6 rad (global errors: docs/simulator.md).
  CvodeOptions cvode{CvodeOptions::Adams, 1e-6, 1e-3, 0.1, 100000};
  /// Skip evaluating the contact and sea roots while a closing-speed bound proves they cannot
  /// change sign (docs/simulator.md). Results are identical either way; off is for checking that.
  bool root_gating = true;
  SuccessCriteria success{};

  /// Validates every field and sub-struct (keys prefix.field, e.g. "world.uav.mass_kg").
  void validate(std::string_view prefix) const;
};

/// Independent random streams of one run (one std::mt19937_64 each).
enum class RandomStream : std::uint64_t {
  ShipPhases = 1, Waves, ShipGps, UavGps, CommonGps, Link, Camera, Gust,
  ShipIns,  ///< The ship INS/MRU's deck attitude errors (appended: no other stream moves).
};
/// Seed of one stream of the run with seed run_seed (splitmix64 of the pair): a change in one
/// source's use of its stream (e.g. its rate) never changes another source's draws.
std::uint64_t stream_seed(std::uint64_t run_seed, RandomStream s);

/// Model A in the run with seed run_seed: ship_a with its phases drawn from the run's
/// ShipPhases stream (the world, synth and the kinematic loop all use it).
TableMotionParams run_ship_a_params(const TableMotionParams& ship_a, std::uint64_t run_seed);
/// Model B in the run with seed run_seed: ship_b with waves.seed from the run's Waves stream
/// (WaveShipMotion draws the surge, sway and yaw phases from that seed).
WaveMotionParams run_ship_b_params(const WaveMotionParams& ship_b, std::uint64_t run_seed);

/// Why a run ended.
enum class Termination {
  Touchdown,       ///< A landing leg met the deck plane inside the deck area.
  Sea,             ///< The UAV's centre reached the sea surface.
  DeckCollision,   ///< A leg was found below the deck plane inside the deck area at a tick
                   ///< without a touchdown root (entered the deck from the side).
  Timeout,
};
const char* to_string(Termination t);

/// The moment of contact (valid when Termination::Touchdown).
struct TouchdownInfo {
  double t_s = 0.0;                   ///< Contact time [s].
  int leg = -1;                       ///< Index of the first leg to touch.
  Vec3 p_D_m = Vec3::Zero();          ///< UAV centre relative to the pad in D [m].
  Vec2 touchdown_D_m = Vec2::Zero();  ///< Its deck-plane part (x_D, y_D) [m].
  double error_m = 0.0;               ///< |touchdown_D_m|: touchdown error (paper-notes item 11).
  /// UAV centre vertical speed minus the deck's vertical speed below it, down positive [m/s].
  double vz_rel_mps = 0.0;
  Vec3 v_rel_D_mps = Vec3::Zero();    ///< UAV velocity relative to the deck point below it, in D.
  Euler deck_attitude_rad;            ///< Deck roll, pitch, yaw at contact.
  Euler uav_attitude_rad;             ///< UAV attitude at contact.
};

/// What the plant reports after advance_to.
enum class PlantEvent { None, Touchdown, Sea };

/// The physics of one run: ship + quadrotor under a held input, integrated by CVODE with the
/// touchdown (one root per leg against the deck plane) and sea (UAV centre at the sea surface)
/// roots. Leg-plane crossings outside the deck area, and leg crossings upward, are stepped over.
class WorldPlant {
 public:
  /// Builds the ship (model A phases / model B waves from the seed's streams), puts the UAV at
  /// the start (trimmed for v_start_W_mps) and starts CVODE at t = 0 with the input
  /// (v_start, yaw rate 0) and a zero gust input. Validates params (prefix "world").
  WorldPlant(const WorldParams& params, std::uint64_t seed);
  ~WorldPlant();
  WorldPlant(WorldPlant&&) noexcept;
  WorldPlant& operator=(WorldPlant&&) noexcept;

  /// Integrates to t_s >= t_s() (Exact: CVODE steps onto t_s; Interpolate: may step past and
  /// returns its interpolant, only when the input does not change at t_s), or stops earlier at
  /// a touchdown or sea contact (then t_s() is the contact time and touchdown() is filled).
  PlantEvent advance_to(double t_s, StopMode mode = StopMode::Exact);
  /// Holds a new input from now on (re-initialises CVODE at t_s()).
  void set_input(const QuadrotorInput& u);
  const QuadrotorInput& input() const;

  double t_s() const;
  const double* y() const;  ///< SI state at t_s(): the UAV's 17 states (QuadrotorState), then model B's 6.
  QuadrotorState uav() const;              ///< UAV state at t_s().
  ShipState ship() const;                  ///< Ship state at t_s().
  DeckState deck() const;                  ///< Deck (pad) state at t_s().
  /// Signed height of leg i above the deck plane at t_s() [m] (the root function).
  double leg_height_m(std::size_t i) const;
  /// Leg i's contact point relative to the pad, in D, at t_s() [m].
  Vec3 leg_D_m(std::size_t i) const;
  bool over_deck(const Vec3& p_D_m) const;  ///< |x_D|, |y_D| inside the deck area.
  const TouchdownInfo& touchdown() const;
  /// Draws the next held gust input from the run's gust stream (the caller then holds it with
  /// set_input).
  Vec3 draw_gust_input();
  /// World down coordinate of the sea surface [m].
  double sea_z_W_m() const;

  const Quadrotor& quadrotor() const;
  const WorldParams& params() const;
  const TableMotionParams& ship_a_params() const;  ///< run_ship_a_params: this run's phases.
  const WaveMotionParams& ship_b_params() const;   ///< run_ship_b_params: this run's wave seed.
  long num_steps() const;      ///< CVODE steps since construction.
  long num_rhs_evals() const;  ///< Right-hand-side evaluations since construction.

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// One control tick: the truth at t and what the stack decided.
struct TickRecord {
  double t_s = 0.0;
  ShipState ship;
  DeckState deck;
  QuadrotorState uav;
  Vec3 wind_W_mps = Vec3::Zero();   ///< Air velocity at the UAV (mean + gust) [m/s].
  stack::StackStep step;
};

/// A measurement as delivered to the stack: its reception time, the control tick that consumed
/// it, and the sample (with its own time of validity m.t_s).
template <class M>
struct Delivered {
  /// Control tick at which the stack was given the sample [s]: the first tick with
  /// t_rx_s <= tick + stack::kFeedTolerance_s.
  double t_delivered_s = 0.0;
  /// Reception time [s]: sample time + sensor latency (+ link latency for the ship), computed as
  /// the simulator's feed orders by it (stack/feed.hpp). This is the dataset's `t_rx_s` column, so
  /// a replay from the files orders the measurements exactly as the simulator did.
  double t_rx_s = 0.0;
  M m{};
};

/// Everything a run can record (the world writes nothing itself). Buffers are cleared and
/// reserved by run_world before the loop starts.
struct WorldRecord {
  std::vector<TickRecord> ticks;
  std::vector<Delivered<stack::ShipNavSample>> ship_nav;
  std::vector<Delivered<stack::UavNavSample>> uav_nav;
  std::vector<Delivered<stack::CameraFrame>> camera;
  std::vector<mission::TransitionRecord> transitions;  ///< Including the start (Reason::Start).
};

/// The outcome of one run.
struct WorldOutcome {
  std::uint64_t seed = 0;
  Termination termination = Termination::Timeout;
  double t_end_s = 0.0;               ///< Simulated time at the end [s].
  bool touchdown = false;             ///< termination == Touchdown.
  TouchdownInfo td{};                 ///< Valid when touchdown.
  mission::State state_at_end = mission::State::Rendezvous;  ///< Stack state at the last tick.
  bool in_landing_state = false;      ///< Touchdown with the stack in Landing.
  bool success = false;               ///< SuccessCriteria met.
  int transitions = 0;                ///< State changes (the start not counted).
  int holds = 0, risings = 0, resets = 0;  ///< Entries into Hold, Rising, back to Rendezvous.
  /// Ours (stack.terminal): final descents begun (commits) and aborted (wave-offs); 0 otherwise.
  int commits = 0, wave_offs = 0;
  double t_landing_state_s = -1.0;    ///< First entry into Landing [s] (-1: never).
  int ticks = 0;                      ///< Control ticks run.
  long cvode_steps = 0, rhs_evals = 0;
  int ship_samples_delivered = 0, uav_samples_delivered = 0, frames_delivered = 0;
  /// Bit (1 << int(s)) set when the stack was in state s at some tick (the start state included).
  unsigned visited_states = 0;
  /// Ticks whose command had a non-finite component (the stack must never produce one).
  int nonfinite_commands = 0;
  StateEntryTimes first_entry_s{};    ///< First entry into each state [s] (+inf: never).
};

/// Whether outcome o meets criteria c.
bool is_success(const WorldOutcome& o, const SuccessCriteria& c);

/// Runs one closed-loop landing with seed `seed`. record (optional) receives every tick, every
/// delivered measurement and every transition; nullptr records nothing and costs nothing.
/// Throws InvalidParameter for bad parameters, CvodeError if the integration fails.
WorldOutcome run_world(const stack::StackParams& stack_params, const WorldParams& params,
                       std::uint64_t seed, WorldRecord* record = nullptr);

}  // namespace ffibvs::sim
