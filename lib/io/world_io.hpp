#pragma once
/// \file world_io.hpp
/// Reads the simulated world of `ffibvs sim` from a Config ([world] and below; docs/config.md).

#include <filesystem>
#include <vector>

#include "io/config.hpp"
#include "sim/world.hpp"

namespace ffibvs::io {

/// [world], [world.ship_a], [world.ship_b], [world.ship_c], [world.uav], [world.wind],
/// [world.ship_nav], [world.link], [world.uav_nav], [world.camera], [world.cvode], [world.success].
/// world.ship_model = "recorded" reads the track world.ship_c.file (a path relative to the config
/// file's directory unless absolute) with read_ship_track_csv. With load_ship_track = false the
/// track is not read (only the key's presence and type are checked) and the world returned has
/// no model-C motion: for a config read away from its track (a dataset's meta.json).
sim::WorldParams read_world_params(const Config& c, bool load_ship_track = true);

/// The name of a ship model in world.ship_model and in a synth dataset's meta.json:
/// "table" (A), "waves" (B), "recorded" (C).
const char* ship_model_name(sim::ShipModel m);

/// Reads a ship track CSV (docs/log-format.md, ship_track.csv): header with the columns
/// t_s, n_m, e_m, d_m, vn_mps, ve_mps, vd_mps, roll_rad, pitch_rad, yaw_rad (any order; extra
/// columns ignored), one sample per line, at least 4, t_s strictly increasing. Read with
/// io::CsvReader (fast-cpp-csv-parser, fields as text converted by std::from_chars): every cell
/// must be a finite number; empty cells are rejected. Throws CsvError (an InputError) naming the
/// file, the line and the column.
std::vector<sim::ShipTrackSample> read_ship_track_csv(const std::filesystem::path& file);

}  // namespace ffibvs::io
