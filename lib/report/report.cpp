#include "report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/error.hpp"
#include "io/config.hpp"
#include "formats/dataset_reader.hpp"
#include "formats/output_dir.hpp"
#include "formats/log_format.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "report/subprocess.hpp"
#include "stats/statistics.hpp"

namespace ffibvs::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kPlotScript = "report_plots.py";

std::string read_text(const fs::path& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw InputError(file.string() + ": cannot read");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

json read_json(const fs::path& file) {
  try {
    return json::parse(read_text(file));
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": not valid JSON: " + e.what());
  }
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

/// A CSV file as header + rows of cells (no quoting: the project's CSVs have none).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(std::string_view name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
  std::string cell(std::size_t row, std::string_view name) const {
    const int c = col(name);
    if (c < 0 || static_cast<std::size_t>(c) >= rows[row].size()) return "";
    return rows[row][static_cast<std::size_t>(c)];
  }
};

Csv read_csv(const fs::path& file) {
  std::istringstream in(read_text(file));
  Csv csv;
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    while (true) {
      const std::size_t end = l.find(',', start);
      cells.push_back(l.substr(start, end == std::string::npos ? std::string::npos : end - start));
      if (end == std::string::npos) break;
      start = end + 1;
    }
    return cells;
  };
  bool first = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (first) csv.header = split(line);
    else csv.rows.push_back(split(line));
    first = false;
  }
  return csv;
}

std::string fmt(double v, int digits = 2) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string fmt_json(const json& j, const char* key, int digits = 2) {
  if (!j.contains(key) || !j[key].is_number()) return "n/a";
  return fmt(j[key].get<double>(), digits);
}

/// The recorded dataset directories of a sim output (run_XXXX with meta.json), sorted.
std::vector<fs::path> recorded_datasets(const fs::path& run_dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && name.rfind("run_", 0) == 0 && is_file(e.path() / io::logfmt::kMetaFile))
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The run's configuration, as far as it can be recovered: a dataset's meta.json carries the
/// full text; else the config_file named in summary.json, if it still exists.
struct RunConfig {
  std::optional<io::Config> config;
  std::string origin;  ///< where it came from, for the report
};

RunConfig find_config(const std::optional<fs::path>& dataset, const json& summary) {
  RunConfig rc;
  if (dataset) {
    const json meta = read_json(*dataset / io::logfmt::kMetaFile);
    if (meta.contains("config") && meta["config"].is_string() && !meta["config"].get<std::string>().empty()) {
      rc.config = io::Config::parse(meta["config"].get<std::string>(), (*dataset / "meta.json").string());
      rc.origin = "the config text recorded in " + dataset->filename().string() + "/meta.json";
      return rc;
    }
  }
  if (summary.contains("config_file") && summary["config_file"].is_string()) {
    const fs::path f = summary["config_file"].get<std::string>();
    if (is_file(f)) {
      rc.config = io::Config::load(f);
      rc.origin = f.string();
    }
  }
  return rc;
}

/// Model A with Table 1 unscaled at the paper's 10 kn: the paper's simulation scenario.
bool is_paper_scenario(const sim::WorldParams& w) {
  if (w.ship_model != sim::ShipModel::TableA) return false;
  if (std::abs(w.ship_a.speed_mps - PaperNumbers::kShipSpeed_mps) > 0.01) return false;
  const sim::TableMotionParams ref = sim::TableMotionParams::paper_table1();
  for (std::size_t d = 0; d < ref.dof.size(); ++d)
    for (std::size_t k = 0; k < ref.dof[d].size(); ++k) {
      const auto& a = w.ship_a.dof[d][k];
      const auto& b = ref.dof[d][k];
      if (std::abs(a.amplitude - b.amplitude) > 1e-9 * (1.0 + std::abs(b.amplitude)) ||
          std::abs(a.period_s - b.period_s) > 1e-9 * (1.0 + b.period_s))
        return false;
    }
  return true;
}

std::string pad_csv_text(const pad::PadLayout& pad) {
  std::string s = "id,level,slot,x_D_m,y_D_m,size_m\n";
  char b[160];
  for (const auto& t : pad.tags) {
    std::snprintf(b, sizeof b, "%d,%d,%d,%.9g,%.9g,%.9g\n", t.id, t.level, t.slot, t.centre_D_m.x(),
                  t.centre_D_m.y(), t.size_m);
    s += b;
  }
  return s;
}

