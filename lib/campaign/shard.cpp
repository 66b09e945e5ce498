#include "campaign/shard.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "core/error.hpp"
#include "formats/csv_reader.hpp"
#include "io/config.hpp"
#include "io/monte_carlo_io.hpp"

namespace ffibvs::campaign {
namespace fs = std::filesystem;

namespace {

// A decimal integer of digits only (no sign, no spaces) that fits an int.
bool parse_digits(std::string_view s, int& v) {
  if (s.empty() || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

ShardSpec parse_shard(std::string_view text, int runs, const std::string& option) {
  const std::string what = option + " " + std::string(text) + ": ";
  const std::size_t slash = text.find('/');
  ShardSpec s;
  if (slash == std::string_view::npos || !parse_digits(text.substr(0, slash), s.index) ||
      !parse_digits(text.substr(slash + 1), s.count))
    throw InputError(what + "expected K/N, two decimal integers (shard K of N, K in 0..N-1)");
  if (s.count < 1) throw InputError(what + "N must be at least 1");
  if (s.index >= s.count)
    throw InputError(what + "K must be in 0..N-1 = 0.." + std::to_string(s.count - 1) + " (K is 0-based)");
  if (s.count > runs)
    throw InputError(what + "N = " + std::to_string(s.count) + " shards for --runs " + std::to_string(runs) +
                     ": N must not exceed the runs (a shard would be empty)");
  return s;
}

RunRange shard_range(const ShardSpec& s, int runs) {
  const auto at = [&](long long k) { return static_cast<int>(k * runs / s.count); };
  return {at(s.index), at(s.index + 1LL)};
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

std::string config_hash(std::string_view bytes) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016" PRIx64, fnv1a64(bytes));
  return buf;
}

std::string build_id() {
  std::string id;
#if defined(__clang__)
  id = "clang " __clang_version__;
#elif defined(__GNUC__)
  id = "gcc " __VERSION__;
#else
  id = "unknown-compiler";
#endif
#if defined(__x86_64__)
  id += " x86_64";
#elif defined(__aarch64__)
  id += " aarch64";
#endif
#ifdef NDEBUG
  id += " NDEBUG";
#endif
#ifdef __FAST_MATH__
  id += " fast-math";
#endif
  return id;
}

std::string fault_outcomes_name(std::size_t j) {
  char name[40];
  std::snprintf(name, sizeof name, "fault_%03zu.outcomes.csv", j);
  return name;
}

std::string heldout_outcomes_name(bool tuned, std::size_t j) {
  char name[64];
  std::snprintf(name, sizeof name, "heldout_%s_%03zu.outcomes.csv", tuned ? "tuned" : "defaults", j);
  return name;
}

std::string run_dataset_name(int i) {
  char name[32];
  std::snprintf(name, sizeof name, "run_%04d", i);
  return name;
}

// ---------------------------------------------------------------------------------------------
// shard.json

std::string shard_json(const ShardInfo& s) {
  nlohmann::json j;
  j["verb"] = s.verb;
  j["shard_index"] = s.shard.index;
  j["shard_count"] = s.shard.count;
  j["runs"] = s.runs;
  j["seed"] = s.seed;
  j["run_begin"] = s.range.begin;
  j["run_end"] = s.range.end;
  j["record"] = s.record;
  j["camera"] = s.camera;
  j["config_file"] = s.config_file;
  j["config_hash"] = s.config_hash;
  j["tool_version"] = s.tool_version;
  j["build_id"] = s.build_id;
  j["threads"] = s.threads;
  j["wall_seconds"] = s.wall_seconds;
  if (s.verb == "tune") {
    j["tuned_config"] = s.tuned_config;
    j["tuned_hash"] = s.tuned_hash;
    j["scenarios"] = s.scenarios;
  }
  if (s.verb == "faults") {
    j["stack"] = s.stack;
    j["command"] = s.command;
    j["rate_checks"] = s.rate_checks;
    j["per_run"] = s.per_run;
    j["faults"] = nlohmann::json::array();
    for (const FaultShardEntry& f : s.faults) {
      nlohmann::json crashes = nlohmann::json::array();
      for (std::size_t c = 0; c < f.crashes.size(); ++c)
        crashes.push_back({{"run", f.crashed_runs[c]}, {"what", f.crashes[c]}});
      j["faults"].push_back({{"file", f.file}, {"config_hash", f.config_hash}, {"crashes", crashes}});
    }
  }
  return j.dump(2) + "\n";
}

ShardInfo read_shard_json(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot read");
  std::ostringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw InputError(file.string() + ": not a JSON object");
  const auto field = [&](const char* key) -> const nlohmann::json& {
    if (!j.contains(key)) throw InputError(file.string() + ": field '" + key + "' missing");
    return j.at(key);
  };
  const auto bad = [&](const char* key, const char* what) {
    return InputError(file.string() + ": field '" + key + "' = " + j.at(key).dump() + ": expected " + what);
  };
  const auto integer = [&](const char* key) {
    const nlohmann::json& v = field(key);
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 2147483647LL)
      throw bad(key, "an integer in [0, 2^31 - 1]");
    return v.get<int>();
  };
  const auto text = [&](const char* key) {
    const nlohmann::json& v = field(key);
    if (!v.is_string()) throw bad(key, "a string");
    return v.get<std::string>();
  };
  ShardInfo s;
  s.verb = text("verb");
  s.shard.index = integer("shard_index");
  s.shard.count = integer("shard_count");
  s.runs = integer("runs");
  if (!field("seed").is_number_unsigned() && !(field("seed").is_number_integer() && field("seed").get<long long>() >= 0))
    throw bad("seed", "an integer in [0, 2^64 - 1]");
  s.seed = field("seed").get<std::uint64_t>();
  s.range.begin = integer("run_begin");
  s.range.end = integer("run_end");
  s.record = integer("record");
  s.camera = text("camera");
  s.config_file = text("config_file");
  s.config_hash = text("config_hash");
  s.tool_version = text("tool_version");
  s.build_id = text("build_id");
  s.threads = integer("threads");
  if (!field("wall_seconds").is_number()) throw bad("wall_seconds", "a number");
  s.wall_seconds = field("wall_seconds").get<double>();
  if (s.verb == "tune") {
    s.tuned_config = text("tuned_config");
    s.tuned_hash = text("tuned_hash");
    if (!field("scenarios").is_array() || j.at("scenarios").empty()) throw bad("scenarios", "a non-empty array of config files");
    for (const nlohmann::json& f : j.at("scenarios")) {
      if (!f.is_string()) throw bad("scenarios", "an array of strings");
      s.scenarios.push_back(f.get<std::string>());
    }
    return s;
  }
  if (s.verb != "faults") return s;
  s.stack = text("stack");
  s.command = text("command");
  for (const char* key : {"rate_checks", "per_run"})
    if (!field(key).is_boolean()) throw bad(key, "true or false");
  s.rate_checks = j.at("rate_checks").get<bool>();
  s.per_run = j.at("per_run").get<bool>();
  if (!field("faults").is_array()) throw bad("faults", "an array of fault configs");
  for (const nlohmann::json& f : j.at("faults")) {
    const auto where = [&](const std::string& what) {
      return InputError(file.string() + ": field 'faults' entry " + f.dump() + ": " + what);
    };
    if (!f.is_object() || !f.contains("file") || !f["file"].is_string() || !f.contains("config_hash") ||
        !f["config_hash"].is_string() || !f.contains("crashes") || !f["crashes"].is_array())
      throw where("expected {file, config_hash, crashes}");
    FaultShardEntry e;
    e.file = f["file"].get<std::string>();
    e.config_hash = f["config_hash"].get<std::string>();
    for (const nlohmann::json& c : f["crashes"]) {
      if (!c.is_object() || !c.contains("run") || !c["run"].is_number_integer() || !c.contains("what") ||
          !c["what"].is_string())
        throw where("a crash is {run, what}");
      const int run = c["run"].get<int>();
      if (!s.range.contains(run) || (!e.crashed_runs.empty() && run <= e.crashed_runs.back()))
        throw where("crashed run " + std::to_string(run) + " not in the shard's runs, in order");
      e.crashed_runs.push_back(run);
      e.crashes.push_back(c["what"].get<std::string>());
    }
    s.faults.push_back(std::move(e));
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// outcomes.csv

namespace {

constexpr std::size_t kStates = mission::kAllStates.size();
constexpr std::array<std::string_view, 41> kScalarColumns{
    "run", "seed", "termination", "t_end_s", "touchdown", "td_t_s", "td_leg", "td_p_D_x_m", "td_p_D_y_m",
    "td_p_D_z_m", "td_touchdown_D_x_m", "td_touchdown_D_y_m", "td_error_m", "td_vz_rel_mps", "td_v_rel_D_x_mps",
    "td_v_rel_D_y_mps", "td_v_rel_D_z_mps", "td_deck_roll_rad", "td_deck_pitch_rad", "td_deck_yaw_rad",
    "td_uav_roll_rad", "td_uav_pitch_rad", "td_uav_yaw_rad", "state_at_end", "in_landing_state", "success",
    "transitions", "holds", "risings", "resets", "commits", "wave_offs", "t_landing_state_s", "ticks",
    "cvode_steps", "rhs_evals", "ship_samples_delivered", "uav_samples_delivered", "frames_delivered",
    "visited_states", "nonfinite_commands"};
constexpr std::size_t kColumns = kScalarColumns.size() + kStates;

// The first-entry column of each state: "first_entry_<State>_s" (storage for the string_views).
const std::array<std::string, kStates>& state_columns() {
  static const std::array<std::string, kStates> names = [] {
    std::array<std::string, kStates> n;
    for (std::size_t k = 0; k < kStates; ++k)
      n[k] = std::string("first_entry_") + mission::to_string(mission::kAllStates[k]) + "_s";
    return n;
  }();
  return names;
}

std::array<std::string_view, kColumns> all_columns() {
  std::array<std::string_view, kColumns> c{};
  std::copy(kScalarColumns.begin(), kScalarColumns.end(), c.begin());
  for (std::size_t k = 0; k < kStates; ++k) c[kScalarColumns.size() + k] = state_columns()[k];
  return c;
}

void append_double(std::string& s, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, ",%.17g", v);
  s += buf;
}
void append_int(std::string& s, long long v) {
  s += ',';
  s += std::to_string(v);
}

}  // namespace

std::string outcomes_csv(const std::vector<sim::WorldOutcome>& outcomes, int first_run, const std::vector<int>& absent) {
  std::string csv;
  for (const std::string_view c : all_columns()) {
    if (!csv.empty()) csv += ',';
    csv += c;
  }
  csv += '\n';
  int run = first_run;
  std::size_t next_absent = 0;
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    const sim::WorldOutcome& o = outcomes[k];
    const sim::TouchdownInfo& td = o.td;
    while (next_absent < absent.size() && absent[next_absent] == run) {
      ++run;
      ++next_absent;
    }
    csv += std::to_string(run++);
    csv += ',';
    csv += std::to_string(o.seed);
    csv += ',';
    csv += sim::to_string(o.termination);
    append_double(csv, o.t_end_s);
    append_int(csv, o.touchdown);
    append_double(csv, td.t_s);
    append_int(csv, td.leg);
    for (int a = 0; a < 3; ++a) append_double(csv, td.p_D_m[a]);
    for (int a = 0; a < 2; ++a) append_double(csv, td.touchdown_D_m[a]);
    append_double(csv, td.error_m);
    append_double(csv, td.vz_rel_mps);
    for (int a = 0; a < 3; ++a) append_double(csv, td.v_rel_D_mps[a]);
    for (const Euler& e : {td.deck_attitude_rad, td.uav_attitude_rad}) {
      append_double(csv, e.roll);
      append_double(csv, e.pitch);
      append_double(csv, e.yaw);
    }
    csv += ',';
    csv += mission::to_string(o.state_at_end);
    append_int(csv, o.in_landing_state);
    append_int(csv, o.success);
    for (const int v : {o.transitions, o.holds, o.risings, o.resets, o.commits, o.wave_offs}) append_int(csv, v);
    append_double(csv, o.t_landing_state_s);
    append_int(csv, o.ticks);
    append_int(csv, o.cvode_steps);
    append_int(csv, o.rhs_evals);
    for (const int v : {o.ship_samples_delivered, o.uav_samples_delivered, o.frames_delivered}) append_int(csv, v);
    append_int(csv, o.visited_states);
    append_int(csv, o.nonfinite_commands);
    for (const double t : o.first_entry_s) append_double(csv, t);
    csv += '\n';
  }
  return csv;
}

std::vector<sim::WorldOutcome> read_outcomes_csv(const fs::path& file, const RunRange& range, std::uint64_t seed,
                                                 const std::vector<int>& absent) {
  io::CsvReader<kColumns> r(file, all_columns());
  std::vector<sim::WorldOutcome> out;
  out.reserve(static_cast<std::size_t>(std::max(0, range.size())));
  std::size_t col = 0;
  const auto real = [&]() {
    const std::size_t i = col++;
    const std::optional<double> v = io::parse_double(r.text(i));
    if (!v) r.fail(i, "'" + std::string(r.text(i)) + "' is not a number");
    return *v;
  };
  const auto integer = [&]() { return r.integer(col++); };
  const auto flag = [&]() {
    const std::size_t i = col++;
    const long long v = r.integer(i);
    if (v != 0 && v != 1) r.fail(i, std::to_string(v) + " is not 0 or 1");
    return v == 1;
  };
  const auto as_int = [&]() {
    const std::size_t i = col;
    const long long v = integer();
    if (v < -2147483647LL - 1 || v > 2147483647LL) r.fail(i, std::to_string(v) + " does not fit an int");
    return static_cast<int>(v);
  };
  int run = range.begin;  // the next run the file must hold
  std::size_t next_absent = 0;
  const auto skip_absent = [&] {
    while (next_absent < absent.size() && absent[next_absent] == run) {
      ++run;
      ++next_absent;
    }
  };
  skip_absent();
  const int expected_rows = range.size() - static_cast<int>(absent.size());
  while (r.next_row()) {
    col = 0;
    if (out.size() > 0) {
      ++run;
      skip_absent();
    }
    if (!range.contains(run)) r.fail_line("more rows than the shard's runs [" + std::to_string(range.begin) + ", " +
                                          std::to_string(range.end) + ")");
    if (integer() != run) r.fail(0, "expected run " + std::to_string(run) + " (rows in run order)");
    sim::WorldOutcome o;
    const std::uint64_t want_seed = seed + static_cast<std::uint64_t>(run);
    if (r.text(1) != std::to_string(want_seed))
      r.fail(1, "'" + std::string(r.text(1)) + "': expected seed " + std::to_string(want_seed) + " (seed + run)");
    o.seed = want_seed;
    col = 2;
    {
      const std::string_view t = r.text(col);
      bool found = false;
      for (const sim::Termination term : {sim::Termination::Touchdown, sim::Termination::Sea,
                                          sim::Termination::DeckCollision, sim::Termination::Timeout})
        if (t == sim::to_string(term)) {
          o.termination = term;
          found = true;
        }
      if (!found) r.fail(col, "'" + std::string(t) + "' is not a termination");
      ++col;
    }
    o.t_end_s = real();
    o.touchdown = flag();
    sim::TouchdownInfo& td = o.td;
    td.t_s = real();
    td.leg = as_int();
    for (int a = 0; a < 3; ++a) td.p_D_m[a] = real();
    for (int a = 0; a < 2; ++a) td.touchdown_D_m[a] = real();
    td.error_m = real();
    td.vz_rel_mps = real();
    for (int a = 0; a < 3; ++a) td.v_rel_D_mps[a] = real();
    for (Euler* e : {&td.deck_attitude_rad, &td.uav_attitude_rad}) {
      e->roll = real();
      e->pitch = real();
      e->yaw = real();
    }
    {
      const std::optional<mission::State> s = mission::parse_state(r.text(col));
      if (!s) r.fail(col, "'" + std::string(r.text(col)) + "' is not a stack state");
      o.state_at_end = *s;
      ++col;
    }
    o.in_landing_state = flag();
    o.success = flag();
    for (int* v : {&o.transitions, &o.holds, &o.risings, &o.resets, &o.commits, &o.wave_offs}) *v = as_int();
    o.t_landing_state_s = real();
    o.ticks = as_int();
    o.cvode_steps = static_cast<long>(integer());
    o.rhs_evals = static_cast<long>(integer());
    for (int* v : {&o.ship_samples_delivered, &o.uav_samples_delivered, &o.frames_delivered}) *v = as_int();
    {
      const std::size_t i = col;
      const long long v = integer();
      if (v < 0 || v > 0xffffffffLL) r.fail(i, std::to_string(v) + " is not a state bit set");
      o.visited_states = static_cast<unsigned>(v);
    }
    o.nonfinite_commands = as_int();
    for (double& t : o.first_entry_s) t = real();
    out.push_back(o);
  }
  if (static_cast<int>(out.size()) != expected_rows)
    throw io::CsvError(file.string(), 0, "",
                       std::to_string(out.size()) + " rows for the shard's " + std::to_string(expected_rows) +
                           " runs [" + std::to_string(range.begin) + ", " + std::to_string(range.end) + ")" +
                           (absent.empty() ? "" : " but " + std::to_string(absent.size()) + " crashed"));
  return out;
}

// ---------------------------------------------------------------------------------------------
// merge

namespace {

// Throws InputError "<dir>: partial shard: ..." unless the directory looks complete.
void check_complete(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir.string() + ": not a shard directory (" + (fs::exists(dir, ec) ? "not a directory" : "no such directory") + ")");
  std::vector<std::string> partial;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() >= 8 && name.compare(name.size() - 8, 8, ".partial") == 0) partial.push_back(name);
  }
  std::sort(partial.begin(), partial.end());
  if (!partial.empty())
    throw InputError(dir.string() + ": partial shard: leftover " + partial.front() +
                     " (an interrupted ffibvs sim, faults or tune --shard; run it again with --force)");
  if (!fs::exists(dir / kShardMarker, ec))
    throw InputError(dir.string() + ": partial shard: no " + std::string(kShardMarker) +
                     " (the completion marker: the shard did not finish, or this is not a shard directory)");
}

// "<field> a vs b" when they differ, "" otherwise.
template <class T>
std::string differ(const char* field, const T& a, const T& b) {
  if (a == b) return "";
  std::ostringstream s;
  s << field << " " << a << " vs " << b;
  return s.str();
}

}  // namespace

