// ffibvs sweep: a sweep file (docs/sweep.md) run cell by cell on this machine, or written out as a
// Slurm job array (one `ffibvs sim --shard` per task) with a dependent merge job; --collect turns
// the merged cell directories into sweep.json / sweep.csv.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "campaign/sweep.hpp"
#include "formats/output_dir.hpp"
#include "io/monte_carlo_io.hpp"
#include "sim/monte_carlo.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json read_summary(const fs::path& f) {
  std::error_code ec;
  if (!fs::is_regular_file(f, ec))
    throw InputError(f.string() + ": missing (no merged result for this cell: did `ffibvs merge` run for it?)");
  std::ifstream in(f, std::ios::binary);
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(f.string() + ": not valid JSON: " + e.what());
  }
}

/// sweep.json and sweep.csv from DIR/cell_NNNN/summary.json (the local run's or the merge's).
int collect(const campaign::SweepSpec& s, const fs::path& dir, bool force) {
  std::vector<json> summaries;
  for (const campaign::SweepCell& c : s.cells) {
    const fs::path f = dir / c.name() / "summary.json";
    summaries.push_back(read_summary(f));
    campaign::check_cell_summary(c, summaries.back(), f.string());
  }
  io::OutputDir out = io::OutputDir::open(
      dir, {"sweep-collect", "sweep.json", force, io::OutputDir::Sharing::Shared, {"sweep.json", "sweep.csv"}});
  out.write("sweep.csv", campaign::sweep_csv(s, summaries));
  out.commit(campaign::sweep_json(s, summaries));
  std::printf("%zu cells collected: %s, %s\n", s.cells.size(), (out.path() / "sweep.json").string().c_str(),
              (out.path() / "sweep.csv").string().c_str());
  return kExitOk;
}

void print_cell(const campaign::SweepCell& c, const sim::MonteCarloSummary& m) {
  std::string what;
  for (const auto& a : c.assignments) what += (what.empty() ? "" : ", ") + a.key + " = " + a.value.toml;
  std::printf("%s (%s): %d/%d successes (%.1f %%, 95 %% [%.1f, %.1f] %%), touchdown error mean %.3f m, "
              "p95 |vz_rel| %.2f m/s\n",
              c.name().c_str(), what.c_str(), m.successes, m.runs, 100.0 * m.success_rate,
              100.0 * m.success_rate_ci95.low, 100.0 * m.success_rate_ci95.high, m.touchdown_error_mean_m,
              m.touchdown_vz_rel_q_mps.p95);
}

}  // namespace

