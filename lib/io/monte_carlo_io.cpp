#include "io/monte_carlo_io.hpp"

#include <cmath>
#include <cstdio>

namespace ffibvs::io {

std::string runs_csv(const std::vector<sim::WorldOutcome>& outcomes) {
  std::string csv =
      "run,seed,termination,success,touchdown,in_landing_state,t_end_s,t_touchdown_s,"
      "touchdown_x_D_m,touchdown_y_D_m,touchdown_error_m,vz_rel_mps,holds,risings,resets,state_at_end,"
      "t_landing_state_s,commits,wave_offs\n";
  char buf[512];
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto& r = outcomes[i];
    std::snprintf(buf, sizeof buf, "%zu,%llu,%s,%d,%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d,%d,%s,%.6f,%d,%d\n", i,
                  static_cast<unsigned long long>(r.seed), sim::to_string(r.termination), r.success, r.touchdown,
                  r.in_landing_state, r.t_end_s, r.touchdown ? r.td.t_s : NAN,
                  r.touchdown ? r.td.touchdown_D_m.x() : NAN, r.touchdown ? r.td.touchdown_D_m.y() : NAN,
                  r.touchdown ? r.td.error_m : NAN, r.touchdown ? r.td.vz_rel_mps : NAN, r.holds, r.risings,
                  r.resets, mission::to_string(r.state_at_end), r.t_landing_state_s >= 0.0 ? r.t_landing_state_s : NAN, r.commits, r.wave_offs);
    csv += buf;
  }
  return csv;
}

std::string summary_text(const sim::MonteCarloSummary& m, const std::string& where) {
  char buf[1024];
  std::string t;
  std::snprintf(buf, sizeof buf, "runs %d, successes %d (%.1f %%), touchdowns %d (%d in Landing), sea %d, timeouts %d\n",
                m.runs, m.successes, 100.0 * m.success_rate, m.touchdowns, m.touchdowns_in_landing, m.sea, m.timeouts);
  t += buf;
  std::snprintf(buf, sizeof buf,
                "touchdown error mean %.3f m, std %.3f m, max %.3f m; max |vz_rel| %.2f m/s; "
                "mean time to land %.1f s\n",
                m.touchdown_error_mean_m, m.touchdown_error_std_m, m.touchdown_error_max_m, m.touchdown_vz_rel_max_mps,
                m.mean_time_to_land_s);
  t += buf;
  std::snprintf(buf, sizeof buf,
                "success rate 95 %% interval [%.1f %%, %.1f %%]; touchdown error p50/p95/p99 %.3f/%.3f/%.3f m; "
                "|vz_rel| p50/p95/p99 %.2f/%.2f/%.2f m/s\n",
                100.0 * m.success_rate_ci95.low, 100.0 * m.success_rate_ci95.high, m.touchdown_error_q_m.p50,
                m.touchdown_error_q_m.p95, m.touchdown_error_q_m.p99, m.touchdown_vz_rel_q_mps.p50,
                m.touchdown_vz_rel_q_mps.p95, m.touchdown_vz_rel_q_mps.p99);
  t += buf;
  std::snprintf(buf, sizeof buf, "simulated %.0f s in %.2f s wall (%.0fx realtime); results in ", m.sim_seconds,
                m.wall_seconds, m.realtime_factor);
  t += buf;
  t += where;
  t += '\n';
  return t;
}

}  // namespace ffibvs::io
