// ffibvs synth: ship motion and ship sensor logs without a UAV (sim/synth.hpp), written as a
// dataset directory (docs/log-format.md): ship_nav.csv, truth.csv, ship_track.csv, meta.json.

#include <cstdio>
#include <fstream>
#include <sstream>

#include "io/dataset_writer.hpp"
#include "io/params_io.hpp"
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
              unsigned long long seed = 1;
              double duration_s = 300.0, truth_rate_hz = 10.0;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "TOML config file ([world] as for ffibvs sim)")->required();
            cmd->add_option("--out,-o", o->out, "dataset directory to create (must not exist)")->required();
            cmd->add_option("--seed,-s", o->seed, "seed (same streams as ffibvs sim's run with this seed)")
                ->capture_default_str();
            cmd->add_option("--duration,-t", o->duration_s, "simulated duration [s]")->capture_default_str();
            cmd->add_option("--truth-rate", o->truth_rate_hz, "rate of truth.csv and ship_track.csv [Hz]")
                ->capture_default_str();
            return [o] {
              const io::Config c = io::Config::load(o->config);
              (void)io::read_stack_params(c);  // the same config as ffibvs sim: validated whole
              const sim::WorldParams wp = io::read_world_params(c);
              c.touch("vision");
              c.touch("demo");
              c.touch("scenario");
              c.reject_unknown();
              const sim::SynthParams sp{o->duration_s, o->truth_rate_hz};
              const sim::SynthRecord rec = sim::run_synth(wp, sp, o->seed);
              std::ifstream f(o->config, std::ios::binary);
              std::ostringstream text;
              text << f.rdbuf();
              io::write_synth_dataset(o->out, rec,
                                      io::DatasetMeta{"synth", FFIBVS_VERSION, o->seed, o->config, text.str()},
                                      io::SynthMeta{o->duration_s, io::ship_model_name(wp.ship_model)});
              std::printf("synth: %.1f s of %s ship motion, %zu ship GPS/INS samples, %zu truth rows -> %s\n",
                          o->duration_s, io::ship_model_name(wp.ship_model), rec.ship_nav.size(), rec.truth.size(),
                          o->out.c_str());
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
