// ffibvs check: load and validate configs, print what each resolves to.

#include <cstdio>
#include <string>
#include <vector>

#include "io/scenario_io.hpp"
#include "tune/tuning.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

namespace {

/// Validates one config as the verbs read it and prints what it resolves to.
void check_one(const std::string& file) {
  const io::Config c = io::Config::load(file);
  if (c.has("tune")) {  // a tune config: validated as ffibvs tune reads it, every scenario with it
    const tune::TuneSetup t = tune::load_tune_setup(file);
    std::printf("%s: ok (a tune config: %zu scenario configs, base %s)\n", file.c_str(),
                t.scenarios.size(), t.config.base_config.string().c_str());
    return;
  }
  const stack::StackParams s = io::read_scenario_config(c).stack;  // every table any verb reads
  std::printf("%s: ok\n", file.c_str());
  std::printf("camera: %dx%d px, fx %.2f fy %.2f px, principal point (%.1f, %.1f)\n",
              s.camera.width_px, s.camera.height_px, s.camera.fx_px, s.camera.fy_px,
              s.camera.cx_px, s.camera.cy_px);
  for (int l = 1; l <= 3; ++l) {
    const auto& lp = s.levels[static_cast<std::size_t>(l - 1)];
    std::printf("IBVS level %d: square %.3f m, target altitude %.2f m -> desired side "
                "%.1f px, lambda %.3f 1/s, completion < %.1f px\n",
                l, lp.side_m, lp.desired_altitude_m,
                ibvs::desired_side_px(lp, s.camera.fx_px), lp.lambda,
                s.mission.completion_threshold_px[static_cast<std::size_t>(l - 1)]);
  }
}

}  // namespace

Verb check_verb() {
  return {"check", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "check", "Validate a config (a scenario config, every table any verb reads, or a tune config): "
                         "every key known, every value in range; print the derived camera and IBVS numbers");
            auto files = std::make_shared<std::vector<std::string>>();
            cmd->add_option("--config,-c", *files, "TOML config file (repeatable: each is checked, in order)")
                ->required();
            return [files] {
              for (const std::string& f : *files) check_one(f);  // the first bad one throws (exit 2)
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
