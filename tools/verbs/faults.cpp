// ffibvs faults: the fault matrix (docs/faults.md). Runs every fault config of a directory (or
// the --config files) as a Monte Carlo (sim::run_monte_carlo), checks each config's
// [fault.expect] table against the outcomes, and writes faults.md and faults.json. Exit code 1
// when an expectation is violated, 2 for a bad config.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/dataset_writer.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "sim/monte_carlo.hpp"
#include "verbs/summary_json.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

namespace {

namespace fs = std::filesystem;
using mission::State;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A fault config's [fault] table: what it is, what the paper prescribes, and the expectations.
struct Expect {
  double min_success_rate = 0.0;
  double min_touchdown_rate = 0.0;
  double max_timeout_rate = 1.0;
  double max_error_mean_m = kInf;
  double min_armed_fraction = 0.0;
  std::vector<State> must_visit, must_not_visit;
  double must_visit_fraction = 1.0;
  double min_reset_fraction = 0.0, max_reset_fraction = 1.0;
  bool no_nan_commands = true;
};

struct Fault {
  std::string file, name, description, behaviour, limitation;
  stack::StackParams sp;
  sim::WorldParams wp;
  Expect expect;
};

std::vector<State> read_states(const io::Config& c, const std::string& key) {
  std::vector<State> out;
  if (!c.has(key)) return out;
  for (std::size_t i = 0, n = c.array_size(key); i < n; ++i) {
    const std::string s = c.string(key + "[" + std::to_string(i) + "]", "");
    const auto st = mission::parse_state(s);
    if (!st) c.fail(key, "\"" + s + "\": allowed Rendezvous, Ibvs1, Ibvs2, Ibvs3, Hold, Rising, Landing");
    out.push_back(*st);
  }
  return out;
}

double fraction(const io::Config& c, const std::string& key, double fallback) {
  const double v = c.number(key, fallback);
  if (!(v >= 0.0 && v <= 1.0)) c.fail(key, check::fmt(v) + ": allowed [0, 1]");
  return v;
}

Fault load_fault(const fs::path& file) {
  const io::Config c = io::Config::load(file);
  Fault f;
  f.file = file.string();
  f.sp = io::read_stack_params(c);
  f.wp = io::read_world_params(c);
  f.name = c.string("fault.name", file.stem().string());
  f.description = c.string("fault.description", "");
  f.behaviour = c.string("fault.behaviour", "");
  f.limitation = c.string("fault.limitation", "");
  Expect& e = f.expect;
  const std::string x = "fault.expect.";
  e.min_success_rate = fraction(c, x + "min_success_rate", e.min_success_rate);
  e.min_touchdown_rate = fraction(c, x + "min_touchdown_rate", e.min_touchdown_rate);
  e.max_timeout_rate = fraction(c, x + "max_timeout_rate", e.max_timeout_rate);
  e.max_error_mean_m = c.number(x + "max_error_mean_m", e.max_error_mean_m);
  if (!(e.max_error_mean_m > 0.0)) c.fail(x + "max_error_mean_m", check::fmt(e.max_error_mean_m) + ": allowed > 0");
  e.min_armed_fraction = fraction(c, x + "min_armed_fraction", e.min_armed_fraction);
  e.must_visit = read_states(c, x + "must_visit");
  e.must_not_visit = read_states(c, x + "must_not_visit");
  e.must_visit_fraction = fraction(c, x + "must_visit_fraction", e.must_visit_fraction);
  e.min_reset_fraction = fraction(c, x + "min_reset_fraction", e.min_reset_fraction);
  e.max_reset_fraction = fraction(c, x + "max_reset_fraction", e.max_reset_fraction);
  e.no_nan_commands = c.boolean(x + "no_nan_commands", e.no_nan_commands);
  c.touch("vision");
  c.touch("demo");
  c.touch("scenario");
  c.reject_unknown();
  return f;
}

/// Every fault window of the world: the run is "armed" when one of them opened before its end.
std::vector<sim::TimeWindow> fault_windows(const sim::WorldParams& w) {
  std::vector<sim::TimeWindow> v;
  for (const auto* list : {&w.ship_nav.dropouts, &w.ship_nav.nan_windows, &w.uav_nav.dropouts, &w.camera.dropouts,
                           &w.camera.nan_corner_windows})
    v.insert(v.end(), list->begin(), list->end());
  for (const auto& o : w.camera.occlusions) v.push_back(o.window());
  return v;
}

bool armed(const sim::WorldOutcome& o, const std::vector<sim::TimeWindow>& windows) {
  if (windows.empty()) return true;  // a whole-run fault (latency, loss, wind, sea, speed)
  for (const auto& w : windows) {
    const double t_ref = w.after ? o.first_entry_s[static_cast<std::size_t>(*w.after)] : 0.0;
    if (t_ref + w.t0_s < o.t_end_s) return true;
  }
  return false;
}

bool visited(const sim::WorldOutcome& o, State s) { return (o.visited_states >> static_cast<unsigned>(s)) & 1u; }

struct Check {
  std::string what;
  bool ok = true;
  std::string measured;
};

std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f %%", 100.0 * x);
  return b;
}
std::string num3(double x) {
  if (!std::isfinite(x)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", x);
  return b;
}

struct Result {
  const Fault* fault = nullptr;
  std::vector<sim::WorldOutcome> outcomes;
  std::vector<std::string> crashes;  // "seed S: message"
  sim::MonteCarloSummary summary;
  int armed = 0;
  int nan_command_ticks = 0, nan_command_runs = 0;
  std::array<int, mission::kAllStates.size()> visits{};  // armed runs that visited each state
  int resets = 0;               // armed runs with at least one reset
  std::vector<Check> checks;
  bool ok = true;
};

Result run_fault(const Fault& f, int runs, std::uint64_t seed, int threads, bool rate_checks) {
  Result r;
  r.fault = &f;
  try {
    sim::MonteCarloResult mc = sim::run_monte_carlo(f.sp, f.wp, runs, seed, threads);
    r.outcomes = std::move(mc.outcomes);
  } catch (const std::exception&) {
    // A run threw (a crash): run them one by one to know which, keeping the others.
    r.outcomes.clear();
    for (int i = 0; i < runs; ++i) {
      const std::uint64_t s = seed + static_cast<std::uint64_t>(i);
      try {
        r.outcomes.push_back(sim::run_world(f.sp, f.wp, s));
      } catch (const std::exception& e) {
        r.crashes.push_back("seed " + std::to_string(s) + ": " + e.what());
      }
    }
  }
  r.summary = sim::summarize(r.outcomes);
  const auto windows = fault_windows(f.wp);
  for (const auto& o : r.outcomes) {
    r.nan_command_ticks += o.nonfinite_commands;
    r.nan_command_runs += o.nonfinite_commands > 0;
    if (!armed(o, windows)) continue;
    ++r.armed;
    for (State s : mission::kAllStates) r.visits[static_cast<std::size_t>(s)] += visited(o, s);
    r.resets += o.resets > 0;
  }

  const Expect& e = f.expect;
  const double n = runs, na = std::max(1, r.armed);
  const auto add = [&](std::string what, bool ok, std::string measured) {
    r.checks.push_back({std::move(what), ok, std::move(measured)});
    r.ok = r.ok && ok;
  };
  add("never a crash (no run throws)", r.crashes.empty(), std::to_string(r.crashes.size()) + " crashed");
  if (e.no_nan_commands)
    add("no NaN command", r.nan_command_ticks == 0,
        std::to_string(r.nan_command_ticks) + " non-finite commands in " + std::to_string(r.nan_command_runs) + " runs");
  if (e.min_armed_fraction > 0.0)
    add("fault fired in >= " + pct(e.min_armed_fraction) + " of runs", r.armed >= e.min_armed_fraction * n - 1e-9,
        std::to_string(r.armed) + "/" + std::to_string(runs));
  if (rate_checks) {
    const auto& m = r.summary;
    if (e.min_success_rate > 0.0)
      add("success rate >= " + pct(e.min_success_rate), m.successes >= e.min_success_rate * n - 1e-9,
          pct(m.successes / n));
    if (e.min_touchdown_rate > 0.0)
      add("touchdown rate >= " + pct(e.min_touchdown_rate), m.touchdowns >= e.min_touchdown_rate * n - 1e-9,
          pct(m.touchdowns / n));
    if (e.max_timeout_rate < 1.0)
      add("timeout rate <= " + pct(e.max_timeout_rate), m.timeouts <= e.max_timeout_rate * n + 1e-9,
          pct(m.timeouts / n));
    if (std::isfinite(e.max_error_mean_m))
      add("touchdown error mean <= " + num3(e.max_error_mean_m) + " m",
          m.touchdowns > 0 && m.touchdown_error_mean_m <= e.max_error_mean_m, num3(m.touchdown_error_mean_m) + " m");
  }
  for (State s : e.must_visit) {
    const int v = r.visits[static_cast<std::size_t>(s)];
    add(std::string("visits ") + mission::to_string(s) + " in >= " + pct(e.must_visit_fraction) + " of armed runs",
        r.armed > 0 && v >= e.must_visit_fraction * r.armed - 1e-9, std::to_string(v) + "/" + std::to_string(r.armed));
  }
  for (State s : e.must_not_visit) {
    const int v = r.visits[static_cast<std::size_t>(s)];
    add(std::string("never visits ") + mission::to_string(s), v == 0,
        std::to_string(v) + "/" + std::to_string(r.armed));
  }
  if (e.min_reset_fraction > 0.0)
    add("reset to Rendezvous in >= " + pct(e.min_reset_fraction) + " of armed runs",
        r.armed > 0 && r.resets >= e.min_reset_fraction * r.armed - 1e-9,
        std::to_string(r.resets) + "/" + std::to_string(r.armed));
  if (e.max_reset_fraction < 1.0)
    add("reset to Rendezvous in <= " + pct(e.max_reset_fraction) + " of armed runs",
        r.resets <= e.max_reset_fraction * na + 1e-9, std::to_string(r.resets) + "/" + std::to_string(r.armed));
  return r;
}

nlohmann::json result_json(const Result& r, bool per_run) {
  const auto& m = r.summary;
  nlohmann::json j;
  j["name"] = r.fault->name;
  j["config"] = r.fault->file;
  j["description"] = r.fault->description;
  j["behaviour"] = r.fault->behaviour;
  j["limitation"] = r.fault->limitation;
  // The summary of the runs that finished, then the whole count (crashed runs included).
  j.update(summary_json(m, false));
  j["runs"] = m.runs + static_cast<int>(r.crashes.size());
  j["armed_runs"] = r.armed;
  j["success_rate"] = j["runs"].get<int>() > 0 ? m.successes / j["runs"].get<double>() : 0.0;
  j["nonfinite_command_ticks"] = r.nan_command_ticks;
  j["crashes"] = r.crashes;
  nlohmann::json v;
  for (State s : mission::kAllStates) v[mission::to_string(s)] = r.visits[static_cast<std::size_t>(s)];
  j["armed_runs_visiting"] = v;
  j["armed_runs_with_reset"] = r.resets;
  nlohmann::json checks = nlohmann::json::array();
  for (const auto& c : r.checks) checks.push_back({{"expectation", c.what}, {"ok", c.ok}, {"measured", c.measured}});
  j["checks"] = checks;
  j["ok"] = r.ok;
  if (!per_run) return j;
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& o : r.outcomes)
    runs.push_back({{"seed", o.seed},
                    {"termination", sim::to_string(o.termination)},
                    {"success", o.success},
                    {"touchdown_error_m", o.touchdown ? json_number(o.td.error_m) : nlohmann::json(nullptr)},
                    {"vz_rel_mps", o.touchdown ? json_number(o.td.vz_rel_mps) : nlohmann::json(nullptr)},
                    {"state_at_end", mission::to_string(o.state_at_end)},
                    {"visited_states", o.visited_states},
                    {"holds", o.holds},
                    {"risings", o.risings},
                    {"resets", o.resets},
                    {"nonfinite_commands", o.nonfinite_commands}});
  j["per_run"] = runs;
  return j;
}