ShardSet read_shards(const std::vector<fs::path>& dirs) {
  if (dirs.empty()) throw InputError("ffibvs merge: no shard directory given");
  ShardSet set;
  std::vector<ShardInfo> infos;
  std::map<int, std::size_t> by_index;  // K -> position in dirs
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    const fs::path& dir = dirs[d];
    check_complete(dir);
    ShardInfo s = read_shard_json(dir / kShardMarker);
    const std::string name = dir.string() + ": ";
    if (s.verb != "sim" && s.verb != "faults" && s.verb != "tune")
      throw InputError(name + "a shard of ffibvs " + s.verb + ", not of ffibvs sim, faults or tune");
    if (s.verb == "faults") {
      for (const FaultShardEntry& fe : s.faults)
        if (fe.crashed_runs.size() != fe.crashes.size()) throw InputError(name + "bad crash list");
      if (s.faults.empty()) throw InputError(name + "a faults shard without fault configs");
    }
    if (s.shard.count < 1 || s.shard.index >= s.shard.count || s.shard.count > s.runs ||
        s.range.begin != shard_range(s.shard, s.runs).begin || s.range.end != shard_range(s.shard, s.runs).end)
      throw InputError(name + "mismatched shard: runs [" + std::to_string(s.range.begin) + ", " +
                       std::to_string(s.range.end) + ") are not shard " + std::to_string(s.shard.index) + "/" +
                       std::to_string(s.shard.count) + " of " + std::to_string(s.runs) + " runs");
    if (!infos.empty()) {
      const ShardInfo& f = infos.front();
      std::string diff;
      std::string files_s, files_f;
      for (const FaultShardEntry& fe : s.faults) files_s += " " + fe.file + "=" + fe.config_hash;
      for (const FaultShardEntry& fe : f.faults) files_f += " " + fe.file + "=" + fe.config_hash;
      std::string scen_s, scen_f;
      for (const std::string& x : s.scenarios) scen_s += " " + x;
      for (const std::string& x : f.scenarios) scen_f += " " + x;
      for (const std::string& x :
           {differ("verb", s.verb, f.verb), differ("runs", s.runs, f.runs), differ("seed", s.seed, f.seed),
            differ("shard count N", s.shard.count, f.shard.count), differ("--record", s.record, f.record),
            differ("--camera", s.camera, f.camera), differ("--config", s.config_file, f.config_file),
            differ("config hash", s.config_hash, f.config_hash),
            differ("tool_version", s.tool_version, f.tool_version), differ("build_id", s.build_id, f.build_id),
            differ("fault configs", files_s, files_f), differ("--stack", s.stack, f.stack),
            differ("command", s.command, f.command), differ("rate_checks", s.rate_checks, f.rate_checks),
            differ("per_run", s.per_run, f.per_run), differ("tuned config", s.tuned_config, f.tuned_config),
            differ("tuned config hash", s.tuned_hash, f.tuned_hash), differ("scenarios", scen_s, scen_f)})
        if (!x.empty()) diff += (diff.empty() ? "" : "; ") + x;
      if (!diff.empty())
        throw InputError(name + "mismatched shard: it does not belong with " + dirs.front().string() + ": " + diff +
                         " (a shard of another campaign)");
    }
    if (const auto it = by_index.find(s.shard.index); it != by_index.end())
      throw InputError(name + "duplicated shard " + std::to_string(s.shard.index) + "/" +
                       std::to_string(s.shard.count) + ": " + dirs[it->second].string() + " is shard " +
                       std::to_string(s.shard.index) + " too");
    for (int i = s.range.begin; i < std::min(s.record, s.range.end); ++i)
      if (!fs::is_directory(dir / run_dataset_name(i)))
        throw InputError(name + "partial shard: no dataset " + run_dataset_name(i) + " (shard.json records --record " +
                         std::to_string(s.record) + ")");
    by_index[s.shard.index] = d;
    infos.push_back(std::move(s));
  }
  const int n = infos.front().shard.count;
  std::string missing;
  int n_missing = 0;
  for (int k = 0; k < n; ++k)
    if (!by_index.count(k)) {
      missing += (missing.empty() ? "" : ", ") + std::to_string(k);
      ++n_missing;
    }
  if (n_missing > 0)
    throw InputError("ffibvs merge: " + std::to_string(n_missing) + " of " + std::to_string(n) +
                     " shards missing (K = " + missing + "); given " + std::to_string(dirs.size()) +
                     " shard directories, the first " + dirs.front().string());

  set.outcomes.reserve(static_cast<std::size_t>(infos.front().runs));
  set.threads_max = 1;
  for (const auto& [k, d] : by_index) {
    const ShardInfo& s = infos[d];
    if (s.verb == "faults") {
      set.fault_runs.resize(s.faults.size());
      for (std::size_t j = 0; j < s.faults.size(); ++j) {
        const FaultShardEntry& fe = s.faults[j];
        FaultRuns& all = set.fault_runs[j];
        std::vector<sim::WorldOutcome> part =
            read_outcomes_csv(dirs[d] / fault_outcomes_name(j), s.range, s.seed, fe.crashed_runs);
        all.outcomes.insert(all.outcomes.end(), part.begin(), part.end());
        all.crashed_runs.insert(all.crashed_runs.end(), fe.crashed_runs.begin(), fe.crashed_runs.end());
        all.crashes.insert(all.crashes.end(), fe.crashes.begin(), fe.crashes.end());
      }
    } else if (s.verb == "tune") {
      set.heldout_defaults.resize(s.scenarios.size());
      set.heldout_tuned.resize(s.scenarios.size());
      for (std::size_t j = 0; j < s.scenarios.size(); ++j)
        for (const bool tuned : {false, true}) {
          std::vector<sim::WorldOutcome> part =
              read_outcomes_csv(dirs[d] / heldout_outcomes_name(tuned, j), s.range, s.seed);
          std::vector<sim::WorldOutcome>& all = (tuned ? set.heldout_tuned : set.heldout_defaults)[j];
          all.insert(all.end(), part.begin(), part.end());
        }
    } else {
      std::vector<sim::WorldOutcome> part = read_outcomes_csv(dirs[d] / kOutcomesFile, s.range, s.seed);
      set.outcomes.insert(set.outcomes.end(), part.begin(), part.end());
    }
    set.dirs.push_back(dirs[d]);
    set.wall_seconds_sum += s.wall_seconds;
    set.threads_max = std::max(set.threads_max, s.threads);
    if (k == 0) set.info = s;
  }
  return set;
}

