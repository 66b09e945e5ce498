// deck_study: the deck-motion study of issue 18 (reports/deck_motion/, scripts/deck_study.sh).
// N closed-loop landings of one scenario (ours: estimator.model = "deck"), each recorded, turned
// into a dataset (io::dataset_from_world) and replayed (replay::run_replay); the errors of the
// deck estimate and its forecast against the simulator's truth, pooled over every scored tick of
// every run (sums of squares and counts, never means of per-run RMSEs), as JSON on stdout.
//
//   deck_study --config FILE [--overlay FILE]... [--runs N] [--seed S] [--camera-only-replay]
//              [--cone-csv FILE] > study.json
//
// Seeds S, S+1, ..., S+N-1 (default 9000, 200 runs), one after the other: deterministic.
// Sections (each a "mode" object):
//   as_flown            the dataset as recorded (the replay reproduces the flight's estimates
//                       bit for bit: `replay_mismatched_ticks` counts the ticks where it did not)
//   camera_only_replay  (--camera-only-replay) the same datasets with ship_nav cleared: the UAV's
//                       recorded flight stays, the estimator runs on camera + UAV navigation alone
// Each mode holds:
//   forecast[h = 1, 2, 3 s]  the heave-displacement forecast's RMSE beside persistence (h = 0) and
//                            constant-velocity extrapolation (replay::DeckForecastScore, pooled by
//                            its ticks), their ratio, the 95 % interval's coverage; the per-run
//                            ratio's 10/50/90 % points; by_age_since_valid: the same recomputed
//                            from the steps, by the time since that run's forecast became valid
//   attitude                 deck roll/pitch RMSE [deg] and 2-dof NEES over attitude-valid ticks:
//                            all, INS live, camera-only (no ship GPS/INS live), camera-only with
//                            the UAV below 5 m above the pad (true height)
//   velocity                 pad horizontal velocity RMSE (north, east, and of the horizontal error
//                            vector) [m/s] and 4-dof NEES of (p, v) north/east, by the state flown
//                            (the recorded mission state; `Terminal` = StackStep::terminal_active,
//                            `Landing_no_live_estimate` = Landing with no live source),
//                            over all valid ticks and over camera-only ticks
//   nees                     pooled: horizontal (4 dof), pad down velocity (1), pad down position (1)
//   nis                      per deck source (ship GPS/INS, camera, INS attitude, UAV GPS): updates,
//                            mean NIS, mean dof (a step's dof is that of its summed updates), ratio
// ship_gps_velocity_samples: the ship GPS/INS velocity samples themselves against the truth at
// their time (the sensor's own error, beside the estimate's). Progress on stderr. A measurement tool (bench/), not a test.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "formats/json_number.hpp"
#include "io/config.hpp"
#include "io/dataset_from_world.hpp"
#include "io/scenario_io.hpp"
#include "replay/replay.hpp"
#include "sim/world.hpp"

using namespace ffibvs;
using nlohmann::json;