std::string quote_cmd(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

/// Runs the plot script; on failure throws with its name, status and stderr.
std::vector<ReportFigure> run_plots(const PythonFound& py, const fs::path& plots_dir, const fs::path& context,
                                    const fs::path& out_dir) {
  const fs::path script = plots_dir / kPlotScript;
  if (!is_file(script))
    throw InputError(script.string() + ": plot script not found (the report needs the repository's scripts/plots)");
  const std::vector<std::string> argv{py.path, script.string(), "--context", context.string()};
  const ProcessResult r = run_process(argv, {"MPLBACKEND=Agg", "PYTHONDONTWRITEBYTECODE=1"});
  if (!r.ok()) {
    std::string err = r.err.size() > 6000 ? "...\n" + r.err.substr(r.err.size() - 6000) : r.err;
    throw std::runtime_error(std::string(kPlotScript) + " failed (" + r.status_text() + ")\n  command: " +
                             quote_cmd(argv) + "\n  its stderr:\n" + err);
  }
  const fs::path manifest = out_dir / "figures.json";
  if (!is_file(manifest)) throw std::runtime_error(std::string(kPlotScript) + " wrote no figures.json");
  const json m = read_json(manifest);
  std::vector<ReportFigure> figs;
  for (const auto& f : m.at("figures")) {
    ReportFigure g;
    g.file = f.at("file").get<std::string>();
    g.section = f.value("section", "");
    g.title = f.value("title", g.file);
    g.caption = f.value("caption", "");
    g.width_px = f.value("width_px", 0);
    g.height_px = f.value("height_px", 0);
    if (!is_file(out_dir / g.file))
      throw std::runtime_error(std::string(kPlotScript) + ": listed " + g.file + " but did not write it");
    figs.push_back(g);
  }
  return figs;
}

void append_figures(std::string& md, const std::vector<ReportFigure>& figs) {
  std::string section;
  for (const auto& f : figs) {
    if (f.section != section) {
      section = f.section;
      md += "\n## " + section + "\n";
    }
    md += "\n### " + f.title + "\n\n![" + f.title + "](" + f.file + ")\n\n" + f.caption + "\n";
  }
}

std::string md_row(std::initializer_list<std::string> cells) {
  std::string s = "|";
  for (const auto& c : cells) s += " " + c + " |";
  return s + "\n";
}

/// summary.json's success_rate_ci95, or (a summary written before it existed) the same interval
/// computed from its runs and successes.
stats::RateInterval success_interval(const json& s) {
  const json* ci = s.contains("success_rate_ci95") ? &s["success_rate_ci95"] : nullptr;
  if (ci && ci->is_array() && ci->size() == 2 && (*ci)[0].is_number() && (*ci)[1].is_number())
    return {(*ci)[0].get<double>(), (*ci)[1].get<double>()};
  const int runs = s.value("runs", 0);
  return stats::clopper_pearson(std::clamp(s.value("successes", 0), 0, std::max(runs, 0)), std::max(runs, 0));
}

/// The summary table of a sim output, with the paper's column when the scenario is the paper's.
std::string sim_summary_table(const json& s, bool paper, double ship_speed_mps) {
  const auto P = [paper](const std::string& v) { return paper ? v : std::string(); };
  std::string md;
  if (paper) {
    md += md_row({"quantity", "ours", "paper (simulation, SS4)"});
    md += "|---|---|---|\n";
  } else {
    md += md_row({"quantity", "ours"});
    md += "|---|---|\n";
  }
  const auto row = [&](const std::string& q, const std::string& ours, const std::string& theirs) {
    md += paper ? md_row({q, ours, theirs}) : md_row({q, ours});
  };
  const int runs = s.value("runs", 0);
  row("runs", std::to_string(runs), P(std::to_string(PaperNumbers::kRuns)));
  row("successful landings", std::to_string(s.value("successes", 0)) + " (" +
                                 fmt(100.0 * s.value("success_rate", 0.0), 0) + " %)", P("— (no criterion given)"));
  const stats::RateInterval ci = success_interval(s);
  row("success rate, 95 % interval (Clopper–Pearson)",
      "[" + fmt(100.0 * ci.low, 1) + " %, " + fmt(100.0 * ci.high, 1) + " %]", P("—"));
  row("touchdowns (in Landing state)", std::to_string(s.value("touchdowns", 0)) + " (" +
                                           std::to_string(s.value("touchdowns_in_landing_state", 0)) + ")",
      P("10 (a touchdown error for each run)"));
  row("sea / deck collisions / timeouts", std::to_string(s.value("sea", 0)) + " / " +
                                              std::to_string(s.value("deck_collisions", 0)) + " / " +
                                              std::to_string(s.value("timeouts", 0)), P("—"));
  if (s.contains("wave_offs"))
    row("wave-offs (runs with one or more)", std::to_string(s.value("wave_offs", 0)) + " (" +
                                                std::to_string(s.value("runs_with_wave_off", 0)) + ")", P("— (none in its procedure)"));
  row("touchdown error, mean [m]", fmt_json(s, "touchdown_error_mean_m"), P(fmt(PaperNumbers::kTouchdownMean_m)));
  row("touchdown error, std [m]", fmt_json(s, "touchdown_error_std_m"), P(fmt(PaperNumbers::kTouchdownStd_m)));
  row("touchdown error, max [m]", fmt_json(s, "touchdown_error_max_m"), P(fmt(PaperNumbers::kTouchdownMax_m)));
  row("touchdown error, p50 / p95 / p99 [m]", fmt_json(s, "touchdown_error_p50_m") + " / " +
                                                  fmt_json(s, "touchdown_error_p95_m") + " / " +
                                                  fmt_json(s, "touchdown_error_p99_m"), P("—"));
  row("max vertical speed rel. deck [m/s]", fmt_json(s, "touchdown_vz_rel_max_mps"), P("—"));
  row("vertical speed rel. deck \\|vz_rel\\|, p50 / p95 / p99 [m/s]",
      fmt_json(s, "touchdown_vz_rel_p50_mps") + " / " + fmt_json(s, "touchdown_vz_rel_p95_mps") + " / " +
          fmt_json(s, "touchdown_vz_rel_p99_mps"),
      P("—"));
  row("mean time to land [s]", fmt_json(s, "mean_time_to_land_s", 1), P("—"));
  row("ship speed [m/s]", fmt(ship_speed_mps), P(fmt(PaperNumbers::kShipSpeed_mps)));
  return md;
}

std::string runs_table(const Csv& runs) {
  std::string md = md_row({"run", "seed", "termination", "success", "t touchdown [s]", "x_D [m]", "y_D [m]",
                           "error [m]", "vz rel [m/s]", "holds", "risings", "resets"});
  md += "|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  const auto num = [](const std::string& c, int d) {
    if (c.empty()) return std::string("—");
    char* end = nullptr;
    const double v = std::strtod(c.c_str(), &end);
    return end == c.c_str() || !std::isfinite(v) ? std::string("—") : fmt(v, d);
  };
  for (std::size_t i = 0; i < runs.rows.size(); ++i)
    md += md_row({runs.cell(i, "run"), runs.cell(i, "seed"), runs.cell(i, "termination"),
                  runs.cell(i, "success") == "1" ? "yes" : "no", num(runs.cell(i, "t_touchdown_s"), 1),
                  num(runs.cell(i, "touchdown_x_D_m"), 2), num(runs.cell(i, "touchdown_y_D_m"), 2),
                  num(runs.cell(i, "touchdown_error_m"), 2), num(runs.cell(i, "vz_rel_mps"), 2),
                  runs.cell(i, "holds"), runs.cell(i, "risings"), runs.cell(i, "resets")});
  return md;
}

