// Fuzz harness: PX4 ulog2csv import (io::import_px4) and the import frame file
// (io::read_import_frame, DIR/import.json); lib/io/importers.hpp.
//
// The scratch directory holds a valid UAV + ship log (tests/data/import/px4_*). Input: byte 0
// selects the fuzzed file (low 3 bits) and the clock alignment (bit 3); the rest is the file.
//   0 uav vehicle_attitude   1 uav vehicle_local_position   2 uav vehicle_gps_position
//   3 uav landing_target_pose   4 uav vehicle_land_detected   5 ship sensor_gps
//   6 ship vehicle_attitude   7 import.json (read_import_frame, then the frame is used by the
//     PX4, detections and NMEA imports of the valid files)
//   +8: ship clock offset given (--ship-clock-offset-s 7) instead of the UTC alignment
// Contract: every loader returns or throws InputError (CsvError); a PX4 import returns UAV samples
// with finite times, t_s strictly increasing and t_rx_s non-decreasing and >= t_s.
#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include "formats/importers.hpp"
#include "fuzz_common.hpp"

#ifndef FFIBVS_SOURCE_DIR
#error "FFIBVS_SOURCE_DIR must name the source tree (base files in tests/data/import)"
#endif

namespace ffibvs::fuzz::h_px4 {

constexpr const char* kName = "px4";

struct Topic {
  const char* prefix;  // "uav" or "ship"
  const char* topic;
};
constexpr std::array<Topic, 7> kTopics{{{"uav", "vehicle_attitude"},
                                        {"uav", "vehicle_local_position"},
                                        {"uav", "vehicle_gps_position"},
                                        {"uav", "landing_target_pose"},
                                        {"uav", "vehicle_land_detected"},
                                        {"ship", "sensor_gps"},
                                        {"ship", "vehicle_attitude"}}};

std::string file_name(const Topic& t) { return std::string(t.prefix) + "_" + t.topic + "_0.csv"; }

struct Base {
  std::array<std::string, 7> text;
  std::string detections, nmea;
};

void check_px4(const io::Px4Import& r) {
  const auto& v = r.uav_nav;
  fuzz::require(!v.empty(), kName, "an import without UAV samples");
  for (std::size_t i = 0; i < v.size(); ++i) {
    fuzz::require(std::isfinite(v[i].m.t_s) && std::isfinite(v[i].t_rx_s), kName, "non-finite UAV time");
    fuzz::require(v[i].t_rx_s >= v[i].m.t_s, kName, "UAV t_rx_s before t_s");
    if (i) {
      fuzz::require(v[i].m.t_s > v[i - 1].m.t_s, kName, "UAV t_s not increasing");
      fuzz::require(v[i].t_rx_s >= v[i - 1].t_rx_s, kName, "UAV t_rx_s going backwards");
    }
  }
}

FFIBVS_FUZZ_TARGET(px4) {
  static const fuzz::ScratchDir dir(kName);
  static const Base base = [] {
    const std::filesystem::path src = std::filesystem::path(FFIBVS_SOURCE_DIR) / "tests/data/import";
    Base b;
    for (std::size_t i = 0; i < kTopics.size(); ++i) {
      b.text[i] = fuzz::read_file(src / ("px4_" + file_name(kTopics[i])));
      fuzz::write_file(dir / file_name(kTopics[i]), b.text[i]);
    }
    b.detections = fuzz::read_file(src / "detections_mc.csv");
    fuzz::write_file(dir / "detections.csv", b.detections);
    b.nmea = fuzz::read_file(src / "ship.nmea");
    return b;
  }();
  if (size == 0) return 0;
  const unsigned sel = fuzz::selector(data[0], 16);
  const unsigned file = sel & 7;
  io::Px4Options o;
  o.uav_prefix = (dir / "uav").string();
  o.ship_prefix = (dir / "ship").string();
  o.link_latency_s = 0.05;
  if (sel & 8) o.ship_clock_offset_s = 7.0;

  const std::filesystem::path path = file == 7 ? dir / "import.json" : dir / file_name(kTopics[file]);
  fuzz::write_file(path, data + 1, size - 1);
  fuzz::expect_loads_or_input_error(kName, [&] {
    io::ImportFrame frame;
    if (file == 7) {
      frame = io::read_import_frame(dir.path());
      (void)io::import_frame_json(frame);
      // The frame feeds the other importers too (origin, t0, clock link).
      io::ImportFrame f2 = frame;
      io::ImportStats st;
      fuzz::expect_loads_or_input_error(kName, [&] {
        (void)io::import_detections(dir / "detections.csv", f2, 0.04, st);
      });
      f2 = frame;
      std::istringstream in(base.nmea);
      fuzz::expect_loads_or_input_error(kName, [&] { (void)io::import_nmea(in, f2, io::NmeaOptions{0.05}, st); });
    }
    check_px4(io::import_px4(o, frame));
  });
  // Restore the valid log.
  if (file == 7) std::filesystem::remove(path);
  else fuzz::write_file(path, base.text[file]);
  return 0;
}

}  // namespace ffibvs::fuzz::h_px4
