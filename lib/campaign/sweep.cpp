#include "campaign/sweep.hpp"

#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "formats/json_number.hpp"

namespace ffibvs::campaign {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

[[noreturn]] void fail_at(const std::string& file, int line, const std::string& what) {
  throw io::ConfigError(file + ":" + std::to_string(line) + ": " + what);
}

std::string quote_toml_string(const std::string& s) {
  std::string q = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"') q += "\\\"";
    else if (ch == '\\') q += "\\\\";
    else if (c < 0x20 || c == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      q += b;
    } else q += ch;
  }
  return q + "\"";
}

bool bare_key(std::string_view k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

/// A TOML value as a TOML literal and as JSON; a date/time is refused.
void convert(const toml::node& n, const std::string& file, std::string& toml_text, json& j) {
  if (const auto* v = n.as_integer()) {
    toml_text = std::to_string(v->get());
    j = v->get();
  } else if (const auto* f = n.as_floating_point()) {
    const double d = f->get();
    if (std::isnan(d)) toml_text = "nan";
    else if (std::isinf(d)) toml_text = d > 0 ? "inf" : "-inf";
    else {
      char b[64];
      const auto r = std::to_chars(b, b + sizeof b, d);
      toml_text.assign(b, r.ptr);
      if (toml_text.find_first_of(".eE") == std::string::npos) toml_text += ".0";
    }
    j = io::json_number(d);
  } else if (const auto* b = n.as_boolean()) {
    toml_text = b->get() ? "true" : "false";
    j = b->get();
  } else if (const auto* s = n.as_string()) {
    toml_text = quote_toml_string(s->get());
    j = s->get();
  } else if (const auto* a = n.as_array()) {
    toml_text = "[";
    j = json::array();
    for (std::size_t i = 0; i < a->size(); ++i) {
      std::string t;
      json e;
      convert(*a->get(i), file, t, e);
      toml_text += (i ? ", " : "") + t;
      j.push_back(std::move(e));
    }
    toml_text += "]";
  } else if (const auto* t = n.as_table()) {
    toml_text = "{";
    j = json::object();
    bool first = true;
    for (const auto& [k, v] : *t) {
      std::string vt;
      json e;
      convert(v, file, vt, e);
      const std::string key(k.str());
      toml_text += std::string(first ? " " : ", ") + (bare_key(key) ? key : quote_toml_string(key)) + " = " + vt;
      j[key] = std::move(e);
      first = false;
    }
    toml_text += first ? "}" : " }";
  } else {
    fail_at(file, line_of(n), "a date/time value cannot be swept");
  }
}

SweepValue make_value(const toml::node& n, const std::string& file, int line) {
  SweepValue v;
  convert(n, file, v.toml, v.json);
  v.line = line;
  return v;
}

/// A swept key must be a dotted path of bare keys, not `base`.
void check_key(const std::string& key, const std::string& file, int line) {
  static const std::regex dotted("[A-Za-z0-9_-]+(\\.[A-Za-z0-9_-]+)*");
  if (!std::regex_match(key, dotted))
    fail_at(file, line, "key = \"" + key + "\": a dotted config key (e.g. world.ship_b.sea_state); an element "
                        "of an array of tables (a[3].b) cannot be swept, sweep the whole array");
  if (key == "base") fail_at(file, line, "key = \"base\": the base is [sweep] base, it cannot be swept");
}

/// Refuses a key given twice, or one inside another (world.wind and world.wind.mean_W_mps).
void check_distinct(const std::vector<std::pair<std::string, int>>& keys, const std::string& file) {
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const std::string& a = keys[i].first;
      const std::string& b = keys[j].first;
      if (a == b) fail_at(file, keys[i].second, a + ": swept twice (also line " + std::to_string(keys[j].second) + ")");
      const auto inside = [](const std::string& in, const std::string& out) {
        return in.size() > out.size() && in.compare(0, out.size(), out) == 0 && in[out.size()] == '.';
      };
      if (inside(a, b) || inside(b, a))
        fail_at(file, keys[i].second, a + ": overlaps " + b + " (line " + std::to_string(keys[j].second) +
                                          "): sweep one or the other");
    }
}

/// The leaves of a cell table, dotted, in the file's order.
void flatten(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) flatten(*sub, key, out);
    else out.emplace_back(key, &v);
  }
}

