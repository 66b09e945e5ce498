#pragma once
/// \file sweep.hpp
/// Sweeps (docs/sweep.md): a sweep file names a base scenario config, the runs of every cell,
/// one seed range shared by all cells (common random numbers) and either a grid of axes (config
/// key + list of values; the cells are the Cartesian product, last axis fastest) or an explicit
/// list of cells (each a table of key = value). Here:
///  - the reader and the expansion (parse_sweep, pure: text in, cells out), with every error
///    naming the sweep file and line;
///  - the cell config files (cell_config_text: `base = "<abs base>"` + the cell's keys, laid
///    over the base by io::Config's base machinery) and their check against the scenario schema
///    (load_cell_config: unknown keys and bad values mapped back to the sweep file's line);
///  - the Slurm job array's task -> (cell, shard) mapping and the batch scripts' text;
///  - the collected results: sweep.json and sweep.csv text from the cells' summary.json.
/// Nothing here reads a clock or prints; only load_sweep, load_cell_config and
/// check_sweep_cells touch files (they say so).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "io/config.hpp"
#include "io/scenario_io.hpp"

namespace ffibvs::campaign {

/// One value of a swept key: its TOML literal (written into the cell file, e.g. `4`, `5.0`,
/// `[8.0, 0.0, 0.0]`, `"jonswap"`), its JSON form (sweep.json) and where it is in the sweep file.
struct SweepValue {
  std::string toml;    ///< TOML literal, as written into the cell file
  nlohmann::json json; ///< the same value as JSON
  int line = 0;        ///< line of the value (its axis's `values` line, or the cell's key) in the sweep file
};

/// A grid axis: a config key (dotted path, e.g. "world.ship_b.sea_state") and its values in order.
struct SweepAxis {
  std::string key;
  std::vector<SweepValue> values;  ///< non-empty
  int line = 0;                    ///< line of the axis's `key` in the sweep file
};

/// One key = value of a cell.
struct SweepAssignment {
  std::string key;
  SweepValue value;
  int key_line = 0;  ///< line of the key in the sweep file (the axis's `key`, or the cell's key = value)
};

/// One cell of the sweep: its assignments (in axis order, or the cell table's order), its seeds.
struct SweepCell {
  int index = 0;                               ///< 0-based, the order of the expansion
  std::vector<SweepAssignment> assignments;
  std::uint64_t seed = 0;                      ///< first seed; run i uses seed + i (the sweep's seed)
  int runs = 0;                                ///< the sweep's runs
  /// "cell_0003": the name of its config (cells/cell_0003.toml) and its result directory.
  std::string name() const;
};

/// A sweep file, read and expanded.
struct SweepSpec {
  std::string file;                 ///< the sweep file as named in messages
  std::filesystem::path base;       ///< [sweep] base, absolute (relative to the sweep file's directory)
  int runs = 0;                     ///< landings per cell, >= 1
  std::uint64_t seed = 1;           ///< every cell runs seeds seed .. seed + runs - 1
  int shards = 1;                   ///< Slurm: tasks (shards) per cell, in [1, runs]
  bool grid = true;                 ///< true: [[sweep.axis]]; false: [[sweep.cell]]
  /// Grid: the axes. List: one pseudo-axis per key, in order of first appearance, with the
  /// distinct values in order of first appearance (what the heat maps are drawn over).
  std::vector<SweepAxis> axes;
  std::vector<SweepCell> cells;     ///< in expansion order (grid: last axis fastest)
};

/// Reads a sweep file's text (see the file comment and docs/sweep.md). `source_name` names the
/// file in messages; `dir` is the directory `base` is relative to (absolute, for an absolute
/// SweepSpec::base: load_sweep passes one). Refused with ConfigError
/// "<file>:<line>: ...": a syntax error, a missing or non-string base, runs < 1, a seed < 0,
/// shards outside [1, runs], both or neither of axis/cell, an axis without key or with empty
/// `values`, a key that is not a dotted path of bare keys (array elements `a[3].b` cannot be
/// swept), a key given twice (or a key inside another swept key), `base` swept, a duplicate value
/// on an axis, an empty cell, an unknown key in [sweep]. Keys that do not exist in the scenario
/// schema are found by load_cell_config. Pure.
SweepSpec parse_sweep(std::string_view text, const std::string& source_name, const std::filesystem::path& dir);

/// Reads the sweep file `file` (parse_sweep with its text and directory). Throws ConfigError for
/// a missing or unreadable file.
SweepSpec load_sweep(const std::filesystem::path& file);

/// Grid index of a cell: the value index on each axis (last axis fastest). Grid form only.
std::vector<int> grid_coordinates(const SweepSpec& s, int cell);

/// The text of a cell's config file: a comment, `base = "<s.base>"`, then one line
/// `key = value` per assignment (line 3 + i for assignment i; cell_line_of maps back). Pure.
std::string cell_config_text(const SweepSpec& s, const SweepCell& c);

/// The assignment that is on line `line` of cell_config_text(s, c), or -1.
int cell_assignment_at_line(const SweepCell& c, int line);

/// Loads a cell's config file `cell_file` (written with cell_config_text) and reads it with the
/// scenario schema (io::read_scenario_config). A ConfigError that names a line of the cell file
/// is rethrown naming the sweep file's line instead (an unknown key: the line of the key; any
/// other error, e.g. a wrong type or range: the line of the value), e.g.
/// `sweep.toml:9: unknown key world.ship.sea_stat [cell_0002: world.ship.sea_stat = 4]`;
/// any other error (e.g. one in the base) gets "<sweep file>: cell_0002 (<assignments>): " in front.
/// Reads files.
io::ScenarioConfig load_cell_config(const SweepSpec& s, const SweepCell& c, const std::filesystem::path& cell_file);

/// Checks every cell before anything runs: writes each cell's config into a fresh temporary
/// directory, load_cell_config's it, removes the directory. Throws the first cell's ConfigError.
/// Writes and removes files (only under the temporary directory).
void check_sweep_cells(const SweepSpec& s);

/// A Slurm array task's work: cell `cell`, shard `shard` of the cell's `shards`.
struct SlurmTask {
  int cell = 0;
  int shard = 0;
  bool operator==(const SlurmTask&) const = default;
};
/// The array index task -> (cell, shard): cell = task / shards, shard = task % shards (shards of
/// one cell are neighbours). task in [0, cells * shards); the scripts compute the same in bash.
SlurmTask slurm_task(int task, int shards);
/// The array size: cells * shards (indices 0 .. cells * shards - 1).
int slurm_task_count(const SweepSpec& s);

/// Options of the Slurm scripts (ffibvs sweep --slurm; docs/sweep.md).
struct SlurmOptions {
  std::filesystem::path ffibvs;      ///< absolute path of the ffibvs binary the tasks run
  std::filesystem::path sweep_file;  ///< absolute path of the sweep file (for --collect)
  std::filesystem::path out_dir;     ///< absolute output directory of the sweep
  std::string partition;             ///< #SBATCH --partition ("" = the cluster's default)
  std::string time = "01:00:00";     ///< #SBATCH --time of each task and of the merge job
  int cpus = 1;                      ///< #SBATCH --cpus-per-task (ffibvs sim --threads)
};

/// DIR/sweep.sbatch: the job array (`#SBATCH --array=0-<cells*shards-1>`); task t runs
/// `ffibvs sim --config DIR/cells/cell_NNNN.toml --runs R --seed S --shard K/N --record 0
/// --force --out DIR/shards/cell_NNNN/shard_KKK` with (NNNN, K) = slurm_task(t, N). Pure.
std::string slurm_array_script(const SweepSpec& s, const SlurmOptions& o);
/// DIR/merge.sbatch: per cell `ffibvs merge DIR/shards/cell_NNNN/shard_* --out DIR/cell_NNNN`,
/// then `ffibvs sweep --config SWEEP --collect DIR`. Pure.
std::string slurm_merge_script(const SweepSpec& s, const SlurmOptions& o);
/// DIR/submit.sh: submits sweep.sbatch, then merge.sbatch with --dependency=afterok:<array job>. Pure.
std::string slurm_submit_script(const SlurmOptions& o);

/// The statistics of one cell's summary.json that sweep.json/sweep.csv carry (missing statistics,
/// e.g. no touchdown, are JSON null / "nan").
inline constexpr const char* kSweepStatistics[] = {
    "runs", "successes", "success_rate", "success_rate_ci95", "touchdown_error_mean_m",
    "touchdown_error_p95_m", "touchdown_vz_rel_p95_mps", "touchdowns", "timeouts", "wave_offs"};

/// Checks that `summary` (a cell's summary.json) is the cell's run: its runs and seed equal the
/// cell's. Throws InputError naming `where` otherwise.
void check_cell_summary(const SweepCell& c, const nlohmann::json& summary, const std::string& where);

/// sweep.json (docs/sweep.md): the sweep (file, base, runs, seeds, shards, form, axes) and per
/// cell its name, assignments, grid coordinates (grid form), seeds and kSweepStatistics from
/// `summaries[i]` (cell i's summary.json). Ends with a newline. Pure.
std::string sweep_json(const SweepSpec& s, const std::vector<nlohmann::json>& summaries);
/// sweep.csv: one row per cell: cell, one column per axis key (the TOML literal, quoted when it
/// holds a comma), seed_first, seed_last, runs, successes, success_rate, ci95_low, ci95_high,
/// touchdown_error_mean_m, touchdown_error_p95_m, touchdown_vz_rel_p95_mps, timeouts. Pure.
std::string sweep_csv(const SweepSpec& s, const std::vector<nlohmann::json>& summaries);

}  // namespace ffibvs::campaign
