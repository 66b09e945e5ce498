// ffibvs synth: ship motion and ship sensor logs without a UAV (sim/synth.hpp), written as a
// dataset directory (docs/log-format.md): ship_nav.csv, truth.csv, ship_track.csv, meta.json.

#include <cstdio>
#include <filesystem>

#include "formats/log_format.hpp"
#include "formats/output_dir.hpp"
#include "io/dataset_writer.hpp"
#include "io/scenario_io.hpp"
#include "io/world_io.hpp"
#include "sim/synth.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb synth_verb() {
  return {"synth", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "synth", "Ship motion and ship GPS/INS logs without a UAV (the world's ship, sensors "
                         "and link; for estimator studies), written as a dataset directory");
            struct Opts {
              std::string config, out;
              std::uint64_t seed = 1;
              double duration_s = 300.0, truth_rate_hz = 10.0;
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "TOML config file ([world] as for ffibvs sim)")->required();
            cmd->add_option("--out,-o", o->out, "dataset directory to create (docs/verbs.md, \"Outputs\")")->required();
            add_seed_option(cmd, "--seed,-s", o->seed, "seed (same streams as ffibvs sim's run with this seed; default 1)");
            cmd->add_option("--duration,-t", o->duration_s, "simulated duration [s]")->capture_default_str();
            cmd->add_option("--truth-rate", o->truth_rate_hz, "rate of truth.csv and ship_track.csv [Hz]")
                ->capture_default_str();
            cmd->add_flag("--force", o->force, "replace what an earlier ffibvs synth wrote in --out");
            return [o] {
              const io::Config c = io::Config::load(o->config);
              const sim::WorldParams wp = io::read_scenario_config(c).world;  // validated whole, as ffibvs sim
              const sim::SynthParams sp{o->duration_s, o->truth_rate_hz};
              io::OutputDir out = io::OutputDir::open(o->out, {"synth", std::string(io::logfmt::kMetaFile), o->force});
              const sim::SynthRecord rec = sim::run_synth(wp, sp, o->seed);
              // Built whole inside the output under a temporary name (the dataset writer's
              // completeness rule; in the manifest, so --force cleans an interrupted one), then
              // moved in with meta.json last: a failed or killed synth leaves nothing beside --out.
              const std::filesystem::path staging = out.add(".synth-dataset");
              io::write_synth_dataset(staging, rec,
                                      io::DatasetMeta{"synth", FFIBVS_VERSION, o->seed, o->config, c.text()},
                                      io::SynthMeta{o->duration_s, io::ship_model_name(wp.ship_model)});
              out.adopt(staging);
              std::printf("synth: %.1f s of %s ship motion, %zu ship GPS/INS samples, %zu truth rows -> %s\n",
                          o->duration_s, io::ship_model_name(wp.ship_model), rec.ship_nav.size(), rec.truth.size(),
                          o->out.c_str());
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
