// Simulator speed (docs/simulator.md §5). Stack and world: configs/paper_ss4.toml (model A) and
// configs/ss4_waves.toml (model B).
//   BM_OneLanding/<model>   one full landing (Rendezvous from the paper's start to touchdown);
//                           counter realtime_x = simulated seconds per CPU second (one core).
//   BM_OneLandingOurs       the same with ours' stack (configs/ours_ss4.toml).
//   BM_OneLandingSundialsVectorOps  model A with SUNDIALS' own (unoptimised) vector kernels:
//                           the baseline of ffibvs' kernels (sim/internal/serial_vector_ops.hpp).
//   BM_ShipMotion/<model>   the ship alone over 600 s at 10 Hz: model B (CVODE) against model A.
//   BM_MonteCarlo1000/threads:<k>  1000 landings (paper_ss4) on k threads (2, then 1 as the
//                           baseline), one iteration; wall time is the figure (target < 30 s on
//                           2), realtime_x the aggregate factor.
#include <benchmark/benchmark.h>

#include <chrono>

#include "io/config.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "sim/monte_carlo.hpp"
#include "sim/ship_dynamics.hpp"
#include "sim/ship_motion.hpp"

using namespace ffibvs;

namespace {

struct Setup {
  stack::StackParams stack;
  sim::WorldParams world;
};

Setup load(const char* file) {
  const io::Config c = io::Config::load(std::string(FFIBVS_SOURCE_DIR "/configs/") + file);
  return {io::read_stack_params(c), io::read_world_params(c)};
}

const Setup& paper() {
  static const Setup s = load("paper_ss4.toml");
  return s;
}
const Setup& waves() {
  static const Setup s = load("ss4_waves.toml");
  return s;
}

void one_landing(benchmark::State& state, const stack::StackParams& stack, const sim::WorldParams& world) {
  std::uint64_t seed = 1;
  double sim_s = 0.0;
  long steps = 0, ticks = 0;
  for (auto _ : state) {
    const sim::WorldOutcome o = sim::run_world(stack, world, seed++);
    benchmark::DoNotOptimize(o.td.error_m);
    sim_s += o.t_end_s;
    steps += o.cvode_steps;
    ticks += o.ticks;
  }
  state.counters["realtime_x"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  state.counters["sim_s_per_run"] = sim_s / static_cast<double>(state.iterations());
  state.counters["cvode_steps_per_tick"] = static_cast<double>(steps) / static_cast<double>(ticks);
}
void BM_OneLanding(benchmark::State& state) {
  const Setup& s = state.range(0) == 0 ? paper() : waves();
  one_landing(state, s.stack, s.world);
}
BENCHMARK(BM_OneLanding)->Arg(0)->Arg(1)->ArgName("modelB")->Unit(benchmark::kMillisecond)->MinTime(3.0);

// Ours (configs/ours_ss4.toml: the paper's world, the deck estimator and the terminal phase) beside
// BM_OneLanding/modelB:0, the paper's stack on the same world and seeds (issue "Land every time":
// >= 5000x real time per core).
const Setup& ours() {
  static const Setup s = load("ours_ss4.toml");
  return s;
}
void BM_OneLandingOurs(benchmark::State& state) { one_landing(state, ours().stack, ours().world); }
BENCHMARK(BM_OneLandingOurs)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// Baseline of BM_OneLanding/modelB:0: the same landings with SUNDIALS' own serial vector kernels
// (CvodeOptions::fast_vector_ops = false; Debian builds them without optimisation).
void BM_OneLandingSundialsVectorOps(benchmark::State& state) {
  sim::WorldParams world = paper().world;
  world.cvode.fast_vector_ops = false;
  one_landing(state, paper().stack, world);
}
BENCHMARK(BM_OneLandingSundialsVectorOps)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The ship alone: model B (irregular sea, heave/roll/pitch integrated by CVODE) sampled at 10 Hz
// over 600 s, against model A (Table 1, closed form) at the same samples. Counter realtime_x =
// simulated seconds per CPU second.
void BM_ShipMotion(benchmark::State& state) {
  const bool model_b = state.range(0) == 1;
  constexpr double kDuration_s = 600.0, kDt_s = 0.1;
  double sim_s = 0.0, sink = 0.0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    if (model_b) {
      sim::WaveMotionParams b = waves().world.ship_b;
      b.waves.seed = seed++;
      sim::WaveShipMotion m(b);
      for (int k = 1; k <= static_cast<int>(kDuration_s / kDt_s); ++k) sink += m.state(k * kDt_s).p_W_m.z();
    } else {
      sim::TableMotionParams a = paper().world.ship_a;
      a.randomize_phases(seed++);
      const sim::TableShipMotion m(a);
      for (int k = 1; k <= static_cast<int>(kDuration_s / kDt_s); ++k) sink += m.state(k * kDt_s).p_W_m.z();
    }
    sim_s += kDuration_s;
  }
  benchmark::DoNotOptimize(sink);
  state.counters["realtime_x"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ShipMotion)->Arg(0)->Arg(1)->ArgName("modelB")->Unit(benchmark::kMillisecond);

void BM_MonteCarlo1000(benchmark::State& state) {
  const auto now = [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  for (auto _ : state) {
    const int threads = static_cast<int>(state.range(0));
    const sim::MonteCarloResult r = sim::run_monte_carlo(paper().stack, paper().world, 1000, 1, threads, {}, now);
    state.counters["wall_s"] = r.summary.wall_seconds;
    state.counters["realtime_x"] = r.summary.realtime_factor;
    state.counters["success_rate"] = r.summary.success_rate;
    state.counters["error_mean_m"] = r.summary.touchdown_error_mean_m;
  }
}
BENCHMARK(BM_MonteCarlo1000)->Arg(2)->Arg(1)->ArgName("threads")->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace
