#include "replay/replay_io.hpp"

#include <set>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "formats/json_number.hpp"
#include "formats/log_format.hpp"

namespace ffibvs::replay {

namespace {

void num(std::string& s, double v) {
  if (std::isfinite(v)) {
    char buf[40];
    const int n = std::snprintf(buf, sizeof buf, "%.17g", v);
    s.append(buf, static_cast<std::size_t>(n));
  }
}
void cell(std::string& s, double v) {
  s += ',';
  num(s, v);
}
void cell(std::string& s, int v) {
  s += ',';
  s += std::to_string(v);
}
void cell(std::string& s, bool v) { s += v ? ",1" : ",0"; }
void cell(std::string& s, const char* v) {
  s += ',';
  s += v;
}

using io::json_number;

nlohmann::json nis_json(const NisScore& n) {
  return {{"updates", n.updates},     {"gated", n.gated},       {"dof", n.dof},
          {"mean", json_number(n.mean)},     {"band_lo", json_number(n.band_lo)}, {"band_hi", json_number(n.band_hi)},
          {"in_band_fraction", json_number(n.in_band_fraction)}};
}

/// The deck estimator's scores (keys deck_forecast, deck_attitude_rmse_deg, deck_vd; null
/// without truth). Only for a replay that ran the deck estimator.
nlohmann::json deck_json(const Scores& s) {
  nlohmann::json j;
  if (!s.deck_has_truth) {
    j["deck_forecast"] = nullptr;
    j["deck_attitude_rmse_deg"] = nullptr;
    j["deck_vd"] = nullptr;
    return j;
  }
  nlohmann::json fc;
  for (std::size_t i = 0; i < s.deck_forecast.size(); ++i) {
    const DeckForecastScore& f = s.deck_forecast[i];
    std::string key = "h";  // (not "h" + to_string: GCC 12 warns falsely, -Wrestrict)
    key += std::to_string(std::lround(f.h_s));
    fc[key] = {{"h_s", f.h_s},
                                       {"ticks", f.ticks},
                                       {"rmse_m", json_number(f.rmse_m)},
                                       {"persistence_rmse_m", json_number(f.persistence_rmse_m)},
                                       {"const_velocity_rmse_m", json_number(f.const_velocity_rmse_m)},
                                       {"coverage_95", json_number(f.coverage_95)},
                                       {"sigma_mean_m", json_number(f.sigma_mean_m)}};
  }
  j["deck_forecast"] = fc;
  j["deck_attitude_rmse_deg"] = {{"ticks", s.deck_attitude_ticks},
                                 {"roll", json_number(s.deck_roll_rmse_deg)},
                                 {"pitch", json_number(s.deck_pitch_rmse_deg)}};
  j["deck_vd"] = {{"ticks", s.deck_vd_ticks},
                  {"rmse_mps", json_number(s.deck_vd_rmse_mps)},
                  {"nees_mean", json_number(s.deck_vd_nees_mean)},
                  {"nees_dof", 1},
                  {"nees_in_band_fraction", json_number(s.deck_vd_nees_in_band_fraction)}};
  return j;
}

nlohmann::json one_json(const Scores& s) {
  nlohmann::json j;
  j["name"] = s.name;
  j["mode"] = s.mode();
  j["camera_only"] = s.camera_only;
  j["estimator_only"] = s.estimator_only;
  j["no_camera"] = s.no_camera;
  j["ticks"] = s.ticks;
  j["t_start_s"] = s.t_start_s;
  j["t_end_s"] = s.t_end_s;
  j["has_truth"] = s.has_truth;
  j["truth_ticks"] = s.truth_ticks;
  j["pos_rmse_n_m"] = json_number(s.pos_rmse_NE_m.x());
  j["pos_rmse_e_m"] = json_number(s.pos_rmse_NE_m.y());
  j["vel_rmse_n_mps"] = json_number(s.vel_rmse_NE_mps.x());
  j["vel_rmse_e_mps"] = json_number(s.vel_rmse_NE_mps.y());
  j["nees_mean"] = json_number(s.nees_mean);
  j["nees_dof"] = 4;
  j["nees_in_band_fraction"] = json_number(s.nees_in_band_fraction);
  j["nis_gps"] = nis_json(s.gps);
  j["nis_camera"] = nis_json(s.camera);
  nlohmann::json st;
  for (mission::State x : mission::kAllStates)
    st[mission::to_string(x)] = json_number(s.time_in_state_s[static_cast<std::size_t>(x)]);
  j["time_in_state_s"] = st;
  j["transitions"] = s.transitions;
  j["marker_losses"] = s.marker_losses;
  j["longest_marker_gap_s"] = json_number(s.longest_marker_gap_s);
  j["t_landing_state_s"] = json_number(s.t_landing_state_s);
  j["t_touchdown_s"] = json_number(s.t_touchdown_s);
  j["touchdown_error_m"] = json_number(s.touchdown_error_m);
  j["commands_compared"] = s.commands_compared;
  const char* names[4] = {"vn_mps", "ve_mps", "vd_mps", "yaw_rate_radps"};
  nlohmann::json mx, rms;
  for (int i = 0; i < 4; ++i) {
    mx[names[i]] = json_number(s.command_max_abs_diff[i]);
    rms[names[i]] = json_number(s.command_rms_diff[i]);
  }
  j["command_max_abs_diff"] = mx;
  j["command_rms_diff"] = rms;
  j["state_mismatches"] = s.state_mismatches;
  if (s.deck_active) j.update(deck_json(s));  // the paper's stack: no deck keys at all
  return j;
}

}  // namespace

std::string replay_csv(const ReplayResult& r) {
  std::string s;
  for (std::size_t i = 0; i < io::logfmt::kReplayColumns.size(); ++i) {
    if (i) s += ',';
    s += io::logfmt::kReplayColumns[i];
  }
  s += '\n';
  s.reserve(s.size() + r.steps.size() * 600);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (const ReplayStep& x : r.steps) {
    const stack::StackStep& st = x.step;
    const auto& e = st.estimate;
    num(s, st.t_s);
    cell(s, mission::to_string(st.mission.state));
    cell(s, mission::to_string(st.mission.velocity_source));
    cell(s, st.mission.ibvs_level);
    for (int i = 0; i < 4; ++i) cell(s, st.command_W[i]);
    cell(s, e.valid);
    const auto pad = [&](const estimation::PadEstimate& p, bool ok, bool full) {
      cell(s, ok ? p.p_NE_m.x() : nan);
      cell(s, ok ? p.p_NE_m.y() : nan);
      cell(s, ok ? p.v_NE_mps.x() : nan);
      cell(s, ok ? p.v_NE_mps.y() : nan);
      cell(s, ok ? p.P_p_m2(0, 0) : nan);
      if (full) cell(s, ok ? p.P_p_m2(1, 1) : nan);
      cell(s, ok ? p.P_v_m2s2(0, 0) : nan);
      if (full) cell(s, ok ? p.P_v_m2s2(1, 1) : nan);
    };
    pad(e.fused, e.valid, true);
    cell(s, e.gps.live);
    pad(e.gps.estimate, e.gps.initialised, false);
    cell(s, e.gps.nis);
    cell(s, e.gps.nis_dof);
    cell(s, e.camera.live);
    pad(e.camera.estimate, e.camera.initialised, false);
    cell(s, e.camera.nis);
    cell(s, e.camera.nis_dof);
    for (int l = 0; l < 3; ++l) cell(s, st.level_visible[static_cast<std::size_t>(l)]);
    const int lvl = st.mission.ibvs_level;
    cell(s, lvl >= 1 ? st.side_error_px[static_cast<std::size_t>(lvl - 1)] : nan);
    cell(s, st.ibvs_active);
    cell(s, st.ibvs_active ? std::sqrt(st.ibvs.error_px.squaredNorm() / 8.0) : nan);
    cell(s, st.ibvs_active ? st.ibvs.condition_number : nan);
    cell(s, st.ibvs_active ? st.ibvs.ad_z : nan);
    cell(s, x.has_truth ? x.p_true_NE_m.x() : nan);
    cell(s, x.has_truth ? x.p_true_NE_m.y() : nan);
    cell(s, x.has_truth ? x.v_true_NE_mps.x() : nan);
    cell(s, x.has_truth ? x.v_true_NE_mps.y() : nan);
    for (int i = 0; i < 4; ++i) cell(s, x.logged_command_W[i]);
    s += '\n';
  }
  return s;
}

std::string scores_json(const std::vector<Scores>& s) {
  if (s.size() == 1) return one_json(s.front()).dump(2) + "\n";
  nlohmann::json a = nlohmann::json::array();
  for (const Scores& x : s) a.push_back(one_json(x));
  return a.dump(2) + "\n";
}

const std::vector<std::string>& batch_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> v{"name", "mode", "ticks", "t_end_s", "pos_rmse_n_m", "pos_rmse_e_m",
                               "vel_rmse_n_mps", "vel_rmse_e_mps", "nees_mean", "nees_in_band",
                               "nis_gps_mean", "nis_gps_in_band", "nis_cam_mean", "nis_cam_in_band"};
    for (mission::State x : mission::kAllStates) v.push_back(std::string("time_") + mission::to_string(x) + "_s");
    for (const char* n : {"transitions", "marker_losses", "longest_marker_gap_s", "t_landing_state_s",
                          "t_touchdown_s", "touchdown_error_m", "commands_compared", "cmd_max_diff_vn_mps",
                          "cmd_max_diff_ve_mps", "cmd_max_diff_vd_mps", "cmd_max_diff_yaw_rate_radps",
                          "state_mismatches"})
      v.emplace_back(n);
    return v;
  }();
  return c;
}

