#pragma once
/// \file importers.hpp
/// Importers from real flight logs to the dataset format (docs/import.md):
///  - PX4 logs converted by pyulog's `ulog2csv` (one CSV per topic) for the UAV and for a
///    Pixhawk used as the ship's GPS/INS;
///  - NMEA 0183 from a ship GNSS receiver (GGA, RMC, VTG, HDT);
///  - the mission computer's detections CSV.
/// Geodetic positions go to W, a local NED tangent plane at a documented origin (WGS-84, exact
/// ECEF rotation, no flat-earth approximation).

#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "io/dataset_reader.hpp"

namespace ffibvs::io {

/// A WGS-84 geodetic position.
struct Geodetic {
  double lat_deg = 0.0;  ///< Latitude [deg], north positive.
  double lon_deg = 0.0;  ///< Longitude [deg], east positive.
  double alt_m = 0.0;    ///< Height [m] (ellipsoidal; see docs/import.md for MSL inputs).
};

/// Earth-centred, earth-fixed position of g [m] (WGS-84).
Vec3 ecef_from_geodetic(const Geodetic& g);

/// The local tangent plane W: NED axes at `origin`, positions by the exact ECEF difference
/// rotated into the origin's north-east-down axes.
class LocalTangentPlane {
 public:
  explicit LocalTangentPlane(const Geodetic& origin);
  /// Position of g in W [m].
  Vec3 ned_m(const Geodetic& g) const;
  const Geodetic& origin() const { return origin_; }

 private:
  Geodetic origin_;
  Vec3 ecef0_;
  Mat3 R_ned_ecef_;
};

/// What the import of one stream did.
struct ImportStats {
  long lines = 0;          ///< Lines (or rows) read.
  long used = 0;           ///< Samples written.
  long bad_checksum = 0;   ///< NMEA: checksum mismatch.
  long partial = 0;        ///< NMEA: no '$', no '*hh', or truncated sentence.
  long malformed = 0;      ///< NMEA: a field that does not parse (sentence skipped).
  long unsupported = 0;    ///< NMEA: sentence types other than GGA, RMC, VTG, HDT (ignored).
  long no_fix = 0;         ///< Epochs without a valid fix or without velocity (skipped).
  long invalid_rows = 0;   ///< PX4: rows flagged invalid by the topic (e.g. xy_valid = 0).
};

/// The time and space references an import uses; stored as import.json in the dataset so that
/// later imports into the same directory agree.
struct ImportFrame {
  std::optional<Geodetic> origin;   ///< W origin (nullopt: the first fix of this import).
  std::optional<long long> t0_us;   ///< Dataset t = 0 on the UAV flight controller clock [us].
  /// UTC minus the UAV clock [us] (from the UAV's GPS time_utc_usec), to place UTC-stamped
  /// streams (NMEA) on the dataset clock.
  std::optional<long long> utc_minus_clock_us;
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

/// Options of the NMEA import.
struct NmeaOptions {
  /// Added to each epoch's time to give its reception time t_rx_s [s] (the receiver-to-stack
  /// delay; NMEA carries none).
  double rx_latency_s = 0.0;
};

/// Ship GPS/INS samples from an NMEA stream. An epoch is the set of sentences between two
/// changes of the UTC time (GGA/RMC); VTG and HDT join the epoch in progress. Position from GGA
/// (fix quality > 0; altitude = MSL + geoid separation) or RMC (status A; altitude 0); velocity
/// from VTG (true course, km/h) or RMC (true course, knots), vertical 0; heading from HDT, else
/// the course over ground. Times: UTC seconds of day (+ RMC date when present, else a wrap past
/// midnight is assumed when the time falls back by more than 12 h); on the dataset clock through
/// frame.utc_minus_clock_us and t0_us when known, else relative to the first epoch. Corrupt or
/// partial sentences are skipped and counted (stats), never repaired. Sets frame.origin to the
/// first fix when unset.
std::vector<stack::Received<stack::ShipNavSample>> import_nmea(std::istream& in, ImportFrame& frame,
                                                               const NmeaOptions& options,
                                                               ImportStats& stats);

// ---------------------------------------------------------------------------------------------
// PX4 (pyulog ulog2csv)

/// Options of the PX4 import. A topic file is `<prefix>_<topic>_<instance>.csv`.
struct Px4Options {
  std::string uav_prefix;                 ///< UAV log prefix (required), e.g. "logs/log_12".
  std::optional<std::string> ship_prefix; ///< Ship Pixhawk log prefix (optional).
  int instance = 0;                       ///< Topic instance (multi-id) to read.
  /// Ship clock minus UAV clock [s]; nullopt: from both logs' GPS time_utc_usec.
  std::optional<double> ship_clock_offset_s;
  double link_latency_s = 0.0;            ///< Ship sample -> UAV reception delay [s].
};

/// What the PX4 import produced.
struct Px4Import {
  std::vector<stack::Received<stack::UavNavSample>> uav_nav;
  std::vector<stack::Received<stack::ShipNavSample>> ship_nav;  ///< Empty without a ship log.
  std::optional<TouchdownLog> touchdown;  ///< From landing_target_pose at the first landing.
  ImportStats uav_stats, ship_stats;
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
/// t = 0 at the first UAV local-position row. Updates `frame`. Throws CsvError/InputError.
Px4Import import_px4(const Px4Options& options, ImportFrame& frame);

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

/// ship_nav.csv / uav_nav.csv / detections.csv text (columns of io/log_format.hpp, 17 digits).
std::string ship_nav_csv(const std::vector<stack::Received<stack::ShipNavSample>>& v,
                         std::string_view source);
std::string uav_nav_csv(const std::vector<stack::Received<stack::UavNavSample>>& v);
std::string detections_csv(const std::vector<stack::Received<stack::CameraFrame>>& v);

}  // namespace ffibvs::io
