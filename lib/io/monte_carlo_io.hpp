#pragma once
/// \file monte_carlo_io.hpp
/// The output formats of a Monte Carlo of closed-loop landings (docs/log-format.md, "Outputs of
/// `ffibvs sim`"): the JSON of a sim::MonteCarloSummary (sim's summary.json, tune's report.json,
/// faults.json share these key names and units) and the per-run table runs.csv.
/// summary_json is header-only (the including target links nlohmann_json).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/json_number.hpp"
#include "sim/monte_carlo.hpp"

namespace ffibvs::io {

/// Every field of MonteCarloSummary (docs/simulator.md, "ffibvs sim"); the timing fields only when
/// `with_timing` (they differ from run to run, so tune's and faults' reports leave them out).
/// Non-finite statistics (no touchdown) are JSON null.
inline nlohmann::json summary_json(const sim::MonteCarloSummary& m, bool with_timing = true) {
  nlohmann::json j;
  j["runs"] = m.runs;
  j["successes"] = m.successes;
  j["success_rate"] = m.success_rate;
  j["success_rate_ci95"] = {m.success_rate_ci95.low, m.success_rate_ci95.high};
  j["touchdowns"] = m.touchdowns;
  j["touchdowns_in_landing_state"] = m.touchdowns_in_landing;
  j["sea"] = m.sea;
  j["deck_collisions"] = m.deck_collisions;
  j["timeouts"] = m.timeouts;
  j["wave_offs"] = m.wave_offs;
  j["runs_with_wave_off"] = m.runs_with_wave_off;
  j["touchdown_error_mean_m"] = json_number(m.touchdown_error_mean_m);
  j["touchdown_error_std_m"] = json_number(m.touchdown_error_std_m);
  j["touchdown_error_max_m"] = json_number(m.touchdown_error_max_m);
  j["touchdown_vz_rel_max_mps"] = json_number(m.touchdown_vz_rel_max_mps);
  j["touchdown_error_p50_m"] = json_number(m.touchdown_error_q_m.p50);
  j["touchdown_error_p95_m"] = json_number(m.touchdown_error_q_m.p95);
  j["touchdown_error_p99_m"] = json_number(m.touchdown_error_q_m.p99);
  j["touchdown_vz_rel_p50_mps"] = json_number(m.touchdown_vz_rel_q_mps.p50);
  j["touchdown_vz_rel_p95_mps"] = json_number(m.touchdown_vz_rel_q_mps.p95);
  j["touchdown_vz_rel_p99_mps"] = json_number(m.touchdown_vz_rel_q_mps.p99);
  j["mean_time_to_land_s"] = json_number(m.mean_time_to_land_s);
  if (with_timing) {
    j["sim_seconds"] = m.sim_seconds;
    j["wall_seconds"] = m.wall_seconds;
    j["realtime_factor"] = m.realtime_factor;
  }
  return j;
}

/// What `ffibvs sim` (and `ffibvs merge`, which must write the same) adds to summary_json in its
/// summary.json: the seed of run 0, the worker threads, the config file as given and the tool
/// version. One home for sim's summary.json, so that a merged campaign equals a one-machine one
/// (docs/log-format.md, "Shard directories": the machine fields wall_seconds, realtime_factor
/// and threads are the only ones that may differ).
struct SimRunInfo {
  std::uint64_t seed = 1;   ///< seed of run 0 (run i: seed + i)
  int threads = 1;          ///< worker threads (a machine field)
  std::string config_file;  ///< --config as given
  std::string tool_version; ///< FFIBVS_VERSION of the binary
};

/// sim's summary.json object: summary_json(m) plus the SimRunInfo keys.
inline nlohmann::json sim_summary_json(const sim::MonteCarloSummary& m, const SimRunInfo& info) {
  nlohmann::json j = summary_json(m);
  j["seed"] = info.seed;
  j["threads"] = info.threads;
  j["config_file"] = info.config_file;
  j["tool_version"] = info.tool_version;
  return j;
}

/// The lines `ffibvs sim` prints after a batch (counts, touchdown statistics, intervals and
/// quantiles, wall time), each ending in '\n'; `where` names the results directory.
std::string summary_text(const sim::MonteCarloSummary& m, const std::string& where);

/// runs.csv: a header line, then one row per outcome (index i in column `run`), %.6f for times
/// and distances, `nan` where a run has no touchdown (or never entered Landing); the last two
/// columns, commits and wave_offs, count the terminal phase's (0 for the paper's stack).
std::string runs_csv(const std::vector<sim::WorldOutcome>& outcomes);

}  // namespace ffibvs::io
