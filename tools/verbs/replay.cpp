// ffibvs replay: recorded or synthetic datasets run through the landing stack exactly as online
// (lib/replay, docs/replay.md): per-step CSV, scores.json, a batch table.

#include <fnmatch.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "io/dataset_reader.hpp"
#include "io/dataset_writer.hpp"
#include "io/log_format.hpp"
#include "io/params_io.hpp"
#include "replay/replay.hpp"
#include "replay/replay_io.hpp"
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

struct Setup {
  stack::StackParams stack;
  replay::ReplayOptions options;
  std::string config_source;  // where the settings came from
};

Setup setup_from(const io::Config& c, const std::string& source) {
  Setup s;
  s.stack = io::read_stack_params(c);
  s.options.control_rate_hz = c.number("world.control_rate_hz", s.options.control_rate_hz);
  s.config_source = source;
  return s;
}

// Settings for one log: --config, else the config recorded in the log's meta.json, else defaults.
Setup setup_for(const fs::path& dir, const std::string& config_file) {
  if (!config_file.empty()) return setup_from(io::Config::load(config_file), config_file);
  const fs::path meta = dir / io::logfmt::kMetaFile;
  if (fs::exists(meta)) {
    std::ifstream f(meta);
    nlohmann::json j;
    try {
      f >> j;
    } catch (const std::exception& e) {
      throw InputError(meta.string() + ": not valid JSON: " + e.what());
    }
    if (j.contains("config") && j["config"].is_string() && !j["config"].get<std::string>().empty())
      return setup_from(io::Config::parse(j["config"].get<std::string>(), meta.string() + "[config]"),
                        meta.string());
  }
  Setup s;
  s.config_source = "defaults";
  return s;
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
              bool force = false, quiet = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--log,-l", o->logs, "dataset directories (or glob patterns)")->required();
            cmd->add_option("--config,-c", o->config,
                            "TOML config (default: the config in each log's meta.json, else built-in defaults)");
            cmd->add_option("--out,-o", o->out, "output directory (created)")->required();
            cmd->add_option("--ticks", o->ticks, "control ticks: auto (logged if present), logged, grid")
                ->check(CLI::IsMember({"auto", "logged", "grid"}))
                ->capture_default_str();
            cmd->add_option("--images", o->images,
                            "image directory or video in place of detections.csv (default: LOG/images when "
                            "the log has no detections.csv)");
            cmd->add_option("--times", o->times, "times.csv of --images (default: LOG/times.csv)");
            cmd->add_option("--image-latency-s", o->image_latency_s,
                            "t_rx_s = t_s + this when times.csv has no t_rx_s [s]")
                ->capture_default_str();
            cmd->add_flag("--force", o->force, "overwrite the outputs of an earlier replay in --out");
            cmd->add_flag("--quiet,-q", o->quiet, "no console table");
            return [o] {
              const std::vector<fs::path> dirs = expand_logs(o->logs);
              const fs::path out(o->out);
              if (fs::exists(out / io::logfmt::kScoresFile) && !o->force)
                throw InputError((out / io::logfmt::kScoresFile).string() + ": exists (use --force)");

              // Read and replay everything first: a bad input leaves no output behind.
              std::vector<replay::ReplayResult> results;
              std::vector<std::string> names;
              std::map<std::string, int> seen;
              for (const fs::path& dir : dirs) {
                const Setup s = setup_for(dir, o->config);
                replay::ReplayOptions opt = s.options;
                opt.ticks = o->ticks == "logged" ? replay::TickSource::Logged
                            : o->ticks == "grid" ? replay::TickSource::Grid
                                                 : replay::TickSource::Auto;
                const fs::path images = !o->images.empty() ? fs::path(o->images) : dir / "images";
                const fs::path times = !o->times.empty() ? fs::path(o->times) : dir / "times.csv";
                const bool from_images =
                    !o->images.empty() || (!fs::exists(dir / io::logfmt::kDetectionsFile) && fs::exists(images));
                io::Dataset d = io::read_dataset(dir, !from_images);
                if (from_images) {
                  const auto frames = vision::detect_images(images, times, s.stack.pad, s.stack.camera, {},
                                                            false, o->image_latency_s);
                  d.camera.clear();
                  for (const auto& f : frames) {
                    if (!d.camera.empty() && f.t_rx_s < d.camera.back().t_rx_s)
                      throw InputError(times.string() + ": frame reception times go backwards");
                    d.camera.push_back({f.t_rx_s, f.frame});
                  }
                }
                std::string name = d.name.empty() ? "log" : d.name;
                if (seen[name]++ > 0) name += "_" + std::to_string(seen[name]);
                d.name = name;
                names.push_back(name);
                results.push_back(replay::run_replay(s.stack, d, opt));
                if (!o->quiet)
                  std::cerr << "replay: " << dir.string() << ": " << results.back().steps.size()
                            << " ticks (settings: " << s.config_source << ")"
                            << (results.back().scores.camera_only ? ", camera only" : "") << "\n";
              }

              std::error_code ec;
              fs::create_directories(out, ec);
              if (!fs::is_directory(out)) throw InputError(out.string() + ": cannot create: " + ec.message());
              // scores.json marks a complete replay: with --force, drop the old one before any
              // file is replaced, so an interrupted rerun never looks complete with mixed files.
              fs::remove(out / io::logfmt::kScoresFile);
              std::vector<replay::Scores> scores;
              const bool batch = results.size() > 1;
              for (std::size_t i = 0; i < results.size(); ++i) {
                const fs::path dir = batch ? out / names[i] : out;
                fs::create_directories(dir);
                io::write_file_atomic(dir / io::logfmt::kReplayFile, replay::replay_csv(results[i]));
                scores.push_back(results[i].scores);
              }
              if (batch) io::write_file_atomic(out / io::logfmt::kBatchFile, replay::batch_csv(scores));
              io::write_file_atomic(out / io::logfmt::kScoresFile, replay::scores_json(scores));  // last
              if (!o->quiet) std::cout << replay::scores_table(scores);
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
