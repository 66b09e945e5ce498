// ffibvs sim: N closed-loop landings in the CVODE world (run i uses seed S+i), a per-run CSV,
// summary.json, and full datasets (docs/log-format.md) of the first --record runs. With --shard K/N,
// only the runs of shard K into a shard directory that ffibvs merge combines (lib/campaign/shard.hpp).

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "campaign/shard.hpp"
#include "core/error.hpp"
#include "formats/output_dir.hpp"
#include "io/dataset_writer.hpp"
#include "io/monte_carlo_io.hpp"
#include "io/scenario_io.hpp"
#include "sim/monte_carlo.hpp"
#include "verbs/verb.hpp"
#include "verbs/vision_config.hpp"

namespace ffibvs::tools {

Verb sim_verb() {
  return {"sim", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "sim", "Closed-loop landings in the simulated world (quadrotor, ship, sensors; "
                       "CVODE): per-run CSV, summary.json and recorded datasets");
            struct Opts {
              std::string config, out;
              int runs = 10, threads = 0, record = 1;
              std::uint64_t seed = 1;
              double min_success = 0.0;
              std::string camera = "features";
              std::string shard;  // "" = the whole campaign
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "TOML config file")->required();
            cmd->add_option("--out,-o", o->out, "output directory (created; docs/verbs.md, \"Outputs\")")->required();
            cmd->add_option("--runs,-n", o->runs, "number of landings")->capture_default_str()->check(CLI::Range(1, 1000000));
            add_seed_option(cmd, "--seed,-s", o->seed, "seed of run 0; run i uses seed+i (default 1)");
            cmd->add_option("--threads,-j", o->threads, "worker threads (0 = all cores); results do not depend on it")
                ->capture_default_str()->check(CLI::Range(0, 256));
            cmd->add_option("--record", o->record, "write a full dataset for the first N runs")
                ->capture_default_str()->check(CLI::Range(0, 1000000));
            cmd->add_flag("--force", o->force, "replace what an earlier ffibvs sim wrote in --out");
            add_min_success_option(cmd, o->min_success);
            cmd->add_option("--camera", o->camera, "features (ideal detections + pixel noise) or images (each frame "
                                                   "rendered and its tags detected, docs/vision.md: slow, 1 thread)")
                ->capture_default_str()->check(CLI::IsMember({"features", "images"}));
            cmd->add_option("--shard", o->shard,
                            "K/N: run only shard K (0-based) of N of the --runs runs, runs [floor(K*R/N), "
                            "floor((K+1)*R/N)), into a shard directory for ffibvs merge (docs/verbs.md)");
            return [o] {
              check_seed_range(o->seed, o->runs);
              const bool sharded = !o->shard.empty();
              campaign::ShardSpec shard;  // the whole campaign: shard 0 of 1
              if (sharded) {
                shard = campaign::parse_shard(o->shard, o->runs);
                if (o->min_success > 0.0)
                  throw InputError("--min-success with --shard: the rate is the whole campaign's; give "
                                   "--min-success to ffibvs merge");
              }
              const campaign::RunRange range = campaign::shard_range(shard, o->runs);
              const io::Config c = io::Config::load(o->config);
              const io::ScenarioConfig sc = io::read_scenario_config(c);
              const stack::StackParams& sp = sc.stack;
              sim::WorldParams wp = sc.world;
              if (o->camera == "images")  // the image-level loop: render + detect in place of the features
                wp.camera.frame_hook = image_camera_hook(sc);
              io::OutputDir out =
                  io::OutputDir::open(o->out, {"sim", sharded ? campaign::kShardMarker : "summary.json", o->force});
              const int threads = o->camera == "images" ? 1 : worker_threads(o->threads);  // images: one renderer
              const auto t0 = std::chrono::steady_clock::now();
              const auto now = [t0] {
                return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              };
              if (sharded)
                std::fprintf(stderr, "ffibvs sim: shard %d/%d: runs %d..%d of %d, seeds %llu..%llu, %d threads\n",
                             shard.index, shard.count, range.begin, range.end - 1, o->runs,
                             static_cast<unsigned long long>(o->seed + static_cast<std::uint64_t>(range.begin)),
                             static_cast<unsigned long long>(o->seed + static_cast<std::uint64_t>(range.end) - 1),
                             threads);
              else
                std::fprintf(stderr, "ffibvs sim: %d runs, seeds %llu..%llu, %d threads\n", o->runs,
                             static_cast<unsigned long long>(o->seed),
                             static_cast<unsigned long long>(o->seed + static_cast<std::uint64_t>(o->runs) - 1),
                             threads);
              const auto progress = [&](int done, int total) {
                if (done == total || done % std::max(1, total / 20) == 0)
                  std::fprintf(stderr, "\r  %d/%d runs (%.1f s)", done, total, now());
                if (done == total) std::fprintf(stderr, "\n");
              };
              const sim::MonteCarloResult mc =
                  sim::run_monte_carlo_range(sp, wp, range.begin, range.end, o->seed, threads, progress, now);

              if (sharded)
                out.write(campaign::kOutcomesFile, campaign::outcomes_csv(mc.outcomes, range.begin));
              else
                out.write("runs.csv", io::runs_csv(mc.outcomes));

              // Datasets of the first runs (re-run with recording: same seed, same result).
              const std::string& config_text = c.text();  // merged with its base, if any
              for (int i = range.begin; i < std::min(o->record, range.end); ++i) {
                sim::WorldRecord rec;
                const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(i);
                const sim::WorldOutcome r = sim::run_world(sp, wp, seed, &rec);
                io::write_world_dataset(out.add(campaign::run_dataset_name(i)), rec, r,
                                        io::DatasetMeta{"sim", FFIBVS_VERSION, seed, o->config, config_text});
              }

              const auto& m = mc.summary;
              if (sharded) {
                campaign::ShardInfo info;
                info.shard = shard;
                info.runs = o->runs;
                info.seed = o->seed;
                info.range = range;
                info.record = o->record;
                info.camera = o->camera;
                info.config_file = o->config;
                info.config_hash = campaign::config_hash(config_text);
                info.tool_version = FFIBVS_VERSION;
                info.build_id = campaign::build_id();
                info.threads = threads;
                info.wall_seconds = m.wall_seconds;
                out.commit(campaign::shard_json(info));  // last: marks completion
                std::printf("shard %d/%d (runs %d..%d of %d): ", shard.index, shard.count, range.begin,
                            range.end - 1, o->runs);
              } else {
                out.commit(io::sim_summary_json(m, io::SimRunInfo{o->seed, threads, o->config, FFIBVS_VERSION})
                               .dump(2) +
                           "\n");  // last: marks completion
              }
              std::fputs(io::summary_text(m, out.path().string()).c_str(), stdout);
              return min_success_exit(m.success_rate, o->min_success);
            };
          }};
}

}  // namespace ffibvs::tools