std::string touchdown_table(const json& td) {
  std::string md = md_row({"quantity", "value"}) + "|---|---|\n";
  md += md_row({"termination", td.value("termination", "?")});
  md += md_row({"success", td.value("success", false) ? "yes" : "no"});
  md += md_row({"touchdown in Landing state", td.value("in_landing_state", false) ? "yes" : "no"});
  md += md_row({"time of touchdown [s]", fmt_json(td, "t_touchdown_s", 1)});
  md += md_row({"touchdown point x_D, y_D [m]", fmt_json(td, "touchdown_x_D_m") + ", " + fmt_json(td, "touchdown_y_D_m")});
  md += md_row({"touchdown error [m]", fmt_json(td, "touchdown_error_m")});
  md += md_row({"vertical speed rel. deck [m/s]", fmt_json(td, "vz_rel_mps")});
  return md;
}

// Scalars of a JSON document as a two-column table, nested keys dotted ("nis_gps.mean"); arrays
// and long texts (Ceres full reports) are left out.
void flatten(const json& j, const std::string& prefix, std::string& md, int depth) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const json& v = it.value();
    if (v.is_object() && depth < 3) flatten(v, key, md, depth + 1);
    else if (v.is_number_integer() || v.is_boolean()) md += md_row({"`" + key + "`", v.dump()});
    else if (v.is_number()) {
      char b[64];
      std::snprintf(b, sizeof b, "%.6g", v.get<double>());
      md += md_row({"`" + key + "`", b});
    } else if (v.is_string() && v.get<std::string>().size() <= 100 && v.get<std::string>().find('\n') == std::string::npos)
      md += md_row({"`" + key + "`", v.get<std::string>()});
    else if (v.is_null()) md += md_row({"`" + key + "`", "—"});
    else if (v.is_array() && !v.empty() && v.size() <= 4 &&
             std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_number(); })) {
      std::string cell = "[";  // e.g. success_rate_ci95
      for (std::size_t i = 0; i < v.size(); ++i) {
        char b[64];
        std::snprintf(b, sizeof b, "%.6g", v[i].get<double>());
        cell += (i ? ", " : "") + std::string(b);
      }
      md += md_row({"`" + key + "`", cell + "]"});
    }
  }
}

