#pragma once
/// \file heldout_shard.hpp
/// The held-out validation of `ffibvs tune` on its own, whole or in deterministic shards
/// (`ffibvs tune --config TUNE --validate-only TUNED.toml [--shard K/N] --out DIR`), and the merge
/// of its shards (`ffibvs merge`) into exactly the `heldout` section one `ffibvs tune` writes in
/// its report.json (docs/tune.md, "Validation"; docs/verbs.md, "Shards and `ffibvs merge`").
///
/// The validation flies the defaults (the base config's stack) and the tuned stack (TUNED.toml's)
/// on the held-out runs i = 0 .. R - 1 (seed heldout_seed + i, R = heldout_runs) of every
/// scenario of the tune config. Partition: shard K of N holds the runs
/// [floor(K R / N), floor((K + 1) R / N)) *of every scenario* (shard_range, per scenario, not over
/// the flattened (scenario, run) list), for both stacks. A shard directory holds
///  - heldout_defaults_%03d.outcomes.csv, heldout_tuned_%03d.outcomes.csv: the outcomes of
///    scenario j with each stack, in run order, lossless (outcomes_csv, %.17g);
///  - shard.json (written last), verb "tune": K, N, R, S, the range, the tune config as given and
///    heldout_setup_hash, the tuned config as given and its hash, the scenarios, tool version,
///    build id, threads, wall time.
/// The merge (read_shards, then merged_heldout_json) reloads the tune and tuned configs from the
/// paths the shards recorded, refuses them if they no longer hash as in the shards, and scores the
/// concatenated outcomes in run order with tune::score_scenarios: the statistics and the cost are
/// those of one machine, bit for bit, whatever the shard order.
///
/// Errors are InputError (exit code 2) naming the file, key or shard directory.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "campaign/shard.hpp"
#include "formats/output_dir.hpp"
#include "sim/monte_carlo.hpp"
#include "stack/landing_stack.hpp"
#include "tune/tuning.hpp"

namespace ffibvs::campaign {

/// Everything a held-out validation reads.
struct HeldoutValidation {
  tune::TuneSetup setup;        ///< the tune config, base and scenarios (problem 1's datasets unread)
  std::string tuned_file;       ///< the tuned config, as given
  stack::StackParams tuned;     ///< its stack (io::read_scenario_config, validated whole)
  std::string setup_hash;       ///< heldout_setup_hash(setup)
  std::string tuned_hash;       ///< config_hash of the tuned config's text (merged with its base)
};

/// config_hash of the tune config's, the base config's and every scenario config's text (each
/// prefixed by its length, in that order): what a shard's results depend on besides the tuned config.
std::string heldout_setup_hash(const tune::TuneSetup& setup);

/// Loads the tune config `tune_file` (tune::load_tune_setup without problem 1's datasets) and the
/// tuned config `tuned_file` (any complete config: its stack is the "tuned" one). Throws
/// io::ConfigError for either config's errors, and InputError naming the tune file and key when it
/// has no held-out validation: no closed_loop problem, or tune.closed_loop.heldout_runs = 0.
HeldoutValidation load_heldout_validation(const std::filesystem::path& tune_file,
                                          const std::filesystem::path& tuned_file);

/// The held-out outcomes of both stacks: [scenario][run - first run], scenario in tune-config order.
struct HeldoutRuns {
  std::vector<std::vector<sim::WorldOutcome>> defaults, tuned;
};

/// Flies the defaults, then the tuned stack, on the held-out runs `range` of every scenario
/// (tune::fly_scenarios with the tune config's options: its cl.run when set, a test's toy) on
/// `threads` threads. Requires range within [0, heldout_runs).
HeldoutRuns fly_heldout(const HeldoutValidation& v, const RunRange& range, int threads,
                        const sim::MonteCarloProgress& progress = {});

/// heldout.json of a validation whose `all` outcomes hold every held-out run: {"tool_version",
/// "tune_config", "tuned_config", "threads", "heldout": tune::heldout_json(...) plus
/// "wall_seconds"}. `heldout` is report.json's section of one `ffibvs tune` whose tuned stack is
/// the tuned config's (its wall_seconds is the machine field). Ends with a newline.
std::string heldout_result_json(const HeldoutValidation& v, const HeldoutRuns& all, const std::string& tool_version,
                                int threads, double wall_seconds);

/// Two lines for the terminal from heldout_result_json's text: per stack (defaults, tuned) the
/// successes of the runs, the touchdown error mean and max [m] and the cost.
std::string heldout_summary_text(const std::string& heldout_result);

/// The shard.json of shard `s` of v's validation (verb "tune"; R = heldout_runs, S = heldout_seed;
/// the range shard_range(s, R); build_id()).
ShardInfo heldout_shard_info(const HeldoutValidation& v, const ShardSpec& s, const std::string& tool_version,
                             int threads, double wall_seconds);

/// Writes a tune validation shard into `out`: the two outcome files of every scenario
/// (heldout_outcomes_name; `runs` holds the shard's range of info), then shard.json last.
void write_heldout_shard(const ShardInfo& info, const HeldoutRuns& runs, io::OutputDir& out);

/// heldout.json of merged tune validation shards (`set` from read_shards, verb "tune"): the
/// validation reloaded from the shards' tune and tuned config paths, which must still hash as in
/// the shards and list the same scenarios (InputError naming the file and shard 0 otherwise);
/// tool_version from the shards, threads their largest, wall_seconds the sum of theirs.
std::string merged_heldout_json(const ShardSet& set);

}  // namespace ffibvs::campaign
