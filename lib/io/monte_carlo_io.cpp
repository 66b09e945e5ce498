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

}  // namespace ffibvs::io
