#include "io/dataset_writer.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "formats/importers.hpp"
#include "formats/log_format.hpp"

namespace ffibvs::io {

namespace {

namespace fs = std::filesystem;

// Appends printf-formatted text to s (numbers with enough digits to round-trip doubles).
template <class... A>
void add(std::string& s, const char* fmt, A... a) {
  char buf[512];
  const int n = std::snprintf(buf, sizeof buf, fmt, a...);
  s.append(buf, static_cast<std::size_t>(std::max(0, n)));
}

std::string num(double v) {
  if (std::isnan(v)) return "";  // empty cell = not available (documented)
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream f(file, std::ios::binary);
  if (!f) throw InputError(file.string() + ": cannot open for writing");
  f << text;
  if (!f.flush()) throw InputError(file.string() + ": write failed");
}

/// A simulated run's delivered samples as received samples (what the one writer of each
/// measurement file takes: io::ship_nav_csv, uav_nav_csv, detections_csv).
template <class M>
std::vector<stack::Received<M>> received(const std::vector<sim::Delivered<M>>& rows) {
  std::vector<stack::Received<M>> v;
  v.reserve(rows.size());
  for (const auto& d : rows) v.push_back({d.t_rx_s, d.m});
  return v;
}

/// One truth.csv row; u == nullptr leaves the UAV columns empty.
void truth_row(std::string& t, double t_s, const sim::DeckState& d, const sim::QuadrotorState* u,
               const sim::ShipState& ship) {
  t += num(t_s) + ',' + num(d.p_W_pad_m.x()) + ',' + num(d.p_W_pad_m.y()) + ',' + num(d.p_W_pad_m.z()) +
       ',' + num(d.v_W_pad_mps.x()) + ',' + num(d.v_W_pad_mps.y()) + ',' + num(d.v_W_pad_mps.z()) + ',' +
       num(d.attitude_rad.roll) + ',' + num(d.attitude_rad.pitch) + ',' + num(d.attitude_rad.yaw) + ',';
  if (u)
    t += num(u->p_W_m.x()) + ',' + num(u->p_W_m.y()) + ',' + num(u->p_W_m.z()) + ',' + num(u->v_W_mps.x()) +
         ',' + num(u->v_W_mps.y()) + ',' + num(u->v_W_mps.z()) + ',' + num(u->attitude_rad.roll) + ',' +
         num(u->attitude_rad.pitch) + ',' + num(u->attitude_rad.yaw) + ',';
  else
    t += ",,,,,,,,,";
  t += num(ship.p_W_m.x()) + ',' + num(ship.p_W_m.y()) + ',' + num(ship.p_W_m.z()) + ',' +
       num(ship.attitude_rad.roll) + ',' + num(ship.attitude_rad.pitch) + ',' + num(ship.attitude_rad.yaw) +
       '\n';
}

fs::path begin_dataset(const fs::path& dir) {
  if (fs::exists(dir)) throw InputError(dir.string() + ": exists; refusing to overwrite a dataset");
  const fs::path tmp = dir.string() + ".partial";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (!fs::create_directories(tmp, ec)) throw InputError(tmp.string() + ": cannot create: " + ec.message());
  return tmp;
}

nlohmann::json meta_json(const DatasetMeta& meta) {
  nlohmann::json j;
  j["format_version"] = logfmt::kFormatVersion;
  j["kind"] = meta.kind;
  j["tool_version"] = meta.tool_version;
  j["seed"] = meta.seed;
  j["config_file"] = meta.config_file;
  j["config"] = meta.config_text;
  return j;
}

}  // namespace

void write_world_dataset(const fs::path& dir, const sim::WorldRecord& rec,
                         const sim::WorldOutcome& out, const DatasetMeta& meta) {
  const fs::path tmp = begin_dataset(dir);
  write_text(tmp / logfmt::kShipNavFile, ship_nav_csv(received(rec.ship_nav), "sim"));
  write_text(tmp / logfmt::kUavNavFile, uav_nav_csv(received(rec.uav_nav)));
  write_text(tmp / logfmt::kDetectionsFile, detections_csv(received(rec.camera)));
  {
    std::string s = logfmt::csv_header(logfmt::kCommandsColumns);
    std::string t = logfmt::csv_header(logfmt::kTruthColumns);
    for (const auto& r : rec.ticks) {
      const auto& st = r.step;
      const auto& e = st.estimate;
      const int lvl = st.mission.ibvs_level;
      const double side_err = lvl >= 1 ? st.side_error_px[static_cast<std::size_t>(lvl - 1)] : NAN;
      s += num(st.t_s) + ',' + mission::to_string(st.mission.state) + ',' +
           mission::to_string(st.mission.velocity_source) + ',' + std::to_string(lvl) + ',' +
           num(st.command_W[0]) + ',' + num(st.command_W[1]) + ',' + num(st.command_W[2]) + ',' +
           num(st.command_W[3]) + ',' + num(e.fused.p_NE_m.x()) + ',' + num(e.fused.p_NE_m.y()) + ',' +
           num(e.fused.v_NE_mps.x()) + ',' + num(e.fused.v_NE_mps.y()) + ',' +
           num(e.fused.P_v_m2s2(0, 0)) + ',' + num(e.fused.P_v_m2s2(1, 1)) + ',' +
           std::to_string(e.gps.live) + ',' + std::to_string(e.camera.live) + ',' + num(e.gps.nis) +
           ',' + num(e.camera.nis) + ',' + std::to_string(st.level_visible[0]) + ',' +
           std::to_string(st.level_visible[1]) + ',' + std::to_string(st.level_visible[2]) + ',' +
           num(side_err) + ',' + num(st.ibvs_active ? st.ibvs.condition_number : NAN) + ',' +
           num(st.ibvs_active ? st.ibvs.ad_z : NAN) + '\n';
      truth_row(t, r.t_s, r.deck, &r.uav, r.ship);
    }
    write_text(tmp / logfmt::kCommandsFile, s);
    write_text(tmp / logfmt::kTruthFile, t);
  }
  {
    std::string s = logfmt::csv_header(logfmt::kEventsColumns);
    for (const auto& tr : rec.transitions)
      s += num(tr.t_s) + ',' + mission::to_string(tr.state) + ',' + mission::to_string(tr.reason) + '\n';
    write_text(tmp / logfmt::kEventsFile, s);
  }
  {
    nlohmann::json j;
    j["termination"] = sim::to_string(out.termination);
    j["touchdown"] = out.touchdown;
    j["success"] = out.success;
    j["in_landing_state"] = out.in_landing_state;
    j["t_end_s"] = out.t_end_s;
    if (out.touchdown) {
      j["t_touchdown_s"] = out.td.t_s;
      j["touchdown_x_D_m"] = out.td.touchdown_D_m.x();
      j["touchdown_y_D_m"] = out.td.touchdown_D_m.y();
      j["touchdown_error_m"] = out.td.error_m;
      j["vz_rel_mps"] = out.td.vz_rel_mps;
      j["deck_roll_rad"] = out.td.deck_attitude_rad.roll;
      j["deck_pitch_rad"] = out.td.deck_attitude_rad.pitch;
      j["leg"] = out.td.leg;
    }
    write_text(tmp / logfmt::kTouchdownFile, j.dump(2) + "\n");
  }
  write_text(tmp / logfmt::kMetaFile, meta_json(meta).dump(2) + "\n");  // last
  fs::rename(tmp, dir);
}

void write_synth_dataset(const fs::path& dir, const sim::SynthRecord& rec, const DatasetMeta& meta,
                         const SynthMeta& synth) {
  const fs::path tmp = begin_dataset(dir);
  write_text(tmp / logfmt::kShipNavFile, ship_nav_csv(received(rec.ship_nav), "sim"));
  std::string t = logfmt::csv_header(logfmt::kTruthColumns);
  std::string k = logfmt::csv_header(logfmt::kShipTrackColumns);
  for (const sim::SynthTruth& r : rec.truth) {
    truth_row(t, r.t_s, r.deck, nullptr, r.ship);
    const sim::ShipState& s = r.ship;
    k += num(r.t_s) + ',' + num(s.p_W_m.x()) + ',' + num(s.p_W_m.y()) + ',' + num(s.p_W_m.z()) + ',' +
         num(s.v_W_mps.x()) + ',' + num(s.v_W_mps.y()) + ',' + num(s.v_W_mps.z()) + ',' +
         num(s.attitude_rad.roll) + ',' + num(s.attitude_rad.pitch) + ',' + num(s.attitude_rad.yaw) + '\n';
  }
  write_text(tmp / logfmt::kTruthFile, t);
  write_text(tmp / logfmt::kShipTrackFile, k);
  nlohmann::json j = meta_json(meta);
  j["duration_s"] = synth.duration_s;
  j["ship_model"] = synth.ship_model;
  write_text(tmp / logfmt::kMetaFile, j.dump(2) + "\n");  // last
  fs::rename(tmp, dir);
}

}  // namespace ffibvs::io
