#pragma once
/// \file dataset_reader.hpp
/// A dataset directory (docs/log-format.md) read into memory: the measurements exactly as they
/// were delivered to the landing stack (each with its reception time t_rx_s), and, when present,
/// the logged commands, events, ground truth and touchdown outcome. Used by replay
/// (replay/replay.hpp) and tuning. An in-memory simulated run (sim::WorldRecord) becomes the same
/// type through io::dataset_from_world (io/dataset_from_world.hpp, which needs the simulator).

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mission/landing_state_machine.hpp"
#include "stack/feed.hpp"

namespace ffibvs::io {

/// Ground truth at one instant (truth.csv; synthetic datasets only, usually).
struct TruthRow {
  double t_s = 0.0;                  ///< Time [s].
  Vec3 p_W_pad_m = Vec3::Zero();     ///< Pad centre in W (NED) [m].
  Vec3 v_W_pad_mps = Vec3::Zero();   ///< Pad centre velocity in W [m/s].
  Euler deck_attitude_rad;           ///< Deck roll, pitch, yaw [rad].
  Vec3 p_W_uav_m = Vec3::Zero();     ///< UAV centre of mass in W [m].
  Vec3 v_W_uav_mps = Vec3::Zero();   ///< UAV velocity in W [m/s].
  Euler uav_attitude_rad;            ///< UAV roll, pitch, yaw [rad].
};

/// One logged control tick (commands.csv): what the stack decided when the log was made.
struct LoggedCommand {
  double t_s = 0.0;                                     ///< Tick time [s].
  mission::State state = mission::State::Rendezvous;   ///< State after the tick.
  int ibvs_level = 0;                                   ///< Active IBVS level (0: none).
  Vec4 command_W = Vec4::Zero();  ///< (v_north, v_east, v_down) [m/s], yaw rate [rad/s].
  Vec2 est_p_NE_m = Vec2::Constant(std::nan(""));      ///< Fused pad position (NaN: invalid) [m].
  Vec2 est_v_NE_mps = Vec2::Constant(std::nan(""));    ///< Fused pad velocity [m/s].
};

/// The touchdown outcome (touchdown.json), when the log has one.
struct TouchdownLog {
  bool touchdown = false;            ///< A touchdown on the deck happened.
  double t_s = std::nan("");         ///< Contact time [s] (NaN: unknown).
  Vec2 p_D_m = Vec2::Constant(std::nan(""));  ///< UAV centre relative to the pad in the deck plane [m].
  double error_m = std::nan("");     ///< |p_D_m| [m].
  double vz_rel_mps = std::nan("");  ///< Vertical speed relative to the deck, down + [m/s].
};

/// Everything replay needs of one log. Measurement vectors are in reception order (t_rx_s
/// non-decreasing); `truth` and `commands` in time order.
struct Dataset {
  std::string name;                                            ///< Directory name (or "sim").
  bool has_ship_nav = false;  ///< ship_nav.csv present (false: camera-only replay).
  bool has_uav_nav = false;   ///< uav_nav.csv present (false: the estimator alone on ship_nav).
  bool has_detections = false;  ///< detections.csv present (false: no camera, unless filled from images).
  std::vector<stack::Received<stack::ShipNavSample>> ship_nav;
  std::vector<stack::Received<stack::UavNavSample>> uav_nav;
  std::vector<stack::Received<stack::CameraFrame>> camera;
  std::vector<TruthRow> truth;                  ///< Empty when the log has no truth.
  std::vector<LoggedCommand> commands;          ///< Empty when the log has no commands.
  std::vector<mission::TransitionRecord> events;  ///< Logged transitions (first: the start).
  std::optional<mission::State> start_state;    ///< From the events' Start row, if any.
  std::optional<TouchdownLog> touchdown;        ///< touchdown.json, if present.

  /// Last reception time of any measurement [s] (0 when there is none).
  double last_rx_s() const;
};

/// Reads a dataset directory. uav_nav.csv and detections.csv are required; ship_nav.csv,
/// commands.csv, events.csv, truth.csv and touchdown.json are optional. Every row is checked:
/// no empty numeric cell (except where the format allows one), no NaN/Inf, times finite,
/// t_s strictly increasing per stream (per frame for detections: a frame's rows are consecutive
/// and share t_s and t_rx_s), t_rx_s non-decreasing and >= t_s, tag ids within [0, 1000) or -1
/// for a frame without tags, at most pad::kMaxTags tags per frame; ship_nav.csv with or without
/// its trailing roll_rad, pitch_rad columns (both or neither; empty cell or no column: NaN, no
/// INS attitude; a value within |angle| <= pi/2, plausible::kTilt_rad). Throws CsvError (file, line,
/// column) or InputError. With require_detections = false a missing detections.csv gives no
/// camera frames (the caller fills them, e.g. from images: vision::detect_images).
Dataset read_dataset(const std::filesystem::path& dir, bool require_detections = true);

/// Reads one detections.csv (docs/log-format.md) by the rules read_dataset applies to it: the one
/// parser of the file (`ffibvs detect` writes it with io::detections_csv). Throws CsvError (file,
/// line, column) or InputError.
std::vector<stack::Received<stack::CameraFrame>> read_detections_csv(const std::filesystem::path& file);

/// Which streams read_dataset requires; the others are read when present.
struct DatasetNeeds {
  bool uav_nav = true;     ///< uav_nav.csv (`ffibvs import px4 --uav`)
  bool detections = true;  ///< detections.csv (`ffibvs import detections`, `ffibvs detect`)
};
/// read_dataset with the required streams of `needs`. Whatever is required, a dataset needs
/// ship_nav.csv or uav_nav.csv (InputError naming the imports that write them). A missing
/// required stream is a CsvError naming the file and the command that writes it.
Dataset read_dataset(const std::filesystem::path& dir, const DatasetNeeds& needs);

/// The command that writes a dataset stream (file name as in log_format.hpp), for messages:
/// e.g. "ffibvs import px4 --uav LOG.ulg --out DIR"; "" for a file no import writes.
std::string stream_producer(std::string_view file);

}  // namespace ffibvs::io