std::int64_t integer_at(const toml::table& t, const char* key, const std::string& file, int table_line,
                        bool required, std::int64_t fallback) {
  const toml::node* n = t.get(key);
  if (!n) {
    if (required) fail_at(file, table_line, std::string("[sweep] ") + key + " is missing");
    return fallback;
  }
  const auto* v = n->as_integer();
  if (!v) fail_at(file, line_of(*n), std::string("sweep.") + key + ": expected an integer");
  return v->get();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csv_number(const json& j) {
  if (!j.is_number()) return "nan";
  if (j.is_number_integer()) return std::to_string(j.get<long long>());
  char b[64];
  std::snprintf(b, sizeof b, "%.6f", j.get<double>());
  return b;
}

std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string SweepCell::name() const {
  char b[32];
  std::snprintf(b, sizeof b, "cell_%04d", index);
  return b;
}

SweepSpec parse_sweep(std::string_view text, const std::string& file, const fs::path& dir) {
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    fail_at(file, static_cast<int>(e.source().begin.line), "TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& [k, v] : root)
    if (k.str() != "sweep") fail_at(file, line_of(v), "unknown key " + std::string(k.str()) + " (a sweep file has only [sweep], docs/sweep.md)");
  const toml::table* sw = root["sweep"].as_table();
  if (!sw) throw io::ConfigError(file + ": no [sweep] table (docs/sweep.md)");
  const int sw_line = line_of(*sw);
  static const std::set<std::string> known{"base", "runs", "seed", "shards", "axis", "cell", "description"};
  for (const auto& [k, v] : *sw)
    if (!known.count(std::string(k.str()))) fail_at(file, line_of(v), "unknown key sweep." + std::string(k.str()));

  SweepSpec s;
  s.file = file;
  const toml::node* base = sw->get("base");
  if (!base) fail_at(file, sw_line, "[sweep] base is missing: the scenario config every cell starts from");
  if (!base->as_string() || base->as_string()->get().empty())
    fail_at(file, line_of(*base), "sweep.base: expected the path of a config file (a string)");
  s.base = (dir / base->as_string()->get()).lexically_normal();

  const std::int64_t runs = integer_at(*sw, "runs", file, sw_line, true, 0);
  if (runs < 1 || runs > 1000000)
    fail_at(file, line_of(*sw->get("runs")), "sweep.runs = " + std::to_string(runs) + ": allowed 1..1000000");
  s.runs = static_cast<int>(runs);
  const std::int64_t seed = integer_at(*sw, "seed", file, sw_line, false, 1);
  if (seed < 0) fail_at(file, line_of(*sw->get("seed")), "sweep.seed = " + std::to_string(seed) + ": allowed >= 0");
  s.seed = static_cast<std::uint64_t>(seed);
  const std::int64_t shards = integer_at(*sw, "shards", file, sw_line, false, 1);
  if (shards < 1 || shards > runs)
    fail_at(file, line_of(*sw->get("shards")),
            "sweep.shards = " + std::to_string(shards) + ": allowed 1..runs (" + std::to_string(runs) + ")");
  s.shards = static_cast<int>(shards);
  if (const toml::node* d = sw->get("description"); d && !d->is_string())
    fail_at(file, line_of(*d), "sweep.description: expected a string");

  const toml::node* axis = sw->get("axis");
  const toml::node* cell = sw->get("cell");
  if (axis && cell)
    fail_at(file, line_of(*cell), "[[sweep.cell]] and [[sweep.axis]] in one sweep: a sweep is a grid or a list");
  if (!axis && !cell) fail_at(file, sw_line, "no [[sweep.axis]] (a grid) and no [[sweep.cell]] (a list of cells)");

  std::vector<std::pair<std::string, int>> keys;
  if (axis) {
    const toml::array* axes = axis->as_array();
    if (!axes || !axes->is_array_of_tables()) fail_at(file, line_of(*axis), "sweep.axis: expected [[sweep.axis]] tables");
    for (const toml::node& an : *axes) {
      const toml::table& a = *an.as_table();
      const int aline = line_of(a);
      for (const auto& [k, v] : a)
        if (k.str() != "key" && k.str() != "values")
          fail_at(file, line_of(v), "unknown key sweep.axis." + std::string(k.str()) + " (an axis has key and values)");
      const toml::node* kn = a.get("key");
      if (!kn || !kn->as_string()) fail_at(file, kn ? line_of(*kn) : aline, "sweep.axis: key = \"<config key>\" is missing");
      SweepAxis ax;
      ax.key = kn->as_string()->get();
      ax.line = line_of(*kn);
      check_key(ax.key, file, ax.line);
      const toml::node* vn = a.get("values");
      if (!vn) fail_at(file, ax.line, ax.key + ": the axis has no values");
      const toml::array* vals = vn->as_array();
      if (!vals) fail_at(file, line_of(*vn), ax.key + ": values must be an array");
      if (vals->empty()) fail_at(file, line_of(*vn), ax.key + ": values = []: an axis needs at least one value");
      for (const toml::node& v : *vals) {
        SweepValue sv = make_value(v, file, line_of(v) > 0 ? line_of(v) : line_of(*vn));
        for (const SweepValue& o : ax.values)
          if (o.toml == sv.toml) fail_at(file, sv.line, ax.key + ": value " + sv.toml + " given twice");
        ax.values.push_back(std::move(sv));
      }
      keys.emplace_back(ax.key, ax.line);
      s.axes.push_back(std::move(ax));
    }
    check_distinct(keys, file);
    std::size_t n = 1;
    for (const SweepAxis& a : s.axes) {
      n *= a.values.size();
      if (n > 1000000) fail_at(file, a.line, "more than 1000000 cells");
    }
    for (std::size_t i = 0; i < n; ++i) {
      SweepCell c;
      c.index = static_cast<int>(i);
      c.seed = s.seed;
      c.runs = s.runs;
      std::size_t rest = i;
      std::vector<std::size_t> idx(s.axes.size());
      for (std::size_t a = s.axes.size(); a-- > 0;) {  // last axis fastest
        idx[a] = rest % s.axes[a].values.size();
        rest /= s.axes[a].values.size();
      }
      for (std::size_t a = 0; a < s.axes.size(); ++a) c.assignments.push_back({s.axes[a].key, s.axes[a].values[idx[a]], s.axes[a].line});
      s.cells.push_back(std::move(c));
    }
  } else {
    s.grid = false;
    const toml::array* cells = cell->as_array();
    if (!cells || !cells->is_array_of_tables()) fail_at(file, line_of(*cell), "sweep.cell: expected [[sweep.cell]] tables");
    for (const toml::node& cn : *cells) {
      const toml::table& t = *cn.as_table();
      std::vector<std::pair<std::string, const toml::node*>> leaves;
      flatten(t, "", leaves);
      if (leaves.empty()) fail_at(file, line_of(t), "[[sweep.cell]] " + std::to_string(s.cells.size()) + " sets no key");
      std::stable_sort(leaves.begin(), leaves.end(), [](const auto& a, const auto& b) {
        const auto& sa = a.second->source().begin;
        const auto& sb = b.second->source().begin;
        return sa.line != sb.line ? sa.line < sb.line : sa.column < sb.column;
      });
      SweepCell c;
      c.index = static_cast<int>(s.cells.size());
      c.seed = s.seed;
      c.runs = s.runs;
      std::vector<std::pair<std::string, int>> ck;
      for (const auto& [key, node] : leaves) {
        const int line = line_of(*node);
        check_key(key, file, line);
        ck.emplace_back(key, line);
        c.assignments.push_back({key, make_value(*node, file, line), line});
      }
      check_distinct(ck, file);
      // Pseudo-axes: keys and values in order of first appearance.
      for (const SweepAssignment& as : c.assignments) {
        auto it = std::find_if(s.axes.begin(), s.axes.end(), [&](const SweepAxis& a) { return a.key == as.key; });
        if (it == s.axes.end()) {
          s.axes.push_back({as.key, {}, as.value.line});
          it = s.axes.end() - 1;
        }
        if (std::none_of(it->values.begin(), it->values.end(), [&](const SweepValue& v) { return v.toml == as.value.toml; }))
          it->values.push_back(as.value);
      }
      s.cells.push_back(std::move(c));
    }
  }
  return s;
}

SweepSpec load_sweep(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw io::ConfigError(file.string() + ": no such sweep file");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream t;
  t << in.rdbuf();
  if (!in && !in.eof()) throw io::ConfigError(file.string() + ": cannot read the sweep file");
  return parse_sweep(t.str(), file.string(), fs::absolute(file).parent_path());
}

std::vector<int> grid_coordinates(const SweepSpec& s, int cell) {
  std::vector<int> idx(s.axes.size());
  int rest = cell;
  for (std::size_t a = s.axes.size(); a-- > 0;) {
    const int n = static_cast<int>(s.axes[a].values.size());
    idx[a] = rest % n;
    rest /= n;
  }
  return idx;
}

std::string cell_config_text(const SweepSpec& s, const SweepCell& c) {
  std::string t = "# " + c.name() + " of the sweep " + s.file + " (ffibvs sweep; seeds " + std::to_string(c.seed) +
                  ".." + std::to_string(c.seed + static_cast<std::uint64_t>(c.runs) - 1) + ")\n";
  t += "base = " + quote_toml_string(s.base.string()) + "\n";
  for (const SweepAssignment& a : c.assignments) t += a.key + " = " + a.value.toml + "\n";
  return t;
}

int cell_assignment_at_line(const SweepCell& c, int line) {
  const int i = line - 3;
  return i >= 0 && i < static_cast<int>(c.assignments.size()) ? i : -1;
}

io::ScenarioConfig load_cell_config(const SweepSpec& s, const SweepCell& c, const fs::path& cell_file) {
  try {
    const io::Config cfg = io::Config::load(cell_file);
    return io::read_scenario_config(cfg);
  } catch (const io::ConfigError& e) {
    const std::string prefix = cell_file.string() + ":";
    std::istringstream in(e.what());
    std::string line, out;
    bool mapped = false;
    while (std::getline(in, line)) {
      std::string l = line;
      const auto at = l.find(prefix);
      if (at != std::string::npos) {
        std::size_t end = at + prefix.size();
        int n = 0;
        while (end < l.size() && std::isdigit(static_cast<unsigned char>(l[end]))) n = n * 10 + (l[end++] - '0');
        const int i = cell_assignment_at_line(c, n);
        if (i >= 0) {
          const SweepAssignment& a = c.assignments[static_cast<std::size_t>(i)];
          const bool unknown = l.compare(end, 14, ": unknown key ") == 0;
          l = l.substr(0, at) + s.file + ":" + std::to_string(unknown ? a.key_line : a.value.line) + l.substr(end) +
              " [" + c.name() + ": " +
              a.key + " = " + a.value.toml + "]";
          mapped = true;
        }
      }
      out += (out.empty() ? "" : "\n") + l;
    }
    if (mapped) throw io::ConfigError(out);
    std::string what;
    for (const SweepAssignment& a : c.assignments) what += (what.empty() ? "" : ", ") + a.key + " = " + a.value.toml;
    throw io::ConfigError(s.file + ": " + c.name() + " (" + what + "): " + e.what());
  }
}

void check_sweep_cells(const SweepSpec& s) {
  std::string tmpl = (fs::temp_directory_path() / "ffibvs-sweep-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw InputError(tmpl + ": cannot create a temporary directory to check the cells");
  const fs::path dir = tmpl;
  struct Remove {
    fs::path d;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  } remove{dir};
  for (const SweepCell& c : s.cells) {
    const fs::path f = dir / (c.name() + ".toml");
    {
      std::ofstream o(f, std::ios::binary);
      o << cell_config_text(s, c);
      if (!o) throw InputError(f.string() + ": cannot write");
    }
    (void)load_cell_config(s, c, f);
  }
}

SlurmTask slurm_task(int task, int shards) { return {task / shards, task % shards}; }

int slurm_task_count(const SweepSpec& s) { return static_cast<int>(s.cells.size()) * s.shards; }

namespace {
std::string sbatch_header(const SlurmOptions& o, const std::string& job, const std::string& log) {
  std::string t = "#!/bin/bash\n";
  t += "#SBATCH --job-name=" + job + "\n";
  t += "#SBATCH --output=" + (o.out_dir / "logs" / log).string() + "\n";
  t += "#SBATCH --cpus-per-task=" + std::to_string(o.cpus) + "\n";
  t += "#SBATCH --time=" + o.time + "\n";
  if (!o.partition.empty()) t += "#SBATCH --partition=" + o.partition + "\n";
  return t;
}
}  // namespace

std::string slurm_array_script(const SweepSpec& s, const SlurmOptions& o) {
  std::string t = sbatch_header(o, "ffibvs-sweep", "sim_%A_%a.out");
  t += "#SBATCH --array=0-" + std::to_string(slurm_task_count(s) - 1) + "\n";
  t += "# Written by `ffibvs sweep --slurm` for " + s.file + " (docs/sweep.md): " + std::to_string(s.cells.size()) +
       " cells x " + std::to_string(s.shards) + " shards; task t runs shard t % SHARDS of cell t / SHARDS.\n";
  t += "set -euo pipefail\n";
  t += "FFIBVS=" + sh_quote(o.ffibvs.string()) + "\n";
  t += "DIR=" + sh_quote(o.out_dir.string()) + "\n";
  t += "SHARDS=" + std::to_string(s.shards) + "\n";
  t += "RUNS=" + std::to_string(s.runs) + "\n";
  t += "SEED=" + std::to_string(s.seed) + "\n";
  t += "task=${SLURM_ARRAY_TASK_ID:?run this script with sbatch (a job array task)}\n";
  t += "cell=$(( task / SHARDS ))\n";
  t += "shard=$(( task % SHARDS ))\n";
  t += "printf -v cell_name 'cell_%04d' \"$cell\"\n";
  t += "printf -v shard_name 'shard_%03d' \"$shard\"\n";
  t += "mkdir -p \"$DIR/shards/$cell_name\"\n";
  t += "exec \"$FFIBVS\" sim --config \"$DIR/cells/$cell_name.toml\" --runs \"$RUNS\" --seed \"$SEED\" \\\n"
       "  --shard \"$shard/$SHARDS\" --threads \"${SLURM_CPUS_PER_TASK:-1}\" --record 0 --force \\\n"
       "  --out \"$DIR/shards/$cell_name/$shard_name\"\n";
  return t;
}

std::string slurm_merge_script(const SweepSpec& s, const SlurmOptions& o) {
  std::string t = sbatch_header(o, "ffibvs-sweep-merge", "merge_%j.out");
  t += "# Written by `ffibvs sweep --slurm` for " + s.file + " (docs/sweep.md): merges each cell's shards, then "
       "collects sweep.json and sweep.csv.\n";
  t += "set -euo pipefail\n";
  t += "FFIBVS=" + sh_quote(o.ffibvs.string()) + "\n";
  t += "DIR=" + sh_quote(o.out_dir.string()) + "\n";
  t += "SWEEP=" + sh_quote(o.sweep_file.string()) + "\n";
  t += "CELLS=" + std::to_string(s.cells.size()) + "\n";
  t += "SHARDS=" + std::to_string(s.shards) + "\n";
  t += "for (( cell = 0; cell < CELLS; cell++ )); do\n";
  t += "  printf -v cell_name 'cell_%04d' \"$cell\"\n";
  t += "  shard_dirs=()\n";
  t += "  for (( k = 0; k < SHARDS; k++ )); do\n";
  t += "    printf -v shard_name 'shard_%03d' \"$k\"\n";
  t += "    shard_dirs+=(\"$DIR/shards/$cell_name/$shard_name\")\n";
  t += "  done\n";
  t += "  \"$FFIBVS\" merge \"${shard_dirs[@]}\" --out \"$DIR/$cell_name\"\n";
  t += "done\n";
  t += "exec \"$FFIBVS\" sweep --config \"$SWEEP\" --collect \"$DIR\"\n";
  return t;
}

std::string slurm_submit_script(const SlurmOptions& o) {
  std::string t = "#!/bin/bash\n";
  t += "# Written by `ffibvs sweep --slurm` (docs/sweep.md): the shard array, then the merge when every task succeeded.\n";
  t += "set -euo pipefail\n";
  t += "cd " + sh_quote(o.out_dir.string()) + "\n";
  t += "mkdir -p logs\n";
  t += "jid=$(sbatch --parsable sweep.sbatch)\n";
  t += "jid=${jid%%;*}\n";
  t += "mid=$(sbatch --parsable --dependency=afterok:$jid merge.sbatch)\n";
  t += "echo \"submitted: array job $jid, merge job ${mid%%;*} (after $jid succeeds)\"\n";
  return t;
}

void check_cell_summary(const SweepCell& c, const json& summary, const std::string& where) {
  if (!summary.is_object()) throw InputError(where + ": not a JSON object");
  const auto runs = summary.find("runs");
  if (runs == summary.end() || !runs->is_number_integer() || runs->get<long long>() != c.runs)
    throw InputError(where + ": runs = " + (runs == summary.end() ? std::string("(missing)") : runs->dump()) +
                     ", the sweep's " + c.name() + " has " + std::to_string(c.runs) + " runs");
  const auto seed = summary.find("seed");
  if (seed == summary.end() || !seed->is_number_unsigned() || seed->get<std::uint64_t>() != c.seed)
    throw InputError(where + ": seed = " + (seed == summary.end() ? std::string("(missing)") : seed->dump()) +
                     ", the sweep's " + c.name() + " starts at seed " + std::to_string(c.seed));
}

std::string sweep_json(const SweepSpec& s, const std::vector<json>& summaries) {
  json j;
  j["sweep_file"] = s.file;
  j["base"] = s.base.string();
  j["form"] = s.grid ? "grid" : "list";
  j["runs"] = s.runs;
  j["seed"] = s.seed;
  j["seed_last"] = s.seed + static_cast<std::uint64_t>(s.runs) - 1;
  j["shards"] = s.shards;
  j["axes"] = json::array();
  for (const SweepAxis& a : s.axes) {
    json ax{{"key", a.key}, {"values", json::array()}, {"values_toml", json::array()}};
    for (const SweepValue& v : a.values) {
      ax["values"].push_back(v.json);
      ax["values_toml"].push_back(v.toml);
    }
    j["axes"].push_back(std::move(ax));
  }
  j["cells"] = json::array();
  for (const SweepCell& c : s.cells) {
    json cj;
    cj["name"] = c.name();
    cj["index"] = c.index;
    cj["assignments"] = json::object();
    cj["assignments_toml"] = json::object();
    for (const SweepAssignment& a : c.assignments) {
      cj["assignments"][a.key] = a.value.json;
      cj["assignments_toml"][a.key] = a.value.toml;
    }
    if (s.grid) cj["grid"] = grid_coordinates(s, c.index);
    cj["seed"] = c.seed;
    cj["seed_last"] = c.seed + static_cast<std::uint64_t>(c.runs) - 1;
    const json& m = summaries.at(static_cast<std::size_t>(c.index));
    for (const char* k : kSweepStatistics) cj[k] = m.contains(k) ? m.at(k) : json(nullptr);
    j["cells"].push_back(std::move(cj));
  }
  return j.dump(2) + "\n";
}

std::string sweep_csv(const SweepSpec& s, const std::vector<json>& summaries) {
  std::string t = "cell";
  for (const SweepAxis& a : s.axes) {
    t += ',';
    t += csv_field(a.key);
  }
  t += ",seed_first,seed_last,runs,successes,success_rate,ci95_low,ci95_high,touchdown_error_mean_m,"
       "touchdown_error_p95_m,touchdown_vz_rel_p95_mps,timeouts\n";
  for (const SweepCell& c : s.cells) {
    const json& m = summaries.at(static_cast<std::size_t>(c.index));
    const auto num = [&](const char* k) { return csv_number(m.contains(k) ? m.at(k) : json(nullptr)); };
    t += c.name();
    for (const SweepAxis& a : s.axes) {
      const auto it = std::find_if(c.assignments.begin(), c.assignments.end(),
                                   [&](const SweepAssignment& x) { return x.key == a.key; });
      t += ',';
      t += it == c.assignments.end() ? std::string("base") : csv_field(it->value.toml);
    }
    const json ci = m.value("success_rate_ci95", json::array());
    const std::vector<std::string> fields{
        std::to_string(c.seed), std::to_string(c.seed + static_cast<std::uint64_t>(c.runs) - 1), num("runs"),
        num("successes"), num("success_rate"), csv_number(ci.size() == 2 ? ci[0] : json(nullptr)),
        csv_number(ci.size() == 2 ? ci[1] : json(nullptr)), num("touchdown_error_mean_m"),
        num("touchdown_error_p95_m"), num("touchdown_vz_rel_p95_mps"), num("timeouts")};
    for (const std::string& f : fields) {
      t += ',';
      t += f;
    }
    t += '\n';
  }
  return t;
}

}  // namespace ffibvs::campaign