std::string batch_csv(const std::vector<Scores>& all) {
  std::string s;
  const auto& cols = batch_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) s += (i ? "," : "") + cols[i];
  s += '\n';
  for (const Scores& x : all) {
    s += x.name;
    cell(s, x.mode().c_str());
    cell(s, x.ticks);
    cell(s, x.t_end_s);
    cell(s, x.pos_rmse_NE_m.x());
    cell(s, x.pos_rmse_NE_m.y());
    cell(s, x.vel_rmse_NE_mps.x());
    cell(s, x.vel_rmse_NE_mps.y());
    cell(s, x.nees_mean);
    cell(s, x.nees_in_band_fraction);
    cell(s, x.gps.mean);
    cell(s, x.gps.in_band_fraction);
    cell(s, x.camera.mean);
    cell(s, x.camera.in_band_fraction);
    for (double t : x.time_in_state_s) cell(s, t);
    cell(s, x.transitions);
    cell(s, x.marker_losses);
    cell(s, x.longest_marker_gap_s);
    cell(s, x.t_landing_state_s);
    cell(s, x.t_touchdown_s);
    cell(s, x.touchdown_error_m);
    cell(s, x.commands_compared);
    for (int i = 0; i < 4; ++i) cell(s, x.command_max_abs_diff[i]);
    cell(s, x.state_mismatches);
    s += '\n';
  }
  return s;
}

