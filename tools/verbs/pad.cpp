// ffibvs pad: the printable landing pad (PNG at a DPI, or vector PDF) and its layout file, plus
// the altitude band of each level for the config's camera.

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "formats/output_dir.hpp"
#include "verbs/vision_config.hpp"
#include "verbs/verb.hpp"
#include "vision/vision_io.hpp"

namespace ffibvs::tools {

Verb pad_verb() {
  return {"pad", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "pad", "Write the printable landing pad (PNG at --dpi, or vector PDF) and its layout "
                       "file; print each level's altitude band");
            struct Opts {
              std::string config = "configs/default.toml";
              std::string out, layout;
              double dpi = 0, margin_m = 0, size_m = 0, min_tag_px = 0;
              bool force = false;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "TOML config file ([pad], [camera], [vision.*])")
                ->capture_default_str();
            cmd->add_option("--out,-o", o->out, "output file: .png (raster) or .pdf (vector)")->required();
            cmd->add_option("--layout", o->layout, "layout file to write (default: --out with extension .toml)");
            auto* dpi_opt = cmd->add_option("--dpi", o->dpi, "PNG resolution [dots per inch] (default [vision.print] dpi = 100)");
            auto* margin_opt = cmd->add_option("--margin-m", o->margin_m, "white board around the outer tags [m] (default 0.10)");
            auto* size_opt = cmd->add_option("--size-m", o->size_m,
                            "scale the pad so the board's longer side is this [m] (default: the layout's own size)");
            auto* min_opt = cmd->add_option("--min-tag-px", o->min_tag_px, "smallest detectable tag side for the bands [px] (default 20)");
            cmd->add_flag("--force", o->force, "replace an existing --out or --layout file");
            return [o, dpi_opt, margin_opt, size_opt, min_opt] {
              const io::ScenarioConfig sc = io::read_scenario_config(io::Config::load(o->config));
              io::VisionParams v = sc.vision;
              if (dpi_opt->count() > 0) v.print.dpi = o->dpi;
              if (margin_opt->count() > 0) v.print.margin_m = o->margin_m;
              if (min_opt->count() > 0) v.bands.min_tag_px = o->min_tag_px;
              v.print.validate("print");
              v.bands.validate("bands");
              std::filesystem::path out(o->out);
              std::string ext = out.extension().string();
              for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
              if (ext != ".png" && ext != ".pdf")
                throw InvalidParameter("--out", "\"" + o->out + "\"", "a file name ending in .png or .pdf");
              const std::filesystem::path layout =
                  o->layout.empty() ? std::filesystem::path(out).replace_extension(".toml") : std::filesystem::path(o->layout);
              // Both files checked before either is written.
              const io::OutputFiles files = io::OutputFiles::open({out, layout}, {"--out", "--layout"}, o->force);
              pad::PadLayout pad = sc.stack.pad;
              double scale = 1.0;
              if (size_opt->count() > 0) {
                check::positive("", "--size-m", o->size_m);
                // The margin scales with the pad, so the board is exactly size_m.
                const vision::BoardExtent b0 = vision::board_extent(pad, v.print.margin_m);
                scale = o->size_m / std::max(b0.width_m(), b0.height_m());
                pad = vision::scaled_pad(pad, scale);
                v.print.margin_m *= scale;
              }
              const vision::BoardExtent b = vision::board_extent(pad, v.print.margin_m);
              std::string what, image;
              if (ext == ".png") {
                const cv::Mat img = vision::draw_pad(pad, v.print);
                std::vector<uchar> bytes;
                if (!cv::imencode(".png", img, bytes)) throw InputError(o->out + ": PNG encoding failed");
                image.assign(bytes.begin(), bytes.end());
                what = std::to_string(img.cols) + " x " + std::to_string(img.rows) + " px at " +
                       check::fmt(v.print.dpi) + " dpi";
              } else {
                image = vision::pad_pdf(pad, v.print);
                what = "vector PDF, 1 page";
              }
              char head[512];
              std::snprintf(head, sizeof head,
                            "Layout of the pad printed in %s (ffibvs pad, from %s, scale %.6g).\n"
                            "Board %.4f m (port-starboard) x %.4f m (stern-bow), white margin %.4f m.\n"
                            "Use it as the [pad] section of a config (ffibvs detect --config ...).",
                            out.filename().string().c_str(), o->config.c_str(), scale, b.width_m(),
                            b.height_m(), v.print.margin_m);
              files.write(out, image);
              files.write(layout, vision::pad_layout_toml(pad, head));
              std::printf("pad: %s (%s), board %.3f x %.3f m, %s, %zu tags\n", o->out.c_str(), what.c_str(),
                          b.width_m(), b.height_m(), pad.dictionary.c_str(), pad.tags.size());
              std::printf("layout: %s\n", layout.string().c_str());
              for (const pad::Tag& t : pad.tags)
                std::printf("  tag id %3d  level %d slot %d  centre (%+.4f, %+.4f) m  size %.4f m\n", t.id,
                            t.level, t.slot, t.centre_D_m.x(), t.centre_D_m.y(), t.size_m);
              io::ScenarioConfig scaled = sc;
              scaled.stack.pad = pad;
              std::fputs(bands_text(scaled, v.bands).c_str(), stdout);
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
