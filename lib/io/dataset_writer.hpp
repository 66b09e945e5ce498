#pragma once
/// \file dataset_writer.hpp
/// Writes a dataset directory (docs/log-format.md) from a simulated run. The directory is built
/// under "<dir>.partial" and renamed to <dir> only when every file is complete, so an interrupted
/// run never leaves a dataset that looks complete.

#include <filesystem>
#include <string>

#include "formats/output_dir.hpp"  // write_file_atomic
#include "sim/synth.hpp"
#include "sim/world.hpp"

namespace ffibvs::io {

/// What meta.json records besides the format version.
struct DatasetMeta {
  std::string kind = "sim";     ///< "sim", "synth" or "recorded".
  std::string tool_version;     ///< ffibvs version that wrote it.
  std::uint64_t seed = 0;       ///< Seed of the run (every random draw derives from it).
  std::string config_file;      ///< Path of the config used.
  std::string config_text;      ///< Its full text, so the run can be reproduced.
};

/// What a synthetic (ship-only) dataset's meta.json records besides DatasetMeta.
struct SynthMeta {
  double duration_s = 0.0;      ///< Simulated duration [s].
  std::string ship_model;       ///< "table", "waves" or "recorded".
};

/// Writes the run's measurements, commands, events, truth and touchdown outcome to `dir`.
/// Throws InputError if `dir` exists or a file cannot be written.
void write_world_dataset(const std::filesystem::path& dir, const sim::WorldRecord& rec,
                         const sim::WorldOutcome& outcome, const DatasetMeta& meta);

/// Writes a ship-only dataset (`ffibvs synth`): ship_nav.csv, truth.csv (UAV columns empty),
/// ship_track.csv (the motion centre at the truth rate, model C's format) and meta.json, under
/// "<dir>.partial" renamed on completion. Throws InputError if `dir` exists or a write fails.
void write_synth_dataset(const std::filesystem::path& dir, const sim::SynthRecord& rec,
                         const DatasetMeta& meta, const SynthMeta& synth);

}  // namespace ffibvs::io
