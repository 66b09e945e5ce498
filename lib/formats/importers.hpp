#pragma once
/// \file importers.hpp
/// Importers from real flight logs to the dataset format (docs/import.md):
///  - PX4 logs converted by pyulog's `ulog2csv` (one CSV per topic) for the UAV and for a
///    Pixhawk used as the ship's GPS/INS;
///  - NMEA 0183 from a ship GNSS receiver (GGA, RMC, VTG, HDT);
///  - the mission computer's detections CSV.
/// Geodetic positions go to W, a local NED tangent plane at a documented origin (WGS-84, exact
/// ECEF rotation, no flat-earth approximation: core/geodesy.hpp).

#include <filesystem>
#include <istream>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "core/geodesy.hpp"
#include "formats/dataset_reader.hpp"

namespace ffibvs::io {

/// At most this many bad lines are listed by an import (ImportStats::bad_lines); the rest are
/// only counted.
inline constexpr std::size_t kMaxBadLines = 5;

/// What the import of one stream did.
struct ImportStats {
  long lines = 0;          ///< Lines (or rows) read.
  long used = 0;           ///< Samples written.
  long sentences = 0;      ///< NMEA: lines that pass the framing and checksum check (any type).
  long bad_checksum = 0;   ///< NMEA: checksum mismatch.
  long partial = 0;        ///< NMEA: no '$', no '*hh', or truncated sentence.
  long malformed = 0;      ///< NMEA: a field that does not parse (sentence skipped).
  long unsupported = 0;    ///< NMEA: sentence types other than GGA, RMC, VTG, HDT, THS, HDG (ignored).
  long no_fix = 0;         ///< Epochs without a valid fix or without velocity (skipped).
  long unjoined = 0;       ///< NMEA: untimed sentences with no epoch to join (file start or end).
  long no_heading = 0;     ///< NMEA: samples without a heading (empty heading_rad cell).
  long empty_heading = 0;  ///< NMEA: heading sentences with an empty or invalid heading field.
  long heading_from_course = 0;  ///< NMEA: samples whose heading is the course (explicit fallback).
  long no_altitude = 0;    ///< NMEA: samples without altitude (RMC only: empty d_m cell).
  long invalid_rows = 0;   ///< PX4: rows flagged invalid by the topic (e.g. xy_valid = 0).
  /// The first kMaxBadLines bad lines, each "<file>:<line>: <why>" (as CsvError names them).
  std::vector<std::string> bad_lines;
  /// Summary lines the import states (inferred sentence order, warnings, clock-link spread).
  std::vector<std::string> notes;
};

/// The time and space references an import uses; stored as import.json in the dataset so that
/// later imports into the same directory agree. Each value records which import set it ("px4",
/// "nmea", "detections"), so that `import K --force` recomputes exactly what import K set.
struct ImportFrame {
  std::optional<Geodetic> origin;   ///< W origin (nullopt: the first fix of this import).
  std::optional<long long> t0_us;   ///< Dataset t = 0 on the UAV flight controller clock [us].
  /// UTC minus the UAV clock [us] (median over the UAV's GPS time_utc_usec rows), to place
  /// UTC-stamped streams (NMEA) on the dataset clock.
  std::optional<long long> utc_minus_clock_us;
  std::string origin_from, t0_from, utc_from;  ///< The import that set each value ("" unknown).
};

/// Forgets the values of `frame` that import `kind` set (origin, t0, clock link), so that a
/// `--force` rerun of that import recomputes them; values other imports set are kept.
void forget_import(ImportFrame& frame, const std::string& kind);

/// Time span [s] on the dataset clock of the streams already in a dataset directory.
struct TimeSpan {
  double first_s = 0.0, last_s = 0.0;
  std::string files;  ///< The stream files it comes from, comma-separated.
};

/// The time span of the dataset streams (ship_nav.csv, uav_nav.csv, detections.csv: column t_s)
/// in `dir`, except the files in `skip` (those the running import replaces); nullopt when there
/// are none. Throws CsvError for a stream it cannot read.
std::optional<TimeSpan> dataset_time_span(const std::filesystem::path& dir, const std::vector<std::string>& skip);

/// Where a new stream must lie to join a dataset (docs/import.md, "Mismatched logs").
struct StreamFit {
  /// Refuse a stream none of whose positions is within this horizontal distance of the origin
  /// [km] (> 0).
  double max_distance_km = 50.0;
  /// Refuse a stream whose time span is further than this from the dataset's existing span [s]
  /// (> 0).
  double max_gap_s = 600.0;
  std::optional<TimeSpan> existing;  ///< The dataset's streams (dataset_time_span); nullopt: none.
};

/// Reads DIR/import.json (an absent file gives an empty frame). Throws InputError when invalid.
ImportFrame read_import_frame(const std::filesystem::path& dir);
/// import.json text of a frame.
std::string import_frame_json(const ImportFrame& f);

// ---------------------------------------------------------------------------------------------
// NMEA 0183

/// One checked NMEA sentence: the talker-less type ("GGA") and the comma-separated fields
/// after it (checksum removed).
struct NmeaSentence {
  std::string type;
  std::vector<std::string> fields;
};

/// Why a line was not a usable sentence.
enum class NmeaCheck { Ok, Partial, BadChecksum };

/// Checks framing ("$" or "!", a 5-character address, "*hh" checksum = XOR of the characters
/// between '$' and '*') and splits. Trailing CR/LF is ignored.
NmeaCheck check_nmea(std::string_view line, NmeaSentence& out);

/// Which epoch the untimed sentences (VTG, HDT, THS, HDG) that lie between two epochs join.
enum class UntimedJoin {
  Auto,      ///< inferred from the file (VTG speed and course against each neighbour's RMC)
  Previous,  ///< the epoch before them (receivers printing GGA, RMC, VTG, HDT)
  Next,      ///< the epoch after them (receivers printing VTG, HDT, GGA, RMC)
};

/// Inference of UntimedJoin::Auto: a VTG between two epochs with RMC velocity votes for the
/// neighbour whose RMC velocity it matches better, when the two mismatches differ by more than
/// this [m/s] (the same solution printed twice agrees to its rounding, ~0.01 m/s).
inline constexpr double kJoinVoteMargin_mps = 0.05;
/// ... and the order is inferred when at least kJoinMinVotes votes were cast and at least
/// kJoinMinShare of them agree; else the importer uses Previous and says so.
inline constexpr long kJoinMinVotes = 3;
inline constexpr double kJoinMinShare = 0.8;

/// The heading/course check: "under way" is a speed over ground of at least this [m/s]...
inline constexpr double kUnderWay_mps = 1.0;
/// ... and the import warns when, over at least kHeadingCheckMinEpochs epochs under way with a
/// measured heading, the median |heading - course| exceeds this [deg] (a ship crabs by less;
/// more suggests a heading offset, a magnetic heading or a wrong sensor).
inline constexpr double kHeadingCourseWarn_deg = 30.0;
inline constexpr long kHeadingCheckMinEpochs = 10;

/// Options of the NMEA import.
struct NmeaOptions {
  NmeaOptions() = default;
  /// The defaults with a reception latency [s] (the options' first field, as before they grew).
  explicit NmeaOptions(double rx_latency) : rx_latency_s(rx_latency) {}
  /// Added to each epoch's time to give its reception time t_rx_s [s] (the receiver-to-stack
  /// delay; NMEA carries none).
  double rx_latency_s = 0.0;
  UntimedJoin untimed_joins = UntimedJoin::Auto;  ///< Epoch assembly (see UntimedJoin).
  /// Heading of an epoch without a measured heading: false = not available (empty cell);
  /// true = the course over ground (only under way, >= kUnderWay_mps; counted).
  bool heading_from_course = false;
  /// Added to every measured heading (antenna mounting: ship heading = measured + this) [deg];
  /// the sum is wrapped to (-180, 180]. Not applied to the course fallback.
  double heading_offset_deg = 0.0;
  std::string source = "nmea";  ///< The file name diagnostics use ("<source>:<line>: why").
  StreamFit fit;                ///< Where the stream must lie to join the dataset.
};

/// Ship GPS/INS samples from an NMEA stream (docs/import.md, "NMEA 0183", states every rule).
/// An epoch is a run of timed sentences (GGA, RMC) with one UTC time; untimed sentences (VTG,
/// HDT, THS, HDG) inside the run join it, those between two epochs join the one
/// options.untimed_joins says (Auto: inferred, stated in stats.notes). Position from GGA (fix
/// quality > 0; MSL altitude) or RMC (status A; no altitude: d_m NaN); velocity from VTG (true
/// course, km/h) or RMC (knots), vertical 0; heading from HDT or THS (true), else HDG (magnetic
/// + deviation + variation), plus options.heading_offset_deg; no heading: NaN (or the course,
/// when options.heading_from_course). Times: UTC seconds of day (+ RMC date when present, else a
/// wrap past midnight is assumed when the time falls back by more than 12 h); on the dataset
/// clock through frame.utc_minus_clock_us and t0_us when known, else relative to the first
/// epoch. Corrupt or partial sentences are skipped and counted (stats; the first ones listed in
/// stats.bad_lines), never repaired. Sets frame.origin to the first fix with altitude when
/// unset. Throws InputError: no NMEA sentence at all; no usable epoch; a stream far from the
/// origin or apart in time from options.fit.existing; a UTC link without RMC dates; no
/// altitude to set the origin.
std::vector<stack::Received<stack::ShipNavSample>> import_nmea(std::istream& in, ImportFrame& frame,
                                                               const NmeaOptions& options,
                                                               ImportStats& stats);

// ---------------------------------------------------------------------------------------------
// PX4 (pyulog ulog2csv)

/// Options of the PX4 import. A topic file is `<prefix>_<topic>_<instance>.csv`.
struct Px4Options {
  std::string uav_prefix;                 ///< UAV log prefix (required), e.g. "logs/log_12", or a .ulg
  std::optional<std::string> ship_prefix; ///< Ship Pixhawk log prefix or .ulg (optional).
  int instance = 0;                       ///< Topic instance (multi-id) to read.
  /// Ship clock minus UAV clock [s]; nullopt: from both logs' GPS time_utc_usec.
  std::optional<double> ship_clock_offset_s;
  double link_latency_s = 0.0;            ///< Ship sample -> UAV reception delay [s].
  StreamFit fit;  ///< Where the ship stream must lie (its distance to the origin; time gap).
};

/// A clock link fitted over a GPS topic's rows: offsets d_i = time_utc_usec - timestamp.
struct ClockLink {
  long long median_us = 0;      ///< median of d_i: the link used [us]
  long long p5_us = 0, p95_us = 0;  ///< 5th and 95th percentiles of d_i [us]
  long long mad_us = 0;         ///< median |d_i - median| [us]
  double drift_ppm = 0.0;       ///< robust slope of d_i over timestamp (median of paired slopes) [ppm]
  long rows = 0;                ///< rows with time_utc_usec > 0
};

/// The clock link of rows (t_us, utc_us), utc_us <= 0 ignored; nullopt without any.
std::optional<ClockLink> fit_clock_link(const std::vector<std::pair<long long, long long>>& t_utc_us);

/// "UTC - clock: median ... s, p5-p95 ... ms, MAD ... ms, drift ... ppm over N rows".
std::string describe(const ClockLink& c);

/// What the PX4 import produced.
struct Px4Import {
  std::vector<stack::Received<stack::UavNavSample>> uav_nav;
  std::vector<stack::Received<stack::ShipNavSample>> ship_nav;  ///< Empty without a ship log.
  std::optional<TouchdownLog> touchdown;  ///< From landing_target_pose at the first landing.
  ImportStats uav_stats, ship_stats;
  std::optional<ClockLink> uav_clock, ship_clock;  ///< The UTC links fitted (none: no time_utc_usec).
};

/// Reads the topics (docs/import.md lists every field used):
///  UAV: vehicle_local_position (timestamp[, timestamp_sample], x, y, z, vx, vy, vz, xy_valid,
///       v_xy_valid, ref_lat, ref_lon, ref_alt), vehicle_attitude (timestamp, q[0..3]);
///       optional vehicle_gps_position or sensor_gps (time_utc_usec: UTC link),
///       landing_target_pose (x_rel, y_rel, rel_pos_valid) and vehicle_land_detected (landed).
///  Ship: vehicle_gps_position or sensor_gps (lat/lon/alt in 1e-7 deg and mm, or latitude_deg /
///       longitude_deg / altitude_msl_m; vel_n_m_s, vel_e_m_s, vel_d_m_s, fix_type >= 3),
///       vehicle_attitude (heading = yaw of q).
/// W is the UAV's local frame: origin = its (ref_lat, ref_lon, ref_alt). Times in us since boot;
/// t = 0 at the first UAV local-position row. Clock links: the median of time_utc_usec -
/// timestamp over all rows (fit_clock_link; the spread goes to the stats' notes). Updates
/// `frame`. Throws CsvError/InputError, also when the dataset's origin (set by another import)
/// is not the UAV's local-position reference (the positions would mix frames) and when the
/// ship stream does not fit options.fit.
///
/// Native ULog: a uav_prefix or ship_prefix that names a `.ulg` file (is_ulog_file) is read with
/// io::ulog (docs/ulog.md) into the files `ulog2csv` writes for these topics, in a temporary
/// directory removed afterwards, and imported from them: the same dataset, byte for byte, as
/// `ulog2csv` + the prefix. Messages then name "<file.ulg>: table <topic>_<instance>.csv:<line>";
/// the stats' notes add what the ULog reader read past, a truncation and the logging dropouts.
Px4Import import_px4(const Px4Options& options, ImportFrame& frame);

/// `path` ends in ".ulg" and is a regular file (a ULog, not a ulog2csv prefix).
bool is_ulog_file(const std::string& path);

// ---------------------------------------------------------------------------------------------
// Detections CSV (mission computer)

/// Column names of the detections CSV (docs/import.md): time_us (exposure, UAV clock),
/// optional rx_time_us, tag_id, u0_px, v0_px ... u3_px, v3_px (corners TL, TR, BR, BL).
inline constexpr std::array<std::string_view, 11> kMissionDetectionsColumns{
    "time_us", "tag_id", "u0_px", "v0_px", "u1_px", "v1_px", "u2_px", "v2_px", "u3_px", "v3_px",
    "rx_time_us"};

/// Camera frames from a detections CSV: rows of one frame are consecutive with the same time;
/// tag_id -1 with empty corners = a frame without detections. Time on the dataset clock through
/// frame.t0_us (set to the first row's time when unset). t_rx = rx_time_us when the column
/// exists, else t + rx_latency_s. Throws CsvError.
std::vector<stack::Received<stack::CameraFrame>> import_detections(const std::filesystem::path& file,
                                                                   ImportFrame& frame,
                                                                   double rx_latency_s, ImportStats& stats);

// ---------------------------------------------------------------------------------------------
// Dataset files

/// ship_nav.csv / uav_nav.csv / detections.csv text (columns of io/log_format.hpp, 17 digits;
/// a NaN value, "not available", is an empty cell). ship_nav_csv is the one writer of ship_nav.csv
/// (the simulator's and synth's datasets, write_world_dataset / write_synth_dataset, use it too);
/// `source` is its source cell ("sim", "nmea", "px4"); a sample's roll_rad / pitch_rad (NaN when the
/// source has no INS attitude, as the importers') go to the last two columns.
std::string ship_nav_csv(const std::vector<stack::Received<stack::ShipNavSample>>& v,
                         std::string_view source);
std::string uav_nav_csv(const std::vector<stack::Received<stack::UavNavSample>>& v);
std::string detections_csv(const std::vector<stack::Received<stack::CameraFrame>>& v);

}  // namespace ffibvs::io