std::string key_value_table(const json& j) {
  std::string md = md_row({"key", "value"}) + "|---|---|\n";
  if (j.is_object()) flatten(j, "", md, 0);
  else if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i)
      if (j[i].is_object()) flatten(j[i], "[" + std::to_string(i) + "]", md, 1);
  return md;
}

struct Prepared {
  json context;
  pad::PadLayout pad = pad::PadLayout::paper_default();
  bool paper = false;
  double ship_speed_mps = NAN;
  std::string config_origin;
};

// Reads the config (if recoverable) for the pad, the scenario test and the ship speed.
void apply_config(Prepared& p, const RunConfig& rc) {
  if (!rc.config) {
    p.config_origin = "not recoverable (no dataset with meta.json, config file gone): paper pad assumed";
    return;
  }
  const io::Config& c = *rc.config;
  const stack::StackParams sp = io::read_stack_params(c);
  const sim::WorldParams wp = io::read_world_params(c);
  p.pad = sp.pad;
  p.paper = is_paper_scenario(wp);
  p.ship_speed_mps = wp.ship_model == sim::ShipModel::TableA  ? wp.ship_a.speed_mps
                     : wp.ship_model == sim::ShipModel::WavesB ? wp.ship_b.speed_mps
                                                               : NAN;
  p.config_origin = rc.origin;
}

