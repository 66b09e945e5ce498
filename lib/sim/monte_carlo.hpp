#pragma once
/// \file monte_carlo.hpp
/// Many independent closed-loop landings (run_world) on a pool of threads. Run i uses seed
/// S + i; each run is independent and its outcome is stored at index i, so the outcomes and the
/// summary are identical for any thread count. lib/ reads no clock: pass `now` to get wall time.

#include <cstdint>
#include <functional>
#include <vector>

#include "sim/world.hpp"
#include "stats/statistics.hpp"

namespace ffibvs::sim {

/// Statistics over a batch. Touchdown-error statistics are over the runs that touched down on
/// the deck (touchdowns), whether or not they met the success criteria. Intervals and quantiles
/// are defined in docs/statistics.md (lib/stats): the 95 % Clopper–Pearson interval, type-7
/// quantiles.
struct MonteCarloSummary {
  int runs = 0;
  int successes = 0;
  double success_rate = 0.0;          ///< successes / runs.
  stats::RateInterval success_rate_ci95;  ///< 95 % Clopper–Pearson interval ([0, 1] without runs).
  int touchdowns = 0;                 ///< Runs that ended with a touchdown on the deck.
  int touchdowns_in_landing = 0;      ///< ... of them with the stack in its Landing state.
  int sea = 0, deck_collisions = 0, timeouts = 0;
  int wave_offs = 0;                  ///< Ours: wave-offs of all runs (WorldOutcome::wave_offs).
  int runs_with_wave_off = 0;         ///< Runs with at least one wave-off.
  double touchdown_error_mean_m = 0.0;  ///< Mean touchdown error [m] (NaN without touchdowns).
  double touchdown_error_std_m = 0.0;   ///< Sample std (n - 1) [m] (0 with one touchdown).
  double touchdown_error_max_m = 0.0;   ///< [m]
  double touchdown_vz_rel_max_mps = 0.0;  ///< Largest |vz_rel| at touchdown [m/s].
  stats::Quantiles touchdown_error_q_m;     ///< p50, p95, p99 of the touchdown error [m] (NaN: none).
  stats::Quantiles touchdown_vz_rel_q_mps;  ///< p50, p95, p99 of |vz_rel| at touchdown [m/s].
  double mean_time_to_land_s = 0.0;   ///< Mean touchdown time of the touchdowns [s].
  double sim_seconds = 0.0;           ///< Simulated time of all runs [s].
  double wall_seconds = 0.0;          ///< Wall time (from `now`; 0 without it) [s].
  double realtime_factor = 0.0;       ///< sim_seconds / wall_seconds (0 without `now`).
};

/// Outcomes (index i: seed S + i) and their summary.
struct MonteCarloResult {
  std::vector<WorldOutcome> outcomes;
  MonteCarloSummary summary;
};

/// Summary of a list of outcomes (in their order; wall time left at 0).
MonteCarloSummary summarize(const std::vector<WorldOutcome>& outcomes);

/// Called after each finished run with (runs finished, runs in total), from the worker thread
/// that finished it, under a lock (calls never overlap).
using MonteCarloProgress = std::function<void(int done, int total)>;

/// Runs `runs` landings, run i with seed `seed + i`, on `threads` threads (>= 1; clamped to
/// runs). `now` (optional) returns a wall-clock time in seconds: called once before and once
/// after the batch to fill wall_seconds and realtime_factor. If a run throws, the batch is
/// finished and the lowest-index failing run's error is rethrown: an InputError or
/// std::invalid_argument as it is, any other std::exception as std::runtime_error
/// "run i (seed S+i): <what>", so a failure in a campaign of 10^5 runs names its seed.
MonteCarloResult run_monte_carlo(const stack::StackParams& stack_params, const WorldParams& world,
                                 int runs, std::uint64_t seed, int threads,
                                 const MonteCarloProgress& progress = {},
                                 const std::function<double()>& now = {});

/// A slice of a larger batch (a shard, docs/simulator.md "Shards"): runs the global runs
/// [begin, end) (0 <= begin <= end), run i with seed `seed + i` exactly as run_monte_carlo does,
/// so outcome k (of end - begin) is bit for bit outcome begin + k of run_monte_carlo(..., end,
/// seed, ...). Progress counts the runs of the slice; the summary is the slice's.
MonteCarloResult run_monte_carlo_range(const stack::StackParams& stack_params, const WorldParams& world,
                                       int begin, int end, std::uint64_t seed, int threads,
                                       const MonteCarloProgress& progress = {},
                                       const std::function<double()>& now = {});

}  // namespace ffibvs::sim
