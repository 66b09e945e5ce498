#include "campaign/fault_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/monte_carlo_io.hpp"

namespace ffibvs::campaign {

namespace {

using mission::State;

// Slack of the count-versus-fraction comparisons (a fraction times a run count is not exact).
constexpr double kCountSlack = 1e-9;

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

bool visited(const sim::WorldOutcome& o, State s) { return (o.visited_states >> static_cast<unsigned>(s)) & 1u; }

int visits(const FaultResult& r, State s) { return r.visits[static_cast<std::size_t>(s)]; }

nlohmann::json result_json(const FaultResult& r, bool per_run) {
  const auto& m = r.summary;
  nlohmann::json j;
  j["name"] = r.fault.name;
  j["config"] = r.fault.file;
  j["description"] = r.fault.description;
  j["behaviour"] = r.fault.behaviour;
  j["limitation"] = r.fault.limitation;
  // The summary of the runs that finished, then the whole count (crashed runs included).
  j.update(io::summary_json(m, false));
  j["runs"] = r.runs();
  j["armed_runs"] = r.armed;
  j["success_rate"] = r.runs() > 0 ? m.successes / static_cast<double>(r.runs()) : 0.0;
  j["nonfinite_command_ticks"] = r.nan_command_ticks;
  j["crashes"] = r.crashes;
  nlohmann::json v;
  for (State s : mission::kAllStates) v[mission::to_string(s)] = visits(r, s);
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
                    {"touchdown_error_m", o.touchdown ? io::json_number(o.td.error_m) : nlohmann::json(nullptr)},
                    {"vz_rel_mps", o.touchdown ? io::json_number(o.td.vz_rel_mps) : nlohmann::json(nullptr)},
                    {"state_at_end", mission::to_string(o.state_at_end)},
                    {"visited_states", o.visited_states},
                    {"holds", o.holds},
                    {"risings", o.risings},
                    {"resets", o.resets},
                    {"nonfinite_commands", o.nonfinite_commands}});
  j["per_run"] = runs;
  return j;
}

bool same_criteria(const sim::SuccessCriteria& a, const sim::SuccessCriteria& b) {
  return a.max_error_m == b.max_error_m && a.max_vz_rel_mps == b.max_vz_rel_mps &&
         a.require_landing_state == b.require_landing_state;
}

}  // namespace

FaultConfig read_fault_config(const io::Config& c, const std::string& file, bool other_stack) {
  io::ScenarioConfig s = io::read_scenario_config(c);
  if (!s.fault) s.fault.emplace();  // a scenario without [fault]: no description, default expectations
  FaultConfig f;
  f.file = file;
  f.stack = std::move(s.stack);
  f.world = std::move(s.world);
  f.name = s.fault->name.empty() ? std::filesystem::path(file).stem().string() : s.fault->name;
  f.description = s.fault->description;
  f.behaviour = s.fault->behaviour;
  f.limitation = s.fault->limitation;
  f.expect = s.fault->expect;
  if (other_stack) {  // the expectations are the paper stack's: keep only the stack-independent one
    io::FaultExpectations e;
    e.no_nan_commands = f.expect.no_nan_commands;
    f.expect = e;
  }
  return f;
}

std::vector<sim::TimeWindow> fault_windows(const sim::WorldParams& w) {
  std::vector<sim::TimeWindow> v;
  for (const auto* list : {&w.ship_nav.dropouts, &w.ship_nav.nan_windows, &w.uav_nav.dropouts, &w.camera.dropouts,
                           &w.camera.nan_corner_windows})
    v.insert(v.end(), list->begin(), list->end());
  for (const auto& o : w.camera.occlusions) v.push_back(o.window());
  return v;
}

bool fault_armed(const sim::WorldOutcome& o, const std::vector<sim::TimeWindow>& windows) {
  if (windows.empty()) return true;
  return std::any_of(windows.begin(), windows.end(),
                     [&](const sim::TimeWindow& w) { return w.start_s(o.first_entry_s) < o.t_end_s; });
}