/// The Markdown of a sweep directory (docs/sweep.md): what was swept, then one table row per cell
/// from sweep.json (the heat maps follow as figures).
std::string sweep_markdown(const json& sw, const fs::path& run_dir) {
  const auto str = [](const json& j) { return j.is_string() ? j.get<std::string>() : j.dump(); };
  std::vector<std::string> keys;
  for (const auto& a : sw.at("axes")) keys.push_back(a.at("key").get<std::string>());
  const auto& cells = sw.at("cells");
  std::string md = "Sweep (`ffibvs sweep`) of `" + sw.value("sweep_file", std::string("?")) + "`: " +
                   std::to_string(cells.size()) + " cells (" +
                   (sw.value("form", std::string("grid")) == "grid" ? "a grid, last axis fastest" : "a list of cells") +
                   "), " + std::to_string(sw.value("runs", 0)) + " runs per cell on seeds " +
                   std::to_string(sw.value("seed", 0ULL)) + " to " + std::to_string(sw.value("seed_last", 0ULL)) +
                   " in every cell (common random numbers), base config `" + sw.value("base", std::string("?")) +
                   "`. Run directory: `" + run_dir.string() + "`; each cell's Monte Carlo is in its `cell_NNNN/`.\n\n";
  md += "## Cells\n\n| cell |";
  std::string rule = "|---|";
  for (const auto& k : keys) {
    md += " `" + k + "` |";
    rule += "---|";
  }
  md += " successes | success rate [95 % CI] | touchdowns | touchdown error mean [m] | p95 [m] | p95 \\|vz_rel\\| [m/s] | "
        "timeouts |\n";
  md += rule + "---:|---:|---:|---:|---:|---:|---:|\n";
  std::string worst;
  double worst_low = 2.0;
  for (const auto& c : cells) {
    md += "| " + c.value("name", std::string("?")) + " |";
    const json asg = c.value("assignments_toml", json::object());
    for (const auto& k : keys) {
      md += ' ';
      md += asg.contains(k) ? str(asg.at(k)) : std::string("(base)");
      md += " |";
    }
    const json ci = c.value("success_rate_ci95", json::array());
    std::string rate = fmt_json(c, "success_rate", 3);
    if (c.contains("success_rate") && c.at("success_rate").is_number()) {
      rate = fmt(100.0 * c.at("success_rate").get<double>(), 1) + " %";
      if (ci.size() == 2 && ci[0].is_number() && ci[1].is_number()) {
        rate += " [" + fmt(100.0 * ci[0].get<double>(), 1) + ", " + fmt(100.0 * ci[1].get<double>(), 1) + "]";
        if (ci[0].get<double>() < worst_low) {
          worst_low = ci[0].get<double>();
          worst = c.value("name", std::string("?"));
        }
      }
    }
    md += ' ';
    md += std::to_string(c.value("successes", 0)) + "/" + std::to_string(c.value("runs", 0)) + " | " + rate +
          " | " + std::to_string(c.value("touchdowns", 0)) + " | " + fmt_json(c, "touchdown_error_mean_m", 3) + " | " + fmt_json(c, "touchdown_error_p95_m", 3) + " | " +
          fmt_json(c, "touchdown_vz_rel_p95_mps", 2) + " | " + std::to_string(c.value("timeouts", 0)) + " |\n";
  }
  if (!worst.empty())
    md += "\nThe weakest cell, by the lower end of its interval, is " + worst + ": its success rate is at least " +
          fmt(100.0 * worst_low, 1) + " % with 97.5 % confidence. `ffibvs report` on a cell directory gives that "
          "cell's full report (runs needed for a claimed rate, docs/statistics.md).\n";
  return md;
}

}  // namespace

const char* to_string(RunKind k) {
  switch (k) {
    case RunKind::Sim: return "sim";
    case RunKind::Dataset: return "dataset";
    case RunKind::Replay: return "replay";
    case RunKind::Tune: return "tune";
    case RunKind::Sweep: return "sweep";
    case RunKind::Unknown: return "unknown";
  }
  return "unknown";
}

RunKind detect_run_kind(const fs::path& d) {
  if (is_file(d / "sweep.json")) return RunKind::Sweep;
  if (is_file(d / "summary.json") && is_file(d / "runs.csv")) return RunKind::Sim;
  if (is_file(d / io::logfmt::kReplayFile)) return RunKind::Replay;
  if (is_file(d / "report.json") && is_file(d / "trace.csv")) return RunKind::Tune;
  if (is_file(d / io::logfmt::kMetaFile) && is_file(d / io::logfmt::kCommandsFile)) return RunKind::Dataset;
  return RunKind::Unknown;
}

fs::path default_plots_dir() { return FFIBVS_PLOTS_DIR; }

std::string rate_claims_markdown(int successes, int runs) {
  if (runs <= 0 || successes < 0 || successes > runs) return "";
  const stats::RateInterval ci = stats::clopper_pearson(successes, runs, 0.95);
  std::string md = "## What these runs support\n\n";
  md += std::to_string(successes) + " successes in " + std::to_string(runs) +
        " runs: the success rate is at least " + fmt(100.0 * ci.low, 1) +
        " % with 97.5 % confidence (the lower end of its 95 % Clopper–Pearson interval, [" + fmt(100.0 * ci.low, 1) +
        " %, " + fmt(100.0 * ci.high, 1) + " %]). Runs needed to show a claimed success rate, i.e. for the "
        "interval's lower end to reach it, with a given number of failures among them (docs/statistics.md):\n\n";
  md += md_row({"claimed success rate", "no failure", "1 failure", "5 failures"});
  md += "|---|---:|---:|---:|\n";
  for (const double claim : kReportedClaims) {
    char c[32];
    std::snprintf(c, sizeof c, "%g %%", 100.0 * claim);
    md += md_row({c, std::to_string(stats::runs_needed(claim, 0)), std::to_string(stats::runs_needed(claim, 1)),
                  std::to_string(stats::runs_needed(claim, 5))});
  }
  return md;
}

