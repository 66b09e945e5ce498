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
#include "mission/landing_state_machine.hpp"
#include "sim/monte_carlo.hpp"
#include "stack/landing_stack.hpp"

namespace ffibvs::campaign {

/// [fault.expect]: what must hold over a fault's Monte Carlo. Every field is optional in the
/// config; the defaults check nothing, except no_nan_commands. Rates are over all runs,
/// fractions of states and resets over the armed runs (fault_armed).
struct FaultExpectations {
  double min_success_rate = 0.0;    ///< successes / runs >= this, in [0, 1]
  double min_touchdown_rate = 0.0;  ///< touchdowns / runs >= this, in [0, 1]
  double max_timeout_rate = 1.0;    ///< timeouts / runs <= this, in [0, 1]
  /// Mean touchdown error over the touchdowns <= this [m], > 0 (+inf: no check).
  double max_error_mean_m = std::numeric_limits<double>::infinity();
  double min_armed_fraction = 0.0;  ///< armed runs / runs >= this, in [0, 1]
  std::vector<mission::State> must_visit;      ///< each entered in >= must_visit_fraction of the armed runs
  std::vector<mission::State> must_not_visit;  ///< entered by no armed run
  double must_visit_fraction = 1.0;            ///< in [0, 1]
  double min_reset_fraction = 0.0;  ///< armed runs with a reset to Rendezvous >= this, in [0, 1]
  double max_reset_fraction = 1.0;  ///< ... <= this, in [0, 1]
  bool no_nan_commands = true;      ///< no tick of any run commands a NaN/Inf

  /// Throws InvalidParameter naming prefix + "." + field for a value outside its range.
  void validate(std::string_view prefix) const;
};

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

/// Reads [fault.expect] of c (every key optional). Throws io::ConfigError naming file, line, key.
FaultExpectations read_fault_expectations(const io::Config& c);

/// Reads a whole fault config: the stack and world as `ffibvs sim` does, the [fault] table, and
/// rejects unknown keys ([vision], [demo], [scenario] are allowed and ignored). `file` names the
/// config in the reports; the name defaults to its stem. Throws io::ConfigError.
FaultConfig read_fault_config(const io::Config& c, const std::string& file);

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

/// Runs f as a Monte Carlo (sim::run_monte_carlo). If the batch throws, its runs are repeated one
/// by one (sim::run_world) so that each crash is attributed to its seed and the other runs kept;
/// then evaluate_fault.
FaultResult run_fault(const FaultConfig& f, const FaultMatrixOptions& options);

/// Runs every fault in order; `done` (optional) is called after each.
std::vector<FaultResult> run_fault_matrix(const std::vector<FaultConfig>& faults, const FaultMatrixOptions& options,
                                          const std::function<void(const FaultResult&)>& done = {});

/// True when every result met every expectation.
bool all_met(const std::vector<FaultResult>& results);

/// faults.json (docs/faults.md): the options, then per fault its description, summary, armed and
/// visit counts, checks, and (options.per_run) every run's outcome. Ends with a newline.
std::string fault_matrix_json(const std::vector<FaultResult>& results, const FaultMatrixOptions& options);

/// faults.md: the matrix table, the limitations, then per fault its checks. The success
/// criteria printed are those of the configs run (world.success).
std::string fault_matrix_markdown(const std::vector<FaultResult>& results, const FaultMatrixOptions& options);

/// "on the pad (≤ 1.35 m) at |vz_rel| ≤ 1.5 m/s" (+ ", in the Landing state" when required).
std::string success_criteria_text(const sim::SuccessCriteria& c);

}  // namespace ffibvs::campaign