FaultResult evaluate_fault(const FaultConfig& f, std::vector<sim::WorldOutcome> outcomes,
                           std::vector<std::string> crashes, int runs, bool rate_checks) {
  FaultResult r;
  r.fault = f;
  r.outcomes = std::move(outcomes);
  r.crashes = std::move(crashes);
  r.summary = sim::summarize(r.outcomes);
  const auto windows = fault_windows(f.world);
  for (const auto& o : r.outcomes) {
    r.nan_command_ticks += o.nonfinite_commands;
    r.nan_command_runs += o.nonfinite_commands > 0;
    if (!fault_armed(o, windows)) continue;
    ++r.armed;
    for (State s : mission::kAllStates) r.visits[static_cast<std::size_t>(s)] += visited(o, s);
    r.resets += o.resets > 0;
  }

  const FaultExpectations& e = f.expect;
  const double n = runs, na = std::max(1, r.armed);
  const std::string armed_of = "/" + std::to_string(r.armed);
  const auto add = [&](std::string what, bool ok, std::string measured) {
    r.checks.push_back({std::move(what), ok, std::move(measured)});
    r.ok = r.ok && ok;
  };
  add("never a crash (no run throws)", r.crashes.empty(), std::to_string(r.crashes.size()) + " crashed");
  if (e.no_nan_commands)
    add("no NaN command", r.nan_command_ticks == 0,
        std::to_string(r.nan_command_ticks) + " non-finite commands in " + std::to_string(r.nan_command_runs) + " runs");
  if (e.min_armed_fraction > 0.0)
    add("fault fired in >= " + pct(e.min_armed_fraction) + " of runs", r.armed >= e.min_armed_fraction * n - kCountSlack,
        std::to_string(r.armed) + "/" + std::to_string(runs));
  if (rate_checks) {
    const auto& m = r.summary;
    if (e.min_success_rate > 0.0)
      add("success rate >= " + pct(e.min_success_rate), m.successes >= e.min_success_rate * n - kCountSlack,
          pct(m.successes / n));
    if (e.min_touchdown_rate > 0.0)
      add("touchdown rate >= " + pct(e.min_touchdown_rate), m.touchdowns >= e.min_touchdown_rate * n - kCountSlack,
          pct(m.touchdowns / n));
    if (e.max_timeout_rate < 1.0)
      add("timeout rate <= " + pct(e.max_timeout_rate), m.timeouts <= e.max_timeout_rate * n + kCountSlack,
          pct(m.timeouts / n));
    if (std::isfinite(e.max_error_mean_m))
      add("touchdown error mean <= " + num3(e.max_error_mean_m) + " m",
          m.touchdowns > 0 && m.touchdown_error_mean_m <= e.max_error_mean_m, num3(m.touchdown_error_mean_m) + " m");
  }
  for (State s : e.must_visit) {
    const int v = visits(r, s);
    add(std::string("visits ") + mission::to_string(s) + " in >= " + pct(e.must_visit_fraction) + " of armed runs",
        r.armed > 0 && v >= e.must_visit_fraction * r.armed - kCountSlack, std::to_string(v) + armed_of);
  }
  for (State s : e.must_not_visit) {
    const int v = visits(r, s);
    add(std::string("never visits ") + mission::to_string(s), v == 0, std::to_string(v) + armed_of);
  }
  if (e.min_reset_fraction > 0.0)
    add("reset to Rendezvous in >= " + pct(e.min_reset_fraction) + " of armed runs",
        r.armed > 0 && r.resets >= e.min_reset_fraction * r.armed - kCountSlack, std::to_string(r.resets) + armed_of);
  if (e.max_reset_fraction < 1.0)
    add("reset to Rendezvous in <= " + pct(e.max_reset_fraction) + " of armed runs",
        r.resets <= e.max_reset_fraction * na + kCountSlack, std::to_string(r.resets) + armed_of);
  return r;
}

