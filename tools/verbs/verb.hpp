#pragma once
// A verb of the ffibvs command line: registers its subcommand and options, and runs.

#include <cstdio>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"

namespace ffibvs::tools {

/// One subcommand. `add` declares it on the app and returns the action to run when chosen; the
/// action returns the process exit code.
struct Verb {
  const char* name;
  std::function<std::function<int()>(CLI::App&)> add;
};

/// Every verb, in the order `ffibvs --help` lists them (defined in verbs.cpp).
std::vector<Verb> all_verbs();

/// Exit codes shared by every verb (docs/verbs.md, "Exit codes").
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< the run ran and failed its own test (--min-success, an expectation, a demo landing)
inline constexpr int kExitBadInput = 2; ///< bad usage, option, config, input file or output path

/// The seed rule of every verb (docs/verbs.md, "Seeds"): a decimal integer in [0, 2^64 - 1],
/// digits only (no sign, no exponent, no fraction); anything else is refused, never wrapped or
/// clamped.
inline CLI::Option* add_seed_option(CLI::App* cmd, const std::string& name, std::uint64_t& seed,
                                    const std::string& help) {
  return cmd
      ->add_option_function<std::string>(
          name,
          [&seed, name](const std::string& s) {
            std::uint64_t v = 0;
            const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
            if (s.empty() || s.front() == '+' || ec != std::errc() || end != s.data() + s.size())
              throw CLI::ValidationError(name, "'" + s + "': a seed is an integer in [0, 2^64 - 1] (docs/verbs.md)");
            seed = v;
          },
          help)
      ->type_name("UINT64");
}

/// A number option's check: finite and within [lo, hi] (CLI::Range lets NaN through).
inline CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v) || v < lo || v > hi) {
          std::ostringstream m;
          m << "'" << s << "': allowed a finite number in [" << lo << ", " << hi << "]";
          return m.str();
        }
        return {};
      },
      "", "finite_in");
}

/// Refuses a seed range that leaves [0, 2^64 - 1]: run i of `runs` uses seed + i.
inline void check_seed_range(std::uint64_t seed, long long runs, const std::string& option = "--seed") {
  if (runs > 0 && seed > UINT64_MAX - static_cast<std::uint64_t>(runs - 1))
    throw InvalidParameter(option, std::to_string(seed),
                           "a seed whose last run, seed + " + std::to_string(runs - 1) + ", is <= 2^64 - 1");
}

/// --min-success RATE of the Monte-Carlo verbs (sim, faults): exit 1 when the success rate is
/// below it (docs/verbs.md, "Exit codes").
inline CLI::Option* add_min_success_option(CLI::App* cmd, double& rate) {
  return cmd->add_option("--min-success", rate,
                         "exit 1 when the success rate (successes / runs) is below this, in [0, 1] "
                         "(default: failed landings are results, exit 0)")
      ->check(finite_in(0.0, 1.0));
}

/// The --min-success verdict of a campaign (sim, merge): prints why and returns kExitFailure when
/// `success_rate` is below `min_success`, kExitOk otherwise.
inline int min_success_exit(double success_rate, double min_success) {
  if (success_rate >= min_success) return kExitOk;
  std::printf("success rate %.1f %% is below --min-success %.1f %%\n", 100.0 * success_rate, 100.0 * min_success);
  return kExitFailure;
}

/// The --threads convention of the verbs that run landings: 0 means every core.
inline int worker_threads(int requested) {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace ffibvs::tools
