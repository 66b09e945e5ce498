#pragma once
/// \file replay.hpp
/// Log replay: a dataset (io/dataset_reader.hpp) run through the landing stack exactly as online
/// -- the same LandingStack, fed by the same rule (stack/feed.hpp) at the same control ticks --
/// and scored. Replay is open loop: the replayed commands do not move the logged vehicle, so a
/// changed setting shows how the stack would have decided on the same measurements.
///
///   io::Dataset d = io::read_dataset("run_0000");
///   replay::ReplayResult r = replay::run_replay(stack_params, d);
///   // r.steps[k]: what the stack decided at tick k; r.scores: RMSE, NEES, NIS, states, ...
///
/// Pure: no I/O, no clock; time comes from the dataset. Scores: docs/replay.md.

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "formats/dataset_reader.hpp"
#include "stack/landing_stack.hpp"

namespace ffibvs::replay {

/// The dataset type replay consumes (defined in io, which reads it).
using Dataset = io::Dataset;

/// Where the control ticks come from.
enum class TickSource {
  Auto,    ///< the logged ticks (commands.csv) when present, else the grid
  Logged,  ///< the logged ticks; an error (std::invalid_argument) when the log has none
  Grid,    ///< t_k = k / control_rate_hz, k = 0, 1, ... while t_k <= t_end (as run_world)
};

/// How to replay.
struct ReplayOptions {
  TickSource ticks = TickSource::Auto;
  /// Control rate of the Grid ticks [Hz] (the simulator's world.control_rate_hz).
  double control_rate_hz = 10.0;
  /// Last grid tick time [s]; NaN: the last logged tick if any, else the last reception time.
  double t_end_s = std::nan("");
  /// State to start in; nullopt: the log's start state (events.csv), else Rendezvous.
  std::optional<mission::State> start_state;
  /// Grid ticks: the longest span of a log replayed, from t = 0 to its last tick [s] (4 h).
  double max_span_s = 14400.0;
  /// Grid ticks: the longest time without any measurement, from t = 0 to the first one or
  /// between two receptions [s]. A log beyond either bound is refused (InputError naming the row).
  double max_gap_s = 60.0;
  /// Probability mass of the two-sided chi-square band for the NIS/NEES "in band" fractions.
  double band_probability = 0.95;
  /// Throws InvalidParameter naming prefix.field.
  void validate(std::string_view prefix) const;
};

/// NIS statistics of one source over a replay.
struct NisScore {
  int updates = 0;             ///< Steps with a finite NIS (a measurement was processed).
  int gated = 0;               ///< Measurements rejected by the gate.
  int dof = 0;                 ///< Degrees of freedom of the NIS (GPS 4, camera 2); 0 if none.
  double mean = std::nan("");  ///< Mean NIS (expected: dof when the filter is consistent).
  double band_lo = std::nan(""), band_hi = std::nan("");  ///< The chi-square(dof) band.
  double in_band_fraction = std::nan("");  ///< Share of NIS values inside [band_lo, band_hi].
};

/// Horizons at which replay scores the deck estimator's forecast [s] (scores.json
/// `deck_forecast.h1`, `h2`, `h3`).
inline constexpr std::array<double, 3> kDeckForecastHorizons_s{1.0, 2.0, 3.0};

/// The deck forecast's error at one horizon h against truth (docs/replay.md). What is scored is
/// the pad's heave displacement over the horizon, d(t + h) - d(t) (W down, metres), not its
/// absolute down position: the estimate's absolute down position carries the GPS receivers'
/// common, slowly varying error, which is no error of the forecast and would swamp it. The
/// forecast's displacement is DeckForecast::d_pad_m - DeckEstimate::d_pad_m, the truth's
/// truth.d(t + h) - truth.d(t). Scored ticks: the deck estimator ran, its forecast at h is
/// valid, and truth exists at t and at t + h with t + h no later than the last tick. NaN: none.
struct DeckForecastScore {
  double h_s = 0.0;                   ///< the horizon [s]
  int ticks = 0;                      ///< scored ticks
  double rmse_m = std::nan("");       ///< RMSE of the forecast displacement [m]
  double persistence_rmse_m = std::nan("");      ///< of the h = 0 forecast (displacement 0) [m]
  double const_velocity_rmse_m = std::nan("");   ///< of vd(t) * h, vd the estimate at t [m]
  /// Share of scored ticks with |forecast - truth| <= 1.96 sigma, sigma the forecast's own
  /// displacement standard deviation sqrt(sigma_d^2 - var_d) (DeckForecast::sigma_d_m without
  /// the now-estimate's variance, which cancels in a displacement) [-].
  double coverage_95 = std::nan("");
  double sigma_mean_m = std::nan("");  ///< mean of that sigma over the scored ticks [m]
};

/// Everything replay measures (docs/replay.md defines each number). NaN: not available.
struct Scores {
  std::string name;             ///< Dataset name.
  bool camera_only = false;     ///< The log has no ship GPS/INS: the camera filter alone ran.
  /// The log has no UAV navigation (uav_nav.csv): the estimator alone ran on the ship's GPS/INS
  /// (camera fixes need the UAV's position and attitude). The controller's scores (time in
  /// state, transitions, marker losses, landing time, command comparison) are then NaN / 0:
  /// with no UAV there is nothing to steer.
  bool estimator_only = false;
  bool no_camera = false;       ///< The log has no camera frames (no detections.csv, no images).
  /// "estimator_only", "camera_only", "gps_only" (no camera), or "gps_and_camera".
  std::string mode() const;
  int ticks = 0;                ///< Control ticks replayed.
  double t_start_s = 0.0, t_end_s = 0.0;  ///< First and last tick [s].

