// deck_filter_limit: how well the deck estimator's horizontal filter can know the pad's velocity
// from camera fixes alone, with everything else perfect. One closed-loop landing of CONFIG (+
// overlays) is flown and recorded; then a fresh DeckEstimator (the config's settings) is fed the
// true UAV motion at every tick, ship GPS/INS samples of the true pad until the first entry into
// IBVS 1 (as the ship_gps_lost_landing fault), and camera fixes of the true pad-from-UAV vector with
// white noise of SIGMA metres per axis at every tick while the UAV is within 12 m of the pad's
// height, no latency. It prints the RMSE of the pad's horizontal velocity (error vector) and of
// the pad relative to the UAV over the ticks where the recorded flight was in its terminal phase
// (ours) and the estimate is valid. Used by reports/ours_vs_paper/README.md ("Where it falls short").
//
//   deck_filter_limit --config FILE [--overlay FILE]... [--seed S] [--sigma-m SIGMA] [--noise-seed N]
//
// Defaults: seed 9000, SIGMA 0.01 m, noise seed 1. Deterministic. A measurement tool (bench/).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "estimation/deck/deck_estimator.hpp"
#include "io/config.hpp"
#include "io/scenario_io.hpp"
#include "sim/world.hpp"

using namespace ffibvs;

int main(int argc, char** argv) {
  std::string config;
  std::vector<std::filesystem::path> overlays;
  std::uint64_t seed = 9000, noise_seed = 1;
  double sigma_m = 0.01;
  CLI::App app{"deck_filter_limit: the deck estimator's camera-only pad velocity with perfect inputs (see the file comment)"};
  app.add_option("--config", config, "scenario config (ours)")->required();
  app.add_option("--overlay", overlays, "config laid over --config (repeatable)");
  app.add_option("--seed", seed, "seed of the landing flown");
  app.add_option("--sigma-m", sigma_m, "camera fix noise per axis [m]")->check(CLI::Range(1e-6, 10.0));
  app.add_option("--noise-seed", noise_seed, "seed of the fixes' noise");
  CLI11_PARSE(app, argc, argv);
  try {
    const io::ScenarioConfig sc =
        io::read_scenario_config(io::Config::load(config, overlays));
    sim::WorldRecord rec;
    sim::run_world(sc.stack, sc.world, seed, &rec);
    estimation::DeckEstimator est(sc.stack.deck.estimator);
    std::mt19937_64 rng(noise_seed);
    std::normal_distribution<double> n01;
    double t_ibvs1 = std::numeric_limits<double>::infinity();
    for (const auto& tk : rec.ticks)
      if (tk.step.mission.state == mission::State::Ibvs1) {
        t_ibvs1 = tk.t_s;
        break;
      }
    double sv = 0.0, sr = 0.0;
    int n = 0;
    for (const auto& tk : rec.ticks) {
      est.add(estimation::DeckUavSample{tk.t_s, tk.uav.p_W_m, tk.uav.v_W_mps});
      if (tk.t_s < t_ibvs1) {
        estimation::DeckShipSample s;
        s.t_s = tk.t_s;
        s.p_W_m = tk.deck.p_W_pad_m;
        s.v_W_mps = tk.deck.v_W_pad_mps;
        est.add(s);
      }
      const Vec3 r = tk.deck.p_W_pad_m - tk.uav.p_W_m;
      if (-r.z() < 12.0) {
        estimation::DeckCameraFix f;
        f.t_s = tk.t_s;
        f.p_W_pad_from_uav_m = r + sigma_m * Vec3(n01(rng), n01(rng), n01(rng));
        f.var_W_m2 = Vec3::Constant(sigma_m * sigma_m);
        est.add(f);
      }
      const estimation::DeckEstimate e = est.step(tk.t_s);
      if (!tk.step.terminal_active || !e.valid) continue;
      sv += (e.v_pad_NE_mps - tk.deck.v_W_pad_mps.head<2>()).squaredNorm();
      sr += (e.pad_from_uav_NE_m - r.head<2>()).squaredNorm();
      ++n;
    }
    if (n == 0) {
      std::fprintf(stderr, "deck_filter_limit: seed %llu: no terminal-phase tick with a valid estimate\n",
                   static_cast<unsigned long long>(seed));
      return 1;
    }
    std::printf("%s seed %llu, camera fixes sigma %.4g m: terminal-phase ticks %d, pad velocity RMSE %.3f m/s, "
                "pad-from-UAV RMSE %.4f m\n",
                config.c_str(), static_cast<unsigned long long>(seed), sigma_m, n, std::sqrt(sv / n), std::sqrt(sr / n));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deck_filter_limit: %s\n", e.what());
    return 2;
  }
}