std::string markdown(const std::vector<Result>& rs, int runs, std::uint64_t seed, bool rate_checks,
                     const std::string& command) {
  std::string md = "# Fault matrix\n\nGenerated by `" + command + "` (docs/faults.md): " + std::to_string(runs) +
                   " runs per fault, seeds " + std::to_string(seed) + "–" +
                   std::to_string(seed + static_cast<std::uint64_t>(runs) - 1) +
                   ". Each fault config is `configs/paper_ss4.toml` (the paper's algorithm as published, "
                   "model A unless stated) with one fault added.\n\n";
  if (!rate_checks) md += "Rate expectations were skipped (`--skip-rate-checks`).\n\n";
  md += "Armed: runs in which the fault window opened before the run ended (whole-run faults: every run). "
        "Hold / Rising / reset / Landing: share of the armed runs that entered that state (reset: went back to "
        "Rendezvous). Error: touchdown error over the touchdowns [m]. Success: on the pad (≤ 1.35 m) at "
        "|vz_rel| ≤ 1.5 m/s.\n\n";
  md += "| fault | runs | armed | success | touchdowns | timeouts | sea | error mean | error max | Hold | Rising | "
        "reset | Landing | NaN cmds | crashes | expectations |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char b[1024];
  for (const auto& r : rs) {
    const auto& m = r.summary;
    const int n = m.runs + static_cast<int>(r.crashes.size());
    const double na = std::max(1, r.armed);
    const auto share = [&](State s) { return pct(r.visits[static_cast<std::size_t>(s)] / na); };
    int failed = 0;
    for (const auto& c : r.checks) failed += !c.ok;
    std::snprintf(b, sizeof b, "| %s | %d | %d | %s | %d | %d | %d | %s | %s | %s | %s | %s | %s | %d | %zu | %s |\n",
                  r.fault->name.c_str(), n, r.armed, pct(n > 0 ? m.successes / double(n) : 0.0).c_str(),
                  m.touchdowns, m.timeouts, m.sea, num3(m.touchdown_error_mean_m).c_str(),
                  num3(m.touchdown_error_max_m).c_str(), share(State::Hold).c_str(), share(State::Rising).c_str(),
                  pct(r.resets / na).c_str(), share(State::Landing).c_str(), r.nan_command_ticks, r.crashes.size(),
                  failed == 0 ? "all met" : ("**" + std::to_string(failed) + " violated**").c_str());
    md += b;
  }
  md += "\n";
  bool any_limitation = false;
  for (const auto& r : rs) any_limitation = any_limitation || !r.fault->limitation.empty();
  if (any_limitation) {
    md += "## Where the measured behaviour falls short of the paper's\n\n";
    for (const auto& r : rs)
      if (!r.fault->limitation.empty()) md += "- **" + r.fault->name + "**: " + r.fault->limitation + "\n";
    md += "\nThe expectations of these configs state what does happen (regression bounds), not the paper's claim.\n\n";
  }
  for (const auto& r : rs) {
    md += "## " + r.fault->name + "\n\n`" + r.fault->file + "`\n\n";
    if (!r.fault->description.empty()) md += r.fault->description + "\n\n";
    if (!r.fault->behaviour.empty()) md += "Expected behaviour: " + r.fault->behaviour + "\n\n";
    if (!r.fault->limitation.empty()) md += "**Measured limitation:** " + r.fault->limitation + "\n\n";
    md += "| expectation | measured | |\n|---|---|---|\n";
    for (const auto& c : r.checks) md += "| " + c.what + " | " + c.measured + " | " + (c.ok ? "ok" : "**VIOLATED**") + " |\n";
    for (const auto& c : r.crashes) md += "\nCrash: " + c + "\n";
    md += "\n";
  }
  return md;
}

}  // namespace