namespace {

constexpr double kBelow_m = 5.0;  // "camera-only below 5 m" (issue 18): true UAV height above the pad
constexpr std::size_t kH = replay::kDeckForecastHorizons_s.size();

/// Sum of squares and count.
struct Sq {
  double se = 0.0;
  long n = 0;
  void add(double e) {
    se += e * e;
    ++n;
  }
  double rmse() const { return n > 0 ? std::sqrt(se / static_cast<double>(n)) : std::nan(""); }
};

/// Mean of a statistic (NEES, NIS) and of its dof.
struct Mean {
  double sum = 0.0, dof_sum = 0.0;
  long n = 0;
  void add(double v, double dof) {
    sum += v;
    dof_sum += dof;
    ++n;
  }
  json to_json() const {
    const double m = n > 0 ? sum / n : std::nan(""), d = n > 0 ? dof_sum / n : std::nan("");
    return {{"n", n}, {"mean", io::json_number(m)}, {"dof", io::json_number(d)}, {"ratio_to_dof", io::json_number(m / d)}};
  }
};

/// Roll/pitch errors and their 2-dof NEES over one class of ticks.
struct AttAcc {
  Sq roll, pitch;
  Mean nees;
  void add(const estimation::DeckEstimate& e, const io::TruthRow& t) {
    const double er = wrap_pi(e.roll_rad - t.deck_attitude_rad.roll), ep = wrap_pi(e.pitch_rad - t.deck_attitude_rad.pitch);
    roll.add(er);
    pitch.add(ep);
    if (e.var_attitude_rad2 > 0.0) nees.add((er * er + ep * ep) / e.var_attitude_rad2, 2.0);
  }
  json to_json() const {
    return {{"ticks", roll.n},
            {"roll_rmse_deg", io::json_number(rad2deg(roll.rmse()))},
            {"pitch_rmse_deg", io::json_number(rad2deg(pitch.rmse()))},
            {"nees", nees.to_json()}};
  }
};

/// Horizontal velocity errors of one class of ticks.
struct VelAcc {
  Sq n_, e_, h_;
  Mean nees;
  void add(const replay::ReplayStep& r) {
    const Vec2 dv = r.step.estimate.fused.v_NE_mps - r.v_true_NE_mps;
    n_.add(dv.x());
    e_.add(dv.y());
    h_.add(dv.norm());
    const double x = replay::pad_nees(r.step.estimate.fused, r.p_true_NE_m, r.v_true_NE_mps);
    if (std::isfinite(x)) nees.add(x, 4.0);
  }
  json to_json() const {
    return {{"ticks", h_.n},
            {"rmse_N_mps", io::json_number(n_.rmse())},
            {"rmse_E_mps", io::json_number(e_.rmse())},
            {"rmse_horizontal_mps", io::json_number(h_.rmse())},
            {"nees4", nees.to_json()}};
  }
};

/// Everything pooled for one mode.
struct ModeAcc {
  // Forecast, pooled from the per-run DeckForecastScore by their ticks.
  std::array<double, kH> se{}, se_pers{}, se_cv{}, sig_sum{};
  std::array<long, kH> n{}, covered{};
  std::array<std::vector<double>, kH> run_ratio;
  /// The forecast recomputed from the steps (as replay's score_deck), split by the time since the
  /// run's forecast at that horizon first became valid: [0, 10), [10, 20), [20, inf) s.
  static constexpr std::array<double, 3> kAgeEdges_s{0.0, 10.0, 20.0};
  struct AgeBin {
    Sq err;
    long covered = 0;
    double sig_sum = 0.0;
  };
  std::array<std::array<AgeBin, kAgeEdges_s.size()>, kH> by_age{};
  AttAcc att_all, att_ins, att_cam, att_cam_low;
  std::map<std::string, VelAcc> vel_all, vel_cam;
  Mean nees_h, nees_vd, nees_d;
  Sq vd;
  std::map<std::string, Mean> nis;
  // Cross-check: Scores' own pooled horizontal NEES and velocity RMSE, weighted by truth_ticks.
  double scores_nees_sum = 0.0, scores_sv = 0.0;
  long scores_truth_ticks = 0;
  long runs = 0, deck_ticks = 0, camera_only_ticks = 0;

