// sim_landings: N closed-loop landings of the landing stack in the world simulator
// (lib/sim/world.hpp), on K threads, with a per-run table and the summary beside the paper's
// figures. Stack and [world] from --config (default configs/default.toml, which has no [world]:
// WorldParams{} defaults); the options below override the config's world. A measurement tool for
// docs/simulator.md; `ffibvs sim` is the product verb.
//
//   sim_landings [--config FILE] [--runs N] [--seed S] [--threads K] [--model A|B]
//                [--pad X,Y,Z] [--calm] [--no-wind] [--quiet] [--transitions]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>

#include "io/config.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "sim/monte_carlo.hpp"

using namespace ffibvs;

namespace {

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr, "sim_landings: %s\nusage: sim_landings [--config FILE] [--runs N] [--seed S] "
               "[--threads K] [--model A|B] [--pad X,Y,Z] [--calm] [--no-wind] [--quiet] [--transitions]\n", msg);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string config = FFIBVS_SOURCE_DIR "/configs/default.toml";
  int runs = 10, threads = 2;
  unsigned long long seed = 1;
  bool quiet = false, transitions = false, calm = false, no_wind = false;
  std::optional<sim::ShipModel> model;
  std::optional<Vec3> pad;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      return argv[++i];
    };
    if (a == "--config") config = value();
    else if (a == "--runs") runs = std::atoi(value());
    else if (a == "--seed") seed = std::strtoull(value(), nullptr, 10);
    else if (a == "--threads") threads = std::atoi(value());
    else if (a == "--model") {
      const std::string m = value();
      if (m == "A") model = sim::ShipModel::TableA;
      else if (m == "B") model = sim::ShipModel::WavesB;
      else usage("--model takes A or B");
    } else if (a == "--pad") {
      double x, y, z;
      if (std::sscanf(value(), "%lf,%lf,%lf", &x, &y, &z) != 3) usage("--pad takes X,Y,Z");
      pad = Vec3(x, y, z);
    } else if (a == "--calm") calm = true;
    else if (a == "--no-wind") no_wind = true;
    else if (a == "--quiet") quiet = true;
    else if (a == "--transitions") transitions = true;
    else usage(("unknown option " + a).c_str());
  }
  if (runs < 1 || threads < 1) usage("--runs and --threads must be >= 1");
  const io::Config c = io::Config::load(config);
  const stack::StackParams sp = io::read_stack_params(c);
  sim::WorldParams wp = io::read_world_params(c);
  if (model) wp.ship_model = *model;
  if (pad) wp.p_S_pad_m = *pad;
  if (calm) {
    for (auto& d : wp.ship_a.dof)
      for (auto& s : d) s.amplitude = 0.0;
    wp.ship_b.sea.hs_m = 0.0;
  }
  if (no_wind) {
    wp.wind.gust_sigma_horizontal_mps = 0.0;
    wp.wind.gust_sigma_vertical_mps = 0.0;
  }

  std::printf("sim_landings: %d landings, seeds %llu..%llu, model %s, pad p_S = (%.1f, %.1f, %.1f) m, "
              "%d threads, config %s\n", runs, seed, seed + runs - 1,
              wp.ship_model == sim::ShipModel::TableA ? "A" : "B", wp.p_S_pad_m.x(), wp.p_S_pad_m.y(),
              wp.p_S_pad_m.z(), threads, config.c_str());
  const auto now = [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  const sim::MonteCarloResult r = sim::run_monte_carlo(sp, wp, runs, seed, threads, {}, now);
  if (!quiet) {
    std::printf("%6s %-13s %8s %9s %8s %7s %7s %5s %5s  %s\n", "seed", "end", "t [s]", "error [m]",
                "vz_rel", "x_D", "y_D", "holds", "ok", "state at end");
    for (const sim::WorldOutcome& o : r.outcomes)
      std::printf("%6llu %-13s %8.2f %9.3f %8.2f %7.2f %7.2f %5d %5s  %s\n",
                  static_cast<unsigned long long>(o.seed), sim::to_string(o.termination), o.t_end_s,
                  o.touchdown ? o.td.error_m : NAN, o.touchdown ? o.td.vz_rel_mps : NAN,
                  o.touchdown ? o.td.touchdown_D_m.x() : NAN, o.touchdown ? o.td.touchdown_D_m.y() : NAN,
                  o.holds, o.success ? "yes" : "NO", mission::to_string(o.state_at_end));
  }
  if (transitions) {
    sim::WorldRecord rec;
    const sim::WorldOutcome o = sim::run_world(sp, wp, seed, &rec);
    std::printf("\nrun %llu transitions:\n", seed);
    for (const auto& tr : rec.transitions) {
      const auto k = static_cast<std::size_t>(std::min<double>(tr.t_s * wp.control_rate_hz, rec.ticks.size() - 1));
      const auto& tk = rec.ticks[k];
      const Vec3 rel = tk.uav.p_W_m - tk.deck.p_W_pad_m;
      std::printf("  %8.2f s %-10s (%s)  UAV-pad N %.2f E %.2f h %.2f m\n", tr.t_s, mission::to_string(tr.state),
                  mission::to_string(tr.reason), rel.x(), rel.y(), -rel.z());
    }
    std::printf("  end %s at %.2f s\n", sim::to_string(o.termination), o.t_end_s);
  }
  const sim::MonteCarloSummary& s = r.summary;
  std::printf("\nsuccess %d/%d (%.1f %%); touchdowns %d (%d in Landing), sea %d, deck collisions %d, timeouts %d\n",
              s.successes, s.runs, 100.0 * s.success_rate, s.touchdowns, s.touchdowns_in_landing, s.sea,
              s.deck_collisions, s.timeouts);
  std::printf("touchdown error mean %.3f m, std %.3f m, max %.3f m   (paper, Gazebo, 10 runs: 0.52 / 0.15 / 0.77 m)\n",
              s.touchdown_error_mean_m, s.touchdown_error_std_m, s.touchdown_error_max_m);
  std::printf("max |vz_rel| %.2f m/s, mean time to land %.1f s\n", s.touchdown_vz_rel_max_mps, s.mean_time_to_land_s);
  std::printf("simulated %.0f s in %.2f s wall: %.0fx realtime\n", s.sim_seconds, s.wall_seconds, s.realtime_factor);
  return 0;
}
