#include "io/world_io.hpp"

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "core/plausible.hpp"
#include "formats/csv_reader.hpp"
#include "formats/log_format.hpp"
#include "io/internal/config_read.hpp"

namespace ffibvs::io {

namespace {

using internal::k;
using internal::read;
using internal::read_vec;

void read_gps(const Config& c, const std::string& pre, sim::GpsErrorParams& g) {
  read(c, k(pre, "k_per_s"), g.k_per_s);
  read(c, k(pre, "sigma_ne_m"), g.sigma_ne_m);
  read(c, k(pre, "sigma_d_m"), g.sigma_d_m);
  read(c, k(pre, "ts_ref_s"), g.ts_ref_s);
  read(c, k(pre, "sigma_vel_mps"), g.sigma_vel_mps);
  read(c, k(pre, "rate_hz"), g.rate_hz);
  read(c, k(pre, "latency_s"), g.latency_s);
}

/// The optional trigger state of a fault window (key `after`): t0_s/t1_s then count from the
/// landing stack's first entry into it.
std::optional<mission::State> read_after(const Config& c, const std::string& e) {
  if (!c.has(k(e, "after"))) return std::nullopt;
  const std::string s = c.string(k(e, "after"), "");
  const auto st = mission::parse_state(s);
  if (!st) c.fail(k(e, "after"), "\"" + s + "\": allowed Rendezvous, Ibvs1, Ibvs2, Ibvs3, Hold, Rising, Landing");
  return st;
}

std::vector<sim::TimeWindow> read_windows(const Config& c, const std::string& key) {
  std::vector<sim::TimeWindow> out;
  const std::size_t n = c.array_size(key);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string e = key + "[" + std::to_string(i) + "]";
    sim::TimeWindow w;
    w.t0_s = c.number(k(e, "t0_s"), 0.0);
    w.t1_s = c.number(k(e, "t1_s"), 0.0);
    if (!(w.t1_s >= w.t0_s)) c.fail(k(e, "t1_s"), check::fmt(w.t1_s) + ": allowed >= t0_s");
    w.after = read_after(c, e);
    out.push_back(w);
  }
  return out;
}

/// Cell i as a finite number (parse_double: std::from_chars over the whole cell), else CsvError.
/// (The message is appended piecewise: GCC 12's -Wrestrict misfires on "literal" + std::string.)
template <std::size_t N>
double finite_cell(const CsvReader<N>& in, std::size_t i) {
  const std::string_view s = in.text(i);
  if (s.empty()) in.fail(i, "empty cell where a number is required");
  const std::optional<double> v = parse_double(s);
  if (v && std::isfinite(*v)) return *v;
  std::string m(1, '\'');
  m.append(s).append(v ? "': NaN or Inf not allowed" : "' is not a number");
  in.fail(i, m);
}

}  // namespace

std::vector<sim::ShipTrackSample> read_ship_track_csv(const std::filesystem::path& path) {
  // Fields as text, converted with std::from_chars; empty cells rejected (csv_reader.hpp).
  CsvReader<10> in(path, logfmt::kShipTrackColumns, /*allow_extra=*/true);
  std::vector<sim::ShipTrackSample> out;
  while (in.next_row()) {
    double v[10];
    // Finite, and plausible (core/plausible.hpp): t; n, e, d; vn, ve, vd; roll, pitch, yaw.
    static constexpr double kLimit[10] = {plausible::kTime_s,   plausible::kPosition_m, plausible::kPosition_m,
                                          plausible::kDown_m,   plausible::kSpeed_mps,  plausible::kSpeed_mps,
                                          plausible::kSpeed_mps, plausible::kAngle_rad, plausible::kAngle_rad,
                                          plausible::kAngle_rad};
    static constexpr const char* kUnit[10] = {"s", "m", "m", "m", "m/s", "m/s", "m/s", "rad", "rad", "rad"};
    for (std::size_t i = 0; i < 10; ++i) {
      v[i] = finite_cell(in, i);
      if (const std::string why = plausible::why_not(v[i], kLimit[i], kUnit[i]); !why.empty()) in.fail(i, why);
    }
    sim::ShipTrackSample s;
    s.t_s = v[0];
    s.p_W_m = Vec3(v[1], v[2], v[3]);
    s.v_W_mps = Vec3(v[4], v[5], v[6]);
    s.attitude_rad = Euler{v[7], v[8], v[9]};
    if (!out.empty() && !(s.t_s > out.back().t_s))
      in.fail(0, check::fmt(s.t_s) + " is not after the previous row's " + check::fmt(out.back().t_s));
    out.push_back(s);
  }
  if (out.size() < 4)
    throw CsvError(in.file(), 0, "", std::to_string(out.size()) + " samples; a ship track needs at least 4");
  return out;
}

