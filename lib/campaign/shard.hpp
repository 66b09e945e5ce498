#pragma once
/// \file shard.hpp
/// Deterministic shards of a Monte Carlo of closed-loop landings (`ffibvs sim --shard K/N`) and
/// their merge (`ffibvs merge`) into exactly what one machine would have written
/// (docs/log-format.md, "Shard directories"; docs/simulator.md, "Shards").
///
/// Shard K of N of R runs holds the global runs [floor(K R / N), floor((K + 1) R / N)), run i
/// with seed S + i, as `ffibvs sim --runs R --seed S` runs them. A shard directory holds
///  - outcomes.csv: every field of each sim::WorldOutcome, lossless (%.17g round-trips a double),
///    one row per run of the shard, in run order, with the global run index;
///  - run_%04d/: the datasets of the global runs < --record that fall in the shard;
///  - shard.json, the completion marker (written last): K, N, R, S, the range, --record, the
///    camera mode, the config file, a hash of the merged config text, tool version and build id.
/// The merge reads the shards back (refusing a missing, duplicated, partial or mismatched one,
/// naming it), concatenates the outcomes in run order and summarizes them with sim::summarize,
/// so runs.csv is byte for byte and summary.json's statistics are equal to a one-machine run.
///
/// Errors are InputError (exit code 2), naming the shard directory or file (and line, field).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "campaign/fault_matrix.hpp"
#include "formats/output_dir.hpp"
#include "sim/monte_carlo.hpp"
#include "sim/world.hpp"