  void add(const replay::ReplayResult& res, const io::Dataset& d, const sim::WorldRecord& rec) {
    ++runs;
    const replay::Scores& s = res.scores;
    for (std::size_t i = 0; i < kH; ++i) {
      const replay::DeckForecastScore& f = s.deck_forecast[i];
      if (f.ticks == 0) continue;
      se[i] += f.rmse_m * f.rmse_m * f.ticks;
      se_pers[i] += f.persistence_rmse_m * f.persistence_rmse_m * f.ticks;
      se_cv[i] += f.const_velocity_rmse_m * f.const_velocity_rmse_m * f.ticks;
      sig_sum[i] += f.sigma_mean_m * f.ticks;
      covered[i] += std::lround(f.coverage_95 * f.ticks);
      n[i] += f.ticks;
      run_ratio[i].push_back(f.rmse_m / f.const_velocity_rmse_m);
    }
    if (s.truth_ticks > 0 && std::isfinite(s.nees_mean)) {
      scores_nees_sum += s.nees_mean * s.truth_ticks;
      scores_sv += s.vel_rmse_NE_mps.squaredNorm() * s.truth_ticks;
      scores_truth_ticks += s.truth_ticks;
    }
    if (res.steps.size() != d.truth.size() || rec.ticks.size() != d.truth.size())
      throw std::runtime_error("deck_study: replayed ticks (" + std::to_string(res.steps.size()) + ") != truth rows (" +
                               std::to_string(d.truth.size()) + ")");
    // Forecast by age: the truth at t + h is the truth row at that time (the rows are the ticks).
    for (std::size_t i = 0; i < kH; ++i) {
      const double h = replay::kDeckForecastHorizons_s[i];
      double t_first = std::nan("");
      std::size_t j = 0;
      for (std::size_t k = 0; k < res.steps.size(); ++k) {
        const replay::ReplayStep& r = res.steps[k];
        const estimation::DeckForecast& fc = r.deck_forecast[i];
        if (!r.step.deck_active || !fc.valid) continue;
        if (std::isnan(t_first)) t_first = r.step.t_s;
        const double t_later = r.step.t_s + h;
        if (j < k) j = k;
        while (j + 1 < d.truth.size() && d.truth[j].t_s < t_later - 1e-6) ++j;
        if (std::abs(d.truth[j].t_s - t_later) > 1e-6) continue;
        const double disp = d.truth[j].p_W_pad_m.z() - d.truth[k].p_W_pad_m.z();
        const double err = (fc.d_pad_m - r.step.deck.d_pad_m) - disp;
        const double sigma = std::sqrt(std::max(0.0, fc.sigma_d_m * fc.sigma_d_m - r.step.deck.var_d_m2));
        const double age = r.step.t_s - t_first;
        std::size_t b = kAgeEdges_s.size() - 1;
        while (b > 0 && age < kAgeEdges_s[b]) --b;
        by_age[i][b].err.add(err);
        by_age[i][b].covered += std::abs(err) <= 1.96 * sigma;
        by_age[i][b].sig_sum += sigma;
      }
    }
    for (std::size_t k = 0; k < res.steps.size(); ++k) {
      const replay::ReplayStep& r = res.steps[k];
      const stack::StackStep& st = r.step;
      const io::TruthRow& t = d.truth[k];
      if (std::abs(t.t_s - st.t_s) > 1e-9) throw std::runtime_error("deck_study: tick and truth times differ");
      if (!st.deck_active) continue;
      ++deck_ticks;
      const estimation::DeckEstimate& e = st.deck;
      const bool cam_only = !e.ship.live && !e.ins.live;
      camera_only_ticks += cam_only;
      const double h_true = t.p_W_pad_m.z() - t.p_W_uav_m.z();
      if (e.attitude_valid) {
        att_all.add(e, t);
        if (e.ins.live) att_ins.add(e, t);
        if (cam_only) att_cam.add(e, t);
        if (cam_only && h_true < kBelow_m) att_cam_low.add(e, t);
      }
      const stack::StackStep& flown = rec.ticks[k].step;
      // The state flown; Landing splits into the terminal phase (ours) and the ticks where it did
      // not run because no source was live (the stack then holds on the last live velocity).
      const std::string state = flown.terminal_active ? "Terminal"
                                : flown.mission.state == mission::State::Landing && !flown.estimate_live
                                    ? "Landing_no_live_estimate"
                                    : mission::to_string(flown.mission.state);
      if (r.has_truth && st.estimate.valid) {
        vel_all[state].add(r);
        vel_all["all"].add(r);
        if (cam_only) {
          vel_cam[state].add(r);
          vel_cam["all"].add(r);
        }
        const double x = replay::pad_nees(st.estimate.fused, r.p_true_NE_m, r.v_true_NE_mps);
        if (std::isfinite(x)) nees_h.add(x, 4.0);
      }
      if (e.valid) {
        const double ev = e.vd_pad_mps - t.v_W_pad_mps.z();
        vd.add(ev);
        if (e.var_vd_m2s2 > 0.0) nees_vd.add(ev * ev / e.var_vd_m2s2, 1.0);
        const double ed = e.d_pad_m - t.p_W_pad_m.z();
        if (e.var_d_m2 > 0.0) nees_d.add(ed * ed / e.var_d_m2, 1.0);
      }
      const auto nis_add = [&](const char* name, const estimation::DeckSourceStatus& src) {
        if (std::isfinite(src.nis) && src.nis_dof > 0) nis[name].add(src.nis, src.nis_dof);
      };
      nis_add("ship_gps", e.ship);
      nis_add("camera", e.camera);
      nis_add("ins", e.ins);
      nis_add("uav_gps", e.uav);
    }
  }

