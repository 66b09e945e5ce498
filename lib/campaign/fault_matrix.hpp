#pragma once
/// \file fault_matrix.hpp
/// The fault matrix (docs/faults.md): a fault config is a scenario config (stack + world, one
/// fault injected) with a [fault] table saying what the fault is and what must hold; each is run
/// as a Monte Carlo and its expectations are checked against the outcomes. Here: the [fault]
/// schema and its reader, the expectation engine (a pure function of the outcomes), the runner,
/// and the two reports (faults.json, faults.md) as text. Nothing here reads a clock, prints or
/// writes a file; the verb (`ffibvs faults`) does that.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "io/scenario_io.hpp"
#include "mission/landing_state_machine.hpp"
#include "sim/monte_carlo.hpp"
#include "stack/landing_stack.hpp"

namespace ffibvs::campaign {

/// [fault.expect] (its schema, rules and reader live with the scenario schema, io/scenario_io.hpp).
using io::FaultExpectations;
using io::read_fault_expectations;

/// One fault config: its [fault] description, the scenario it runs, its expectations.
struct FaultConfig {
  std::string file;         ///< Path of the config (printed in the reports).
  std::string name;         ///< [fault] name, default the file's stem: the report's row name.
  std::string description;  ///< [fault] description: what the fault is.
  std::string behaviour;    ///< [fault] behaviour: what the paper prescribes / what should happen.
  std::string limitation;   ///< [fault] limitation: where the measured behaviour falls short ("" none).
  stack::StackParams stack;
  sim::WorldParams world;
  FaultExpectations expect;
};

/// Reads a whole fault config with the scenario schema (io::read_scenario_config: unknown keys
/// refused); without a [fault] table the expectations are the defaults. `file` names the config in the reports; the name
/// defaults to its stem. `other_stack`: a stack other than the one the expectations were written
/// for was laid over the config (`ffibvs faults --stack`): only no_nan_commands is kept. Throws
/// io::ConfigError.
FaultConfig read_fault_config(const io::Config& c, const std::string& file, bool other_stack = false);

/// Every fault window of the world (ship-nav dropouts and NaN windows, UAV-nav dropouts, camera
/// dropouts, NaN-corner windows, tag occlusions).
std::vector<sim::TimeWindow> fault_windows(const sim::WorldParams& world);

/// A run is armed when one of the fault windows opened before the run ended (a window whose
/// trigger state was never entered never opens); with no window (a whole-run fault: latency,
/// loss, wind, sea, speed) every run is armed.
bool fault_armed(const sim::WorldOutcome& o, const std::vector<sim::TimeWindow>& windows);

/// One expectation and how it went.
struct ExpectationCheck {
  std::string what;      ///< e.g. "success rate >= 40 %"
  bool ok = true;
  std::string measured;  ///< e.g. "46 %"
};

/// The outcome of one fault's Monte Carlo and its checks.
struct FaultResult {
  FaultConfig fault;
  std::vector<sim::WorldOutcome> outcomes;  ///< The runs that finished, in seed order.
  std::vector<std::string> crashes;         ///< "seed S: message" of each run that threw.
  sim::MonteCarloSummary summary;           ///< Of `outcomes` (wall time 0).
  int armed = 0;                            ///< Armed runs (fault_armed).
  int nan_command_ticks = 0, nan_command_runs = 0;
  std::array<int, mission::kAllStates.size()> visits{};  ///< Armed runs that visited each state.
  int resets = 0;                           ///< Armed runs with at least one reset.
  std::vector<ExpectationCheck> checks;     ///< In the order of docs/faults.md.
  bool ok = true;                           ///< Every check met.
  /// All runs, crashed ones included.
  int runs() const { return summary.runs + static_cast<int>(crashes.size()); }
};

/// The expectation engine: the statistics of `outcomes` (the runs that finished) and `crashes`
/// and the checks of f.expect. Rates are over `runs` (the runs asked for), state and reset
/// fractions over the armed runs; the rate checks only when `rate_checks`. Pure.
FaultResult evaluate_fault(const FaultConfig& f, std::vector<sim::WorldOutcome> outcomes,
                           std::vector<std::string> crashes, int runs, bool rate_checks);

/// How the matrix is run; `command` is the command line quoted in the reports.
struct FaultMatrixOptions {
  int runs = 50;                ///< Landings per fault, run i with seed + i (>= 1).
  std::uint64_t seed = 1;
  int threads = 1;              ///< Worker threads (>= 1); results do not depend on it.
  bool rate_checks = true;      ///< false: behavioural expectations only (--skip-rate-checks).
  bool per_run = false;         ///< faults.json gets every run's outcome.
  std::string command;
};

/// The runs [begin, end) of a fault (a shard of `ffibvs faults --shard`, or all of them): the
/// outcomes of the runs that finished and, for each that threw, its global run index and
/// "seed S: message", both in run order.
struct FaultRuns {
  std::vector<sim::WorldOutcome> outcomes;
  std::vector<int> crashed_runs;
  std::vector<std::string> crashes;
};

/// Runs [begin, end) of f, run i with seed `seed + i`, on `threads` threads
/// (sim::run_monte_carlo_range). If the batch throws, its runs are repeated one by one
/// (sim::run_world) so that each crash is attributed to its seed and the other runs kept.
FaultRuns run_fault_runs(const FaultConfig& f, int begin, int end, std::uint64_t seed, int threads);

/// Runs f as a Monte Carlo (run_fault_runs over [0, options.runs)), then evaluate_fault.
FaultResult run_fault(const FaultConfig& f, const FaultMatrixOptions& options);

/// Runs every fault in order; `done` (optional) is called after each.
std::vector<FaultResult> run_fault_matrix(const std::vector<FaultConfig>& faults, const FaultMatrixOptions& options,
                                          const std::function<void(const FaultResult&)>& done = {});

/// True when every result met every expectation.
bool all_met(const std::vector<FaultResult>& results);

/// What `ffibvs faults` (and `ffibvs merge` of faults shards) prints after the matrix: the
/// verdict line naming `report` (faults.md's path), then one line per fault whose success rate
/// is below `min_success`; ok when every expectation is met and no rate is below it.
struct FaultVerdict {
  std::string text;
  bool ok = true;
};
FaultVerdict fault_matrix_verdict(const std::vector<FaultResult>& results, double min_success,
                                  const std::string& report);

/// faults.json (docs/faults.md): the options, then per fault its description, summary, armed and
/// visit counts, checks, and (options.per_run) every run's outcome. Ends with a newline.
std::string fault_matrix_json(const std::vector<FaultResult>& results, const FaultMatrixOptions& options);

/// faults.md: the matrix table, the limitations, then per fault its checks. The success
/// criteria printed are those of the configs run (world.success).
std::string fault_matrix_markdown(const std::vector<FaultResult>& results, const FaultMatrixOptions& options);

/// "on the pad (≤ 1.35 m) at |vz_rel| ≤ 1.5 m/s" (+ ", in the Landing state" when required).
std::string success_criteria_text(const sim::SuccessCriteria& c);

}  // namespace ffibvs::campaign
