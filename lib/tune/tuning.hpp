#pragma once
/// \file tuning.hpp
/// A whole tuning as `ffibvs tune` runs it (docs/tune.md): the inputs loaded and checked before
/// any simulation (load_tune_setup), then problem 1 (estimator noise), problem 2 (closed loop),
/// the tuned config checked by reading it back, and the training / held-out statistics of the
/// defaults and the tuned stack (run_tuning). The outputs are returned as text (tuned.toml,
/// trace.csv, report.json); the caller writes them. No clock is read: wall times come from the
/// caller's `now`; progress goes to the caller's `log`.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/dataset_reader.hpp"
#include "tune/tune_io.hpp"

namespace ffibvs::tune {

/// Everything a tuning reads.
struct TuneSetup {
  std::string tune_file;               ///< The tune config, as given (report.json's tune_config).
  TuneConfig config;
  std::string tune_text;               ///< The tune config's text (io::Config::text()).
  std::string base_text;               ///< The base config's text, merged with its own base.
  std::vector<std::string> scenario_texts;  ///< Each scenario config's text, in config order.
  stack::StackParams defaults;         ///< The base config's stack: where the fits start.
  sim::WorldParams base_world;         ///< The base config's world (the recorded runs of problem 1).
  std::vector<Scenario> scenarios;     ///< Problem 2's worlds, in config order.
  std::vector<io::Dataset> datasets;   ///< Problem 1's datasets (tune.estimator_noise.datasets), read.
};

/// Reads the tune config `file`, its base config and every scenario config (each validated whole,
/// unknown keys rejected), checks that the held-out seeds overlap neither the training nor the
/// recorded seeds, and reads problem 1's datasets. Throws io::ConfigError (file, line, key) or the
/// dataset reader's errors; nothing is simulated. Without `read_datasets` problem 1's datasets
/// are left unread (`datasets` empty): what the held-out validation alone needs.
TuneSetup load_tune_setup(const std::filesystem::path& file, bool read_datasets = true);

/// report.json's "heldout" object but its machine field wall_seconds (docs/tune.md): "defaults"
/// and "tuned", each io::summary_json of all held-out runs (no timing fields) with seed_first,
/// seed_last (seed, seed + runs - 1), cost (ScenarioSetStats::cost) and per_scenario (each
/// scenario's summary and its config file, `scenarios` order). The one writer of that section:
/// run_tuning and the sharded validation (campaign/heldout_shard.hpp) both call it.
nlohmann::json heldout_json(const ScenarioSetStats& defaults, const ScenarioSetStats& tuned, std::uint64_t seed,
                            int runs, const std::vector<std::filesystem::path>& scenarios);

/// What a tuning produces.
struct TuneOutputs {
  std::string tuned_toml;   ///< The base config with the tuned values (tuned_config_text).
  std::string trace_csv;    ///< closed_loop_trace_csv, or cost_trace_csv of problem 1.
  std::string report_json;  ///< report.json (docs/tune.md), ends with a newline.
};

/// The caller's side of a tuning. Every member is optional.
struct TuneHooks {
  std::function<void(const std::string& line)> log;  ///< One progress line (no newline).
  /// Called once tuned_toml and trace_csv are final, before the validation runs (so that they
  /// can be written while the statistics are computed).
  std::function<void(const TuneOutputs& partial)> tuned;
  std::function<double()> now;  ///< Wall-clock time [s] for report.json's wall_seconds (0 without).
};

/// Runs the tuning of `setup` (file comment). `tool_version` goes into report.json and the tuned
/// config's header; `tuned_name` names tuned.toml in the read-back check's errors. Throws
/// std::runtime_error if the tuned config does not read back its values bit for bit.
TuneOutputs run_tuning(const TuneSetup& setup, const std::string& tool_version, const std::string& tuned_name,
                       const TuneHooks& hooks = {});

}  // namespace ffibvs::tune