ReportResult write_report(const ReportOptions& o, const PythonFound& python) {
  std::error_code ec;
  if (!fs::is_directory(o.run_dir, ec)) throw InputError(o.run_dir.string() + ": no such directory");
  ReportResult res;
  res.kind = detect_run_kind(o.run_dir);
  switch (res.kind) {
    case RunKind::Sim:
    case RunKind::Dataset:
    case RunKind::Replay:
    case RunKind::Tune:
    case RunKind::Sweep: break;
    case RunKind::Unknown:
      if (is_file(o.run_dir / io::logfmt::kBatchFile))
        throw InputError(o.run_dir.string() + ": a batch of replays (batch.csv); reports are per log: run "
                         "`ffibvs report` on one log's directory, " + (o.run_dir / "<log>").string());
      throw InputError(o.run_dir.string() +
                       ": not a run directory (expected summary.json + runs.csv from `ffibvs sim`, a dataset "
                       "with meta.json + commands.csv, replay.csv from `ffibvs replay`, report.json + "
                       "trace.csv from `ffibvs tune`, or sweep.json from `ffibvs sweep`)");
  }
  const fs::path run_dir = fs::absolute(o.run_dir).lexically_normal();
  const fs::path out_dir = fs::absolute(o.out_dir.empty() ? o.run_dir / "report" : o.out_dir).lexically_normal();
  const fs::path plots_dir = o.plots_dir.empty() ? default_plots_dir() : o.plots_dir;
  if (out_dir == run_dir) throw InputError(out_dir.string() + ": the report directory must not be the run directory");
  io::OutputDir out = io::OutputDir::open(out_dir, {"report", "report.md", o.force});

  Prepared p;
  json summary;
  std::optional<fs::path> dataset;
  if (res.kind == RunKind::Sim) {
    summary = read_json(run_dir / "summary.json");
    const auto sets = recorded_datasets(run_dir);
    if (!o.dataset.empty()) {
      const fs::path d = run_dir / o.dataset;
      if (!is_file(d / io::logfmt::kMetaFile))
        throw InputError(d.string() + ": no recorded dataset there (meta.json missing)");
      dataset = d;
    } else if (!sets.empty()) {
      dataset = sets.front();
    }
    apply_config(p, find_config(dataset, summary));
  } else if (res.kind == RunKind::Dataset) {
    dataset = run_dir;
    apply_config(p, find_config(dataset, json::object()));
  } else {
    p.config_origin = "not needed";
  }
  res.paper_scenario = p.paper && res.kind == RunKind::Sim;
  // The dataset the figures show is read as replay reads it: a truncated or bad file is an error
  // naming it (exit 2), never figures drawn from part of it.
  if (dataset) (void)io::read_dataset(*dataset, /*require_detections=*/false);

  // Inputs of the plot script.
  out.begin();  // the earlier report.md goes first
  out.add("figures.json");  // the plot script's manifest, and the figures it lists (below)
  const fs::path pad_csv = out_dir / "data" / "pad.csv";
  out.write("data/pad.csv", pad_csv_text(p.pad));
  std::string label = run_dir.filename().string();
  if (dataset) {
    const json meta = read_json(*dataset / io::logfmt::kMetaFile);
    label = dataset->filename().string() + ", seed " + std::to_string(meta.value("seed", 0ULL));
  }
  json ctx;
  ctx["kind"] = to_string(res.kind);
  ctx["run_dir"] = run_dir.string();
  ctx["out_dir"] = out_dir.string();
  ctx["dataset"] = dataset ? json(dataset->string()) : json(nullptr);
  ctx["label"] = label;
  ctx["pad_csv"] = pad_csv.string();
  // Degrees of freedom of the NIS columns (estimation/ship_estimator.hpp: GPS 4, camera 2).
  ctx["nis_dof"] = {{"gps", 4}, {"cam", 2}};
  ctx["paper"] = res.paper_scenario
                     ? json{{"mean_m", PaperNumbers::kTouchdownMean_m}, {"std_m", PaperNumbers::kTouchdownStd_m},
                            {"max_m", PaperNumbers::kTouchdownMax_m}}
                     : json(nullptr);
  const fs::path ctx_file = out_dir / "data" / "context.json";
  out.write("data/context.json", ctx.dump(2) + "\n");

  res.figures = run_plots(python, plots_dir, ctx_file, out_dir);
  for (const ReportFigure& f : res.figures) out.note(f.file);

  // The Markdown.
  std::string md = "# ffibvs report: " + run_dir.filename().string() + "\n\n";
  if (res.kind == RunKind::Sim) {
    const unsigned long long seed = summary.value("seed", 0ULL);
    const int runs = summary.value("runs", 0);
    md += "Monte Carlo of `ffibvs sim` (" + std::to_string(runs) + " runs, seeds " + std::to_string(seed) + " to " +
          std::to_string(seed + static_cast<unsigned long long>(std::max(runs, 1)) - 1) + "), config `" +
          summary.value("config_file", std::string("?")) + "`, ffibvs " + summary.value("tool_version", std::string("?")) +
          ". Run directory: `" + run_dir.string() + "`.\n\n";
    md += "Configuration read from " + p.config_origin + ". ";
    md += res.paper_scenario
              ? "Scenario: **the paper's** (ship model A, Table 1 motions of sea state 4, ship at 10 kn); the "
                "paper's simulation results are shown beside ours.\n"
              : "Scenario: not the paper's (the paper's numbers are shown only for ship model A with Table 1 "
                "unscaled at 5.14 m/s).\n";
    md += "\n## Summary\n\n" + sim_summary_table(summary, res.paper_scenario, p.ship_speed_mps);
    md += "\nSimulated " + fmt_json(summary, "sim_seconds", 0) + " s in " + fmt_json(summary, "wall_seconds", 1) +
          " s wall (" + fmt_json(summary, "realtime_factor", 0) + "x real time).\n";
    md += "\n" + rate_claims_markdown(summary.value("successes", 0), summary.value("runs", 0));
    const Csv runs_csv = read_csv(run_dir / "runs.csv");
    if (runs_csv.rows.size() <= 50) md += "\n## Runs\n\n" + runs_table(runs_csv);
    else md += "\n## Runs\n\n" + std::to_string(runs_csv.rows.size()) + " runs: see `runs.csv`.\n";
    if (!dataset)
      md += "\nNo run was recorded (`ffibvs sim --record N` writes datasets), so the figures of one landing "
            "are missing.\n";
    else
      md += "\nThe figures of one landing show " + label + " (the first recorded run unless `--dataset` chose another).\n";
  } else if (res.kind == RunKind::Replay) {
    md += "Replay (`ffibvs replay`) output `" + run_dir.string() + "`.\n";
    if (is_file(run_dir / io::logfmt::kScoresFile))
      md += "\n## Scores\n\n" + key_value_table(read_json(run_dir / io::logfmt::kScoresFile)) +
            "\nDefinitions: docs/replay.md.\n";
  } else if (res.kind == RunKind::Sweep) {
    md += sweep_markdown(read_json(run_dir / "sweep.json"), run_dir);
  } else if (res.kind == RunKind::Tune) {
    md += "Tuning (`ffibvs tune`) output `" + run_dir.string() + "`.";
    if (is_file(run_dir / "tuned.toml")) md += " The tuned configuration is `" + (run_dir / "tuned.toml").string() + "`.";
    md += "\n\n## Results\n\n" + key_value_table(read_json(run_dir / "report.json")) + "\nDefinitions: docs/tune.md.\n";
  } else {
    md += "One dataset (`" + run_dir.string() + "`), " + label + ". Configuration read from " + p.config_origin + ".\n";
    if (is_file(run_dir / io::logfmt::kTouchdownFile))
      md += "\n## Outcome\n\n" + touchdown_table(read_json(run_dir / io::logfmt::kTouchdownFile));
  }
  append_figures(md, res.figures);
  md += "\n---\nWritten by `ffibvs report` with " + python.version + " (" + python.path +
        "); figures by scripts/plots/" + kPlotScript + ".\n";
  res.markdown = out_dir / "report.md";
  out.commit(md);  // last: marks completion
  return res;
}

}  // namespace ffibvs::report