std::vector<FaultResult> merged_fault_results(const ShardSet& set, FaultMatrixOptions& options) {
  const ShardInfo& info = set.info;
  if (info.verb != "faults") throw InputError("merged_fault_results: shards of ffibvs " + info.verb);
  options.runs = info.runs;
  options.seed = info.seed;
  options.threads = set.threads_max;
  options.rate_checks = info.rate_checks;
  options.per_run = info.per_run;
  options.command = info.command;
  std::vector<fs::path> overlay;
  if (!info.stack.empty()) overlay.emplace_back(info.stack);
  std::vector<FaultResult> results;
  for (std::size_t j = 0; j < info.faults.size(); ++j) {
    const FaultShardEntry& fe = info.faults[j];
    const io::Config c = io::Config::load(fe.file, overlay);
    if (config_hash(c.text()) != fe.config_hash)
      throw InputError(fe.file + ": changed since the shards ran (config hash " + config_hash(c.text()) +
                       ", the shards' " + fe.config_hash + "; shard 0: " + set.dirs.front().string() + ")");
    const FaultConfig f = read_fault_config(c, fe.file, !info.stack.empty());
    const FaultRuns& r = set.fault_runs[j];
    results.push_back(evaluate_fault(f, r.outcomes, r.crashes, info.runs, info.rate_checks));
  }
  return results;
}