  // With truth (truth.csv), fused estimate at ticks where it is valid:
  bool has_truth = false;
  int truth_ticks = 0;                               ///< Ticks scored against truth.
  Vec2 pos_rmse_NE_m = Vec2::Constant(std::nan(""));     ///< Pad position RMSE (north, east) [m].
  Vec2 vel_rmse_NE_mps = Vec2::Constant(std::nan(""));   ///< Pad velocity RMSE [m/s].
  double nees_mean = std::nan("");   ///< Mean NEES of (p_N, p_E, v_N, v_E), 4 dof.
  double nees_in_band_fraction = std::nan("");  ///< Share inside the chi-square(4) band.

  NisScore gps, camera;           ///< Per source.

  /// Replayed time in each state, index = int(mission::State) [s] (tick count / rate).
  std::array<double, 7> time_in_state_s{};
  int transitions = 0;            ///< Replayed state changes.
  /// Marker loss: ticks where no level is visible, after the first tick where one was. Count of
  /// visible -> none changes, and the longest such run [s] (an open gap runs to the last tick).
  int marker_losses = 0;
  double longest_marker_gap_s = 0.0;
  double t_landing_state_s = std::nan("");  ///< First replayed tick in Landing [s].
  double t_touchdown_s = std::nan("");      ///< Logged touchdown time (touchdown.json) [s].
  double touchdown_error_m = std::nan("");  ///< Logged touchdown error [m].

  // Replayed minus logged commands, at ticks present in both (matched by time, 1e-6 s):
  int commands_compared = 0;
  Vec4 command_max_abs_diff = Vec4::Constant(std::nan(""));  ///< Max |diff| per component.
  Vec4 command_rms_diff = Vec4::Constant(std::nan(""));      ///< RMS diff per component.
  int state_mismatches = 0;       ///< Ticks whose replayed state differs from the logged one.

