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
#include "campaign/shard.hpp"
#include "formats/output_dir.hpp"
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
              std::string shard;  // "" = every run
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
            cmd->add_option("--shard", o->shard,
                            "K/N: run only shard K (0-based) of N of every fault's --runs runs into a shard directory "
                            "for ffibvs merge (docs/verbs.md); expectations are checked by the merge");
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
              std::vector<std::string> hashes;             // of each config's text (shards)
              std::vector<fs::path> overlay;
              if (!o->stack.empty()) overlay.emplace_back(o->stack);
              for (const auto& f : files) {
                const io::Config c = io::Config::load(f, overlay);
                hashes.push_back(campaign::config_hash(c.text()));
                faults.push_back(campaign::read_fault_config(c, f.string(), !o->stack.empty()));
              }
              check_seed_range(o->seed, o->runs);
              const bool sharded = !o->shard.empty();
              campaign::ShardSpec shard;
              if (sharded) {
                shard = campaign::parse_shard(o->shard, o->runs);
                if (o->min_success > 0.0)
                  throw InputError("--min-success with --shard: the rates are the whole campaign's; give "
                                   "--min-success to ffibvs merge");
              }
              io::OutputDir out =
                  sharded ? io::OutputDir::open(o->out, {"faults", campaign::kShardMarker, o->force})
                          : io::OutputDir::open(o->out, {"faults", "faults.md", o->force,
                                                         io::OutputDir::Sharing::Shared, {"faults.json", "faults.md"}});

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
              if (sharded) {  // the runs of the shard, every fault; the merge evaluates them
                campaign::ShardInfo info;
                info.verb = "faults";
                info.shard = shard;
                info.runs = o->runs;
                info.seed = o->seed;
                info.range = campaign::shard_range(shard, o->runs);
                info.tool_version = FFIBVS_VERSION;
                info.build_id = campaign::build_id();
                info.threads = opt.threads;
                info.stack = o->stack;
                info.command = opt.command;
                info.rate_checks = opt.rate_checks;
                info.per_run = opt.per_run;
                std::string all_hashes;
                for (std::size_t j = 0; j < faults.size(); ++j) {
                  const campaign::FaultRuns r =
                      campaign::run_fault_runs(faults[j], info.range.begin, info.range.end, o->seed, opt.threads);
                  out.write(campaign::fault_outcomes_name(j),
                            campaign::outcomes_csv(r.outcomes, info.range.begin, r.crashed_runs));
                  info.faults.push_back({files[j].string(), hashes[j], r.crashed_runs, r.crashes});
                  all_hashes += hashes[j];
                  std::fprintf(stderr, "%-22s shard %d/%d: runs %d..%d, %zu crashed\n", faults[j].name.c_str(),
                               shard.index, shard.count, info.range.begin, info.range.end - 1, r.crashes.size());
                }
                info.config_hash = campaign::config_hash(all_hashes);
                info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                out.commit(campaign::shard_json(info));  // last: marks completion
                std::printf("%zu faults, shard %d/%d (runs %d..%d of %d) in %s; ffibvs merge checks the expectations\n",
                            faults.size(), shard.index, shard.count, info.range.begin, info.range.end - 1, o->runs,
                            out.path().string().c_str());
                return kExitOk;
              }
              const auto results = campaign::run_fault_matrix(faults, opt, [&](const campaign::FaultResult& r) {
                const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                std::fprintf(stderr, "%-22s success %3d/%d, touchdowns %3d, timeouts %2d, armed %3d: %s (%.0f s)\n",
                             r.fault.name.c_str(), r.summary.successes, o->runs, r.summary.touchdowns,
                             r.summary.timeouts, r.armed, r.ok ? "ok" : "VIOLATED", wall);
                for (const auto& c : r.checks)
                  if (!c.ok) std::fprintf(stderr, "  VIOLATED: %s (measured %s)\n", c.what.c_str(), c.measured.c_str());
                for (const auto& c : r.crashes) std::fprintf(stderr, "  crash: %s\n", c.c_str());
              });
              out.write("faults.json", campaign::fault_matrix_json(results, opt));
              out.commit(campaign::fault_matrix_markdown(results, opt));  // last: marks completion
              const campaign::FaultVerdict v =
                  campaign::fault_matrix_verdict(results, o->min_success, (out.path() / "faults.md").string());
              std::fputs(v.text.c_str(), stdout);
              return v.ok ? kExitOk : kExitFailure;
            };
          }};
}

}  // namespace ffibvs::tools
