#pragma once
/// \file settings.hpp
/// The settings a log is replayed with (docs/replay.md, "Settings"): `--config`, else the config
/// recorded in the log's meta.json, else the built-in defaults. Either config is read with the
/// one scenario schema (io::read_scenario_config), so an unknown key is refused as by every
/// other verb; a meta.json that is there but wrong (not JSON, a format_version other than this
/// format's, a config that is not a string) is an error, never a silent fall back to defaults.

#include <filesystem>
#include <string>

#include "replay/replay.hpp"
#include "stack/landing_stack.hpp"

namespace ffibvs::replay {

/// What a log replays with.
struct ReplaySettings {
  stack::StackParams stack;
  ReplayOptions options;  ///< control_rate_hz from world.control_rate_hz; the rest defaults
  std::string source;     ///< where they came from: the config file, the meta.json, "defaults"
};

/// The settings for the log in `dir`: `config_file` when not empty, else dir/meta.json's config,
/// else defaults. Throws io::ConfigError (file, line, key) or InputError (meta.json, key).
ReplaySettings replay_settings(const std::filesystem::path& dir, const std::string& config_file);

}  // namespace ffibvs::replay