sim::MonteCarloSummary merged_summary(const ShardSet& set) {
  sim::MonteCarloSummary m = sim::summarize(set.outcomes);
  m.wall_seconds = set.wall_seconds_sum;
  m.realtime_factor = m.wall_seconds > 0.0 ? m.sim_seconds / m.wall_seconds : 0.0;
  return m;
}

void write_merged(const ShardSet& set, const sim::MonteCarloSummary& summary, io::OutputDir& out) {
  out.write("runs.csv", io::runs_csv(set.outcomes));
  const ShardInfo& info = set.info;
  const int record = std::min(info.record, info.runs);
  std::size_t k = 0;
  for (int i = 0; i < record; ++i) {
    while (!shard_range(ShardSpec{static_cast<int>(k), info.shard.count}, info.runs).contains(i)) ++k;
    const std::string name = run_dataset_name(i);
    const fs::path dest = out.add(name);
    fs::path tmp = dest;
    tmp += ".partial";  // built under its .partial name, renamed when complete
    std::error_code ec;
    fs::copy(set.dirs[k] / name, tmp, fs::copy_options::recursive, ec);
    if (ec) throw InputError(tmp.string() + ": cannot copy " + (set.dirs[k] / name).string() + ": " + ec.message());
    fs::rename(tmp, dest, ec);
    if (ec) throw InputError(dest.string() + ": cannot rename from " + tmp.string() + ": " + ec.message());
  }
  const nlohmann::json j =
      io::sim_summary_json(summary, io::SimRunInfo{info.seed, set.threads_max, info.config_file, info.tool_version});
  out.commit(j.dump(2) + "\n");  // last: marks completion
}

}  // namespace ffibvs::campaign