  static json quantiles(std::vector<double> v) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    if (v.empty()) return nullptr;
    std::sort(v.begin(), v.end());
    const auto q = [&](double p) { return v[static_cast<std::size_t>(std::lround(p * (v.size() - 1)))]; };
    return {{"runs", v.size()}, {"p10", q(0.1)}, {"p50", q(0.5)}, {"p90", q(0.9)}};
  }

  json age_json(std::size_t i) const {
    json a = json::array();
    for (std::size_t b = 0; b < kAgeEdges_s.size(); ++b) {
      const AgeBin& x = by_age[i][b];
      const double nn = static_cast<double>(x.err.n);
      a.push_back({{"from_s", kAgeEdges_s[b]},
                   {"to_s", b + 1 < kAgeEdges_s.size() ? json(kAgeEdges_s[b + 1]) : json(nullptr)},
                   {"ticks", x.err.n},
                   {"rmse_m", io::json_number(x.err.rmse())},
                   {"coverage_95", io::json_number(x.err.n ? x.covered / nn : std::nan(""))},
                   {"sigma_mean_m", io::json_number(x.err.n ? x.sig_sum / nn : std::nan(""))}});
    }
    return a;
  }

  json to_json() const {
    json j;
    j["runs"] = runs;
    j["deck_ticks"] = deck_ticks;
    j["camera_only_ticks"] = camera_only_ticks;
    json fc = json::array();
    for (std::size_t i = 0; i < kH; ++i) {
      const double nn = static_cast<double>(n[i]);
      const double r = n[i] ? std::sqrt(se[i] / nn) : std::nan(""), cv = n[i] ? std::sqrt(se_cv[i] / nn) : std::nan("");
      fc.push_back({{"h_s", replay::kDeckForecastHorizons_s[i]},
                    {"ticks", n[i]},
                    {"rmse_m", io::json_number(r)},
                    {"persistence_rmse_m", io::json_number(n[i] ? std::sqrt(se_pers[i] / nn) : std::nan(""))},
                    {"const_velocity_rmse_m", io::json_number(cv)},
                    {"ratio_to_const_velocity", io::json_number(r / cv)},
                    {"coverage_95", io::json_number(n[i] ? covered[i] / nn : std::nan(""))},
                    {"sigma_mean_m", io::json_number(n[i] ? sig_sum[i] / nn : std::nan(""))},
                    {"per_run_ratio_to_const_velocity", quantiles(run_ratio[i])},
                    {"by_age_since_valid", age_json(i)}});
    }
    j["forecast"] = fc;
    j["attitude"] = {{"all", att_all.to_json()},
                     {"ins_live", att_ins.to_json()},
                     {"camera_only", att_cam.to_json()},
                     {"camera_only_below_5m", att_cam_low.to_json()}};
    json va, vc;
    for (const auto& [k, v] : vel_all) va[k] = v.to_json();
    for (const auto& [k, v] : vel_cam) vc[k] = v.to_json();
    j["velocity"] = {{"all_valid_ticks", va}, {"camera_only_ticks", vc}};
    j["nees"] = {{"horizontal_p_v_NE", nees_h.to_json()}, {"pad_vd", nees_vd.to_json()}, {"pad_d", nees_d.to_json()}};
    j["pad_vd_rmse_mps"] = io::json_number(vd.rmse());
    json ns;
    for (const auto& [k, v] : nis) ns[k] = v.to_json();
    j["nis"] = ns;
    const double tt = static_cast<double>(scores_truth_ticks);
    j["scores_crosscheck"] = {{"truth_ticks", scores_truth_ticks},
                              {"nees_mean", io::json_number(scores_truth_ticks ? scores_nees_sum / tt : std::nan(""))},
                              {"vel_rmse_horizontal_mps",
                               io::json_number(scores_truth_ticks ? std::sqrt(scores_sv / tt) : std::nan(""))}};
    return j;
  }
};