const char* ship_model_name(sim::ShipModel m) {
  switch (m) {
    case sim::ShipModel::TableA: return "table";
    case sim::ShipModel::WavesB: return "waves";
    case sim::ShipModel::RecordedC: return "recorded";
  }
  return "?";
}

sim::WorldParams read_world_params(const Config& c, bool load_ship_track) {
  sim::WorldParams w;
  using sim::ShipModel;
  w.ship_model = c.choice("world.ship_model", w.ship_model,
                          {{ship_model_name(ShipModel::TableA), ShipModel::TableA},
                           {ship_model_name(ShipModel::WavesB), ShipModel::WavesB},
                           {ship_model_name(ShipModel::RecordedC), ShipModel::RecordedC}});
  // Model C: the track file, relative to the config file's directory.
  if (c.has("world.ship_c.file") || w.ship_model == sim::ShipModel::RecordedC) {
    const std::string f = c.string("world.ship_c.file", "");
    if (f.empty()) c.fail("world.ship_c.file", "missing: world.ship_model = \"recorded\" needs a track file");
    if (load_ship_track) {
      std::filesystem::path path(f);
      if (path.is_relative()) path = std::filesystem::path(c.source_name()).parent_path() / path;
      std::vector<sim::ShipTrackSample> track;
      try {
        track = read_ship_track_csv(path);
      } catch (const InputError& e) {
        c.fail("world.ship_c.file", e.what());
      }
      c.validated([&] { w.ship_c = std::make_shared<const sim::RecordedShipMotion>(std::move(track)); });
    }
  }
  // Model A.
  read(c, "world.ship_a.speed_mps", w.ship_a.speed_mps);
  read(c, "world.ship_a.heading_rad", w.ship_a.heading_rad);
  double scale = 1.0;
  read(c, "world.ship_a.amplitude_scale", scale);
  if (!(scale >= 0.0 && scale <= 10.0)) c.fail("world.ship_a.amplitude_scale", check::fmt(scale) + ": allowed [0, 10]");
  for (auto& d : w.ship_a.dof)
    for (auto& s : d) s.amplitude *= scale;
  // Model B.
  if (c.has("world.ship_b.sea_state")) {
    const int ss = c.integer("world.ship_b.sea_state", 4);
    if (ss < 0 || ss > 7) c.fail("world.ship_b.sea_state", std::to_string(ss) + ": allowed 0..7");
    const auto spectrum = c.choice("world.ship_b.spectrum", sim::SpectrumKind::Ittc,
                                   {{"ittc", sim::SpectrumKind::Ittc}, {"jonswap", sim::SpectrumKind::Jonswap}});
    w.ship_b = sim::WaveMotionParams::from_sea_state(ss, spectrum);
  }
  read(c, "world.ship_b.hs_m", w.ship_b.sea.hs_m);
  read(c, "world.ship_b.period_s", w.ship_b.sea.period_s);
  read(c, "world.ship_b.gamma", w.ship_b.sea.gamma);
  read(c, "world.ship_b.n_components", w.ship_b.waves.n_components);
  read(c, "world.ship_b.wave_heading_rad", w.ship_b.waves.wave_heading_rad);
  read(c, "world.ship_b.speed_mps", w.ship_b.speed_mps);
  read(c, "world.ship_b.heading_rad", w.ship_b.heading_rad);
  read_vec<3>(c, "world.p_S_pad_m", w.p_S_pad_m);
  read_vec<2>(c, "world.deck_half_size_m", w.deck_half_size_m);
  read(c, "world.freeboard_m", w.freeboard_m);
  // Vehicle and wind.
  read(c, "world.uav.mass_kg", w.uav.mass_kg);
  read(c, "world.uav.thrust_to_weight", w.uav.thrust_to_weight);
  read(c, "world.uav.max_tilt_rad", w.uav.max_tilt_rad);
  read(c, "world.uav.attitude_tau_s", w.uav.attitude_tau_s);
  read(c, "world.uav.yaw_rate_tau_s", w.uav.yaw_rate_tau_s);
  read(c, "world.uav.thrust_tau_s", w.uav.thrust_tau_s);
  read(c, "world.uav.max_horizontal_speed_mps", w.uav.max_horizontal_speed_mps);
  read(c, "world.uav.max_climb_speed_mps", w.uav.max_climb_speed_mps);
  read(c, "world.uav.max_descent_speed_mps", w.uav.max_descent_speed_mps);
  read_vec<3>(c, "world.uav.drag_per_s", w.uav.drag_per_s);
  read_vec<3>(c, "world.uav.vel_p_per_s", w.uav.vel_p_per_s);
  read_vec<3>(c, "world.uav.vel_i_per_s2", w.uav.vel_i_per_s2);
  read_vec<3>(c, "world.wind.mean_W_mps", w.wind.mean_W_mps);
  read(c, "world.wind.gust_sigma_horizontal_mps", w.wind.gust_sigma_horizontal_mps);
  read(c, "world.wind.gust_sigma_vertical_mps", w.wind.gust_sigma_vertical_mps);
  read(c, "world.wind.gust_tau_s", w.wind.gust_tau_s);
  // Start.
  read_vec<3>(c, "world.p_start_from_pad_W_m", w.p_start_from_pad_W_m);
  read(c, "world.start_yaw_rad", w.start_yaw_rad);
  if (c.has("world.start_state")) {
    const std::string s = c.string("world.start_state", "");
    const auto st = mission::parse_state(s);
    if (!st) c.fail("world.start_state", "\"" + s + "\": allowed Rendezvous, Ibvs1, Ibvs2, Ibvs3, Landing");
    w.start_state = *st;
  }
  // Sensors and link.
  read_gps(c, "world.ship_nav", w.ship_nav.gps);
  read(c, "world.ship_nav.heading_noise_rad", w.ship_nav.heading_noise_rad);
  read(c, "world.ship_nav.ins.enabled", w.ship_nav.ins.enabled);
  read(c, "world.ship_nav.ins.noise_rad", w.ship_nav.ins.noise_rad);
  read(c, "world.ship_nav.ins.bias_sigma_rad", w.ship_nav.ins.bias_sigma_rad);
  read(c, "world.ship_nav.ins.bias_tau_s", w.ship_nav.ins.bias_tau_s);
  w.ship_nav.dropouts = read_windows(c, "world.ship_nav.dropouts");
  w.ship_nav.nan_windows = read_windows(c, "world.ship_nav.nan_windows");
  read(c, "world.link.latency_s", w.link.latency_s);
  read(c, "world.link.loss_probability", w.link.loss_probability);
  read_gps(c, "world.uav_nav", w.uav_nav.gps);
  read(c, "world.uav_nav.attitude_noise_rad", w.uav_nav.attitude_noise_rad);
  w.uav_nav.dropouts = read_windows(c, "world.uav_nav.dropouts");
  read(c, "world.gps_common_mode_fraction", w.gps_common_mode_fraction);
  read(c, "world.camera.rate_hz", w.camera.camera.rate_hz);
  read(c, "world.camera.latency_s", w.camera.camera.latency_s);
  read(c, "world.camera.pixel_noise_px", w.camera.camera.pixel_noise_px);
  read(c, "world.camera.min_tag_px", w.camera.camera.min_tag_px);
  read(c, "world.camera.frame_drop_probability", w.camera.camera.frame_drop_probability);
  const std::size_t n_occ = c.array_size("world.camera.occlusions");
  for (std::size_t i = 0; i < n_occ; ++i) {
    const std::string e = "world.camera.occlusions[" + std::to_string(i) + "]";
    sim::TagOcclusion o;
    o.tag_id = c.integer(k(e, "tag_id"), -1);
    o.t0_s = c.number(k(e, "t0_s"), 0.0);
    o.t1_s = c.number(k(e, "t1_s"), 0.0);
    o.after = read_after(c, e);
    w.camera.occlusions.push_back(o);
  }
  w.camera.dropouts = read_windows(c, "world.camera.dropouts");
  w.camera.nan_corner_windows = read_windows(c, "world.camera.nan_corner_windows");
  // Loop and integration.
  read(c, "world.control_rate_hz", w.control_rate_hz);
  read(c, "world.command_latency_s", w.command_latency_s);
  read(c, "world.timeout_s", w.timeout_s);
  w.cvode.method = c.choice("world.cvode.method", w.cvode.method,
                            {{"adams", sim::CvodeOptions::Adams}, {"bdf", sim::CvodeOptions::Bdf}});
  read(c, "world.cvode.rtol", w.cvode.rtol);
  read(c, "world.cvode.atol", w.cvode.atol);
  read(c, "world.cvode.max_step_s", w.cvode.max_step_s);
  read(c, "world.cvode.root_gating", w.root_gating);
  read(c, "world.success.max_error_m", w.success.max_error_m);
  read(c, "world.success.max_vz_rel_mps", w.success.max_vz_rel_mps);
  read(c, "world.success.require_landing_state", w.success.require_landing_state);
  if (w.ship_model == sim::ShipModel::RecordedC && !w.ship_c) {
    sim::WorldParams rest = w;  // no track loaded: every other rule still applies
    rest.ship_model = sim::ShipModel::TableA;
    c.validated([&] { rest.validate("world"); });
  } else {
    c.validated([&] { w.validate("world"); });
  }
  return w;
}

}  // namespace ffibvs::io
