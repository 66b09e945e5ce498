// ffibvs tune: automated tuning with Ceres (docs/tune.md). Fits the estimator noise on simulated
// runs with truth and/or the landing stack's settings on closed-loop outcomes (configs x seeds,
// common random numbers), validates defaults and tuned values on held-out seeds
// (tune::run_tuning), and writes DIR/tuned.toml (a complete config), DIR/trace.csv and, last,
// DIR/report.json. With --validate-only TUNED.toml only the held-out validation (defaults vs
// TUNED.toml's stack), into DIR/heldout.json, or with --shard K/N shard K of it into a shard
// directory that ffibvs merge combines (lib/campaign/heldout_shard.hpp).

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "campaign/heldout_shard.hpp"
#include "core/error.hpp"
#include "formats/output_dir.hpp"
#include "tune/tuning.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb tune_verb() {
  return {"tune", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "tune", "Fit estimator noise and landing-stack settings with Ceres on simulated "
                        "landings (common random numbers), validate on held-out seeds; writes "
                        "tuned.toml, report.json, trace.csv");
            struct Opts {
              std::string config, out, validate_only, shard;
              int threads = 0;  // 0: the tune config's tune.threads
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "tune config (TOML with [tune]; docs/tune.md)")->required();
            cmd->add_option("--out,-o", o->out, "output directory (created; docs/verbs.md, \"Outputs\")")->required();
            cmd->add_flag("--force", o->force, "replace what an earlier ffibvs tune wrote in --out");
            cmd->add_option("--validate-only", o->validate_only,
                            "TUNED.toml: no fit, only the held-out validation of the defaults vs this config's stack "
                            "(heldout.json; docs/tune.md)");
            cmd->add_option("--shard", o->shard,
                            "K/N, with --validate-only: only held-out runs [floor(K*R/N), floor((K+1)*R/N)) of every "
                            "scenario, into a shard directory for ffibvs merge (docs/verbs.md)");
            cmd->add_option("--threads,-j", o->threads,
                            "with --validate-only: worker threads (0 = the tune config's tune.threads); results do "
                            "not depend on it")
                ->capture_default_str()->check(CLI::Range(0, 256));
            return [o] {
              namespace fs = std::filesystem;
              const auto t0 = std::chrono::steady_clock::now();
              const auto now = [t0] {
                return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              };
              if (!o->shard.empty() && o->validate_only.empty())
                throw InputError("--shard " + o->shard + ": only the held-out validation is sharded; give "
                                 "--validate-only TUNED.toml (the tuned config of a tuning)");
              if (o->threads != 0 && o->validate_only.empty())
                throw InputError("--threads " + std::to_string(o->threads) +
                                 ": only with --validate-only (a tuning uses the tune config's tune.threads)");
              if (!o->validate_only.empty()) {  // the held-out validation alone, whole or one shard
                const campaign::HeldoutValidation v = campaign::load_heldout_validation(o->config, o->validate_only);
                const tune::TuneConfig& t = v.setup.config;
                const int threads = o->threads > 0 ? o->threads : t.threads;
                const bool sharded = !o->shard.empty();
                campaign::ShardSpec shard;  // the whole validation: shard 0 of 1
                if (sharded) shard = campaign::parse_shard(o->shard, t.heldout_runs);
                const campaign::RunRange range = campaign::shard_range(shard, t.heldout_runs);
                io::OutputDir out =
                    io::OutputDir::open(o->out, {"tune", sharded ? campaign::kShardMarker : "heldout.json", o->force});
                out.begin();  // an earlier marker goes first: a killed rerun never looks complete
                std::fprintf(stderr,
                             "ffibvs tune: held-out validation%s, defaults vs %s: %zu scenario(s) x runs %d..%d of %d "
                             "(seeds %llu..%llu), %d threads\n",
                             sharded ? (" shard " + o->shard).c_str() : "", o->validate_only.c_str(),
                             t.scenarios.size(), range.begin, range.end - 1, t.heldout_runs,
                             static_cast<unsigned long long>(t.heldout_seed + static_cast<std::uint64_t>(range.begin)),
                             static_cast<unsigned long long>(t.heldout_seed + static_cast<std::uint64_t>(range.end) - 1),
                             threads);
                const double fly0 = now();
                const campaign::HeldoutRuns runs = campaign::fly_heldout(v, range, threads);
                const double wall = now() - fly0;  // the landings' wall time, as report.json's heldout
                if (sharded) {
                  campaign::write_heldout_shard(
                      campaign::heldout_shard_info(v, shard, FFIBVS_VERSION, threads, wall), runs, out);
                  std::printf("shard %s of the held-out validation (runs %d..%d of %d per scenario): %s (%.1f s)\n",
                              o->shard.c_str(), range.begin, range.end - 1, t.heldout_runs, out.path().string().c_str(),
                              wall);
                } else {
                  const std::string result = campaign::heldout_result_json(v, runs, FFIBVS_VERSION, threads, wall);
                  out.commit(result);  // last: marks completion
                  std::printf("held-out validation %s (%.1f s)\n%s", (out.path() / "heldout.json").string().c_str(), wall,
                              campaign::heldout_summary_text(result).c_str());
                }
                return kExitOk;
              }
              const tune::TuneSetup setup = tune::load_tune_setup(o->config);  // every input, before any run
              io::OutputDir out = io::OutputDir::open(o->out, {"tune", "report.json", o->force});
              out.begin();  // the earlier report.json goes first: a killed rerun never looks complete
              tune::TuneHooks hooks;
              hooks.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
              hooks.tuned = [&](const tune::TuneOutputs& t) {
                out.write("tuned.toml", t.tuned_toml);
                out.write("trace.csv", t.trace_csv);
              };
              hooks.now = now;
              const fs::path dir = out.path();
              const tune::TuneOutputs res = tune::run_tuning(setup, FFIBVS_VERSION, (dir / "tuned.toml").string(), hooks);
              out.commit(res.report_json);  // last: marks completion
              std::printf("tuned config %s, report %s, trace %s (%.1f s)\n", (dir / "tuned.toml").string().c_str(),
                          (dir / "report.json").string().c_str(), (dir / "trace.csv").string().c_str(), now());
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
