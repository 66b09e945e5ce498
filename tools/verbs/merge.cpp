// ffibvs merge: combines the shard directories of `ffibvs sim --shard K/N` (given in any order)
// into exactly what `ffibvs sim --runs R --seed S` would have written, or those of `ffibvs faults
// --shard K/N` into the faults.json and faults.md of one `ffibvs faults` (lib/campaign/shard.hpp), or
// those of `ffibvs tune --validate-only --shard K/N` into the heldout.json of one unsharded
// validation (lib/campaign/heldout_shard.hpp).

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "campaign/heldout_shard.hpp"
#include "campaign/shard.hpp"
#include "core/error.hpp"
#include "formats/output_dir.hpp"
#include "io/monte_carlo_io.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb merge_verb() {
  return {"merge", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "merge", "Combine the shard directories of ffibvs sim --shard K/N into the runs.csv, summary.json "
                         "and datasets one ffibvs sim would have written (faults shards: faults.json, faults.md; tune "
                         "validation shards: heldout.json)");
            struct Opts {
              std::vector<std::string> shards;
              std::string out;
              double min_success = 0.0;
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("shards", o->shards, "shard directories (every K of 0..N-1 once, any order)")
                ->required();
            cmd->add_option("--out,-o", o->out, "output directory (created; docs/verbs.md, \"Outputs\")")->required();
            cmd->add_flag("--force", o->force, "replace what an earlier ffibvs merge or sim wrote in --out");
            add_min_success_option(cmd, o->min_success);
            return [o] {
              const auto t0 = std::chrono::steady_clock::now();
              const std::vector<std::filesystem::path> dirs(o->shards.begin(), o->shards.end());
              for (const std::filesystem::path& d : dirs)  // --force there would remove the shard
                if (std::filesystem::weakly_canonical(d) == std::filesystem::weakly_canonical(o->out))
                  throw InputError("--out " + o->out + " is the shard directory " + d.string() +
                                   ": write the merge elsewhere");
              const campaign::ShardSet set = campaign::read_shards(dirs);
              if (set.info.verb == "faults") {  // the fault matrix, as one ffibvs faults writes it
                campaign::FaultMatrixOptions opt;
                const std::vector<campaign::FaultResult> results = campaign::merged_fault_results(set, opt);
                if (o->min_success > 0.0) opt.command += " --min-success " + check::fmt(o->min_success);
                io::OutputDir out = io::OutputDir::open(o->out, {"faults", "faults.md", o->force,
                                                                 io::OutputDir::Sharing::Shared,
                                                                 {"faults.json", "faults.md"}});
                out.write("faults.json", campaign::fault_matrix_json(results, opt));
                out.commit(campaign::fault_matrix_markdown(results, opt));  // last: marks completion
                std::printf("merged %d shards of %zu faults: %d runs each, seeds %llu..%llu\n", set.info.shard.count,
                            results.size(), set.info.runs, static_cast<unsigned long long>(set.info.seed),
                            static_cast<unsigned long long>(set.info.seed + static_cast<std::uint64_t>(set.info.runs) - 1));
                const campaign::FaultVerdict v =
                    campaign::fault_matrix_verdict(results, o->min_success, (out.path() / "faults.md").string());
                std::fputs(v.text.c_str(), stdout);
                return v.ok ? kExitOk : kExitFailure;
              }
              if (set.info.verb == "tune") {  // the held-out validation, as one ffibvs tune --validate-only writes it
                if (o->min_success > 0.0)
                  throw InputError("--min-success: not for tune validation shards (heldout.json compares two stacks)");
                io::OutputDir out = io::OutputDir::open(o->out, {"tune", "heldout.json", o->force});
                out.begin();
                const std::string result = campaign::merged_heldout_json(set);
                out.commit(result);  // last: marks completion
                std::printf("merged %d shards of the held-out validation: %d runs per scenario, seeds %llu..%llu: %s\n%s",
                            set.info.shard.count, set.info.runs, static_cast<unsigned long long>(set.info.seed),
                            static_cast<unsigned long long>(set.info.seed + static_cast<std::uint64_t>(set.info.runs) - 1),
                            (out.path() / "heldout.json").string().c_str(),
                            campaign::heldout_summary_text(result).c_str());
                return kExitOk;
              }
              io::OutputDir out = io::OutputDir::open(o->out, {"sim", "summary.json", o->force});
              const sim::MonteCarloSummary m = campaign::merged_summary(set);
              campaign::write_merged(set, m, out);
              const double merge_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              std::printf("merged %d shards: %d runs, seeds %llu..%llu, in %.3f s\n", set.info.shard.count,
                          set.info.runs, static_cast<unsigned long long>(set.info.seed),
                          static_cast<unsigned long long>(set.info.seed + static_cast<std::uint64_t>(set.info.runs) - 1),
                          merge_s);
              std::fputs(io::summary_text(m, out.path().string()).c_str(), stdout);
              return min_success_exit(m.success_rate, o->min_success);
            };
          }};
}

}  // namespace ffibvs::tools
