// ffibvs import: real flight logs to a dataset directory (lib/io/importers.hpp, docs/import.md).
//   ffibvs import px4 --uav PREFIX|FILE.ulg [--ship PREFIX|FILE.ulg] --out DIR
//   ffibvs import nmea FILE --out DIR
//   ffibvs import detections FILE --out DIR
// Several imports may fill one directory: DIR/import.json keeps the shared origin and clock.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/plausible.hpp"
#include "formats/importers.hpp"
#include "formats/json_number.hpp"
#include "formats/log_format.hpp"
#include "formats/output_dir.hpp"
#include "io/dataset_writer.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

namespace {

namespace fs = std::filesystem;

constexpr const char* kImportFile = "import.json";  // the dataset's shared origin and clock

struct Common {
  std::string out;
  bool force = false;
};

void add_common(CLI::App* c, Common& o) {
  c->add_option("--out,-o", o.out, "dataset directory (created; other streams in it are kept)")->required();
  c->add_flag("--force", o.force, "replace the streams an earlier import of this kind wrote (docs/verbs.md)");
}

/// The dataset directory of an import: shared with the other imports and streams of the dataset
/// (docs/verbs.md, "Outputs"); `files` are the streams this import writes.
io::OutputDir prepare(const Common& o, const std::string& verb, std::vector<std::string> files) {
  return io::OutputDir::open(o.out, {verb, "", o.force, io::OutputDir::Sharing::Shared, std::move(files)});
}

void print_stats(const char* what, const io::ImportStats& s) {
  std::cerr << "import " << what << ": " << s.lines << " lines, " << s.used << " samples";
  if (s.bad_checksum) std::cerr << ", " << s.bad_checksum << " bad checksum";
  if (s.partial) std::cerr << ", " << s.partial << " partial";
  if (s.malformed) std::cerr << ", " << s.malformed << " malformed";
  if (s.unsupported) std::cerr << ", " << s.unsupported << " other sentences";
  if (s.no_fix) std::cerr << ", " << s.no_fix << " epochs without fix/velocity";
  if (s.unjoined) std::cerr << ", " << s.unjoined << " untimed sentences without an epoch";
  if (s.invalid_rows) std::cerr << ", " << s.invalid_rows << " invalid rows";
  std::cerr << " (skipped, never repaired)\n";
  if (s.no_heading || s.empty_heading || s.heading_from_course || s.no_altitude) {
    std::cerr << "import " << what << ": not available:";
    if (s.no_heading) std::cerr << " " << s.no_heading << " samples without heading (empty heading_rad)";
    if (s.empty_heading) std::cerr << "; " << s.empty_heading << " empty heading sentences";
    if (s.heading_from_course) std::cerr << "; " << s.heading_from_course << " headings = course (--heading-from-course)";
    if (s.no_altitude) std::cerr << "; " << s.no_altitude << " samples without altitude (empty d_m)";
    std::cerr << "\n";
  }
  for (const std::string& b : s.bad_lines) std::cerr << "  bad line: " << b << "\n";
  const long bad = s.bad_checksum + s.partial + s.malformed;
  if (bad > static_cast<long>(s.bad_lines.size()))
    std::cerr << "  ... " << bad - static_cast<long>(s.bad_lines.size()) << " more bad lines\n";
  for (const std::string& n : s.notes) std::cerr << "import " << what << ": " << n << "\n";
}

/// --force: forget what the same kind of import set in import.json (it is recomputed); a
/// recomputed value that differs from the old one is refused while other streams placed with
/// the old one are in the dataset.
struct Refit {
  io::ImportFrame before;
  void forget(io::ImportFrame& f, bool force, const std::string& kind) {
    before = f;
    if (force) io::forget_import(f, kind);
  }
  void check(const io::ImportFrame& after, const std::filesystem::path& dir, const std::vector<std::string>& own,
             const std::string& kind) const {
    std::string changed;
    const auto add = [&](bool c, const char* what) {
      if (c) changed += (changed.empty() ? "" : ", ") + std::string(what);
    };
    add(before.origin && after.origin &&
            (before.origin->lat_deg != after.origin->lat_deg || before.origin->lon_deg != after.origin->lon_deg ||
             before.origin->alt_m != after.origin->alt_m), "origin");
    add(before.t0_us && after.t0_us && *before.t0_us != *after.t0_us, "t0_us");
    add(before.utc_minus_clock_us && after.utc_minus_clock_us &&
            *before.utc_minus_clock_us != *after.utc_minus_clock_us, "utc_minus_clock_us");
    if (changed.empty()) return;
    // The origin places positions (ship_nav.csv, uav_nav.csv); t0 and the UTC link every stream.
    std::vector<std::string> skip = own;
    if (changed == "origin") skip.emplace_back(io::logfmt::kDetectionsFile);
    if (const auto span = io::dataset_time_span(dir, skip))
      throw InputError("import " + kind + " --force: this log changes the dataset's " + changed + " (import.json), but " +
                       span->files + " in " + dir.string() + " were placed with the old values: remove them and " +
                       "import them again after this one (or use a new directory)");
  }
};

void add_fit(CLI::App* c, io::StreamFit& f) {
  c->add_option("--max-distance-km", f.max_distance_km,
                "refuse a stream none of whose positions lies within this distance of the origin [km]")
      ->capture_default_str()->check(finite_in(1e-9, 1e9));
  c->add_option("--max-gap-s", f.max_gap_s, "refuse a stream this far in time from the dataset's streams [s]")
      ->capture_default_str()->check(finite_in(1e-9, 1e12));
}

std::string touchdown_json(const io::TouchdownLog& t) {
  nlohmann::json j;
  const auto num = io::json_number;
  j["touchdown"] = t.touchdown;
  j["source"] = "px4 landing_target_pose at vehicle_land_detected.landed";
  if (t.touchdown) {
    j["t_touchdown_s"] = num(t.t_s);
    if (std::isfinite(t.p_D_m.x())) {
      j["touchdown_x_D_m"] = t.p_D_m.x();
      j["touchdown_y_D_m"] = t.p_D_m.y();
    }
    if (std::isfinite(t.error_m)) j["touchdown_error_m"] = t.error_m;
  }
  return j.dump(2) + "\n";
}

/// meta.json of an imported dataset (docs/log-format.md): the format version, kind "import" and
/// this ffibvs; no config (replay then uses --config or its defaults). Written with the first
/// import into a directory; an existing meta.json (a recorded or simulated dataset's) is kept.
void write_meta(io::OutputDir& out) {
  if (fs::exists(out.path() / io::logfmt::kMetaFile)) return;
  nlohmann::json j;
  j["format_version"] = io::logfmt::kFormatVersion;
  j["kind"] = "import";
  j["tool_version"] = FFIBVS_VERSION;
  out.update(io::logfmt::kMetaFile, j.dump(2) + "\n");
}

}  // namespace