FaultRuns run_fault_runs(const FaultConfig& f, int begin, int end, std::uint64_t seed, int threads) {
  FaultRuns r;
  try {
    r.outcomes = sim::run_monte_carlo_range(f.stack, f.world, begin, end, seed, threads).outcomes;
  } catch (const std::exception&) {
    // A run threw (a crash): run them one by one to know which, keeping the others.
    r.outcomes.clear();
    for (int i = begin; i < end; ++i) {
      const std::uint64_t s = seed + static_cast<std::uint64_t>(i);
      try {
        r.outcomes.push_back(sim::run_world(f.stack, f.world, s));
      } catch (const std::exception& e) {
        r.crashed_runs.push_back(i);
        r.crashes.push_back("seed " + std::to_string(s) + ": " + e.what());
      }
    }
  }
  return r;
}

FaultResult run_fault(const FaultConfig& f, const FaultMatrixOptions& options) {
  FaultRuns r = run_fault_runs(f, 0, options.runs, options.seed, options.threads);
  return evaluate_fault(f, std::move(r.outcomes), std::move(r.crashes), options.runs, options.rate_checks);
}

std::vector<FaultResult> run_fault_matrix(const std::vector<FaultConfig>& faults, const FaultMatrixOptions& options,
                                          const std::function<void(const FaultResult&)>& done) {
  std::vector<FaultResult> results;
  results.reserve(faults.size());
  for (const FaultConfig& f : faults) {
    results.push_back(run_fault(f, options));
    if (done) done(results.back());
  }
  return results;
}

bool all_met(const std::vector<FaultResult>& results) {
  return std::all_of(results.begin(), results.end(), [](const FaultResult& r) { return r.ok; });
}

FaultVerdict fault_matrix_verdict(const std::vector<FaultResult>& results, double min_success,
                                  const std::string& report) {
  FaultVerdict v;
  const bool all_ok = all_met(results);
  char buf[512];
  v.text = std::to_string(results.size()) + " faults, " + (all_ok ? "every expectation met" : "EXPECTATIONS VIOLATED") +
           "; report " + report + "\n";
  int below = 0;
  for (const auto& r : results) {
    const double rate = r.runs() > 0 ? r.summary.successes / static_cast<double>(r.runs()) : 0.0;
    if (rate < min_success) {
      std::snprintf(buf, sizeof buf, ": success rate %.1f %% is below --min-success %.1f %%\n", 100.0 * rate,
                    100.0 * min_success);
      v.text += r.fault.name + buf;
      ++below;
    }
  }
  v.ok = all_ok && below == 0;
  return v;
}

std::string fault_matrix_json(const std::vector<FaultResult>& results, const FaultMatrixOptions& options) {
  nlohmann::json j;
  j["command"] = options.command;
  j["runs_per_fault"] = options.runs;
  j["seed"] = options.seed;
  j["rate_checks"] = options.rate_checks;
  j["ok"] = all_met(results);
  j["faults"] = nlohmann::json::array();
  for (const auto& r : results) j["faults"].push_back(result_json(r, options.per_run));
  return j.dump(1) + "\n";
}

std::string success_criteria_text(const sim::SuccessCriteria& c) {
  std::string s = "on the pad (≤ " + check::fmt(c.max_error_m) + " m) at |vz_rel| ≤ " + check::fmt(c.max_vz_rel_mps) +
                  " m/s";
  if (c.require_landing_state) s += ", in the Landing state";
  return s;
}

