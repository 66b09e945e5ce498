// ffibvs check: load and validate a config, print what it resolves to.

#include <cstdio>

#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb check_verb() {
  return {"check", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "check", "Validate a config: every key known, every value in range; print the "
                         "derived camera and IBVS numbers");
            auto file = std::make_shared<std::string>();
            cmd->add_option("--config,-c", *file, "TOML config file")->required();
            return [file] {
              const io::Config c = io::Config::load(*file);
              const stack::StackParams s = io::read_stack_params(c);
              (void)io::read_kinematic_scenario(c);
              (void)io::read_world_params(c);  // [world] (ffibvs sim): validated too
              c.touch("vision");               // read by the image-level camera (docs/vision.md)
              c.touch("demo");
              c.touch("fault");  // a fault config's own table (ffibvs faults, docs/faults.md)
              c.reject_unknown();
              std::printf("%s: ok\n", file->c_str());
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
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