std::string scores_table(const std::vector<Scores>& all) {
  std::string s;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-20s %-6s %6s %8s %8s %8s %7s %7s %7s %5s %7s %8s %8s %10s\n", "log", "mode",
                "ticks", "vrmse_n", "vrmse_e", "nees", "nis_gps", "nis_cam", "inband", "loss", "gap_s",
                "t_land_s", "td_err_m", "cmd_diff");
  s += buf;
  const auto f = [](double v, const char* fmt) {
    char b[32];
    if (!std::isfinite(v)) return std::string("-");
    std::snprintf(b, sizeof b, fmt, v);
    return std::string(b);
  };
  for (const Scores& x : all) {
    const double land = std::isfinite(x.t_touchdown_s) ? x.t_touchdown_s : x.t_landing_state_s;
    const double cmd = x.commands_compared > 0 ? x.command_max_abs_diff.maxCoeff() : std::nan("");
    std::snprintf(buf, sizeof buf, "%-20s %-6s %6d %8s %8s %8s %7s %7s %7s %5d %7s %8s %8s %10s\n",
                  x.name.substr(0, 20).c_str(),
                  x.estimator_only ? "est" : x.camera_only ? "cam" : x.no_camera ? "gps" : "gps+c", x.ticks,
                  f(x.vel_rmse_NE_mps.x(), "%.3f").c_str(), f(x.vel_rmse_NE_mps.y(), "%.3f").c_str(),
                  f(x.nees_mean, "%.2f").c_str(), f(x.gps.mean, "%.2f").c_str(), f(x.camera.mean, "%.2f").c_str(),
                  f(x.camera.in_band_fraction, "%.2f").c_str(), x.marker_losses,
                  f(x.longest_marker_gap_s, "%.2f").c_str(), f(land, "%.1f").c_str(),
                  f(x.touchdown_error_m, "%.3f").c_str(), f(cmd, "%.2e").c_str());
    s += buf;
  }
  return s;
}

std::vector<std::string> batch_dir_names(const std::vector<std::string>& names) {
  const auto or_log = [](const std::string& n) { return n.empty() ? std::string("log") : n; };
  std::set<std::string> taken;
  for (const auto& n : names) taken.insert(or_log(n));
  std::set<std::string> chosen;
  std::vector<std::string> out;
  for (const auto& raw : names) {
    std::string n = or_log(raw);
    if (chosen.count(n)) {
      for (int k = 2;; ++k) {
        const std::string c = n + "_" + std::to_string(k);
        if (!taken.count(c) && !chosen.count(c)) {
          n = c;
          break;
        }
      }
    }
    chosen.insert(n);
    out.push_back(n);
  }
  return out;
}

}  // namespace ffibvs::replay
