// Fuzz harness: io::CsvReader (lib/io/csv_reader.hpp) and the ship-track reader built on it
// (io::read_ship_track_csv, lib/io/world_io.hpp).
//
// Input: byte 0 selects the reader, the rest is the file.
//   0-3  CsvReader<3> {t_s, n_m, tag_id}; bit 0: allow_extra, bit 1: allow_missing
//   4-7  CsvReader<11> (the detections columns), same bits
//   8    read_ship_track_csv
// Every cell of every row is read as text, as a number under both cell rules and as an integer;
// a CsvError from one cell is expected and the harness goes on with the next cell, so later rows
// are reached. Contract: construction and next_row() return or throw CsvError; the ship-track
// reader returns >= 4 samples with strictly increasing, finite times or throws an InputError.
#include <array>
#include <cmath>
#include <string_view>

#include "formats/csv_reader.hpp"
#include "formats/log_format.hpp"
#include "fuzz_common.hpp"
#include "io/world_io.hpp"

namespace ffibvs::fuzz::h_csv_reader {

constexpr const char* kName = "csv_reader";

template <std::size_t N>
void read_all(const std::filesystem::path& file, const std::array<std::string_view, N>& cols, bool extra,
              bool missing) {
  io::CsvReader<N> r(file, cols, extra, missing);
  while (r.next_row()) {
    for (std::size_t i = 0; i < N; ++i) {
      const std::string_view t = r.text(i);
      fuzz::require(r.has_column(i) || t.empty(), kName, "an absent column has text");
      fuzz::require(r.empty(i) == t.empty(), kName, "empty() disagrees with text()");
      try {
        const double v = r.number(i);
        fuzz::require(std::isfinite(v), kName, "number() returned a non-finite value");
      } catch (const io::CsvError&) {
      }
      try {
        const double v = r.number(i, io::CellRule::FiniteOrEmpty);
        fuzz::require(std::isfinite(v) || t.empty(), kName, "FiniteOrEmpty gave NaN for a non-empty cell");
      } catch (const io::CsvError&) {
      }
      try {
        (void)r.integer(i);
      } catch (const io::CsvError&) {
      }
    }
    fuzz::require(r.line() >= 2, kName, "a data row before line 2");
  }
}

FFIBVS_FUZZ_TARGET(csv_reader) {
  static const fuzz::ScratchDir dir(kName);
  if (size == 0) return 0;
  const unsigned sel = fuzz::selector(data[0], 9);
  const std::filesystem::path file = dir / "in.csv";
  fuzz::write_file(file, data + 1, size - 1);
  fuzz::expect_loads_or_input_error(kName, [&] {
    if (sel == 8) {
      const auto track = io::read_ship_track_csv(file);
      fuzz::require(track.size() >= 4, kName, "a ship track with fewer than 4 samples");
      for (std::size_t i = 0; i < track.size(); ++i) {
        fuzz::require(std::isfinite(track[i].t_s), kName, "a non-finite track time");
        fuzz::require(i == 0 || track[i].t_s > track[i - 1].t_s, kName, "track times not increasing");
      }
      return;
    }
    const bool extra = sel & 1, missing = sel & 2;
    static constexpr std::array<std::string_view, 3> narrow{"t_s", "n_m", "tag_id"};
    if (sel < 4) read_all(file, narrow, extra, missing);
    else read_all(file, io::logfmt::kDetectionsColumns, extra, missing);
  });
  return 0;
}

}  // namespace ffibvs::fuzz::h_csv_reader
