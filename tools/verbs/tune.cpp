// ffibvs tune: automated tuning with Ceres (docs/tune.md). Fits the estimator noise on simulated
// runs with truth and/or the landing stack's settings on closed-loop outcomes (configs x seeds,
// common random numbers), validates defaults and tuned values on held-out seeds
// (tune::run_tuning), and writes DIR/tuned.toml (a complete config), DIR/trace.csv and, last,
// DIR/report.json.

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "io/dataset_writer.hpp"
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
              const tune::TuneSetup setup = tune::load_tune_setup(o->config);  // every input, before any run
              const fs::path out(o->out);
              if (fs::exists(out / "report.json") && !o->force)
                throw InputError(out.string() + ": holds a previous tuning (report.json); use --force or another --out");
              fs::create_directories(out);
              tune::TuneHooks hooks;
              hooks.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
              hooks.tuned = [&](const tune::TuneOutputs& t) {
                io::write_file_atomic(out / "tuned.toml", t.tuned_toml);
                io::write_file_atomic(out / "trace.csv", t.trace_csv);
              };
              hooks.now = now;
              const tune::TuneOutputs res = tune::run_tuning(setup, FFIBVS_VERSION, (out / "tuned.toml").string(), hooks);
              io::write_file_atomic(out / "report.json", res.report_json);  // last: marks completion
              std::printf("tuned config %s, report %s, trace %s (%.1f s)\n", (out / "tuned.toml").string().c_str(),
                          (out / "report.json").string().c_str(), (out / "trace.csv").string().c_str(), now());
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
