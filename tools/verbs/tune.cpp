// ffibvs tune: automated tuning with Ceres (docs/tune.md). Fits the estimator noise on simulated
// runs with truth and/or the landing stack's settings on closed-loop outcomes (configs x seeds,
// common random numbers), validates defaults and tuned values on held-out seeds, and writes
// DIR/tuned.toml (a complete config), DIR/report.json and DIR/trace.csv.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/dataset_reader.hpp"
#include "io/dataset_writer.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "tune/tune_io.hpp"
#include "verbs/summary_json.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

namespace {

nlohmann::json set_json(const tune::ScenarioSetStats& s, std::uint64_t seed, int runs,
                        const std::vector<std::filesystem::path>& scen) {
  nlohmann::json j = summary_json(s.all, false);
  j["seed_first"] = seed;
  j["seed_last"] = seed + static_cast<std::uint64_t>(runs) - 1;
  j["cost"] = s.cost;
  for (std::size_t i = 0; i < s.per_scenario.size(); ++i) {
    nlohmann::json p = summary_json(s.per_scenario[i], false);
    p["scenario"] = scen[i].string();
    j["per_scenario"].push_back(p);
  }
  return j;
}

void print_stats(const char* what, const sim::MonteCarloSummary& m) {
  std::fprintf(stderr, "  %-18s success %d/%d, touchdowns %d, error mean %.3f m, std %.3f m, max %.3f m\n", what,
               m.successes, m.runs, m.touchdowns, m.touchdown_error_mean_m, m.touchdown_error_std_m,
               m.touchdown_error_max_m);
}

bool overlap(std::uint64_t a, int na, std::uint64_t b, int nb) {
  return na > 0 && nb > 0 && a < b + static_cast<std::uint64_t>(nb) && b < a + static_cast<std::uint64_t>(na);
}


}  // namespace

