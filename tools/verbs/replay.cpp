// ffibvs replay: recorded or synthetic datasets run through the landing stack exactly as online
// (lib/replay, docs/replay.md): per-step CSV, scores.json, a batch table.

#include <fnmatch.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "io/config.hpp"
#include "formats/dataset_reader.hpp"
#include "io/dataset_writer.hpp"
#include "formats/log_format.hpp"
#include "formats/output_dir.hpp"
#include "replay/replay.hpp"
#include "replay/replay_io.hpp"
#include "replay/settings.hpp"
#include "core/plausible.hpp"
#include "verbs/verb.hpp"
#include "vision/vision_io.hpp"

namespace ffibvs::tools {

namespace {

namespace fs = std::filesystem;

// A --log argument: a directory, or a pattern with * ? [ in its last component.
std::vector<fs::path> expand_logs(const std::vector<std::string>& args) {
  std::vector<fs::path> out;
  for (const std::string& a : args) {
    const fs::path p(a);
    if (fs::exists(p) || a.find_first_of("*?[") == std::string::npos) {
      out.push_back(p);
      continue;
    }
    const fs::path parent = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::vector<fs::path> hits;
    if (fs::is_directory(parent))
      for (const auto& e : fs::directory_iterator(parent))
        if (e.is_directory() && fnmatch(p.filename().c_str(), e.path().filename().c_str(), 0) == 0)
          hits.push_back(e.path());
    if (hits.empty()) throw InputError(a + ": no dataset directory matches");
    std::sort(hits.begin(), hits.end());
    out.insert(out.end(), hits.begin(), hits.end());
  }
  return out;
}

}  // namespace

Verb replay_verb() {
  return {"replay", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "replay", "Run recorded or synthetic datasets through the estimator and controller as online; "
                          "per-step CSV, scores.json, batch table (docs/replay.md)");
            struct Opts {
              std::vector<std::string> logs;
              std::string config, out, ticks = "auto", images, times;
              double image_latency_s = 0.0;
              double max_span_s = replay::ReplayOptions{}.max_span_s, max_gap_s = replay::ReplayOptions{}.max_gap_s;
              bool force = false, quiet = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--log,-l", o->logs, "dataset directories (or glob patterns)")->required();
            cmd->add_option("--config,-c", o->config,
                            "TOML config (default: the config in each log's meta.json, else built-in defaults)");
            cmd->add_option("--out,-o", o->out, "output directory (created; docs/verbs.md, \"Outputs\")")->required();
            cmd->add_option("--ticks", o->ticks, "control ticks: auto (logged if present), logged, grid")
                ->check(CLI::IsMember({"auto", "logged", "grid"}))
                ->capture_default_str();
            cmd->add_option("--images", o->images,
                            "image directory or video in place of detections.csv (default: LOG/images when "
                            "the log has no detections.csv)");
            cmd->add_option("--times", o->times, "times.csv of --images (default: LOG/times.csv)");
            cmd->add_option("--image-latency-s", o->image_latency_s,
                            "t_rx_s = t_s + this when times.csv has no t_rx_s [s]")
                ->capture_default_str()->check(finite_in(0.0, plausible::kLatency_s));
            cmd->add_option("--max-span-s", o->max_span_s, "grid ticks: refuse a log spanning more than this from t = 0 [s]")
                ->capture_default_str()->check(finite_in(1e-3, 1e7));
            cmd->add_option("--max-gap-s", o->max_gap_s, "grid ticks: refuse a log with a longer time without any "
                                                         "measurement [s]")
                ->capture_default_str()->check(finite_in(1e-3, 1e7));
            cmd->add_flag("--force", o->force, "replace what an earlier ffibvs replay wrote in --out");
            cmd->add_flag("--quiet,-q", o->quiet, "no console table");
            return [o] {
              const std::vector<fs::path> dirs = expand_logs(o->logs);
              io::OutputDir out = io::OutputDir::open(o->out, {"replay", std::string(io::logfmt::kScoresFile), o->force});

              // Read and replay everything first: a bad input leaves no output behind.
              std::vector<replay::ReplayResult> results;
              std::vector<std::string> names;
              for (const fs::path& dir : dirs) {
                const replay::ReplaySettings s = replay::replay_settings(dir, o->config);
                replay::ReplayOptions opt = s.options;
                opt.ticks = o->ticks == "logged" ? replay::TickSource::Logged
                            : o->ticks == "grid" ? replay::TickSource::Grid
                                                 : replay::TickSource::Auto;
                opt.max_span_s = o->max_span_s;
                opt.max_gap_s = o->max_gap_s;
                const fs::path images = !o->images.empty() ? fs::path(o->images) : dir / "images";
                const fs::path times = !o->times.empty() ? fs::path(o->times) : dir / "times.csv";
                const bool from_images =
                    !o->images.empty() || (!fs::exists(dir / io::logfmt::kDetectionsFile) && fs::exists(images));
                // Replay what the log has (docs/replay.md, "Partial datasets"): only a
                // navigation stream is needed; say what is missing and which command writes it.
                io::Dataset d = io::read_dataset(dir, io::DatasetNeeds{false, false});
                if (from_images) {
                  const auto frames = vision::detect_images(images, times, s.stack.pad, s.stack.camera, {},
                                                            false, o->image_latency_s);
                  d.camera.clear();
                  for (const auto& f : frames) {
                    if (!d.camera.empty() && f.t_rx_s < d.camera.back().t_rx_s)
                      throw InputError(times.string() + ": frame reception times go backwards");
                    d.camera.push_back(f);
                  }
                }
                if (!o->quiet) {
                  const auto missing = [&](std::string_view file, const std::string& what) {
                    std::cerr << "replay: " << dir.string() << ": no " << file << ": " << what << " ("
                              << io::stream_producer(file) << " writes it)\n";
                  };
                  if (!d.has_uav_nav)
                    missing(io::logfmt::kUavNavFile, "the estimator alone on the ship's GPS/INS; no commands, states "
                                                     "or camera fixes (they need the UAV's position and attitude)");
                  if (!d.has_uav_nav && !d.camera.empty())
                    std::cerr << "replay: " << dir.string() << ": its camera frames are not used without "
                              << io::logfmt::kUavNavFile << "\n";
                  if (d.camera.empty() && d.has_uav_nav) missing(io::logfmt::kDetectionsFile, "no camera fixes");
                  if (!d.has_ship_nav) missing(io::logfmt::kShipNavFile, "the camera filter alone");
                }
                names.push_back(d.name);
                results.push_back(replay::run_replay(s.stack, d, opt));
                if (!o->quiet)
                  std::cerr << "replay: " << dir.string() << ": " << results.back().steps.size()
                            << " ticks (settings: " << s.source << ")"
                            << ", mode " << results.back().scores.mode() << "\n";
              }

              std::vector<replay::Scores> scores;
              const bool batch = results.size() > 1;
              const std::vector<std::string> sub = replay::batch_dir_names(names);
              for (std::size_t i = 0; i < results.size(); ++i) {
                results[i].scores.name = sub[i];
                const fs::path file = batch ? fs::path(sub[i]) / io::logfmt::kReplayFile : fs::path(io::logfmt::kReplayFile);
                out.write(file, replay::replay_csv(results[i]));
                scores.push_back(results[i].scores);
              }
              if (batch) out.write(io::logfmt::kBatchFile, replay::batch_csv(scores));
              out.commit(replay::scores_json(scores));  // last: marks completion
              if (!o->quiet) std::cout << replay::scores_table(scores);
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
