// Fuzz harness: NMEA 0183 import (io::import_nmea, io::check_nmea; lib/io/importers.hpp).
// In memory: import_nmea reads a std::istream.
//
// Input: byte 0 selects the import frame, the rest is the NMEA stream.
//   0 empty frame (origin = first fix, t = 0 at the first epoch)
//   1 origin given
//   2 origin and clock link given (dated epochs placed on the UAV clock)
//   3 clock link without origin
// Contract: import_nmea throws nothing but InputError on any stream (bad sentences are counted and
// skipped; no sentence / no usable epoch / a stream that does not fit is an InputError); it
// returns samples with finite, strictly increasing times, t_rx_s = t_s + latency, finite north,
// east and velocities (down and heading may be NaN: not available, docs/import.md), and sets the
// frame's origin when it returns a sample.
#include <cmath>
#include <sstream>
#include <string>

#include "formats/importers.hpp"
#include "fuzz_common.hpp"

namespace ffibvs::fuzz::h_nmea {
constexpr const char* kName = "nmea";

FFIBVS_FUZZ_TARGET(nmea) {
  if (size == 0) return 0;
  const unsigned sel = fuzz::selector(data[0], 4);
  io::ImportFrame frame;
  if (sel == 1 || sel == 2) frame.origin = Geodetic{48.1173, 11.5166667, 545.4};
  if (sel >= 2) {
    frame.t0_us = 995000;
    frame.utc_minus_clock_us = 764426118000000;  // 1994-03-23 12:35:18 UTC at clock 0
  }
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::istringstream in(text);
  io::ImportStats st;
  const double latency = 0.05;
  fuzz::expect_loads_or_input_error(kName, [&] {
    const auto v = io::import_nmea(in, frame, io::NmeaOptions{latency}, st);
    fuzz::require(v.empty() || frame.origin.has_value(), kName, "samples without an origin");
    fuzz::require(st.used == static_cast<long>(v.size()), kName, "stats.used != samples");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto& x = v[i];
      fuzz::require(std::isfinite(x.m.t_s), kName, "non-finite time");
      fuzz::require(i == 0 || x.m.t_s > v[i - 1].m.t_s, kName, "times not increasing");
      fuzz::require(x.t_rx_s == x.m.t_s + latency, kName, "t_rx_s != t_s + latency");
      fuzz::require(x.m.p_W_m.head<2>().allFinite() && x.m.v_W_mps.allFinite(), kName,
                    "non-finite north/east position or velocity");
    }
  });
  // The framing check on its own, line by line.
  std::size_t b = 0;
  while (b < text.size()) {
    std::size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    io::NmeaSentence s;
    const io::NmeaCheck c = io::check_nmea(std::string_view(text).substr(b, e - b), s);
    fuzz::require(c != io::NmeaCheck::Ok || !s.type.empty(), kName, "an Ok sentence without a type");
    b = e + 1;
  }
  return 0;
}

}  // namespace ffibvs::fuzz::h_nmea
