// ffibvs detect: the pad's tags in a sequence of camera images (a directory or a video, timed by
// times.csv), written as a camera-detections CSV (docs/vision.md).

#include <chrono>
#include <cstdio>

#include "formats/importers.hpp"  // io::detections_csv, the one writer of detections.csv
#include "formats/output_dir.hpp"
#include "io/scenario_io.hpp"
#include "core/plausible.hpp"
#include "verbs/verb.hpp"
#include "vision/vision_io.hpp"

namespace ffibvs::tools {

Verb detect_verb() {
  return {"detect", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "detect", "Detect the pad's ArUco tags in images (directory or video + times.csv) and "
                          "write the camera-detections CSV");
            struct Opts {
              std::string config = "configs/default.toml";
              std::string images, times, out;
              double latency_s = 0.0;
              bool full = false, verbose = false, force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "TOML config file ([pad], [camera], [vision.detector])")
                ->capture_default_str();
            cmd->add_option("--images,-i", o->images, "directory of images (sorted by name) or a video file")->required();
            cmd->add_option("--times,-t", o->times, "times.csv: column t_s [s], optional columns image, t_rx_s [s]")->required();
            cmd->add_option("--out,-o", o->out, "detections CSV to write")->required();
            cmd->add_option("--latency-s", o->latency_s,
                            "t_rx_s = t_s + this [s] when times.csv has no t_rx_s column")
                ->capture_default_str()->check(finite_in(0.0, plausible::kLatency_s));
            cmd->add_flag("--full", o->full, "full-frame detection of every image (default: the fast ROI path)");
            cmd->add_flag("--verbose,-v", o->verbose, "print every frame");
            cmd->add_flag("--force", o->force, "replace an existing --out file");
            return [o] {
              const io::ScenarioConfig v = io::read_scenario_config(io::Config::load(o->config));
              const io::OutputFiles out = io::OutputFiles::open({o->out}, {"--out"}, o->force);
              vision::ImageSequence seq(o->images, o->times, v.stack.camera.width_px, v.stack.camera.height_px);
              std::array<int, 3> complete{};
              int fallbacks = 0, regions = 0;
              const auto t0 = std::chrono::steady_clock::now();
              const auto frames = vision::detect_sequence(
                  seq, v.stack.pad, v.vision.detector, o->full, o->latency_s,
                  [&](const std::string& name, const vision::LoggedFrame& lf, const vision::DetectStats& st) {
                    const pad::CameraFrame& f = lf.m;
                    const auto lv = pad::extract_features(v.stack.pad, f);
                    for (std::size_t l = 0; l < 3; ++l) complete[l] += lv[l].complete;
                    fallbacks += st.fell_back;
                    regions += st.regions;
                    if (o->verbose)
                      std::printf("%10.3f s  %-40s %2d tags  levels %c%c%c%s\n", f.t_s, name.c_str(), f.count,
                                  lv[0].complete ? '1' : '-', lv[1].complete ? '2' : '-', lv[2].complete ? '3' : '-',
                                  st.fell_back ? "  (full-frame fallback)" : "");
                  });
              const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
              out.write(o->out, io::detections_csv(frames));
              const double n = std::max<std::size_t>(frames.size(), 1);
              std::printf("detect: %zu frames from %s -> %s (%s)\n", frames.size(), o->images.c_str(), o->out.c_str(),
                          o->full ? "full frame" : "fast path");
              std::printf("levels complete: 1 in %d, 2 in %d, 3 in %d frames; %.1f regions per frame, %d full-frame "
                          "fallbacks; %.1f ms per frame (reading included)\n",
                          complete[0], complete[1], complete[2], regions / n, fallbacks, wall / n);
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
