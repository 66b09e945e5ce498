// ffibvs demo: the README's main job. Runs kinematic closed-loop landings of the full landing
// stack (estimator + FF-IBVS + state machine) on the Table-1 ship and prints the outcome.

#include <chrono>
#include <cmath>
#include <cstdio>

#include "formats/output_dir.hpp"
#include "io/scenario_io.hpp"
#include "io/trace_io.hpp"
#include "verbs/verb.hpp"

namespace ffibvs::tools {

Verb demo_verb() {
  return {"demo", [](CLI::App& app) -> std::function<int()> {
            auto* cmd = app.add_subcommand(
                "demo", "Kinematic closed-loop landings of the full landing stack on the paper's "
                        "Table-1 ship: prints each run's state timeline and touchdown error");
            struct Opts {
              std::string config = "configs/default.toml";
              int runs = -1;
              std::uint64_t seed = 0;
              bool verbose = false, force = false;
              std::string trace;
            };
            auto o = std::make_shared<Opts>();
            cmd->add_option("--config,-c", o->config, "TOML config file")->capture_default_str();
            cmd->add_option("--runs,-n", o->runs, "number of landings (default: [demo] runs)")
                ->check(CLI::Range(1, 100000));
            auto* seed_opt = add_seed_option(cmd, "--seed,-s", o->seed,
                                             "seed of run 1; run i uses seed+i-1 (default: [demo] seed)");
            cmd->add_flag("--verbose,-v", o->verbose, "print every state transition");
            cmd->add_option("--trace", o->trace,
                            "write the control ticks of the first run to this CSV (docs/log-format.md)");
            cmd->add_flag("--force", o->force, "replace an existing --trace file");
            return [o, seed_opt] {
              const io::ScenarioConfig cfg = io::read_scenario_config(io::Config::load(o->config));
              const stack::StackParams& sp = cfg.stack;
              sim::KinematicScenario sc = cfg.kinematic;
              const int runs = o->runs > 0 ? o->runs : cfg.demo.runs;
              const std::uint64_t seed0 = seed_opt->count() > 0 ? o->seed : static_cast<std::uint64_t>(cfg.demo.seed);
              check_seed_range(seed0, runs);
              std::vector<std::filesystem::path> outs;
              if (!o->trace.empty()) outs.emplace_back(o->trace);
              const io::OutputFiles files = io::OutputFiles::open(outs, {"--trace"}, o->force);  // before any run

              std::printf("ffibvs demo: %d kinematic landings, seeds %llu..%llu, config %s\n", runs,
                          static_cast<unsigned long long>(seed0),
                          static_cast<unsigned long long>(seed0 + static_cast<std::uint64_t>(runs) - 1), o->config.c_str());
              std::printf("%6s %7s %9s %10s %10s  %s\n", "seed", "landed", "t_td [s]", "error [m]",
                          "vz_rel", "states");
              const auto t0 = std::chrono::steady_clock::now();
              int landed = 0, in_landing = 0;
              double sum = 0, sum2 = 0, worst = 0, sim_s = 0;
              for (int i = 0; i < runs; ++i) {
                sc.seed = seed0 + static_cast<std::uint64_t>(i);
                std::vector<sim::KinematicSample> trace;
                const bool tracing = i == 0 && !o->trace.empty();
                const sim::LandingResult r = sim::run_kinematic_landing(sp, sc, tracing ? &trace : nullptr);
                if (tracing) files.write(o->trace, io::kinematic_trace_csv(trace));
                std::string states;
                for (const auto& tr : r.transitions) {
                  if (!states.empty()) states += " > ";
                  states += mission::to_string(tr.state);
                }
                std::printf("%6llu %7s %9.2f %10.3f %10.2f  %s\n",
                            static_cast<unsigned long long>(r.seed), r.landed ? "yes" : "NO",
                            r.t_touchdown_s, r.touchdown_error_m, r.vz_rel_mps,
                            o->verbose ? "" : states.c_str());
                if (o->verbose)
                  for (const auto& tr : r.transitions)
                    std::printf("         %8.2f s  %-10s (%s)\n", tr.t_s, mission::to_string(tr.state),
                                mission::to_string(tr.reason));
                sim_s += r.landed ? r.t_touchdown_s : sc.timeout_s;
                in_landing += r.landed && r.in_landing_state;
                if (r.landed) {
                  ++landed;
                  sum += r.touchdown_error_m;
                  sum2 += r.touchdown_error_m * r.touchdown_error_m;
                  worst = std::max(worst, r.touchdown_error_m);
                }
              }
              const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              const double mean = landed ? sum / landed : NAN;
              const double sd = landed > 1 ? std::sqrt(std::max(0.0, (sum2 - landed * mean * mean) / (landed - 1))) : 0.0;
              std::printf("\ntouched down %d/%d (%d of them in the Landing state, the others when the "
                          "heaving deck met the UAV earlier)\ntouchdown error mean %.3f m, std %.3f m, "
                          "max %.3f m (paper, Gazebo, 10 runs: 0.52 / 0.15 / 0.77 m)\n",
                          landed, runs, in_landing, mean, sd, worst);
              std::printf("simulated %.0f s in %.2f s wall (%.0fx realtime)\n", sim_s, wall, sim_s / wall);
              return landed == runs ? kExitOk : kExitFailure;
            };
          }};
}

}  // namespace ffibvs::tools
