#pragma once
/// \file tune_io.hpp
/// The tuner's files: the tune config ([tune], docs/tune.md) and the tuned config writer.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "formats/dataset_reader.hpp"
#include "io/config.hpp"
#include "sim/world.hpp"
#include "tune/closed_loop.hpp"
#include "tune/estimator_fit.hpp"
#include "tune/stack_noise_fit.hpp"

namespace ffibvs::tune {

/// Everything `ffibvs tune` does, read from a tune config (docs/tune.md lists every key).
struct TuneConfig {
  /// [tune] config: the base config (stack + world), relative to the tune file's directory.
  std::filesystem::path base_config;
  int threads = 2;                       ///< [tune] threads, >= 1
  bool estimator_noise = false;          ///< [tune] problems contains "estimator_noise"
  bool closed_loop = true;               ///< [tune] problems contains "closed_loop"

  /// [tune.estimator_noise]. objective "fused_velocity_error" (truth) or "nis_consistency"
  /// (no truth): the stack's estimator replayed (stack_noise_fit.hpp), `keys` fitted;
  /// "likelihood": the GPS source filter's NLL (estimator_fit.hpp), `fit` fields fitted.
  /// Data: `datasets` (dirs, relative to the tune file) or, without them, record_runs simulated
  /// runs of the base config with seeds record_seed + i.
  bool noise_likelihood = false;                ///< objective = "likelihood"
  StackNoiseFitOptions stack_noise{};           ///< objective, keys, range, max_iterations, nis_window
  NoiseFitOptions noise{};                      ///< likelihood: fit, range, max_iterations
  std::vector<std::filesystem::path> datasets;  ///< recorded datasets (empty: simulate)
  std::uint64_t noise_seed = 1000001;           ///< record_seed
  int noise_runs = 4;                           ///< record_runs >= 1

  /// [tune.closed_loop]: scenarios (configs whose [world] is used; default: the base config),
  /// options, held-out validation.
  std::vector<std::filesystem::path> scenarios;
  ClosedLoopOptions cl{};
  std::uint64_t heldout_seed = 100001;   ///< held-out seeds heldout_seed .. + heldout_runs - 1
  int heldout_runs = 200;                ///< >= 0 (0: no validation)
};

/// Reads [tune] from c (file file_dir-relative paths resolved against file_dir) and rejects
/// unknown keys. Errors: io::ConfigError (an InputError) naming file, line, key, value, range.
TuneConfig read_tune_config(const io::Config& c, const std::filesystem::path& file_dir);

/// A complete config: the TOML `base_text` with every (key, value) of `values` set (dotted
/// keys; tables created when absent; existing values replaced), preceded by the comment lines
/// of `header` (each line gets "# "). Comments of the base are not kept (the values are).
/// Throws io::ConfigError when base_text is not TOML or a key's path crosses a non-table.
std::string tuned_config_text(std::string_view base_text, const std::string& source_name,
                              const std::vector<std::pair<std::string, double>>& values,
                              const std::string& header);

/// The one rule that turns a dataset (recorded, or a simulated run through io::dataset_from_world)
/// into the GPS/INS noise series: one step per received ship GPS/INS sample, in reception order,
/// at its reception time t_rx_s, carrying the sample (time of validity, pad position and velocity
/// north/east); when the dataset has truth rows, the true pad velocity at t_rx_s, linearly
/// interpolated between the rows around it (exact at a row's time; no truth outside their span).
NoiseSeries gps_series(const io::Dataset& d);

/// trace.csv of a closed-loop fit (docs/tune.md): header iteration, cost, cost_change,
/// gradient_max_norm, step_norm, trust_region_radius, step_is_successful, runs_simulated, then one
/// column per parameter key; one row per iteration (costs and values %.9g, norms %.6g).
std::string closed_loop_trace_csv(const std::vector<IterationRecord>& trace, const std::vector<ParamSpec>& params);

/// trace.csv without a closed-loop fit: header iteration, cost; one row per cost of the estimator
/// noise fit (written as report.json writes the number; null when not finite). Header only when
/// `costs` is empty.
std::string cost_trace_csv(const std::vector<double>& costs);

}  // namespace ffibvs::tune