namespace ffibvs::campaign {

/// The shard option `K/N`: shard `index` (K, 0-based like SLURM_ARRAY_TASK_ID) of `count` (N).
/// Invariant (after parse_shard): 0 <= index < count, 1 <= count <= runs.
struct ShardSpec {
  int index = 0;
  int count = 1;
};

/// A half-open range [begin, end) of global run indices.
struct RunRange {
  int begin = 0;
  int end = 0;
  int size() const { return end - begin; }
  bool contains(int i) const { return i >= begin && i < end; }
};

/// Parses `K/N` (decimal digits only) for a campaign of `runs` runs. Throws InputError naming
/// `option` and the text: not K/N, N < 1, K outside 0..N-1, N > runs (a shard would be empty).
ShardSpec parse_shard(std::string_view text, int runs, const std::string& option = "--shard");

/// The runs of shard s: [floor(K R / N), floor((K + 1) R / N)) (64-bit arithmetic). The N
/// ranges of 0..N-1 partition [0, R) in order. Requires a valid s (parse_shard) and runs >= 0.
RunRange shard_range(const ShardSpec& s, int runs);

/// 64-bit FNV-1a of `bytes` (the config identity of a shard: a hash of io::Config::text(), the
/// merged text with its base; not cryptographic, it detects accidents, not forgery).
std::uint64_t fnv1a64(std::string_view bytes);
/// "fnv1a64:" and the 16 lowercase hex digits of fnv1a64(bytes).
std::string config_hash(std::string_view bytes);

/// Identifies the compiled code whose floating-point results a shard carries: compiler and
/// version, architecture, optimisation (NDEBUG) and -ffast-math. Two shards with other build ids
/// may differ in the last bit of a run, so the merge refuses them.
std::string build_id();

/// File names in a shard directory.
inline constexpr const char* kShardMarker = "shard.json";
inline constexpr const char* kOutcomesFile = "outcomes.csv";
/// Dataset directory name of global run i: "run_%04d".
std::string run_dataset_name(int i);

/// One fault config of a `ffibvs faults --shard` shard: its outcomes are
/// fault_<index %03d>.outcomes.csv; the runs that threw are not in it but here.
struct FaultShardEntry {
  std::string file;         ///< the fault config as given (reloaded by the merge)
  std::string config_hash;  ///< config_hash of its text (with the --stack overlay)
  std::vector<int> crashed_runs;     ///< global runs that threw, in run order
  std::vector<std::string> crashes;  ///< "seed S: message" of each, same order
};

/// The contents of shard.json (field names are the JSON keys; docs/log-format.md).
struct ShardInfo {
  std::string verb = "sim";  ///< the verb that wrote the shard: "sim", "faults" or "tune" (held-out validation)
  ShardSpec shard;           ///< K and N
  int runs = 0;              ///< R: runs of the whole campaign
  std::uint64_t seed = 1;    ///< S: seed of global run 0
  RunRange range;            ///< this shard's global runs
  int record = 0;            ///< --record M: datasets of global runs < M
  std::string camera = "features";  ///< --camera (features or images: other results)
  std::string config_file;   ///< --config as given (summary.json's config_file; equal in every shard)
  std::string config_hash;   ///< config_hash(io::Config::text())
  std::string tool_version;  ///< FFIBVS_VERSION of the binary that ran the shard
  std::string build_id;      ///< build_id() of that binary
  int threads = 1;           ///< worker threads (machine field)
  double wall_seconds = 0.0; ///< wall time of the shard's batch [s] (machine field)
  // verb "faults" only (runs and seed are per fault; config_hash hashes the faults' hashes):
  std::vector<FaultShardEntry> faults;  ///< the fault configs, in matrix order
  std::string stack;         ///< --stack overlay ("" none)
  std::string command;       ///< the reports' command line (FaultMatrixOptions::command, no --shard)
  bool rate_checks = true;   ///< not --skip-rate-checks
  bool per_run = false;      ///< --per-run
  // verb "tune" only (a held-out validation shard, campaign/heldout_shard.hpp): runs and seed are
  // heldout_runs and heldout_seed per scenario; config_file is the tune config and config_hash
  // heldout_setup_hash of the tune, base and scenario configs.
  std::string tuned_config;  ///< --validate-only TUNED.toml as given
  std::string tuned_hash;    ///< config_hash of its text (merged with its base)
  std::vector<std::string> scenarios;  ///< the scenario configs, in tune-config order
};

/// File name of the held-out outcomes of scenario j flown with the defaults (`tuned` false) or
/// the tuned stack, in a tune validation shard: "heldout_defaults_%03d.outcomes.csv",
/// "heldout_tuned_%03d.outcomes.csv" (outcomes_csv format).
std::string heldout_outcomes_name(bool tuned, std::size_t j);

/// File name of fault j's outcomes in a faults shard: "fault_%03d.outcomes.csv".
std::string fault_outcomes_name(std::size_t j);

/// shard.json text (pretty-printed, ending in '\n').
std::string shard_json(const ShardInfo& info);
/// Reads shard.json; throws InputError naming the file and the missing or bad field.
ShardInfo read_shard_json(const std::filesystem::path& file);

/// outcomes.csv text: a header, then one row per outcome, in run order from global run
/// first_run, skipping the runs of `absent` (sorted: a fault's crashed runs, which have no outcome).
std::string outcomes_csv(const std::vector<sim::WorldOutcome>& outcomes, int first_run,
                         const std::vector<int>& absent = {});
/// Reads outcomes.csv written by outcomes_csv; requires rows for exactly the global runs of
/// `range` but those in `absent` (sorted: a fault's crashed runs), in order, run i with seed
/// `seed + i`. Throws InputError (CsvError: file, line, column).
std::vector<sim::WorldOutcome> read_outcomes_csv(const std::filesystem::path& file, const RunRange& range,
                                                 std::uint64_t seed, const std::vector<int>& absent = {});

/// The shards of one campaign, read and checked (read_shards).
struct ShardSet {
  ShardInfo info;                           ///< shard 0's shard.json (R, S, N, config, ...)
  std::vector<std::filesystem::path> dirs;  ///< the shard directories, index K
  std::vector<sim::WorldOutcome> outcomes;  ///< all R outcomes, global run order
  double wall_seconds_sum = 0.0;            ///< sum of the shards' wall times [s]
  int threads_max = 1;                      ///< largest thread count of a shard
  /// verb "faults": per fault config (info.faults order), its runs in run order.
  std::vector<FaultRuns> fault_runs;
  /// verb "tune": per scenario (info.scenarios order), all R held-out runs in run order, flown
  /// with the defaults and with the tuned stack.
  std::vector<std::vector<sim::WorldOutcome>> heldout_defaults, heldout_tuned;
};

/// Reads and checks shard directories given in any order (all of `ffibvs sim --shard`, all
/// of `ffibvs faults --shard` or all of `ffibvs tune --validate-only --shard`). Throws InputError naming the shard
/// directory: no directory given; not a directory; partial (no shard.json, a leftover
/// `*.partial`, a dataset shard.json promises missing); not written by sim or faults;
/// mismatched with the first one given (verb, R, S, N, --record, --camera, --config path, config
/// hash, tool version, build id; faults: the configs and their hashes, --stack, the command, the flags;
/// tune: the tuned config and its hash, the scenarios), or a range that is not shard_range(K, N, R); a K given twice (both directories
/// named); and, after all are read, the missing K (listed).
ShardSet read_shards(const std::vector<std::filesystem::path>& dirs);

/// The summary the shards' outcomes give (sim::summarize), with the machine fields of the
/// merged run: wall_seconds the sum of the shards' and realtime_factor sim_seconds over it.
sim::MonteCarloSummary merged_summary(const ShardSet& set);

/// verb "faults": the fault matrix the shards give, as one `ffibvs faults` computes it. Each
/// fault config is reloaded from its file (with the --stack overlay) and must still hash to the
/// shards' config_hash (InputError naming the file otherwise); then evaluate_fault over all its
/// runs. `options` receives what faults.json and faults.md quote (runs, seed, command, ...).
std::vector<FaultResult> merged_fault_results(const ShardSet& set, FaultMatrixOptions& options);

/// Writes the merged campaign into `out` (opened with marker "summary.json"), as `ffibvs sim
/// --runs R --seed S --record M` writes it: runs.csv, the datasets run_%04d copied from their
/// shards, then summary.json (io::sim_summary_json of `summary`, tool_version and config_file
/// of shard 0, threads the largest of the shards') last.
void write_merged(const ShardSet& set, const sim::MonteCarloSummary& summary, io::OutputDir& out);

}  // namespace ffibvs::campaign