Verb faults_verb() {
  return {"faults", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "faults", "Fault matrix: run each fault config (configs/faults) as a Monte Carlo, assert its "
                          "[fault.expect] table, write faults.md and faults.json (docs/faults.md)");
            struct Opts {
              std::string dir, out;
              std::vector<std::string> configs;
              int runs = 50, threads = 0;
              unsigned long long seed = 1;
              bool skip_rates = false, per_run = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--dir,-d", o->dir, "directory of fault configs (every *.toml, in name order)");
            cmd->add_option("--config,-c", o->configs, "a fault config (repeatable; with or instead of --dir)");
            cmd->add_option("--out,-o", o->out, "output directory: faults.md, faults.json (created)")->required();
            cmd->add_option("--runs,-n", o->runs, "landings per fault")->capture_default_str()->check(CLI::Range(1, 100000));
            cmd->add_option("--seed,-s", o->seed, "seed of run 0; run i uses seed+i")->capture_default_str();
            cmd->add_option("--threads,-j", o->threads, "worker threads (0 = all cores); results do not depend on it")
                ->capture_default_str()->check(CLI::Range(0, 256));
            cmd->add_flag("--skip-rate-checks", o->skip_rates,
                          "check only the behavioural expectations (states, resets, NaN, crashes), not the rates "
                          "(meaningful only with many seeds)");
            cmd->add_flag("--per-run", o->per_run, "add every run's outcome to faults.json");
            return [o] {
              std::vector<fs::path> files;
              if (!o->dir.empty()) {
                if (!fs::is_directory(o->dir)) throw InputError(o->dir + ": no such directory");
                for (const auto& e : fs::directory_iterator(o->dir))
                  if (e.is_regular_file() && e.path().extension() == ".toml") files.push_back(e.path());
                std::sort(files.begin(), files.end());
              }
              for (const auto& c : o->configs) files.emplace_back(c);
              if (files.empty()) throw InputError("no fault configs: give --dir or --config");
              std::vector<Fault> faults;
              for (const auto& f : files) faults.push_back(load_fault(f));  // all validated before any run
              const int threads = worker_threads(o->threads);
              const auto t0 = std::chrono::steady_clock::now();
              std::vector<Result> results;
              bool all_ok = true;
              for (const auto& f : faults) {
                results.push_back(run_fault(f, o->runs, o->seed, threads, !o->skip_rates));
                const Result& r = results.back();
                const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                std::fprintf(stderr, "%-22s success %3d/%d, touchdowns %3d, timeouts %2d, armed %3d: %s (%.0f s)\n",
                             f.name.c_str(), r.summary.successes, o->runs, r.summary.touchdowns, r.summary.timeouts,
                             r.armed, r.ok ? "ok" : "VIOLATED", wall);
                for (const auto& c : r.checks)
                  if (!c.ok) std::fprintf(stderr, "  VIOLATED: %s (measured %s)\n", c.what.c_str(), c.measured.c_str());
                for (const auto& c : r.crashes) std::fprintf(stderr, "  crash: %s\n", c.c_str());
                all_ok = all_ok && r.ok;
              }
              std::string command = "ffibvs faults";
              if (!o->dir.empty()) command += " --dir " + o->dir;
              for (const auto& c : o->configs) command += " --config " + c;
              command += " --runs " + std::to_string(o->runs) + " --seed " + std::to_string(o->seed);
              if (o->skip_rates) command += " --skip-rate-checks";
              const fs::path out(o->out);
              fs::create_directories(out);
              nlohmann::json j;
              j["command"] = command;
              j["runs_per_fault"] = o->runs;
              j["seed"] = o->seed;
              j["rate_checks"] = !o->skip_rates;
              j["ok"] = all_ok;
              j["faults"] = nlohmann::json::array();
              for (const auto& r : results) j["faults"].push_back(result_json(r, o->per_run));
              io::write_file_atomic(out / "faults.json", j.dump(1) + "\n");
              io::write_file_atomic(out / "faults.md", markdown(results, o->runs, o->seed, !o->skip_rates, command));
              std::printf("%zu faults, %s; report %s\n", results.size(),
                          all_ok ? "every expectation met" : "EXPECTATIONS VIOLATED", (out / "faults.md").c_str());
              return all_ok ? kExitOk : kExitFailure;
            };
          }};
}

}  // namespace ffibvs::tools
