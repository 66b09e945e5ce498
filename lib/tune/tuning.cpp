#include "tune/tuning.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/dataset_from_world.hpp"
#include "io/monte_carlo_io.hpp"
#include "io/scenario_io.hpp"

namespace ffibvs::tune {

namespace {

namespace fs = std::filesystem;

bool overlap(std::uint64_t a, int na, std::uint64_t b, int nb) {
  return na > 0 && nb > 0 && a < b + static_cast<std::uint64_t>(nb) && b < a + static_cast<std::uint64_t>(na);
}

/// printf into a string (progress lines).
[[gnu::format(printf, 1, 2)]] std::string format(const char* fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

nlohmann::json set_json(const ScenarioSetStats& s, std::uint64_t seed, int runs, const std::vector<fs::path>& scen) {
  nlohmann::json j = io::summary_json(s.all, false);
  j["seed_first"] = seed;
  j["seed_last"] = seed + static_cast<std::uint64_t>(runs) - 1;
  j["cost"] = s.cost;
  for (std::size_t i = 0; i < s.per_scenario.size(); ++i) {
    nlohmann::json p = io::summary_json(s.per_scenario[i], false);
    p["scenario"] = scen[i].string();
    j["per_scenario"].push_back(p);
  }
  return j;
}

std::string stats_line(const char* what, const sim::MonteCarloSummary& m) {
  return format("  %-18s success %d/%d, touchdowns %d, error mean %.3f m, std %.3f m, max %.3f m", what, m.successes,
                m.runs, m.touchdowns, m.touchdown_error_mean_m, m.touchdown_error_std_m, m.touchdown_error_max_m);
}

const char* loss_name(LossKind k) {
  return k == LossKind::Huber ? "huber" : k == LossKind::Cauchy ? "cauchy" : "none";
}

const char* stack_noise_objective_name(StackNoiseObjective o) {
  return o == StackNoiseObjective::FusedVelocityError ? "fused_velocity_error" : "nis_consistency";
}

/// The fields problem 1's two fits (NoiseFitResult, StackNoiseFitResult) share, into j.
template <class Fit>
void fit_json(nlohmann::json& j, const char* objective, const Fit& nf) {
  j["objective"] = objective;
  j["initial_cost"] = nf.initial_cost;
  j["final_cost"] = nf.final_cost;
  j["iterations"] = nf.iterations;
  j["usable"] = nf.usable;
  j["ceres_brief_report"] = nf.brief_report;
  j["ceres_full_report"] = nf.full_report;
  j["cost_trace"] = nf.trace;
}

/// The values a problem fitted, for report.json and the tuned config.
struct Fitted {
  std::vector<std::string> keys;
  std::vector<double> initial, final;
};

}  // namespace

nlohmann::json heldout_json(const ScenarioSetStats& defaults, const ScenarioSetStats& tuned, std::uint64_t seed,
                            int runs, const std::vector<fs::path>& scenarios) {
  nlohmann::json j;
  j["defaults"] = set_json(defaults, seed, runs, scenarios);
  j["tuned"] = set_json(tuned, seed, runs, scenarios);
  return j;
}

TuneSetup load_tune_setup(const fs::path& file, bool read_datasets) {
  TuneSetup s;
  s.tune_file = file.string();
  const io::Config tc = io::Config::load(file);
  s.tune_text = tc.text();
  s.config = read_tune_config(tc, file.parent_path());
  const TuneConfig& t = s.config;
  const io::Config bc = io::Config::load(t.base_config);
  s.base_text = bc.text();
  io::ScenarioConfig base = io::read_scenario_config(bc);
  s.defaults = base.stack;
  s.base_world = std::move(base.world);
  for (const fs::path& p : t.scenarios) {
    const io::Config sc = io::Config::load(p);
    s.scenario_texts.push_back(sc.text());
    s.scenarios.push_back(Scenario{p.string(), io::read_scenario_config(sc).world});
  }
  if (t.closed_loop && overlap(t.heldout_seed, t.heldout_runs, t.cl.train_seed, t.cl.train_runs))
    tc.fail("tune.closed_loop.heldout_seed",
            std::to_string(t.heldout_seed) + ": held-out seeds overlap the training seeds");
  if (t.estimator_noise && overlap(t.heldout_seed, t.heldout_runs, t.noise_seed, t.noise_runs))
    tc.fail("tune.estimator_noise.record_seed",
            std::to_string(t.noise_seed) + ": recorded seeds overlap the held-out seeds");
  if (t.estimator_noise && read_datasets)
    for (const fs::path& d : t.datasets) s.datasets.push_back(io::read_dataset(d));
  return s;
}

TuneOutputs run_tuning(const TuneSetup& setup, const std::string& tool_version, const std::string& tuned_name,
                       const TuneHooks& hooks) {
  const TuneConfig& t = setup.config;
  const stack::StackParams& defaults = setup.defaults;
  const auto log = [&](const std::string& line) {
    if (hooks.log) hooks.log(line);
  };
  const auto now = [&] { return hooks.now ? hooks.now() : 0.0; };

  nlohmann::json rep;
  rep["tool_version"] = tool_version;
  rep["tune_config"] = setup.tune_file;
  rep["base_config"] = t.base_config.string();
  rep["threads"] = t.threads;
  std::vector<std::pair<std::string, double>> tuned_values;
  stack::StackParams stack = defaults;
  std::vector<double> noise_cost_trace;  // problem 1's cost per iteration
  TuneOutputs out;

  // Problem 1: estimator noise, on datasets or on recorded simulated runs of the base.
  if (t.estimator_noise) {
    std::vector<io::Dataset> simulated;
    if (setup.datasets.empty()) {
      for (int i = 0; i < t.noise_runs; ++i) {
        sim::WorldRecord rec;
        const std::uint64_t seed = t.noise_seed + static_cast<std::uint64_t>(i);
        const sim::WorldOutcome o = sim::run_world(defaults, setup.base_world, seed, &rec);
        simulated.push_back(io::dataset_from_world(rec, &o, "sim_seed_" + std::to_string(seed)));
      }
    }
    const std::vector<io::Dataset>& data = setup.datasets.empty() ? simulated : setup.datasets;
    log(format("ffibvs tune: estimator noise (%s) on %zu %s",
               t.noise_likelihood ? "likelihood, GPS filter"
               : t.stack_noise.objective == StackNoiseObjective::FusedVelocityError
                   ? "fused velocity error, replayed stack"
                   : "NIS consistency, replayed stack",
               data.size(), setup.datasets.empty() ? "simulated runs of the base config" : "datasets"));
    nlohmann::json j;
    j["datasets"] = nlohmann::json::array();
    for (const fs::path& d : t.datasets) j["datasets"].push_back(d.string());
    if (t.datasets.empty()) {
      j["record_seed_first"] = t.noise_seed;
      j["record_runs"] = t.noise_runs;
    }
    Fitted fit;
    if (t.noise_likelihood) {
      std::vector<NoiseSeries> series;
      for (const io::Dataset& d : data) series.push_back(gps_series(d));
      const NoiseFitResult nf = fit_source_noise(series, defaults.estimator.gps, t.noise);
      fit_json(j, "likelihood", nf);
      noise_cost_trace = nf.trace;
      stack::StackParams a = defaults, b = defaults;
      a.estimator.gps = nf.initial;
      b.estimator.gps = nf.fitted;
      for (const std::string& f : t.noise.fit) {
        fit.keys.push_back("estimator.gps." + f);
        fit.initial.push_back(stack_value(a, fit.keys.back()));
        fit.final.push_back(stack_value(b, fit.keys.back()));
      }
      stack.estimator.gps = nf.fitted;
      log("  " + nf.brief_report);
    } else {
      const StackNoiseFitResult nf = fit_stack_noise(defaults, data, t.stack_noise);
      fit_json(j, stack_noise_objective_name(t.stack_noise.objective), nf);
      noise_cost_trace = nf.trace;
      fit.keys = t.stack_noise.keys;
      fit.initial = nf.initial_values;
      fit.final = nf.final_values;
      stack.estimator = nf.fitted;
      log("  " + nf.brief_report);
      // Fused velocity RMS on the data, before and after (when there is truth).
      StackNoiseFitOptions vo = t.stack_noise;
      vo.objective = StackNoiseObjective::FusedVelocityError;
      double s0 = 0, s1 = 0;
      std::size_t n = 0;
      for (const io::Dataset& d : data) {
        for (double e : stack_noise_residuals(defaults, d, vo)) s0 += e * e;
        for (double e : stack_noise_residuals(stack, d, vo)) {
          s1 += e * e;
          ++n;
        }
      }
      if (n > 0) {
        const double rms0 = std::sqrt(s0 / static_cast<double>(n)), rms1 = std::sqrt(s1 / static_cast<double>(n));
        j["fused_velocity_rms_initial_mps"] = rms0;
        j["fused_velocity_rms_final_mps"] = rms1;
        log(format("  fused velocity RMS %.4f -> %.4f m/s", rms0, rms1));
      }
    }
    for (std::size_t i = 0; i < fit.keys.size(); ++i) {
      j["params"].push_back({{"key", fit.keys[i]},
                             {"initial", fit.initial[i]},
                             {"final", fit.final[i]},
                             {"lower", fit.initial[i] / t.stack_noise.range},
                             {"upper", fit.initial[i] * t.stack_noise.range},
                             {"log_space", true}});
      tuned_values.emplace_back(fit.keys[i], fit.final[i]);
      log(format("  %s: %.6g -> %.6g", fit.keys[i].c_str(), fit.initial[i], fit.final[i]));
    }
    rep["estimator_noise"] = j;
  }

  // Problem 2: closed loop.
  const std::vector<Scenario>& scenarios = setup.scenarios;
  if (t.closed_loop) {
    const int n = static_cast<int>(scenarios.size()) * t.cl.train_runs;
    log(format("ffibvs tune: closed loop, %zu parameters, %zu scenario(s) x %d seeds (%llu..) = %d runs per "
               "evaluation, %d threads",
               t.cl.params.size(), scenarios.size(), t.cl.train_runs,
               static_cast<unsigned long long>(t.cl.train_seed), n, t.threads));
    const auto progress = [&](const IterationRecord& r) {
      std::string line = format("  iter %2d  cost %10.4f  |grad| %9.3g  step %s  runs %6ld  (%.0f s) ", r.iteration,
                                r.cost, r.gradient_max_norm, r.step_is_successful ? "ok  " : "fail",
                                r.runs_simulated, now());
      for (std::size_t i = 0; i < r.values.size(); ++i)
        line += format(" %s=%.5g", t.cl.params[i].key.c_str(), r.values[i]);
      log(line);
    };
    const double tw0 = now();
    const ClosedLoopResult res = tune_closed_loop(stack, scenarios, t.cl, progress);
    const double tw = now() - tw0;
    log("  " + res.brief_report);
    log(format("  tuning wall time %.1f s, %ld runs simulated", tw, res.runs_simulated));
    nlohmann::json j;
    j["initial_cost"] = res.initial_cost;
    j["final_cost"] = res.final_cost;
    j["iterations"] = res.iterations;
    j["usable"] = res.usable;
    j["termination"] = res.termination;
    j["ceres_brief_report"] = res.brief_report;
    j["ceres_full_report"] = res.full_report;
    j["runs_simulated"] = res.runs_simulated;
    j["wall_seconds"] = tw;
    j["train_seed_first"] = t.cl.train_seed;
    j["train_runs_per_scenario"] = t.cl.train_runs;
    j["relative_step_size"] = t.cl.relative_step_size;
    j["loss"] = loss_name(t.cl.loss);
    j["loss_scale_m"] = t.cl.loss_scale_m;
    for (const auto& s : t.scenarios) j["scenarios"].push_back(s.string());
    for (std::size_t i = 0; i < t.cl.params.size(); ++i) {
      const ParamSpec& p = t.cl.params[i];
      j["params"].push_back({{"key", p.key},
                             {"initial", res.initial_values[i]},
                             {"final", res.final_values[i]},
                             {"lower", p.lower},
                             {"upper", p.upper},
                             {"log_space", p.log_space}});
      tuned_values.emplace_back(p.key, res.final_values[i]);
    }
    rep["closed_loop"] = j;
    out.trace_csv = closed_loop_trace_csv(res.trace, t.cl.params);
    stack = res.tuned;
  } else {
    out.trace_csv = cost_trace_csv(noise_cost_trace);
  }

  // The tuned config, checked by reading it back as `ffibvs sim` does.
  std::string header = "ffibvs tune " + tool_version + ": " + t.base_config.string() + " with the tuned values of " +
                       setup.tune_file + "\n(comments of the base config are not kept; see docs/config.md)\ntuned:";
  for (const auto& [k, v] : tuned_values) header += " " + k + "=" + check::fmt(v);
  out.tuned_toml = tuned_config_text(setup.base_text, t.base_config.string(), tuned_values, header);
  {
    const stack::StackParams back = io::read_scenario_config(io::Config::parse(out.tuned_toml, tuned_name)).stack;
    for (const auto& [k, v] : tuned_values)
      if (stack_value(back, k) != v) throw std::runtime_error("tuned.toml does not read back " + k + " = " + check::fmt(v));
  }
  if (hooks.tuned) hooks.tuned(out);

  // Training and held-out statistics, defaults vs tuned.
  if (t.closed_loop) {
    log(format("ffibvs tune: statistics (train seeds %llu.., held-out seeds %llu..%llu)",
               static_cast<unsigned long long>(t.cl.train_seed), static_cast<unsigned long long>(t.heldout_seed),
               static_cast<unsigned long long>(t.heldout_seed + t.heldout_runs - 1)));
    const auto dtr = evaluate_scenarios(defaults, scenarios, t.cl.train_seed, t.cl.train_runs, t.cl, t.threads);
    const auto ttr = evaluate_scenarios(stack, scenarios, t.cl.train_seed, t.cl.train_runs, t.cl, t.threads);
    log(stats_line("train, defaults:", dtr.all));
    log(stats_line("train, tuned:", ttr.all));
    rep["train"]["defaults"] = set_json(dtr, t.cl.train_seed, t.cl.train_runs, t.scenarios);
    rep["train"]["tuned"] = set_json(ttr, t.cl.train_seed, t.cl.train_runs, t.scenarios);
    if (t.heldout_runs > 0) {
      const double th0 = now();
      const auto dho = evaluate_scenarios(defaults, scenarios, t.heldout_seed, t.heldout_runs, t.cl, t.threads);
      const auto tho = evaluate_scenarios(stack, scenarios, t.heldout_seed, t.heldout_runs, t.cl, t.threads);
      log(stats_line("held-out, defaults:", dho.all));
      log(stats_line("held-out, tuned:", tho.all));
      rep["heldout"] = heldout_json(dho, tho, t.heldout_seed, t.heldout_runs, t.scenarios);
      rep["heldout"]["wall_seconds"] = now() - th0;
    }
  }
  rep["wall_seconds"] = now();
  out.report_json = rep.dump(2) + "\n";
  return out;
}

}  // namespace ffibvs::tune
