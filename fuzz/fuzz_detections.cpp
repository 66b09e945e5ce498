// Fuzz harness: the mission computer's detections CSV import (io::import_detections,
// lib/io/importers.hpp).
//
// Input: byte 0 selects the import frame and latency, the rest is the CSV file.
//   bit 0: frame.t0_us preset (995000 us, as after a PX4 import); else the first row sets it
//   bit 1: rx latency 0.04 s (used when the file has no rx_time_us column); else 0
// Contract: returns or throws CsvError; returned frames have finite, strictly increasing t_s,
// non-decreasing t_rx_s >= t_s, at most pad::kMaxTags tags with ids in [0, 1000), no id twice.
#include <cmath>

#include "formats/importers.hpp"
#include "fuzz_common.hpp"

namespace ffibvs::fuzz::h_detections {
constexpr const char* kName = "detections";

FFIBVS_FUZZ_TARGET(detections) {
  static const fuzz::ScratchDir dir(kName);
  if (size == 0) return 0;
  const unsigned sel = fuzz::selector(data[0], 4);
  const std::filesystem::path file = dir / "detections.csv";
  fuzz::write_file(file, data + 1, size - 1);
  io::ImportFrame frame;
  if (sel & 1) frame.t0_us = 995000;
  const double latency = (sel & 2) ? 0.04 : 0.0;
  io::ImportStats st;
  fuzz::expect_loads_or_input_error(kName, [&] {
    const auto v = io::import_detections(file, frame, latency, st);
    fuzz::require(st.used == static_cast<long>(v.size()), kName, "stats.used != frames");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto& f = v[i];
      fuzz::require(std::isfinite(f.m.t_s) && std::isfinite(f.t_rx_s), kName, "non-finite time");
      fuzz::require(f.t_rx_s >= f.m.t_s, kName, "reception before exposure");
      if (i) {
        fuzz::require(f.m.t_s > v[i - 1].m.t_s, kName, "frame times not increasing");
        fuzz::require(f.t_rx_s >= v[i - 1].t_rx_s, kName, "reception times going backwards");
      }
      fuzz::require(f.m.count >= 0 && f.m.count <= pad::kMaxTags, kName, "tag count");
      for (int k = 0; k < f.m.count; ++k) {
        const auto& d = f.m.detections[static_cast<std::size_t>(k)];
        fuzz::require(d.id >= 0 && d.id < 1000, kName, "tag id range");
        for (int j = 0; j < k; ++j) fuzz::require(f.m.detections[static_cast<std::size_t>(j)].id != d.id, kName, "tag id twice");
        for (const auto& c : d.corners_px) fuzz::require(c.allFinite(), kName, "non-finite corner");
      }
    }
  });
  return 0;
}

}  // namespace ffibvs::fuzz::h_detections