  // Ours (estimator.model = "deck"), with truth; NaN / 0 otherwise:
  bool deck_active = false;       ///< The deck estimator ran (StackStep::deck_active at a tick).
  bool deck_has_truth = false;    ///< deck_active and the log has truth rows: deck scores computed.
  /// Forecast scores at kDeckForecastHorizons_s (see DeckForecastScore).
  std::array<DeckForecastScore, kDeckForecastHorizons_s.size()> deck_forecast{};
  /// Deck roll and pitch estimate (DeckEstimate) minus truth (truth.csv deck attitude), over
  /// ticks where DeckEstimate::attitude_valid and truth exists: count and RMSE [deg].
  int deck_attitude_ticks = 0;
  double deck_roll_rmse_deg = std::nan(""), deck_pitch_rmse_deg = std::nan("");
  /// The pad's down velocity estimate (DeckEstimate::vd_pad_mps) against truth over ticks where
  /// the deck estimate is valid: count, RMSE [m/s], mean NEES (1 dof, with var_vd_m2s2) and the
  /// share inside the two-sided chi-square(1) band (ReplayOptions::band_probability).
  int deck_vd_ticks = 0;
  double deck_vd_rmse_mps = std::nan("");
  double deck_vd_nees_mean = std::nan("");
  double deck_vd_nees_in_band_fraction = std::nan("");
};

/// One replayed tick: the stack's decision plus the truth it is scored against.
struct ReplayStep {
  stack::StackStep step;            ///< What the stack decided (estimate, NIS, IBVS, command).
  bool has_truth = false;           ///< Truth was available at this tick.
  Vec2 p_true_NE_m = Vec2::Zero();  ///< True pad position (when has_truth) [m].
  Vec2 v_true_NE_mps = Vec2::Zero();  ///< True pad velocity [m/s].
  /// Logged command at this tick (NaN when the log has none).
  Vec4 logged_command_W = Vec4::Constant(std::nan(""));
  bool has_logged = false;                                  ///< The log has this tick.
  mission::State logged_state = mission::State::Rendezvous;  ///< Its logged state.
  /// Ours: the deck estimator's forecast at t + kDeckForecastHorizons_s[i], asked right after
  /// this tick's step (meaningful when step.deck_active; DeckForecast::valid otherwise false).
  std::array<estimation::DeckForecast, kDeckForecastHorizons_s.size()> deck_forecast{};
};

/// The replay of one dataset.
struct ReplayResult {
  std::vector<ReplayStep> steps;
  Scores scores;
};

/// Replays `d` through LandingStack(params). Throws InvalidParameter for bad params/options,
/// std::invalid_argument when TickSource::Logged is asked of a log without ticks, InputError
/// for a log the settings cannot replay (no navigation at all; estimator.model = "deck", which
/// estimates the pad relative to the UAV, without UAV navigation).
ReplayResult run_replay(const stack::StackParams& params, const Dataset& d,
                        const ReplayOptions& options = {});

/// The NEES of a fused pad estimate against the true pad position and velocity: the sum over
/// north and east of each axis' (position, velocity) error through that axis' 2 x 2 covariance,
/// 4 dof (Scores::nees_mean averages it). NaN when an axis' covariance is not positive definite.
double pad_nees(const estimation::PadEstimate& e, const Vec2& p_true_NE_m, const Vec2& v_true_NE_mps);

/// Scores of replayed steps (run_replay calls it; exposed to score hand-made steps): every
/// number of Scores from `steps` alone, plus the logged touchdown of `d`, d's name and mode, and
/// d.truth for the deck scores (the truth at t + h of a forecast).
Scores score_steps(const std::vector<ReplayStep>& steps, const Dataset& d, const ReplayOptions& options = {});

/// The control tick times replay uses for `d` under `options` [s].
std::vector<double> replay_ticks(const Dataset& d, const ReplayOptions& options);

/// One measurement update seen by a source filter.
struct NisSample {
  double t_s = 0.0;    ///< Tick time of the update [s].
  double nis = 0.0;    ///< Normalised innovation squared.
  int dof = 0;         ///< Its degrees of freedom.
  bool gated = false;  ///< Rejected by the gate.
};

/// Estimator output at one tick with the truth (for tuning).
struct EstimatorTick {
  estimation::EstimatorOutput est;  ///< Fused and per-source estimates with covariances.
  bool has_truth = false;
  Vec2 p_true_NE_m = Vec2::Zero();    ///< True pad position [m].
  Vec2 v_true_NE_mps = Vec2::Zero();  ///< True pad velocity [m/s].
};

/// The estimator's side of a replay, for fitting filter noise from innovations.
struct EstimatorReplay {
  std::vector<EstimatorTick> ticks;
  std::vector<NisSample> gps_nis;     ///< Every GPS update, in time order.
  std::vector<NisSample> camera_nis;  ///< Every camera update, in time order.
  NisScore gps, camera;               ///< Their statistics (as in Scores).
  Vec2 vel_rmse_NE_mps = Vec2::Constant(std::nan(""));  ///< Fused velocity RMSE vs truth [m/s].
  double nees_mean = std::nan("");   ///< Fused 4-dof NEES mean vs truth.
};

/// Replays `d` with the estimator settings `estimator` substituted into `params` and returns
/// the estimator's outputs. It runs the whole LandingStack (the camera fixes of the pad come
/// from the stack's own frame processing, so they are exactly those of the online run); the
/// commands are discarded. Cost: ~ one stack step per tick.
EstimatorReplay run_estimator_only(const stack::StackParams& params,
                                   const estimation::EstimatorParams& estimator, const Dataset& d,
                                   const ReplayOptions& options = {});

/// Two-sided chi-square band [lo, hi] holding `probability` of the mass for `dof` degrees of
/// freedom (dof = 1..8 exact to 1e-6 by bisection on the regularised gamma function).
std::array<double, 2> chi_square_band(int dof, double probability);

}  // namespace ffibvs::replay