Verb import_verb() {
  return {"import", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand("import", "Convert flight logs (PX4 .ulg or ulog2csv, NMEA 0183, detections CSV) "
                                                     "into a dataset directory (docs/import.md)");
            cmd->require_subcommand(1);
            auto which = std::make_shared<std::string>();

            struct Px4 : Common {
              std::string uav, ship;
              int instance = 0;
              double ship_clock_offset_s = 0.0, link_latency_s = 0.0;
              io::StreamFit fit;
            };
            auto px4 = std::make_shared<Px4>();
            auto* p = cmd->add_subcommand("px4", "PX4 logs: a .ulg file, or the topics pyulog's ulog2csv wrote");
            p->add_option("--uav", px4->uav,
                          "UAV log: FILE.ulg, or a ulog2csv prefix (files PREFIX_<topic>_<instance>.csv)")
                ->required();
            p->add_option("--ship", px4->ship, "ship Pixhawk log (the ship's GPS/INS): FILE.ulg or a ulog2csv prefix");
            p->add_option("--instance", px4->instance, "topic instance")->capture_default_str();
            auto* offset_opt = p->add_option("--ship-clock-offset-s", px4->ship_clock_offset_s,
                                             "ship clock minus UAV clock [s] (default: from GPS time_utc_usec)")
                                   ->check(finite_in(-plausible::kClockOffset_s, plausible::kClockOffset_s));
            p->add_option("--link-latency-s", px4->link_latency_s, "ship -> UAV link delay [s]")
                ->capture_default_str()->check(finite_in(0.0, plausible::kLatency_s));
            add_fit(p, px4->fit);
            add_common(p, *px4);
            p->callback([which] { *which = "px4"; });

            struct Nmea : Common {
              std::string file;
              io::NmeaOptions opt;
            };
            auto nmea = std::make_shared<Nmea>();
            auto* n = cmd->add_subcommand("nmea", "NMEA 0183 from the ship's GNSS (GGA, RMC, VTG, HDT, THS, HDG)");
            n->add_option("file", nmea->file, "NMEA text file")->required()->check(CLI::ExistingFile);
            n->add_option("--rx-latency-s", nmea->opt.rx_latency_s, "t_rx_s = t_s + this [s]")
                ->capture_default_str()->check(finite_in(0.0, plausible::kLatency_s));
            n->add_option("--untimed-joins", nmea->opt.untimed_joins,
                          "epoch of the VTG/HDT/THS/HDG sentences between two epochs: auto (inferred from the "
                          "file), previous, next")
                ->transform(CLI::CheckedTransformer(std::map<std::string, io::UntimedJoin>{
                    {"auto", io::UntimedJoin::Auto}, {"previous", io::UntimedJoin::Previous},
                    {"next", io::UntimedJoin::Next}}))
                ->default_str("auto");
            n->add_flag("--heading-from-course", nmea->opt.heading_from_course,
                        "an epoch without a measured heading takes the course over ground (under way only); "
                        "default: not available");
            n->add_option("--heading-offset-deg", nmea->opt.heading_offset_deg,
                          "added to every measured heading (antenna mounting) [deg]")
                ->capture_default_str()->check(finite_in(-360.0, 360.0));
            add_fit(n, nmea->opt.fit);
            add_common(n, *nmea);
            n->callback([which] { *which = "nmea"; });

            struct Det : Common {
              std::string file;
              double rx_latency_s = 0.0;
            };
            auto det = std::make_shared<Det>();
            auto* d = cmd->add_subcommand("detections", "the mission computer's detections CSV");
            d->add_option("file", det->file, "detections CSV (docs/import.md)")->required();
            d->add_option("--rx-latency-s", det->rx_latency_s, "t_rx_s = t + this when there is no rx_time_us [s]")
                ->capture_default_str()->check(finite_in(0.0, plausible::kLatency_s));
            add_common(d, *det);
            d->callback([which] { *which = "detections"; });

            return [which, px4, nmea, det, offset_opt] {
              if (*which == "px4") {
                std::vector<std::string> files{std::string(io::logfmt::kUavNavFile),
                                               std::string(io::logfmt::kTouchdownFile)};
                if (!px4->ship.empty()) files.emplace_back(io::logfmt::kShipNavFile);
                io::OutputDir out = prepare(*px4, "import px4", files);
                io::ImportFrame frame = io::read_import_frame(out.path());
                Refit refit;
                refit.forget(frame, px4->force, "px4");
                io::Px4Options opt;
                opt.fit = px4->fit;
                opt.uav_prefix = px4->uav;
                if (!px4->ship.empty()) opt.ship_prefix = px4->ship;
                opt.instance = px4->instance;
                if (offset_opt->count() > 0) opt.ship_clock_offset_s = px4->ship_clock_offset_s;
                opt.link_latency_s = px4->link_latency_s;
                const io::Px4Import r = io::import_px4(opt, frame);
                refit.check(frame, out.path(), files, "px4");
                out.write(io::logfmt::kUavNavFile, io::uav_nav_csv(r.uav_nav));
                if (opt.ship_prefix) out.write(io::logfmt::kShipNavFile, io::ship_nav_csv(r.ship_nav, "px4"));
                if (r.touchdown) out.write(io::logfmt::kTouchdownFile, touchdown_json(*r.touchdown));
                out.update(kImportFile, io::import_frame_json(frame));
                write_meta(out);
                print_stats("px4 uav", r.uav_stats);
                if (opt.ship_prefix) print_stats("px4 ship", r.ship_stats);
              } else if (*which == "nmea") {
                const std::vector<std::string> files{std::string(io::logfmt::kShipNavFile)};
                io::OutputDir out = prepare(*nmea, "import nmea", files);
                io::ImportFrame frame = io::read_import_frame(out.path());
                Refit refit;
                refit.forget(frame, nmea->force, "nmea");
                std::ifstream in(nmea->file, std::ios::binary);
                if (!in) throw InputError(nmea->file + ": cannot open");
                io::ImportStats st;
                io::NmeaOptions opt = nmea->opt;
                opt.source = nmea->file;
                opt.fit.existing = io::dataset_time_span(out.path(), files);
                const auto v = io::import_nmea(in, frame, opt, st);
                refit.check(frame, out.path(), files, "nmea");
                out.write(io::logfmt::kShipNavFile, io::ship_nav_csv(v, "nmea"));
                out.update(kImportFile, io::import_frame_json(frame));
                write_meta(out);
                print_stats("nmea", st);
              } else {
                const std::vector<std::string> files{std::string(io::logfmt::kDetectionsFile)};
                io::OutputDir out = prepare(*det, "import detections", files);
                io::ImportFrame frame = io::read_import_frame(out.path());
                Refit refit;
                refit.forget(frame, det->force, "detections");
                io::ImportStats st;
                const auto v = io::import_detections(det->file, frame, det->rx_latency_s, st);
                refit.check(frame, out.path(), files, "detections");
                out.write(io::logfmt::kDetectionsFile, io::detections_csv(v));
                out.update(kImportFile, io::import_frame_json(frame));
                write_meta(out);
                print_stats("detections", st);
              }
              return kExitOk;
            };
          }};
}

}  // namespace ffibvs::tools
