#pragma once
// A verb of the ffibvs command line: registers its subcommand and options, and runs.

#include <CLI/CLI.hpp>
#include <functional>
#include <algorithm>
#include <string>
#include <thread>
#include <vector>

namespace ffibvs::tools {

/// One subcommand. `add` declares it on the app and returns the action to run when chosen; the
/// action returns the process exit code.
struct Verb {
  const char* name;
  std::function<std::function<int()>(CLI::App&)> add;
};

/// Every verb, in the order `ffibvs --help` lists them (defined in verbs.cpp).
std::vector<Verb> all_verbs();

/// Exit codes shared by every verb.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< the run itself failed (e.g. a landing failed a check)
inline constexpr int kExitBadInput = 2; ///< bad usage, config or input file

/// The --threads convention of the verbs that run landings: 0 means every core.
inline int worker_threads(int requested) {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace ffibvs::tools
