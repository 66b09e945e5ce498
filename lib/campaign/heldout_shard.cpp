#include "campaign/heldout_shard.hpp"

#include <algorithm>
#include <cstdio>

#include "core/error.hpp"
#include "io/config.hpp"
#include "io/scenario_io.hpp"

namespace ffibvs::campaign {
namespace fs = std::filesystem;

std::string heldout_setup_hash(const tune::TuneSetup& setup) {
  std::string bytes;
  const auto add = [&](const std::string& text) {
    bytes += std::to_string(text.size());
    bytes += ':';
    bytes += text;
  };
  add(setup.tune_text);
  add(setup.base_text);
  for (const std::string& t : setup.scenario_texts) add(t);
  return config_hash(bytes);
}

HeldoutValidation load_heldout_validation(const fs::path& tune_file, const fs::path& tuned_file) {
  HeldoutValidation v;
  v.setup = tune::load_tune_setup(tune_file, /*read_datasets=*/false);
  const tune::TuneConfig& t = v.setup.config;
  if (!t.closed_loop || t.heldout_runs == 0) {
    const io::Config tc = io::Config::load(tune_file);
    if (!t.closed_loop)
      tc.fail("tune.problems", "no closed_loop problem: the tuning has no held-out validation to run");
    tc.fail("tune.closed_loop.heldout_runs", "0: no held-out validation to run");
  }
  const io::Config c = io::Config::load(tuned_file);
  v.tuned_file = tuned_file.string();
  v.tuned = io::read_scenario_config(c).stack;
  v.tuned_hash = config_hash(c.text());
  v.setup_hash = heldout_setup_hash(v.setup);
  return v;
}

HeldoutRuns fly_heldout(const HeldoutValidation& v, const RunRange& range, int threads,
                        const sim::MonteCarloProgress& progress) {
  const tune::TuneConfig& t = v.setup.config;
  HeldoutRuns r;
  r.defaults = tune::fly_scenarios(v.setup.defaults, v.setup.scenarios, t.heldout_seed, range.begin, range.end, t.cl,
                                   threads, progress);
  r.tuned = tune::fly_scenarios(v.tuned, v.setup.scenarios, t.heldout_seed, range.begin, range.end, t.cl, threads,
                                progress);
  return r;
}

std::string heldout_result_json(const HeldoutValidation& v, const HeldoutRuns& all, const std::string& tool_version,
                                int threads, double wall_seconds) {
  const tune::TuneConfig& t = v.setup.config;
  nlohmann::json j;
  j["tool_version"] = tool_version;
  j["tune_config"] = v.setup.tune_file;
  j["tuned_config"] = v.tuned_file;
  j["threads"] = threads;
  j["heldout"] = tune::heldout_json(tune::score_scenarios(all.defaults, t.cl), tune::score_scenarios(all.tuned, t.cl),
                                    t.heldout_seed, t.heldout_runs, t.scenarios);
  j["heldout"]["wall_seconds"] = wall_seconds;
  return j.dump(2) + "\n";
}

std::string heldout_summary_text(const std::string& heldout_result) {
  const nlohmann::json j = nlohmann::json::parse(heldout_result);
  std::string text;
  for (const char* stack : {"defaults", "tuned"}) {
    const nlohmann::json& h = j.at("heldout").at(stack);
    const auto num = [&](const char* key) {
      const nlohmann::json& v = h.at(key);
      if (!v.is_number()) return std::string("-");  // null: no touchdown
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.4f", v.get<double>());
      return std::string(buf);
    };
    text += std::string("  held-out, ") + stack + ": success " + h.at("successes").dump() + "/" + h.at("runs").dump() +
            ", touchdown error mean " + num("touchdown_error_mean_m") + " m, max " + num("touchdown_error_max_m") +
            " m, cost " + num("cost") + "\n";
  }
  return text;
}

ShardInfo heldout_shard_info(const HeldoutValidation& v, const ShardSpec& s, const std::string& tool_version,
                             int threads, double wall_seconds) {
  const tune::TuneConfig& t = v.setup.config;
  ShardInfo info;
  info.verb = "tune";
  info.shard = s;
  info.runs = t.heldout_runs;
  info.seed = t.heldout_seed;
  info.range = shard_range(s, t.heldout_runs);
  info.record = 0;
  info.config_file = v.setup.tune_file;
  info.config_hash = v.setup_hash;
  info.tool_version = tool_version;
  info.build_id = build_id();
  info.threads = threads;
  info.wall_seconds = wall_seconds;
  info.tuned_config = v.tuned_file;
  info.tuned_hash = v.tuned_hash;
  for (const fs::path& p : t.scenarios) info.scenarios.push_back(p.string());
  return info;
}

void write_heldout_shard(const ShardInfo& info, const HeldoutRuns& runs, io::OutputDir& out) {
  if (runs.defaults.size() != info.scenarios.size() || runs.tuned.size() != info.scenarios.size())
    throw std::invalid_argument("write_heldout_shard: outcomes of " + std::to_string(runs.defaults.size()) + " and " +
                                std::to_string(runs.tuned.size()) + " scenarios for " +
                                std::to_string(info.scenarios.size()));
  for (std::size_t j = 0; j < info.scenarios.size(); ++j)
    for (const bool tuned : {false, true}) {
      const std::vector<sim::WorldOutcome>& o = (tuned ? runs.tuned : runs.defaults)[j];
      if (static_cast<int>(o.size()) != info.range.size())
        throw std::invalid_argument("write_heldout_shard: " + std::to_string(o.size()) + " outcomes for the range's " +
                                    std::to_string(info.range.size()) + " runs");
      out.write(heldout_outcomes_name(tuned, j), outcomes_csv(o, info.range.begin));
    }
  out.commit(shard_json(info));  // last: marks completion
}

std::string merged_heldout_json(const ShardSet& set) {
  const ShardInfo& info = set.info;
  if (info.verb != "tune") throw InputError("merged_heldout_json: shards of ffibvs " + info.verb);
  const std::string shard0 = set.dirs.front().string();
  const HeldoutValidation v = load_heldout_validation(info.config_file, info.tuned_config);
  if (v.setup_hash != info.config_hash)
    throw InputError(info.config_file + ": changed since the shards ran (hash of the tune, base and scenario configs " +
                     v.setup_hash + ", the shards' " + info.config_hash + "; shard 0: " + shard0 + ")");
  if (v.tuned_hash != info.tuned_hash)
    throw InputError(info.tuned_config + ": changed since the shards ran (config hash " + v.tuned_hash +
                     ", the shards' " + info.tuned_hash + "; shard 0: " + shard0 + ")");
  std::vector<std::string> scenarios;
  for (const fs::path& p : v.setup.config.scenarios) scenarios.push_back(p.string());
  if (scenarios != info.scenarios || v.setup.config.heldout_runs != info.runs ||
      v.setup.config.heldout_seed != info.seed)
    throw InputError(info.config_file + ": its scenarios or held-out seeds are not the shards' (shard 0: " + shard0 +
                     "; the scenario paths are resolved from the tune config's directory: give the same --config path)");
  HeldoutRuns all{set.heldout_defaults, set.heldout_tuned};
  return heldout_result_json(v, all, info.tool_version, set.threads_max, set.wall_seconds_sum);
}

}  // namespace ffibvs::campaign