std::string fault_matrix_markdown(const std::vector<FaultResult>& rs, const FaultMatrixOptions& options) {
  const int runs = options.runs;
  const std::uint64_t seed = options.seed;
  std::string md = "# Fault matrix\n\nGenerated by `" + options.command + "` (docs/faults.md): " +
                   std::to_string(runs) + " runs per fault, seeds " + std::to_string(seed) + "–" +
                   std::to_string(seed + static_cast<std::uint64_t>(runs) - 1) +
                   ". Each fault config is `configs/paper_ss4.toml` (the paper's algorithm as published, "
                   "model A unless stated) with one fault added.\n\n";
  if (!options.rate_checks) md += "Rate expectations were skipped (`--skip-rate-checks`).\n\n";
  // The success criteria of the configs run: one sentence when they agree, else one per fault.
  const bool one_criteria =
      std::all_of(rs.begin(), rs.end(), [&](const FaultResult& r) {
        return same_criteria(r.fault.world.success, rs.front().fault.world.success);
      });
  md += "Armed: runs in which the fault window opened before the run ended (whole-run faults: every run). "
        "Hold / Rising / reset / Landing: share of the armed runs that entered that state (reset: went back to "
        "Rendezvous). Error: touchdown error over the touchdowns [m]. Success: ";
  md += rs.empty() || !one_criteria ? std::string("the `world.success` criteria of each fault's config, stated in its section")
                                    : success_criteria_text(rs.front().fault.world.success);
  md += ".\n\n";
  md += "| fault | runs | armed | success | touchdowns | timeouts | sea | error mean | error max | Hold | Rising | "
        "reset | Landing | NaN cmds | crashes | expectations |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char b[1024];
  for (const auto& r : rs) {
    const auto& m = r.summary;
    const int n = r.runs();
    const double na = std::max(1, r.armed);
    const auto share = [&](State s) { return pct(visits(r, s) / na); };
    int failed = 0;
    for (const auto& c : r.checks) failed += !c.ok;
    std::snprintf(b, sizeof b, "| %s | %d | %d | %s | %d | %d | %d | %s | %s | %s | %s | %s | %s | %d | %zu | %s |\n",
                  r.fault.name.c_str(), n, r.armed, pct(n > 0 ? m.successes / double(n) : 0.0).c_str(),
                  m.touchdowns, m.timeouts, m.sea, num3(m.touchdown_error_mean_m).c_str(),
                  num3(m.touchdown_error_max_m).c_str(), share(State::Hold).c_str(), share(State::Rising).c_str(),
                  pct(r.resets / na).c_str(), share(State::Landing).c_str(), r.nan_command_ticks, r.crashes.size(),
                  failed == 0 ? "all met" : ("**" + std::to_string(failed) + " violated**").c_str());
    md += b;
  }
  md += "\n";
  const bool any_limitation =
      std::any_of(rs.begin(), rs.end(), [](const FaultResult& r) { return !r.fault.limitation.empty(); });
  if (any_limitation) {
    md += "## Where the measured behaviour falls short of the paper's\n\n";
    for (const auto& r : rs)
      if (!r.fault.limitation.empty()) md += "- **" + r.fault.name + "**: " + r.fault.limitation + "\n";
    md += "\nThe expectations of these configs state what does happen (regression bounds), not the paper's claim.\n\n";
  }
  for (const auto& r : rs) {
    md += "## " + r.fault.name + "\n\n`" + r.fault.file + "`\n\n";
    if (!r.fault.description.empty()) md += r.fault.description + "\n\n";
    if (!r.fault.behaviour.empty()) md += "Expected behaviour: " + r.fault.behaviour + "\n\n";
    if (!r.fault.limitation.empty()) md += "**Measured limitation:** " + r.fault.limitation + "\n\n";
    if (!one_criteria) md += "Success: " + success_criteria_text(r.fault.world.success) + ".\n\n";
    md += "| expectation | measured | |\n|---|---|---|\n";
    for (const auto& c : r.checks) md += "| " + c.what + " | " + c.measured + " | " + (c.ok ? "ok" : "**VIOLATED**") + " |\n";
    for (const auto& c : r.crashes) md += "\nCrash: " + c + "\n";
    md += "\n";
  }
  return md;
}

}  // namespace ffibvs::campaign