/// The first run's forecast cone (--cone-csv): per tick t_s, the true pad down displacement from
/// the first tick [m, W down], and per horizon h the forecast made at t for t + h on the same
/// reference (true d(t) + forecast displacement) with its displacement sigma [m]; NaN when the
/// forecast is not valid. For scripts/plots/deck_study_cone.py.
void write_cone(const std::string& path, const replay::ReplayResult& res, const io::Dataset& d) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("deck_study: cannot write " + path);
  std::fprintf(f, "t_s,d_true_m");
  for (double h : replay::kDeckForecastHorizons_s) std::fprintf(f, ",fc%.0f_d_m,fc%.0f_sigma_m", h, h);
  std::fprintf(f, "\n");
  const double d0 = d.truth.empty() ? 0.0 : d.truth.front().p_W_pad_m.z();
  for (std::size_t k = 0; k < res.steps.size() && k < d.truth.size(); ++k) {
    const replay::ReplayStep& r = res.steps[k];
    const double dt = d.truth[k].p_W_pad_m.z() - d0;
    std::fprintf(f, "%.2f,%.4f", r.step.t_s, dt);
    for (std::size_t i = 0; i < kH; ++i) {
      const estimation::DeckForecast& fc = r.deck_forecast[i];
      if (r.step.deck_active && fc.valid)
        std::fprintf(f, ",%.4f,%.4f", dt + fc.d_pad_m - r.step.deck.d_pad_m,
                     std::sqrt(std::max(0.0, fc.sigma_d_m * fc.sigma_d_m - r.step.deck.var_d_m2)));
      else
        std::fprintf(f, ",nan,nan");
    }
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

}  // namespace