Verb sweep_verb() {
  return {"sweep", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "sweep", "A grid or list of config variations (docs/sweep.md): every cell's Monte Carlo here, or a "
                         "Slurm job array (--slurm) with a dependent merge; sweep.json, sweep.csv");
            struct Opts {
              std::string config, out, collect, ffibvs, partition, time = "01:00:00";
              int threads = 0, cpus = 1;
              bool slurm = false, force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "sweep file (TOML, docs/sweep.md)")->required();
            auto* out_opt = cmd->add_option("--out,-o", o->out, "output directory (created; docs/sweep.md, \"Outputs\")");
            auto* collect_opt = cmd->add_option(
                "--collect", o->collect,
                "write DIR/sweep.json and DIR/sweep.csv from the merged cell directories DIR/cell_NNNN (the "
                "merge job does this)");
            out_opt->excludes(collect_opt);
            cmd->add_option("--threads,-j", o->threads, "worker threads of the local run (0 = all cores); results do not depend on it")
                ->capture_default_str()->check(CLI::Range(0, 256));
            cmd->add_flag("--force", o->force, "replace what an earlier ffibvs sweep wrote in --out (or --collect)");
            auto* slurm = cmd->add_flag("--slurm", o->slurm,
                                        "write the cells and the Slurm scripts (sweep.sbatch, merge.sbatch, submit.sh) "
                                        "instead of running");
            slurm->excludes(collect_opt);
            cmd->add_option("--ffibvs", o->ffibvs, "--slurm: the ffibvs binary the jobs run (default: this one)")->needs(slurm);
            cmd->add_option("--slurm-partition", o->partition, "--slurm: #SBATCH --partition (default: the cluster's)")->needs(slurm);
            cmd->add_option("--slurm-time", o->time, "--slurm: #SBATCH --time of each task and of the merge job")
                ->capture_default_str()->needs(slurm);
            cmd->add_option("--slurm-cpus", o->cpus, "--slurm: #SBATCH --cpus-per-task (each task's sim --threads)")
                ->capture_default_str()->check(CLI::Range(1, 256))->needs(slurm);
            return [o] {
              const campaign::SweepSpec s = campaign::load_sweep(o->config);
              check_seed_range(s.seed, s.runs, "sweep.seed");
              if (!o->collect.empty()) return collect(s, o->collect, o->force);
              if (o->out.empty()) throw InputError("ffibvs sweep: --out DIR (or --collect DIR) is required");
              campaign::check_sweep_cells(s);  // every cell's config, before anything is written or run
              const std::string marker = o->slurm ? "submit.sh" : "sweep.json";
              io::OutputDir out = io::OutputDir::open(o->out, {"sweep", marker, o->force});
              for (const campaign::SweepCell& c : s.cells)
                out.write(fs::path("cells") / (c.name() + ".toml"), campaign::cell_config_text(s, c));

              if (o->slurm) {
                campaign::SlurmOptions so;
                std::error_code ec;
                so.ffibvs = o->ffibvs.empty() ? fs::read_symlink("/proc/self/exe", ec) : fs::absolute(o->ffibvs);
                if (so.ffibvs.empty()) throw InputError("--ffibvs: cannot find this binary's path; give --ffibvs PATH");
                so.sweep_file = fs::absolute(o->config).lexically_normal();
                so.out_dir = fs::absolute(out.path()).lexically_normal();
                so.partition = o->partition;
                so.time = o->time;
                so.cpus = o->cpus;
                const int tasks = campaign::slurm_task_count(s);
                if (tasks > 1001)
                  std::fprintf(stderr, "ffibvs sweep: warning: %d array tasks; Slurm's default MaxArraySize is 1001 "
                                       "(fewer shards, or ask the cluster's limit: scontrol show config)\n", tasks);
                fs::create_directories(out.add("logs"));  // Slurm does not create the --output directory
                out.write("sweep.sbatch", campaign::slurm_array_script(s, so));
                out.write("merge.sbatch", campaign::slurm_merge_script(s, so));
                out.commit(campaign::slurm_submit_script(so));
                fs::permissions(out.path() / "submit.sh", fs::perms::owner_exec | fs::perms::group_exec,
                                fs::perm_options::add, ec);
                std::printf("%zu cells x %d shards = %d array tasks; submit with: bash %s\n", s.cells.size(), s.shards,
                            tasks, (so.out_dir / "submit.sh").string().c_str());
                return kExitOk;
              }

              const int threads = worker_threads(o->threads);
              const auto t0 = std::chrono::steady_clock::now();
              const auto now = [t0] {
                return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              };
              std::fprintf(stderr, "ffibvs sweep: %zu cells x %d runs, seeds %llu..%llu in every cell, %d threads\n",
                           s.cells.size(), s.runs, static_cast<unsigned long long>(s.seed),
                           static_cast<unsigned long long>(s.seed + static_cast<std::uint64_t>(s.runs) - 1), threads);
              std::vector<json> summaries;
              for (const campaign::SweepCell& c : s.cells) {
                const fs::path cell_file = out.path() / "cells" / (c.name() + ".toml");
                const io::ScenarioConfig sc = campaign::load_cell_config(s, c, cell_file);
                const auto progress = [&](int done, int total) {
                  if (done == total || done % std::max(1, total / 20) == 0)
                    std::fprintf(stderr, "\r  %s (%d/%zu): %d/%d runs (%.1f s)", c.name().c_str(), c.index + 1,
                                 s.cells.size(), done, total, now());
                  if (done == total) std::fprintf(stderr, "\n");
                };
                const sim::MonteCarloResult mc =
                    sim::run_monte_carlo(sc.stack, sc.world, c.runs, c.seed, threads, progress, now);
                // The files `ffibvs sim --config cells/cell_NNNN.toml --runs R --seed S --record 0` writes.
                out.write(fs::path(c.name()) / "runs.csv", io::runs_csv(mc.outcomes));
                json j = io::sim_summary_json(mc.summary, {c.seed, threads, cell_file.string(), FFIBVS_VERSION});
                out.write(fs::path(c.name()) / "summary.json", j.dump(2) + "\n");
                summaries.push_back(std::move(j));
                print_cell(c, mc.summary);
              }
              out.write("sweep.csv", campaign::sweep_csv(s, summaries));
              out.commit(campaign::sweep_json(s, summaries));  // last: marks completion
              std::printf("sweep of %zu cells in %.1f s; results in %s (report: ffibvs report %s)\n", s.cells.size(),
                          now(), out.path().string().c_str(), out.path().string().c_str());
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
