#include "sim/monte_carlo.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"

namespace ffibvs::sim {

MonteCarloSummary summarize(const std::vector<WorldOutcome>& outcomes) {
  MonteCarloSummary s;
  s.runs = static_cast<int>(outcomes.size());
  double sum = 0.0, t_sum = 0.0;
  for (const WorldOutcome& o : outcomes) {
    s.sim_seconds += o.t_end_s;
    s.successes += o.success;
    s.sea += o.termination == Termination::Sea;
    s.deck_collisions += o.termination == Termination::DeckCollision;
    s.timeouts += o.termination == Termination::Timeout;
    s.wave_offs += o.wave_offs;
    s.runs_with_wave_off += o.wave_offs > 0;
    if (!o.touchdown) continue;
    ++s.touchdowns;
    s.touchdowns_in_landing += o.in_landing_state;
    sum += o.td.error_m;
    t_sum += o.td.t_s;
    s.touchdown_error_max_m = std::max(s.touchdown_error_max_m, o.td.error_m);
    s.touchdown_vz_rel_max_mps = std::max(s.touchdown_vz_rel_max_mps, std::abs(o.td.vz_rel_mps));
  }
  s.success_rate = s.runs > 0 ? static_cast<double>(s.successes) / s.runs : 0.0;
  s.success_rate_ci95 = stats::clopper_pearson(s.successes, s.runs, 0.95);
  std::vector<double> errors_m, closing_mps;  // in run order; the quantiles sort copies
  errors_m.reserve(static_cast<std::size_t>(s.touchdowns));
  closing_mps.reserve(static_cast<std::size_t>(s.touchdowns));
  for (const WorldOutcome& o : outcomes)
    if (o.touchdown) {
      errors_m.push_back(o.td.error_m);
      closing_mps.push_back(std::abs(o.td.vz_rel_mps));
    }
  s.touchdown_error_q_m = stats::quantiles_p50_p95_p99(errors_m);
  s.touchdown_vz_rel_q_mps = stats::quantiles_p50_p95_p99(closing_mps);
  if (s.touchdowns == 0) {
    s.touchdown_error_mean_m = std::numeric_limits<double>::quiet_NaN();
    s.mean_time_to_land_s = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  s.touchdown_error_mean_m = sum / s.touchdowns;
  s.mean_time_to_land_s = t_sum / s.touchdowns;
  double ss = 0.0;
  for (const WorldOutcome& o : outcomes)
    if (o.touchdown) ss += (o.td.error_m - s.touchdown_error_mean_m) * (o.td.error_m - s.touchdown_error_mean_m);
  s.touchdown_error_std_m = s.touchdowns > 1 ? std::sqrt(ss / (s.touchdowns - 1)) : 0.0;
  return s;
}

MonteCarloResult run_monte_carlo(const stack::StackParams& stack_params, const WorldParams& world,
                                 int runs, std::uint64_t seed, int threads,
                                 const MonteCarloProgress& progress,
                                 const std::function<double()>& now) {
  if (runs < 0) throw std::invalid_argument("run_monte_carlo: runs = " + std::to_string(runs) + " < 0");
  return run_monte_carlo_range(stack_params, world, 0, runs, seed, threads, progress, now);
}

MonteCarloResult run_monte_carlo_range(const stack::StackParams& stack_params, const WorldParams& world,
                                       int begin, int end, std::uint64_t seed, int threads,
                                       const MonteCarloProgress& progress,
                                       const std::function<double()>& now) {
  if (begin < 0 || end < begin)
    throw std::invalid_argument("run_monte_carlo_range: [" + std::to_string(begin) + ", " + std::to_string(end) +
                                ") is not a run range");
  const int runs = end - begin;
  if (threads < 1) throw std::invalid_argument("run_monte_carlo_range: threads = " + std::to_string(threads) + " < 1");
  world.validate("world");  // the stack's parameters are validated by each run's LandingStack
  const double t0 = now ? now() : 0.0;

  MonteCarloResult res;
  res.outcomes.resize(static_cast<std::size_t>(runs));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(runs));
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  const auto worker = [&] {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= runs) return;
      const auto k = static_cast<std::size_t>(i);
      try {
        res.outcomes[k] = run_world(stack_params, world, seed + static_cast<std::uint64_t>(begin + i));
      } catch (...) {
        errors[k] = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (progress) progress(done, runs);
    }
  };
  const int n_threads = std::max(1, std::min(threads, runs));
  if (n_threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(n_threads));
    for (int i = 0; i < n_threads; ++i) pool.emplace_back(worker);
    for (std::thread& th : pool) th.join();
  }
  for (std::size_t k = 0; k < errors.size(); ++k) {
    if (!errors[k]) continue;
    // The lowest-index failure, named by its run and seed when the run itself failed (a
    // simulation error: CVODE, a NaN state); bad input and bad parameters keep their type.
    try {
      std::rethrow_exception(errors[k]);
    } catch (const InputError&) {
      throw;
    } catch (const std::invalid_argument&) {
      throw;
    } catch (const std::exception& e) {
      const int run = begin + static_cast<int>(k);
      throw std::runtime_error("run " + std::to_string(run) + " (seed " +
                               std::to_string(seed + static_cast<std::uint64_t>(run)) + "): " + e.what());
    }
  }

  res.summary = summarize(res.outcomes);
  if (now) {
    res.summary.wall_seconds = now() - t0;
    res.summary.realtime_factor =
        res.summary.wall_seconds > 0.0 ? res.summary.sim_seconds / res.summary.wall_seconds : 0.0;
  }
  return res;
}

}  // namespace ffibvs::sim