int main(int argc, char** argv) {
  std::string config;
  std::vector<std::filesystem::path> overlays;
  std::uint64_t seed = 9000;
  long runs = 200;
  bool camera_only = false;
  std::string cone_csv;
  CLI::App app{"deck_study: the deck-motion study of issue 18 as JSON on stdout (see the file comment)"};
  app.add_option("--config", config, "scenario config (ours: estimator.model = \"deck\")")->required();
  app.add_option("--overlay", overlays, "config laid over --config (repeatable)");
  app.add_option("--runs", runs, "landings, seeds --seed ..")->check(CLI::Range(1L, 100000000L));
  app.add_option("--seed", seed, "seed of the first landing");
  app.add_flag("--camera-only-replay", camera_only, "also replay each landing with ship_nav cleared");
  app.add_option("--cone-csv", cone_csv, "write the first landing's forecast cone as CSV");
  CLI11_PARSE(app, argc, argv);
  try {
    const io::ScenarioConfig sc = io::read_scenario_config(io::Config::load(config, overlays));
    if (sc.stack.estimator_model != stack::EstimatorModel::Deck)
      throw std::runtime_error("deck_study: " + config + ": estimator.model is not \"deck\"");
    ModeAcc flown, cam;
    Sq raw_vn, raw_ve, raw_vh;  // the ship GPS/INS velocity samples themselves against truth
    long raw_unmatched = 0;
    long touchdowns = 0, successes = 0, mismatched = 0, commits = 0, wave_offs = 0;
    for (long r = 0; r < runs; ++r) {
      const std::uint64_t s = seed + static_cast<std::uint64_t>(r);
      sim::WorldRecord rec;
      const sim::WorldOutcome o = sim::run_world(sc.stack, sc.world, s, &rec);
      touchdowns += o.touchdown;
      successes += o.success;
      commits += o.commits;
      wave_offs += o.wave_offs;
      io::Dataset d = io::dataset_from_world(rec, &o, "seed_" + std::to_string(s));
      const replay::ReplayResult res = replay::run_replay(sc.stack, d);
      for (std::size_t k = 0; k < res.steps.size() && k < rec.ticks.size(); ++k) {
        const auto& a = res.steps[k].step.deck;
        const auto& b = rec.ticks[k].step.deck;
        if (!same(a.d_pad_m, b.d_pad_m) || !same(a.vd_pad_mps, b.vd_pad_mps) || !same(a.roll_rad, b.roll_rad) ||
            !same(a.v_pad_NE_mps.x(), b.v_pad_NE_mps.x()))
          ++mismatched;
      }
      if (r == 0 && !cone_csv.empty()) write_cone(cone_csv, res, d);
      flown.add(res, d, rec);
      for (std::size_t i = 0, j = 0; i < d.ship_nav.size(); ++i) {
        const stack::ShipNavSample& m = d.ship_nav[i].m;
        while (j + 1 < d.truth.size() && d.truth[j].t_s < m.t_s - 1e-6) ++j;
        if (d.truth.empty() || std::abs(d.truth[j].t_s - m.t_s) > 1e-6) {
          ++raw_unmatched;
          continue;
        }
        const Vec2 dv = m.v_W_mps.head<2>() - d.truth[j].v_W_pad_mps.head<2>();
        raw_vn.add(dv.x());
        raw_ve.add(dv.y());
        raw_vh.add(dv.norm());
      }
      if (camera_only) {
        d.ship_nav.clear();
        d.has_ship_nav = false;
        cam.add(replay::run_replay(sc.stack, d), d, rec);
      }
      if ((r + 1) % 10 == 0 || r + 1 == runs)
        std::fprintf(stderr, "deck_study: %s: %ld/%ld runs (touchdowns %ld)\n", config.c_str(), r + 1, runs, touchdowns);
    }
    json j;
    j["config"] = config;
    json ov = json::array();
    for (const auto& p : overlays) ov.push_back(p.string());
    j["overlays"] = ov;
    j["seeds"] = {{"first", seed}, {"last", seed + static_cast<std::uint64_t>(runs) - 1}, {"runs", runs}};
    j["outcomes"] = {{"touchdowns", touchdowns}, {"successes", successes}, {"commits", commits}, {"wave_offs", wave_offs}};
    j["replay_mismatched_ticks"] = mismatched;
    j["below_m"] = kBelow_m;
    j["ship_gps_velocity_samples"] = {{"samples", raw_vh.n},
                                      {"unmatched_to_truth", raw_unmatched},
                                      {"rmse_N_mps", io::json_number(raw_vn.rmse())},
                                      {"rmse_E_mps", io::json_number(raw_ve.rmse())},
                                      {"rmse_horizontal_mps", io::json_number(raw_vh.rmse())}};
    j["as_flown"] = flown.to_json();
    if (camera_only) j["camera_only_replay"] = cam.to_json();
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deck_study: error: %s\n", e.what());
    return 1;
  }
}