Verb tune_verb() {
  return {"tune", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "tune", "Fit estimator noise and landing-stack settings with Ceres on simulated "
                        "landings (common random numbers), validate on held-out seeds; writes "
                        "tuned.toml, report.json, trace.csv");
            struct Opts {
              std::string config, out;
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "tune config (TOML with [tune]; docs/tune.md)")->required();
            cmd->add_option("--out,-o", o->out, "output directory (created)")->required();
            cmd->add_flag("--force", o->force, "replace an existing output directory's files");
            return [o] {
              namespace fs = std::filesystem;
              const auto t0 = std::chrono::steady_clock::now();
              const auto now = [t0] {
                return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              };
              // Inputs, all checked before any simulation.
              const io::Config tc = io::Config::load(o->config);
              const tune::TuneConfig t = tune::read_tune_config(tc, fs::path(o->config).parent_path());
              const io::Config bc = io::Config::load(t.base_config);
              const std::string& base_text = bc.text();  // merged with its own base, if any
              const stack::StackParams defaults = io::read_stack_params(bc);
              const sim::WorldParams base_world = io::read_world_params(bc);
              bc.touch("demo");
              bc.touch("scenario");
              bc.reject_unknown();
              std::vector<tune::Scenario> scenarios;
              for (const fs::path& p : t.scenarios) {
                const io::Config sc = io::Config::load(p);
                io::read_stack_params(sc);
                tune::Scenario s{p.string(), io::read_world_params(sc)};
                sc.touch("demo");
                sc.touch("scenario");
                sc.reject_unknown();
                scenarios.push_back(std::move(s));
              }
              if (t.closed_loop && overlap(t.heldout_seed, t.heldout_runs, t.cl.train_seed, t.cl.train_runs))
                tc.fail("tune.closed_loop.heldout_seed", std::to_string(t.heldout_seed) +
                                                             ": held-out seeds overlap the training seeds");
              if (t.estimator_noise && overlap(t.heldout_seed, t.heldout_runs, t.noise_seed, t.noise_runs))
                tc.fail("tune.estimator_noise.record_seed", std::to_string(t.noise_seed) +
                                                                ": recorded seeds overlap the held-out seeds");
              const fs::path out(o->out);
              if (fs::exists(out / "report.json") && !o->force)
                throw InputError(out.string() + ": holds a previous tuning (report.json); use --force or another --out");
              fs::create_directories(out);

              nlohmann::json rep;
              rep["tool_version"] = FFIBVS_VERSION;
              rep["tune_config"] = o->config;
              rep["base_config"] = t.base_config.string();
              rep["threads"] = t.threads;
              std::vector<std::pair<std::string, double>> tuned_values;
              stack::StackParams stack = defaults;
              std::string trace_csv;

              // Problem 1: estimator noise, on datasets or on recorded simulated runs of the base.
              if (t.estimator_noise) {
                std::vector<io::Dataset> data;
                std::vector<tune::NoiseSeries> series;
                if (!t.datasets.empty()) {
                  for (const fs::path& d : t.datasets) data.push_back(io::read_dataset(d));
                } else {
                  for (int i = 0; i < t.noise_runs; ++i) {
                    sim::WorldRecord rec;
                    const std::uint64_t seed = t.noise_seed + static_cast<std::uint64_t>(i);
                    const sim::WorldOutcome out_i = sim::run_world(defaults, base_world, seed, &rec);
                    data.push_back(io::dataset_from_world(rec, &out_i, "sim_seed_" + std::to_string(seed)));
                    series.push_back(tune::gps_series_from_record(rec));
                  }
                }
                std::fprintf(stderr, "ffibvs tune: estimator noise (%s) on %zu %s\n",
                             t.noise_likelihood ? "likelihood, GPS filter"
                             : t.stack_noise.objective == tune::StackNoiseObjective::FusedVelocityError
                                 ? "fused velocity error, replayed stack"
                                 : "NIS consistency, replayed stack",
                             data.size(), t.datasets.empty() ? "simulated runs of the base config" : "datasets");
                nlohmann::json j;
                j["datasets"] = nlohmann::json::array();
                for (const fs::path& d : t.datasets) j["datasets"].push_back(d.string());
                if (t.datasets.empty()) {
                  j["record_seed_first"] = t.noise_seed;
                  j["record_runs"] = t.noise_runs;
                }
                std::vector<std::string> keys;
                std::vector<double> v0s, v1s;
                if (t.noise_likelihood) {
                  if (series.empty()) {
                    for (const io::Dataset& d : data) {  // GPS series straight from the dataset
                      tune::NoiseSeries s;
                      for (const auto& m : d.ship_nav) {
                        tune::NoiseStep st;
                        st.t_s = m.t_rx_s;
                        st.has_measurement = true;
                        st.t_meas_s = m.m.t_s;
                        st.p_NE_m = m.m.p_W_m.head<2>();
                        st.v_NE_mps = m.m.v_W_mps.head<2>();
                        s.steps.push_back(st);
                      }
                      series.push_back(s);
                    }
                  }
                  const tune::NoiseFitResult nf = tune::fit_source_noise(series, defaults.estimator.gps, t.noise);
                  j["objective"] = "likelihood";
                  j["initial_cost"] = nf.initial_cost;
                  j["final_cost"] = nf.final_cost;
                  j["iterations"] = nf.iterations;
                  j["usable"] = nf.usable;
                  j["ceres_brief_report"] = nf.brief_report;
                  j["ceres_full_report"] = nf.full_report;
                  j["cost_trace"] = nf.trace;
                  for (const std::string& f : t.noise.fit) {
                    stack::StackParams a = defaults, b = defaults;
                    a.estimator.gps = nf.initial;
                    b.estimator.gps = nf.fitted;
                    keys.push_back("estimator.gps." + f);
                    v0s.push_back(tune::stack_value(a, keys.back()));
                    v1s.push_back(tune::stack_value(b, keys.back()));
                  }
                  stack.estimator.gps = nf.fitted;
                  std::fprintf(stderr, "  %s\n", nf.brief_report.c_str());
                } else {
                  const tune::StackNoiseFitResult nf = tune::fit_stack_noise(defaults, data, t.stack_noise);
                  j["objective"] = t.stack_noise.objective == tune::StackNoiseObjective::FusedVelocityError
                                       ? "fused_velocity_error" : "nis_consistency";
                  j["initial_cost"] = nf.initial_cost;
                  j["final_cost"] = nf.final_cost;
                  j["iterations"] = nf.iterations;
                  j["usable"] = nf.usable;
                  j["ceres_brief_report"] = nf.brief_report;
                  j["ceres_full_report"] = nf.full_report;
                  j["cost_trace"] = nf.trace;
                  keys = t.stack_noise.keys;
                  v0s = nf.initial_values;
                  v1s = nf.final_values;
                  stack.estimator = nf.fitted;
                  std::fprintf(stderr, "  %s\n", nf.brief_report.c_str());
                  // Fused velocity RMS on the data, before and after (when there is truth).
                  tune::StackNoiseFitOptions vo = t.stack_noise;
                  vo.objective = tune::StackNoiseObjective::FusedVelocityError;
                  double s0 = 0, s1 = 0;
                  std::size_t n = 0;
                  for (const io::Dataset& d : data) {
                    for (double e : tune::stack_noise_residuals(defaults, d, vo)) s0 += e * e;
                    for (double e : tune::stack_noise_residuals(stack, d, vo)) { s1 += e * e; ++n; }
                  }
                  if (n > 0) {
                    j["fused_velocity_rms_initial_mps"] = std::sqrt(s0 / static_cast<double>(n));
                    j["fused_velocity_rms_final_mps"] = std::sqrt(s1 / static_cast<double>(n));
                    std::fprintf(stderr, "  fused velocity RMS %.4f -> %.4f m/s\n", std::sqrt(s0 / static_cast<double>(n)),
                                 std::sqrt(s1 / static_cast<double>(n)));
                  }
                }
                for (std::size_t i = 0; i < keys.size(); ++i) {
                  j["params"].push_back({{"key", keys[i]}, {"initial", v0s[i]}, {"final", v1s[i]},
                                         {"lower", v0s[i] / t.stack_noise.range}, {"upper", v0s[i] * t.stack_noise.range},
                                         {"log_space", true}});
                  tuned_values.emplace_back(keys[i], v1s[i]);
                  std::fprintf(stderr, "  %s: %.6g -> %.6g\n", keys[i].c_str(), v0s[i], v1s[i]);
                }
                rep["estimator_noise"] = j;
              }

              // Problem 2: closed loop.
              if (t.closed_loop) {
                const int n = static_cast<int>(scenarios.size()) * t.cl.train_runs;
                std::fprintf(stderr, "ffibvs tune: closed loop, %zu parameters, %zu scenario(s) x %d seeds (%llu..) = %d "
                                     "runs per evaluation, %d threads\n",
                             t.cl.params.size(), scenarios.size(), t.cl.train_runs,
                             static_cast<unsigned long long>(t.cl.train_seed), n, t.threads);
                const auto progress = [&](const tune::IterationRecord& r) {
                  std::fprintf(stderr, "  iter %2d  cost %10.4f  |grad| %9.3g  step %s  runs %6ld  (%.0f s) ", r.iteration,
                               r.cost, r.gradient_max_norm, r.step_is_successful ? "ok  " : "fail", r.runs_simulated, now());
                  for (std::size_t i = 0; i < r.values.size(); ++i)
                    std::fprintf(stderr, " %s=%.5g", t.cl.params[i].key.c_str(), r.values[i]);
                  std::fprintf(stderr, "\n");
                };
                const double tw0 = now();
                const tune::ClosedLoopResult res = tune::tune_closed_loop(stack, scenarios, t.cl, progress);
                const double tw = now() - tw0;
                std::fprintf(stderr, "  %s\n  tuning wall time %.1f s, %ld runs simulated\n", res.brief_report.c_str(), tw,
                             res.runs_simulated);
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
                j["loss"] = t.cl.loss == tune::LossKind::Huber ? "huber" : t.cl.loss == tune::LossKind::Cauchy ? "cauchy" : "none";
                j["loss_scale_m"] = t.cl.loss_scale_m;
                for (const auto& s : t.scenarios) j["scenarios"].push_back(s.string());
                for (std::size_t i = 0; i < t.cl.params.size(); ++i) {
                  const tune::ParamSpec& p = t.cl.params[i];
                  j["params"].push_back({{"key", p.key}, {"initial", res.initial_values[i]}, {"final", res.final_values[i]},
                                         {"lower", p.lower}, {"upper", p.upper}, {"log_space", p.log_space}});
                  tuned_values.emplace_back(p.key, res.final_values[i]);
                }
                rep["closed_loop"] = j;
                trace_csv = "iteration,cost,cost_change,gradient_max_norm,step_norm,trust_region_radius,step_is_successful,runs_simulated";
                for (const auto& p : t.cl.params) trace_csv += "," + p.key;
                trace_csv += "\n";
                char buf[256];
                for (const auto& r : res.trace) {
                  std::snprintf(buf, sizeof buf, "%d,%.9g,%.9g,%.6g,%.6g,%.6g,%d,%ld", r.iteration, r.cost, r.cost_change,
                                r.gradient_max_norm, r.step_norm, r.trust_region_radius, r.step_is_successful ? 1 : 0,
                                r.runs_simulated);
                  trace_csv += buf;
                  for (double v : r.values) {
                    std::snprintf(buf, sizeof buf, ",%.9g", v);
                    trace_csv += buf;
                  }
                  trace_csv += "\n";
                }
                stack = res.tuned;
              } else {
                trace_csv = "iteration,cost\n";
                if (rep.contains("estimator_noise"))
                  for (std::size_t i = 0; i < rep["estimator_noise"]["cost_trace"].size(); ++i)
                    trace_csv += std::to_string(i) + "," + rep["estimator_noise"]["cost_trace"][i].dump() + "\n";
              }

              // The tuned config, checked by reading it back as `ffibvs sim` does.
              std::string header = "ffibvs tune " FFIBVS_VERSION ": " + t.base_config.string() + " with the tuned values of " +
                                   o->config + "\n(comments of the base config are not kept; see docs/config.md)\ntuned:";
              for (const auto& [k, v] : tuned_values) header += " " + k + "=" + check::fmt(v);
              const std::string tuned_text = tune::tuned_config_text(base_text, t.base_config.string(), tuned_values, header);
              {
                const io::Config rc = io::Config::parse(tuned_text, (out / "tuned.toml").string());
                const stack::StackParams back = io::read_stack_params(rc);
                io::read_world_params(rc);
                rc.touch("demo");
                rc.touch("scenario");
                rc.reject_unknown();
                for (const auto& [k, v] : tuned_values)
                  if (tune::stack_value(back, k) != v)
                    throw std::runtime_error("tuned.toml does not read back " + k + " = " + check::fmt(v));
              }
              io::write_file_atomic(out / "tuned.toml", tuned_text);
              io::write_file_atomic(out / "trace.csv", trace_csv);

              // Training and held-out statistics, defaults vs tuned.
              if (t.closed_loop) {
                tune::ClosedLoopOptions eo = t.cl;
                std::fprintf(stderr, "ffibvs tune: statistics (train seeds %llu.., held-out seeds %llu..%llu)\n",
                             static_cast<unsigned long long>(t.cl.train_seed), static_cast<unsigned long long>(t.heldout_seed),
                             static_cast<unsigned long long>(t.heldout_seed + t.heldout_runs - 1));
                const auto dtr = tune::evaluate_scenarios(defaults, scenarios, t.cl.train_seed, t.cl.train_runs, eo, t.threads);
                const auto ttr = tune::evaluate_scenarios(stack, scenarios, t.cl.train_seed, t.cl.train_runs, eo, t.threads);
                print_stats("train, defaults:", dtr.all);
                print_stats("train, tuned:", ttr.all);
                rep["train"]["defaults"] = set_json(dtr, t.cl.train_seed, t.cl.train_runs, t.scenarios);
                rep["train"]["tuned"] = set_json(ttr, t.cl.train_seed, t.cl.train_runs, t.scenarios);
                if (t.heldout_runs > 0) {
                  const double th0 = now();
                  const auto dho = tune::evaluate_scenarios(defaults, scenarios, t.heldout_seed, t.heldout_runs, eo, t.threads);
                  const auto tho = tune::evaluate_scenarios(stack, scenarios, t.heldout_seed, t.heldout_runs, eo, t.threads);
                  print_stats("held-out, defaults:", dho.all);
                  print_stats("held-out, tuned:", tho.all);
                  rep["heldout"]["defaults"] = set_json(dho, t.heldout_seed, t.heldout_runs, t.scenarios);
                  rep["heldout"]["tuned"] = set_json(tho, t.heldout_seed, t.heldout_runs, t.scenarios);
                  rep["heldout"]["wall_seconds"] = now() - th0;
                }
              }
              rep["wall_seconds"] = now();
              io::write_file_atomic(out / "report.json", rep.dump(2) + "\n");  // last: marks completion
              std::printf("tuned config %s, report %s, trace %s (%.1f s)\n", (out / "tuned.toml").string().c_str(),
                          (out / "report.json").string().c_str(), (out / "trace.csv").string().c_str(), now());
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
