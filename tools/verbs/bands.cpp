// ffibvs bands: each level's altitude band for the config's camera and a minimum tag size, and
// whether the bands cover the heights where the mission uses each level (vision::bands_text).
// With --curve, the measured detection rate per level versus height on rendered images, and with
// --accuracy the feature error against the true projection by tag size
// (vision::measure_detection_curve).

#include <chrono>
#include <cstdio>

#include "formats/output_dir.hpp"
#include "verbs/verb.hpp"
#include "verbs/vision_config.hpp"
#include "vision/detection_curve.hpp"
#include "vision/vision_io.hpp"

namespace ffibvs::tools {

Verb bands_verb() {
  return {"bands", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "bands", "Altitude band of each pad level for the camera and a minimum tag size; with "
                         "--curve, the measured detection rate versus height on rendered images");
            struct Opts {
              std::string config = "configs/default.toml";
              std::string curve, accuracy;
              std::string heights = "0.3:30:24";
              std::string detector = "full";
              double min_tag_px = 0;
              int views = 40;
              std::uint64_t seed = 1;
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "TOML config file")->capture_default_str();
            auto* min_opt = cmd->add_option("--min-tag-px", o->min_tag_px,
                                            "smallest detectable tag side [px] (default [vision.bands] min_tag_px = 20)");
            cmd->add_option("--curve", o->curve, "render and detect, write the detection rate per level versus height (CSV)");
            cmd->add_option("--accuracy", o->accuracy, "with --curve: write the feature error by tag size (CSV)");
            cmd->add_option("--heights", o->heights, "heights for --curve: a:b:n (log-spaced) or a comma list [m]")
                ->capture_default_str();
            cmd->add_option("--views", o->views, "random views per height")->capture_default_str()->check(CLI::Range(1, 100000));
            add_seed_option(cmd, "--seed", o->seed, "seed of the views and the image noise (default 1)");
            cmd->add_flag("--force", o->force, "replace existing --curve / --accuracy files");
            cmd->add_option("--detector", o->detector, "full (OpenCV defaults, full frame), fast (ROI path, predicted "
                                                       "from the true corners shifted by ~10 px) or both (same views)")
                ->capture_default_str()->check(CLI::IsMember({"full", "fast", "both"}));
            return [o, min_opt] {
              const io::ScenarioConfig v = io::read_scenario_config(io::Config::load(o->config));
              vision::BandParams bp = v.vision.bands;
              if (min_opt->count() > 0) bp.min_tag_px = o->min_tag_px;
              bp.validate("--min-tag-px");
              if (o->curve.empty() && !o->accuracy.empty())
                throw InvalidParameter("--accuracy", o->accuracy, "only with --curve");
              std::vector<std::filesystem::path> outs;
              if (!o->curve.empty()) outs.emplace_back(o->curve);
              if (!o->accuracy.empty()) outs.emplace_back(o->accuracy);
              const io::OutputFiles files = io::OutputFiles::open(outs, {"--curve", "--accuracy"}, o->force);
              std::printf("config %s: %s, %zu tags\n", o->config.c_str(), v.stack.pad.dictionary.c_str(),
                          v.stack.pad.tags.size());
              std::fputs(bands_text(v, bp).c_str(), stdout);
              if (o->curve.empty()) return kExitOk;
              vision::DetectionCurveOptions opt;
              opt.heights_m = vision::parse_heights(o->heights, "--heights");
              opt.views = o->views;
              opt.seed = o->seed;
              opt.detector = o->detector == "both"   ? vision::CurveDetector::Both
                             : o->detector == "fast" ? vision::CurveDetector::Fast
                                                     : vision::CurveDetector::Full;
              const auto now_ms = [] {
                return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch())
                    .count();
              };
              const vision::DetectionCurve curve =
                  vision::measure_detection_curve(v.stack.pad, v.stack.camera, v.vision.render, v.vision.detector, opt, now_ms);
              std::fputs(vision::detection_curve_text(curve).c_str(), stdout);
              files.write(o->curve, vision::detection_curve_csv(curve));
              std::printf("curve: %s\n", o->curve.c_str());
              std::fputs(vision::accuracy_text(curve).c_str(), stdout);
              if (!o->accuracy.empty()) {
                files.write(o->accuracy, vision::accuracy_csv(curve));
                std::printf("accuracy: %s\n", o->accuracy.c_str());
              }
              std::fputs(vision::timing_text(curve).c_str(), stdout);
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
