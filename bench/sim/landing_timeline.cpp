// landing_timeline: one closed-loop landing, tick by tick, as CSV on stdout: the truth of the deck
// and the UAV beside ours' deck estimate, its forecast at fixed horizons and the terminal phase's
// decisions (commit, wave-off). The data of the figure "one landing's deck height, forecast and
// commit timeline" (scripts/plots/landing_timeline.py, reports/ours_vs_paper/timeline.png).
//
//   landing_timeline --config FILE [--seed S] [--from-s T]   > timeline.csv
//
// Columns (SI units, NED, down positive; h = UAV centre of mass above the pad, > 0 above it):
//   t_s, mission_state, terminal_state (-1 outside the terminal phase), h_true_m, h_est_m,
//   vd_pad_true_mps, vd_pad_est_mps, vd_uav_mps, roll_true_deg, roll_est_deg,
//   fc{1,2}_vd_mps, fc{1,2}_sigma_vd_mps (the deck's down-velocity forecast made at t for t + 1 s,
//   t + 2 s), fc2_roll_deg, fc2_sigma_roll_deg, t_contact_s (the commit rule's contact time from
//   t, NaN when none), violations (CommitViolation bits), committed, waved_off,
//   horizontal_error_true_m.
// A measurement tool (bench/); rows start at --from-s (default: 10 s before the terminal phase).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "io/config.hpp"
#include "io/scenario_io.hpp"
#include "sim/world.hpp"

using namespace ffibvs;

namespace {

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr, "landing_timeline: %s\nusage: landing_timeline --config FILE [--seed S] [--from-s T]\n", msg);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string config;
  std::uint64_t seed = 9000;
  double from_s = std::numeric_limits<double>::quiet_NaN();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      return argv[++i];
    };
    if (a == "--config") config = value();
    else if (a == "--seed") seed = std::strtoull(value(), nullptr, 10);
    else if (a == "--from-s") from_s = std::atof(value());
    else usage(("unknown option " + a).c_str());
  }
  if (config.empty()) usage("--config is required");
  try {
    const io::ScenarioConfig sc = io::read_scenario_config(io::Config::load(config));
    sim::WorldRecord rec;
    const sim::WorldOutcome o = sim::run_world(sc.stack, sc.world, seed, &rec);
    if (std::isnan(from_s)) {
      from_s = o.t_end_s;
      for (const auto& tk : rec.ticks)
        if (tk.step.terminal_active) {
          from_s = tk.t_s - 10.0;
          break;
        }
    }
    std::fprintf(stderr, "landing_timeline: %s seed %llu: %s at %.2f s, error %.3f m, |vz_rel| %.3f m/s, commits %d, wave-offs %d\n",
                 config.c_str(), static_cast<unsigned long long>(seed), o.touchdown ? "touchdown" : "no touchdown", o.t_end_s,
                 o.td.error_m, std::abs(o.td.v_rel_D_mps.z()), o.commits, o.wave_offs);
    std::printf("t_s,mission_state,terminal_state,h_true_m,h_est_m,vd_pad_true_mps,vd_pad_est_mps,vd_uav_mps,"
                "roll_true_deg,roll_est_deg,fc1_vd_mps,fc1_sigma_vd_mps,fc2_vd_mps,fc2_sigma_vd_mps,fc2_roll_deg,"
                "fc2_sigma_roll_deg,t_contact_s,violations,committed,waved_off,horizontal_error_true_m\n");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const auto& tk : rec.ticks) {
      if (tk.t_s < from_s) continue;
      const stack::StackStep& s = tk.step;
      const auto& d = s.deck;
      const auto& o2 = s.terminal_input.outlook;
      const bool term = s.terminal_active;
      const int k1 = static_cast<int>(std::lround(1.0 / o2.step_s)), k2 = static_cast<int>(std::lround(2.0 / o2.step_s));
      const auto at = [&](const auto& a, int k) { return term && o2.valid ? a[static_cast<std::size_t>(k)] : nan; };
      const auto att = [&](const auto& a, int k) { return term && o2.attitude_valid ? rad2deg(a[static_cast<std::size_t>(k)]) : nan; };
      const double h_true = tk.deck.p_W_pad_m.z() - tk.uav.p_W_m.z();
      const double e_true = (tk.deck.p_W_pad_m - tk.uav.p_W_m).head<2>().norm();
      std::printf("%.2f,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%u,%d,%d,%.4f\n", tk.t_s,
                  static_cast<int>(s.mission.state), term ? static_cast<int>(s.terminal.state) : -1, h_true,
                  s.deck_active ? d.height_m : nan, tk.deck.v_W_pad_mps.z(), s.deck_active ? d.vd_pad_mps : nan,
                  tk.uav.v_W_mps.z(), rad2deg(tk.deck.attitude_rad.roll), s.deck_active && d.attitude_valid ? rad2deg(d.roll_rad) : nan,
                  at(o2.vd_mps, k1), at(o2.sigma_vd_mps, k1), at(o2.vd_mps, k2), at(o2.sigma_vd_mps, k2),
                  att(o2.roll_rad, k2), att(o2.sigma_attitude_rad, k2), term ? s.terminal.check.t_contact_s : nan,
                  term ? s.terminal.check.violations : 0u, term && s.terminal.committed_now ? 1 : 0,
                  term && s.terminal.waved_off_now ? 1 : 0, e_true);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "landing_timeline: error: %s\n", e.what());
    return 1;
  }
}
