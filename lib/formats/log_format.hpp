#pragma once
/// \file log_format.hpp
/// The dataset directory format, recorded and synthetic alike (docs/log-format.md explains every
/// file and column). This header is the one home of the file names and column lists; writers and
/// readers both use it.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace ffibvs::io::logfmt {

inline constexpr int kFormatVersion = 1;

/// Times: `t_s` is the time of validity of a measurement (exposure, GNSS epoch); `t_rx_s` the time
/// it reached the landing stack (after latency and link). Replay feeds each row at its `t_rx_s`.
inline constexpr std::string_view kShipNavFile = "ship_nav.csv";
/// The deck INS/MRU's roll_rad, pitch_rad (D in W, ZYX) come last, after `source`, so the first
/// kShipNavRequiredColumns keep the positions files written before them have; a file may lack
/// both (its samples then have no attitude, NaN), never only one.
inline constexpr std::array<std::string_view, 12> kShipNavColumns{
    "t_s", "t_rx_s", "n_m", "e_m", "d_m", "vn_mps", "ve_mps", "vd_mps", "heading_rad", "source",
    "roll_rad", "pitch_rad"};
/// The columns every ship_nav.csv header has (the leading ones of kShipNavColumns).
inline constexpr std::size_t kShipNavRequiredColumns = 10;

inline constexpr std::string_view kUavNavFile = "uav_nav.csv";
inline constexpr std::array<std::string_view, 11> kUavNavColumns{
    "t_s", "t_rx_s", "n_m", "e_m", "d_m", "vn_mps", "ve_mps", "vd_mps", "roll_rad", "pitch_rad",
    "yaw_rad"};

/// One row per detected tag; a frame with no detection has one row with tag_id = -1 and empty
/// corners, so "no tag seen" and "no frame" differ.
inline constexpr std::string_view kDetectionsFile = "detections.csv";
inline constexpr std::array<std::string_view, 11> kDetectionsColumns{
    "t_s", "t_rx_s", "tag_id", "u0_px", "v0_px", "u1_px", "v1_px", "u2_px", "v2_px", "u3_px",
    "v3_px"};

/// The stack's output at every control tick.
inline constexpr std::string_view kCommandsFile = "commands.csv";
inline constexpr std::array<std::string_view, 24> kCommandsColumns{
    "t_s", "state", "velocity_source", "ibvs_level", "cmd_vn_mps", "cmd_ve_mps", "cmd_vd_mps",
    "cmd_yaw_rate_radps", "est_n_m", "est_e_m", "est_vn_mps", "est_ve_mps", "est_var_vn_m2s2",
    "est_var_ve_m2s2", "gps_live", "cam_live", "nis_gps", "nis_cam", "vis1", "vis2", "vis3",
    "side_err_px", "ibvs_cond", "ibvs_ad_z"};

/// State-machine transitions.
inline constexpr std::string_view kEventsFile = "events.csv";
inline constexpr std::array<std::string_view, 3> kEventsColumns{"t_s", "state", "reason"};

/// Ground truth (synthetic datasets; optional in recorded ones).
inline constexpr std::string_view kTruthFile = "truth.csv";
inline constexpr std::array<std::string_view, 25> kTruthColumns{
    "t_s",         "pad_n_m",      "pad_e_m",     "pad_d_m",       "pad_vn_mps",
    "pad_ve_mps",  "pad_vd_mps",   "deck_roll_rad", "deck_pitch_rad", "deck_yaw_rad",
    "uav_n_m",     "uav_e_m",      "uav_d_m",     "uav_vn_mps",    "uav_ve_mps",
    "uav_vd_mps",  "uav_roll_rad", "uav_pitch_rad", "uav_yaw_rad", "ship_n_m",
    "ship_e_m",    "ship_d_m",     "ship_roll_rad", "ship_pitch_rad", "ship_yaw_rad"};

/// A ship track: the motion centre's trajectory, model C's input (synthetic datasets write it).
inline constexpr std::string_view kShipTrackFile = "ship_track.csv";
inline constexpr std::array<std::string_view, 10> kShipTrackColumns{
    "t_s", "n_m", "e_m", "d_m", "vn_mps", "ve_mps", "vd_mps", "roll_rad", "pitch_rad", "yaw_rad"};

inline constexpr std::string_view kTouchdownFile = "touchdown.json";
inline constexpr std::string_view kMetaFile = "meta.json";

/// Replay output (ffibvs replay, docs/replay.md): one row per replayed control tick. Empty cell:
/// not available (no estimate, no update, level not visible, IBVS inactive, no truth, no log).
/// est_*: fused; gps_* / cam_*: per source; var_*: covariance diagonal; true_*: truth.csv;
/// log_cmd_*: the logged command at this tick (commands.csv).
inline constexpr std::string_view kReplayFile = "replay.csv";
inline constexpr std::array<std::string_view, 51> kReplayColumns{
    "t_s", "state", "velocity_source", "ibvs_level", "cmd_vn_mps", "cmd_ve_mps", "cmd_vd_mps",
    "cmd_yaw_rate_radps", "est_valid", "est_n_m", "est_e_m", "est_vn_mps", "est_ve_mps",
    "est_var_n_m2", "est_var_e_m2", "est_var_vn_m2s2", "est_var_ve_m2s2", "gps_live",
    "gps_n_m", "gps_e_m", "gps_vn_mps", "gps_ve_mps", "gps_var_n_m2", "gps_var_vn_m2s2",
    "nis_gps", "nis_gps_dof", "cam_live", "cam_n_m", "cam_e_m", "cam_vn_mps", "cam_ve_mps",
    "cam_var_n_m2", "cam_var_vn_m2s2", "nis_cam", "nis_cam_dof", "vis1", "vis2", "vis3",
    "side_err_px", "ibvs_active", "ibvs_err_rms_px", "ibvs_cond", "ibvs_ad_z", "true_n_m",
    "true_e_m", "true_vn_mps", "true_ve_mps", "log_cmd_vn_mps", "log_cmd_ve_mps",
    "log_cmd_vd_mps", "log_cmd_yaw_rate_radps"};

/// Replay scores (per log; with several logs an array) and the batch table (one row per log).
inline constexpr std::string_view kScoresFile = "scores.json";
inline constexpr std::string_view kBatchFile = "batch.csv";

/// The header line of a CSV file of these columns, the one spelling every writer uses: the names
/// joined by ',' and a newline.
template <std::size_t N>
std::string csv_header(const std::array<std::string_view, N>& cols) {
  std::string h;
  for (std::size_t i = 0; i < N; ++i) {
    if (i) h += ',';
    h += cols[i];
  }
  return h + '\n';
}

}  // namespace ffibvs::io::logfmt
