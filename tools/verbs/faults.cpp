// ffibvs faults: the fault matrix (docs/faults.md). Runs every fault config of a directory (or
// the --config files) as a Monte Carlo and checks each config's [fault.expect] table against the
// outcomes (lib/campaign/fault_matrix.hpp), and writes faults.md and faults.json. Exit code 1
// when an expectation is violated, 2 for a bad config.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "campaign/fault_matrix.hpp"
#include "io/output_dir.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb faults_verb() {
  return {"faults", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "faults", "Fault matrix: run each fault config (configs/faults) as a Monte Carlo, assert its "
                          "[fault.expect] table, write faults.md and faults.json (docs/faults.md)");
            struct Opts {
              std::string dir, out;
              std::vector<std::string> configs;
              std::string stack;
              int runs = 50, threads = 0;
              std::uint64_t seed = 1;
              double min_success = 0.0;
              bool skip_rates = false, per_run = false, force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--dir,-d", o->dir, "directory of fault configs (every *.toml, in name order)");
            cmd->add_option("--config,-c", o->configs, "a fault config (repeatable; with or instead of --dir)");
            cmd->add_option("--out,-o", o->out, "output directory: faults.md, faults.json (created; docs/verbs.md, \"Outputs\")")->required();
            cmd->add_option("--stack", o->stack,
                            "a stack overlay (e.g. configs/stacks/ours.toml) laid over every fault config; the "
                            "faults' [fault.expect] describe the paper's stack and are then not asserted (docs/faults.md)");
            cmd->add_option("--runs,-n", o->runs, "landings per fault")->capture_default_str()->check(CLI::Range(1, 100000));
            add_seed_option(cmd, "--seed,-s", o->seed, "seed of run 0; run i uses seed+i (default 1)");
            cmd->add_option("--threads,-j", o->threads, "worker threads (0 = all cores); results do not depend on it")
                ->capture_default_str()->check(CLI::Range(0, 256));
            cmd->add_flag("--skip-rate-checks", o->skip_rates,
                          "check only the behavioural expectations (states, resets, NaN, crashes), not the rates "
                          "(meaningful only with many seeds)");
            cmd->add_flag("--per-run", o->per_run, "add every run's outcome to faults.json");
            cmd->add_flag("--force", o->force, "replace the faults.md and faults.json of an earlier ffibvs faults in --out");
            add_min_success_option(cmd, o->min_success)->description(
                "exit 1 when a fault's success rate is below this, in [0, 1] (besides its [fault.expect])");
            return [o] {
              namespace fs = std::filesystem;
              std::vector<fs::path> files;
              if (!o->dir.empty()) {
                if (!fs::is_directory(o->dir)) throw InputError(o->dir + ": no such directory");
                for (const auto& e : fs::directory_iterator(o->dir))
                  if (e.is_regular_file() && e.path().extension() == ".toml") files.push_back(e.path());
                std::sort(files.begin(), files.end());
              }
              for (const auto& c : o->configs) files.emplace_back(c);
              if (files.empty()) throw InputError("no fault configs: give --dir or --config");
              std::vector<campaign::FaultConfig> faults;  // all validated before any run
              std::vector<fs::path> overlay;
              if (!o->stack.empty()) overlay.emplace_back(o->stack);
              for (const auto& f : files)
                faults.push_back(campaign::read_fault_config(io::Config::load(f, overlay), f.string(), !o->stack.empty()));
              check_seed_range(o->seed, o->runs);
              io::OutputDir out = io::OutputDir::open(
                  o->out, {"faults", "faults.md", o->force, io::OutputDir::Sharing::Shared, {"faults.json", "faults.md"}});

              campaign::FaultMatrixOptions opt;
              opt.runs = o->runs;
              opt.seed = o->seed;
              opt.threads = worker_threads(o->threads);
              opt.rate_checks = !o->skip_rates;
              opt.per_run = o->per_run;
              opt.command = "ffibvs faults";
              if (!o->dir.empty()) opt.command += " --dir " + o->dir;
              for (const auto& c : o->configs) opt.command += " --config " + c;
              if (!o->stack.empty()) opt.command += " --stack " + o->stack;
              opt.command += " --runs " + std::to_string(o->runs) + " --seed " + std::to_string(o->seed);
              if (o->min_success > 0.0) opt.command += " --min-success " + check::fmt(o->min_success);
              if (o->skip_rates) opt.command += " --skip-rate-checks";

              const auto t0 = std::chrono::steady_clock::now();
              const auto results = campaign::run_fault_matrix(faults, opt, [&](const campaign::FaultResult& r) {
                const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                std::fprintf(stderr, "%-22s success %3d/%d, touchdowns %3d, timeouts %2d, armed %3d: %s (%.0f s)\n",
                             r.fault.name.c_str(), r.summary.successes, o->runs, r.summary.touchdowns,
                             r.summary.timeouts, r.armed, r.ok ? "ok" : "VIOLATED", wall);
                for (const auto& c : r.checks)
                  if (!c.ok) std::fprintf(stderr, "  VIOLATED: %s (measured %s)\n", c.what.c_str(), c.measured.c_str());
                for (const auto& c : r.crashes) std::fprintf(stderr, "  crash: %s\n", c.c_str());
              });
              const bool all_ok = campaign::all_met(results);
              out.write("faults.json", campaign::fault_matrix_json(results, opt));
              out.commit(campaign::fault_matrix_markdown(results, opt));  // last: marks completion
              std::printf("%zu faults, %s; report %s\n", results.size(),
                          all_ok ? "every expectation met" : "EXPECTATIONS VIOLATED", (out.path() / "faults.md").c_str());
              int below = 0;
              for (const auto& r : results) {
                const double rate = r.runs() > 0 ? r.summary.successes / static_cast<double>(r.runs()) : 0.0;
                if (rate < o->min_success) {
                  std::printf("%s: success rate %.1f %% is below --min-success %.1f %%\n", r.fault.name.c_str(),
                              100.0 * rate, 100.0 * o->min_success);
                  ++below;
                }
              }
              return all_ok && below == 0 ? kExitOk : kExitFailure;
            };
          }};
}

}  // namespace ffibvs::tools
