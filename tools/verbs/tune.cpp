// ffibvs tune: automated tuning with Ceres (docs/tune.md). Fits the estimator noise on simulated
// runs with truth and/or the landing stack's settings on closed-loop outcomes (configs x seeds,
// common random numbers), validates defaults and tuned values on held-out seeds
// (tune::run_tuning), and writes DIR/tuned.toml (a complete config), DIR/trace.csv and, last,
// DIR/report.json.

#include <chrono>
#include <cstdio>
#include <filesystem>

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
              std::string config, out;
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "tune config (TOML with [tune]; docs/tune.md)")->required();
            cmd->add_option("--out,-o", o->out, "output directory (created; docs/verbs.md, \"Outputs\")")->required();
            cmd->add_flag("--force", o->force, "replace what an earlier ffibvs tune wrote in --out");
            return [o] {
              namespace fs = std::filesystem;
              const auto t0 = std::chrono::steady_clock::now();
              const auto now = [t0] {
                return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              };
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
