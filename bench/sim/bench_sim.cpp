// Simulator speed (docs/simulator.md). Stack settings: configs/default.toml; world: WorldParams{}.
//   BM_OneLanding/<model>   one full landing (Rendezvous from the paper's start to touchdown);
//                           counter realtime_x = simulated seconds per wall second (one core).
//   BM_MonteCarlo1000       1000 landings (model A) on 2 threads, one iteration; wall time is
//                           the figure (target < 30 s), realtime_x the aggregate factor.
#include <benchmark/benchmark.h>

#include <chrono>

#include "io/config.hpp"
#include "io/params_io.hpp"
#include "sim/monte_carlo.hpp"

using namespace ffibvs;

namespace {

const stack::StackParams& stack_params() {
  static const stack::StackParams sp =
      io::read_stack_params(io::Config::load(FFIBVS_SOURCE_DIR "/configs/default.toml"));
  return sp;
}

void BM_OneLanding(benchmark::State& state) {
  sim::WorldParams wp;
  wp.ship_model = state.range(0) == 0 ? sim::ShipModel::TableA : sim::ShipModel::WavesB;
  std::uint64_t seed = 1;
  double sim_s = 0.0;
  long steps = 0, ticks = 0;
  for (auto _ : state) {
    const sim::WorldOutcome o = sim::run_world(stack_params(), wp, seed++);
    benchmark::DoNotOptimize(o.td.error_m);
    sim_s += o.t_end_s;
    steps += o.cvode_steps;
    ticks += o.ticks;
  }
  state.counters["realtime_x"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  state.counters["sim_s_per_run"] = sim_s / static_cast<double>(state.iterations());
  state.counters["cvode_steps_per_tick"] = static_cast<double>(steps) / static_cast<double>(ticks);
}
BENCHMARK(BM_OneLanding)->Arg(0)->Arg(1)->ArgName("modelB")->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_MonteCarlo1000(benchmark::State& state) {
  const sim::WorldParams wp;
  const auto now = [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  for (auto _ : state) {
    const sim::MonteCarloResult r = sim::run_monte_carlo(stack_params(), wp, 1000, 1, 2, {}, now);
    state.counters["wall_s"] = r.summary.wall_seconds;
    state.counters["realtime_x"] = r.summary.realtime_factor;
    state.counters["success_rate"] = r.summary.success_rate;
    state.counters["error_mean_m"] = r.summary.touchdown_error_mean_m;
  }
}
BENCHMARK(BM_MonteCarlo1000)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace
