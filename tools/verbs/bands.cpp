// ffibvs bands: each level's altitude band for the config's camera and a minimum tag size, and
// whether the bands cover the heights where the mission uses each level. With --curve, the
// measured detection rate per level versus height on rendered images, and with --accuracy the
// feature error against the true projection by tag size.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "verbs/vision_config.hpp"
#include "verbs/verb.hpp"
#include "vision/scenes.hpp"
#include "vision/vision_io.hpp"

namespace ffibvs::tools {

void print_bands(const VisionConfig& v, const vision::BandParams& bp) {
  const auto bands = vision::altitude_bands(v.stack.pad, v.stack.camera, bp);
  const auto& cam = v.stack.camera;
  std::printf("\naltitude bands (camera %dx%d px, fx %.1f px; tag side >= %.1f px, %g px from the border, "
              "%g quiet cell; camera looking straight down at the pad centre)\n",
              cam.width_px, cam.height_px, cam.fx_px, bp.min_tag_px, bp.border_px, bp.quiet_cells);
  std::printf("  level  tag [m]  lowest, bow up [m]  lowest, any yaw [m]  highest [m]\n");
  for (const auto& b : bands)
    std::printf("  %5d  %7.3f  %18.2f  %19.2f  %11.2f%s\n", b.level, b.tag_size_m, b.min_aligned_m,
                b.min_any_yaw_m, b.max_m, b.usable() ? "" : "  (empty band)");
  // Where the mission uses each level: level 1 from the top of the rendezvous zone to its own
  // target height, level l from level l-1's target to its own (level 3 on, to touchdown).
  const auto& m = v.stack.mission;
  std::printf("  mission use (any yaw):\n");
  for (int l = 1; l <= 3; ++l) {
    const double hi = l == 1 ? m.rendezvous_height_m + 0.5 * m.rendezvous_zone_height_m
                             : v.stack.levels[static_cast<std::size_t>(l - 2)].desired_altitude_m;
    const double lo = v.stack.levels[static_cast<std::size_t>(l - 1)].desired_altitude_m;
    const auto& b = bands[static_cast<std::size_t>(l - 1)];
    const bool ok = b.min_any_yaw_m <= lo && b.max_m >= hi;
    std::printf("    level %d from %.2f m down to %.2f m: %s", l, hi, lo, ok ? "covered" : "NOT covered");
    if (!ok) std::printf(" (band %.2f .. %.2f m)", b.min_any_yaw_m, b.max_m);
    std::printf("\n");
  }
}

namespace {

struct CurveRow {
  double h = 0;
  int views = 0;
  std::array<int, 3> in_view{};
  std::array<std::array<int, 3>, 2> detected{};  ///< [detector][level]: found and in view
  std::array<int, 3> fast_lost{};                ///< levels the full frame found and the fast path did not
};

/// Error statistics for one bin of tag sizes.
struct ErrBin {
  double lo, hi;
  double corner_se = 0, feature_se = 0;
  int corners = 0, features = 0;
};

std::vector<double> parse_heights(const std::string& s) {
  // "a:b:n" = n heights log-spaced from a to b; or a comma list.
  std::vector<double> h;
  const auto c1 = s.find(':');
  if (c1 != std::string::npos) {
    const auto c2 = s.find(':', c1 + 1);
    if (c2 == std::string::npos) throw InvalidParameter("--heights", s, "a:b:n or a comma list");
    const double a = std::stod(s.substr(0, c1)), b = std::stod(s.substr(c1 + 1, c2 - c1 - 1));
    const int n = std::stoi(s.substr(c2 + 1));
    if (!(a > 0 && b > a && n >= 2 && n <= 1000)) throw InvalidParameter("--heights", s, "0 < a < b, 2 <= n <= 1000");
    for (int i = 0; i < n; ++i) h.push_back(a * std::pow(b / a, static_cast<double>(i) / (n - 1)));
  } else {
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) h.push_back(std::stod(item));
    for (double x : h)
      if (!(x > 0)) throw InvalidParameter("--heights", s, "positive heights");
  }
  return h;
}

}  // namespace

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
              long long seed = 1;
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
            cmd->add_option("--seed", o->seed, "seed of the views and the image noise")->capture_default_str()->check(CLI::NonNegativeNumber);
            cmd->add_option("--detector", o->detector, "full (OpenCV defaults, full frame), fast (ROI path, predicted "
                                                       "from the true corners shifted by ~10 px) or both (same views)")
                ->capture_default_str()->check(CLI::IsMember({"full", "fast", "both"}));
            return [o, min_opt] {
              const io::Config c = io::Config::load(o->config);
              VisionConfig v = read_vision_config(c);
              c.reject_unknown();
              if (min_opt->count() > 0) v.bands.min_tag_px = o->min_tag_px;
              v.bands.validate("--min-tag-px");
              std::printf("config %s: %s, %zu tags\n", o->config.c_str(), v.stack.pad.dictionary.c_str(),
                          v.stack.pad.tags.size());
              print_bands(v, v.bands);
              if (o->curve.empty()) {
                if (!o->accuracy.empty()) throw InvalidParameter("--accuracy", o->accuracy, "only with --curve");
                return kExitOk;
              }
              const std::vector<double> heights = parse_heights(o->heights);
              vision::PadRenderer renderer(v.stack.pad, v.stack.camera, v.render);
              vision::PadDetector det(v.stack.pad, v.detector);
              const vision::ViewScatter scatter;
              std::mt19937_64 rng(static_cast<std::uint64_t>(o->seed));
              std::mt19937_64 shift_rng(static_cast<std::uint64_t>(o->seed) + 1);  // views do not depend on --detector
              std::normal_distribution<double> N(0.0, 1.0);
              const bool run_full = o->detector != "fast", run_fast = o->detector != "full";
              std::vector<CurveRow> rows;
              // Errors: of the fast path with --detector fast, else of the full frame.
              std::vector<ErrBin> bins{{10, 20}, {20, 40}, {40, 70}, {70, 100}, {100, 200}, {200, 400}, {400, 1e9}};
              double t_render = 0;
              std::array<double, 2> t_detect{};
              int frames = 0;
              using clk = std::chrono::steady_clock;
              auto ms = [](clk::time_point a, clk::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
              for (double h : heights) {
                CurveRow row;
                row.h = h;
                for (int k = 0; k < o->views; ++k) {
                  const vision::ViewPose view = vision::random_view(h, scatter, rng);
                  const auto t0 = clk::now();
                  const cv::Mat img = renderer.render(view, rng);
                  t_render += ms(t0, clk::now());
                  ++frames;
                  const pad::CameraFrame truth = vision::project_pad(renderer.camera(), v.stack.pad, view, 0.0);
                  const auto ft = pad::extract_features(v.stack.pad, truth);
                  std::array<pad::CameraFrame, 2> found;
                  if (run_full) {
                    const auto a = clk::now();
                    det.detect_full(img, 0.0, found[0]);
                    t_detect[0] += ms(a, clk::now());
                  }
                  if (run_fast) {
                    pad::CameraFrame pred = truth;  // a previous frame's worth of error
                    const Vec2 shift(10.0 * N(shift_rng), 10.0 * N(shift_rng));
                    for (int i = 0; i < pred.count; ++i)
                      for (auto& p : pred.detections[static_cast<std::size_t>(i)].corners_px) p += shift;
                    const auto a = clk::now();
                    det.detect_predicted(img, 0.0, pred, found[1]);
                    t_detect[1] += ms(a, clk::now());
                  }
                  ++row.views;
                  std::array<std::array<bool, 3>, 2> got{};
                  for (std::size_t di = 0; di < 2; ++di) {
                    if (di == 0 ? !run_full : !run_fast) continue;
                    const auto fd = pad::extract_features(v.stack.pad, found[di]);
                    for (std::size_t l = 0; l < 3; ++l) {
                      got[di][l] = fd[l].complete && ft[l].complete;
                      row.detected[di][l] += got[di][l];
                    }
                  }
                  for (std::size_t l = 0; l < 3; ++l) {
                    row.in_view[l] += ft[l].complete;
                    row.fast_lost[l] += run_full && run_fast && got[0][l] && !got[1][l];
                  }
                  // Errors of every detected tag against its true corners, by tag size.
                  const pad::CameraFrame& f = found[run_full ? 0 : 1];
                  for (int i = 0; i < f.count; ++i) {
                    const pad::Detection& d = f.detections[static_cast<std::size_t>(i)];
                    for (int j = 0; j < truth.count; ++j) {
                      const pad::Detection& t = truth.detections[static_cast<std::size_t>(j)];
                      if (t.id != d.id) continue;
                      const double side = vision::min_side_px(t.corners_px);
                      for (ErrBin& b : bins) {
                        if (side < b.lo || side >= b.hi) continue;
                        for (std::size_t q = 0; q < 4; ++q) b.corner_se += (d.corners_px[q] - t.corners_px[q]).squaredNorm();
                        b.corners += 4;
                        const pad::Tag& tag = v.stack.pad.tags[static_cast<std::size_t>(v.stack.pad.find(d.id))];
                        if (tag.level == 3) {
                          for (std::size_t q = 0; q < 4; ++q) b.feature_se += (d.corners_px[q] - t.corners_px[q]).squaredNorm();
                          b.features += 4;
                        } else {
                          b.feature_se += (pad::tag_centre_px(d.corners_px) - pad::tag_centre_px(t.corners_px)).squaredNorm();
                          b.features += 1;
                        }
                      }
                    }
                  }
                }
                rows.push_back(row);
              }
              // CSV: per level, frames in view, then per detector run: found, rate = found / in view.
              std::string csv = "height_m,views";
              for (int l = 1; l <= 3; ++l) {
                csv += ",l" + std::to_string(l) + "_in_view";
                if (run_full) csv += ",l" + std::to_string(l) + "_full_detected,l" + std::to_string(l) + "_full_rate";
                if (run_fast) csv += ",l" + std::to_string(l) + "_fast_detected,l" + std::to_string(l) + "_fast_rate";
                if (run_full && run_fast) csv += ",l" + std::to_string(l) + "_fast_lost";
              }
              csv += "\n";
              std::printf("\nmeasured detection (%s, %d random views per height, seed %lld): a level counts when all "
                          "four of its features are found;\nrate = found / in view (all four tags inside the image)%s\n"
                          "  height [m]",
                          o->detector == "both" ? "full frame / fast path" : o->detector == "full" ? "full frame" : "fast path",
                          o->views, o->seed,
                          run_full && run_fast ? "; lost = the full frame found the level, the fast path did not" : "");
              for (int l = 1; l <= 3; ++l) std::printf("   level %d %s", l, run_full && run_fast ? "(full/fast, lost)   " : "      ");
              std::printf("\n");
              for (const CurveRow& r : rows) {
                char line[512];
                std::snprintf(line, sizeof line, "%.4f,%d", r.h, r.views);
                csv += line;
                std::printf("  %10.2f", r.h);
                for (std::size_t l = 0; l < 3; ++l) {
                  const double n = r.in_view[l];
                  const double rf = n > 0 ? r.detected[0][l] / n : NAN, rq = n > 0 ? r.detected[1][l] / n : NAN;
                  std::snprintf(line, sizeof line, ",%d", r.in_view[l]);
                  csv += line;
                  if (run_full) {
                    std::snprintf(line, sizeof line, ",%d,%.4f", r.detected[0][l], rf);
                    csv += line;
                  }
                  if (run_fast) {
                    std::snprintf(line, sizeof line, ",%d,%.4f", r.detected[1][l], rq);
                    csv += line;
                  }
                  if (run_full && run_fast) {
                    std::snprintf(line, sizeof line, ",%d", r.fast_lost[l]);
                    csv += line;
                  }
                  if (n == 0) {
                    std::printf("   %-25s", run_full && run_fast ? "not in view" : "not in view");
                  } else if (run_full && run_fast) {
                    std::snprintf(line, sizeof line, "%3.0f%%/%3.0f%% of %2d, %d", 100 * rf, 100 * rq, r.in_view[l], r.fast_lost[l]);
                    std::printf("   %-25s", line);
                  } else {
                    std::snprintf(line, sizeof line, "%5.1f%% of %3d", 100 * (run_full ? rf : rq), r.in_view[l]);
                    std::printf("   %-25s", line);
                  }
                }
                csv += "\n";
                std::printf("\n");
              }
              vision::write_file_atomic(o->curve, csv);
              std::printf("curve: %s\n", o->curve.c_str());
              std::printf("\nerror of the %s against the true projection, by tag side (shortest, px):\n"
                          "  side [px]      corners RMS [px]  (n)      features RMS [px]  (n)\n",
                          run_full ? "full frame" : "fast path");
              std::string acc = "side_min_px,side_max_px,corner_rms_px,corners,feature_rms_px,features\n";
              for (const ErrBin& b : bins) {
                const double cr = b.corners ? std::sqrt(b.corner_se / b.corners) : NAN;
                const double fr = b.features ? std::sqrt(b.feature_se / b.features) : NAN;
                char line[256];
                std::snprintf(line, sizeof line, "%.0f,%.0f,%.4f,%d,%.4f,%d\n", b.lo, b.hi < 1e8 ? b.hi : INFINITY, cr,
                              b.corners, fr, b.features);
                acc += line;
                if (b.hi < 1e8)
                  std::printf("  %4.0f .. %-5.0f  %12.3f %8d  %14.3f %8d\n", b.lo, b.hi, cr, b.corners, fr, b.features);
                else
                  std::printf("  %4.0f and up    %12.3f %8d  %14.3f %8d\n", b.lo, cr, b.corners, fr, b.features);
              }
              if (!o->accuracy.empty()) {
                vision::write_file_atomic(o->accuracy, acc);
                std::printf("accuracy: %s\n", o->accuracy.c_str());
              }
              std::printf("\n%d frames: render %.1f ms", frames, t_render / frames);
              if (run_full) std::printf(", full frame %.1f ms", t_detect[0] / frames);
              if (run_fast) std::printf(", fast path %.1f ms", t_detect[1] / frames);
              std::printf(" per frame (wall clock)\n");
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
