#include "replay/settings.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "formats/log_format.hpp"
#include "io/config.hpp"
#include "io/scenario_io.hpp"

namespace ffibvs::replay {

namespace fs = std::filesystem;

namespace {

ReplaySettings from_config(const io::Config& c, const io::ScenarioReadOptions& opt, std::string source) {
  io::ScenarioConfig s = io::read_scenario_config(c, opt);
  ReplaySettings r;
  r.stack = std::move(s.stack);
  r.options.control_rate_hz = s.world.control_rate_hz;
  r.source = std::move(source);
  return r;
}

}  // namespace

ReplaySettings replay_settings(const fs::path& dir, const std::string& config_file) {
  if (!config_file.empty()) return from_config(io::Config::load(config_file), {}, config_file);
  const fs::path meta = dir / io::logfmt::kMetaFile;
  if (!fs::exists(meta)) {
    ReplaySettings s;
    s.source = "defaults";
    return s;
  }
  const std::string m = meta.string();
  std::ifstream f(meta, std::ios::binary);
  nlohmann::json j;
  try {
    f >> j;
  } catch (const std::exception& e) {
    throw InputError(m + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw InputError(m + ": not a JSON object");
  const auto v = j.find("format_version");
  if (v == j.end()) throw InputError(m + ": format_version missing (this format is version " +
                                     std::to_string(io::logfmt::kFormatVersion) + ", docs/log-format.md)");
  if (!v->is_number_integer() || v->get<long long>() != io::logfmt::kFormatVersion)
    throw InputError(m + ": format_version = " + v->dump() + ": this ffibvs reads version " +
                     std::to_string(io::logfmt::kFormatVersion) + " (an integer)");
  const auto c = j.find("config");
  if (c == j.end()) {
    ReplaySettings s;
    s.source = "defaults (" + m + " records no config)";
    return s;
  }
  if (!c->is_string()) throw InputError(m + ": config = " + c->dump().substr(0, 40) + ": expected the config's text (a string)");
  // The track of a model-C run stays beside its config, not in the dataset: not loaded.
  return from_config(io::Config::parse(c->get<std::string>(), m + "[config]"), {/*load_ship_track=*/false}, m);
}

}  // namespace ffibvs::replay
