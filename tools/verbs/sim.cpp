// ffibvs sim: N closed-loop landings in the CVODE world (run i uses seed S+i), a per-run CSV,
// summary.json, and full datasets (docs/log-format.md) of the first --record runs.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/dataset_writer.hpp"
#include "io/monte_carlo_io.hpp"
#include "io/output_dir.hpp"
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
            return [o] {
              check_seed_range(o->seed, o->runs);
              const io::Config c = io::Config::load(o->config);
              const io::ScenarioConfig sc = io::read_scenario_config(c);
              const stack::StackParams& sp = sc.stack;
              sim::WorldParams wp = sc.world;
              if (o->camera == "images")  // the image-level loop: render + detect in place of the features
                wp.camera.frame_hook = image_camera_hook(sc);
              io::OutputDir out = io::OutputDir::open(o->out, {"sim", "summary.json", o->force});
              const int threads = o->camera == "images" ? 1 : worker_threads(o->threads);  // images: one renderer
              const auto t0 = std::chrono::steady_clock::now();
              const auto now = [t0] {
                return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              };
              std::fprintf(stderr, "ffibvs sim: %d runs, seeds %llu..%llu, %d threads\n", o->runs,
                           static_cast<unsigned long long>(o->seed),
                           static_cast<unsigned long long>(o->seed + static_cast<std::uint64_t>(o->runs) - 1), threads);
              const auto progress = [&](int done, int total) {
                if (done == total || done % std::max(1, total / 20) == 0)
                  std::fprintf(stderr, "\r  %d/%d runs (%.1f s)", done, total, now());
                if (done == total) std::fprintf(stderr, "\n");
              };
              const sim::MonteCarloResult mc =
                  sim::run_monte_carlo(sp, wp, o->runs, o->seed, threads, progress, now);

              out.write("runs.csv", io::runs_csv(mc.outcomes));

              // Datasets of the first runs (re-run with recording: same seed, same result).
              const std::string& config_text = c.text();  // merged with its base, if any
              for (int i = 0; i < std::min(o->record, o->runs); ++i) {
                sim::WorldRecord rec;
                const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(i);
                const sim::WorldOutcome r = sim::run_world(sp, wp, seed, &rec);
                char name[32];
                std::snprintf(name, sizeof name, "run_%04d", i);
                io::write_world_dataset(out.add(name), rec, r,
                                        io::DatasetMeta{"sim", FFIBVS_VERSION, seed, o->config, config_text});
              }

              nlohmann::json j = io::summary_json(mc.summary);
              j["seed"] = o->seed;
              j["threads"] = threads;
              j["config_file"] = o->config;
              j["tool_version"] = FFIBVS_VERSION;
              out.commit(j.dump(2) + "\n");  // last: marks completion

              const auto& m = mc.summary;
              std::printf("runs %d, successes %d (%.1f %%), touchdowns %d (%d in Landing), sea %d, timeouts %d\n",
                          m.runs, m.successes, 100.0 * m.success_rate, m.touchdowns, m.touchdowns_in_landing,
                          m.sea, m.timeouts);
              std::printf("touchdown error mean %.3f m, std %.3f m, max %.3f m; max |vz_rel| %.2f m/s; "
                          "mean time to land %.1f s\n",
                          m.touchdown_error_mean_m, m.touchdown_error_std_m, m.touchdown_error_max_m,
                          m.touchdown_vz_rel_max_mps, m.mean_time_to_land_s);
              std::printf("success rate 95 %% interval [%.1f %%, %.1f %%]; touchdown error p50/p95/p99 %.3f/%.3f/%.3f m; "
                          "|vz_rel| p50/p95/p99 %.2f/%.2f/%.2f m/s\n",
                          100.0 * m.success_rate_ci95.low, 100.0 * m.success_rate_ci95.high,
                          m.touchdown_error_q_m.p50, m.touchdown_error_q_m.p95, m.touchdown_error_q_m.p99,
                          m.touchdown_vz_rel_q_mps.p50, m.touchdown_vz_rel_q_mps.p95, m.touchdown_vz_rel_q_mps.p99);
              std::printf("simulated %.0f s in %.2f s wall (%.0fx realtime); results in %s\n", m.sim_seconds,
                          m.wall_seconds, m.realtime_factor, out.path().string().c_str());
              if (m.success_rate < o->min_success) {
                std::printf("success rate %.1f %% is below --min-success %.1f %%\n", 100.0 * m.success_rate,
                            100.0 * o->min_success);
                return kExitFailure;
              }
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
