#pragma once
/// \file closed_loop.hpp
/// Closed-loop tuning: fit landing-stack settings (sigmoid k, c0, lambdas, estimator noise, ...)
/// by minimising touchdown outcomes over a fixed scenario set (worlds x seeds) with Ceres.
///
/// Problem. One residual block per training run (scenario s, seed S + i: the same seeds at every
/// evaluation, common random numbers, so the objective is a deterministic function of the
/// parameters). Each block has kResidualsPerRun residuals (run_residuals) and a robust loss
/// (Huber or Cauchy) on their squared norm, so one wild run cannot dominate. Derivatives:
/// ceres::DynamicNumericDiffCostFunction, CENTRAL, with NumericDiffOptions::relative_step_size
/// raised to ClosedLoopOptions::relative_step_size (5-10 % of the bound box; tunable.hpp), since
/// the objective is piecewise constant at the 1e-6 scale. Bounds: a smooth bounded coordinate map
/// (sigmoid of an unbounded u, tunable.hpp), so Ceres runs unbounded Levenberg-Marquardt with its
/// usual trust-region shrinking and no projected line search.
/// Parallelism: Ceres evaluates residual blocks (= runs) on Solver::Options::num_threads threads.
///
/// Pure: no clock, no I/O; progress goes to a caller callback.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/monte_carlo.hpp"
#include "tune/tunable.hpp"

namespace ffibvs::tune {

/// Residuals of one run.
inline constexpr int kResidualsPerRun = 5;

/// How an outcome becomes residuals [m]. Residual vector of a run:
///   [x_D, y_D, fail, abort, time]
/// x_D, y_D: touchdown point in the deck plane (0 without a touchdown); fail: fail_penalty_m
/// when the run is not a success; abort: abort_penalty_m x (number of Rising entries + resets
/// to Rendezvous); time: time_weight_m_per_s x max(0, t_end - time_ref_s).
struct OutcomeWeights {
  double fail_penalty_m = 3.0;        ///< residual of an unsuccessful run [m] >= 0
  double abort_penalty_m = 0.3;       ///< per Rising entry or reset [m] >= 0
  double time_ref_s = 150.0;          ///< runs ending later are penalised [s] > 0
  double time_weight_m_per_s = 0.01;  ///< [m/s] >= 0
  /// Keys prefix + "." + field.
  void validate(std::string_view prefix) const;
};

/// Residuals of outcome o (see OutcomeWeights).
std::array<double, kResidualsPerRun> run_residuals(const sim::WorldOutcome& o, const OutcomeWeights& w);

/// Robust loss on a block's squared residual norm.
enum class LossKind { None, Huber, Cauchy };

/// One world the stack is flown in (a config's [world]).
struct Scenario {
  std::string name;      ///< for reports (the config file)
  sim::WorldParams world;
};

/// One closed-loop run: (stack, world, seed) -> outcome. Must be a pure function of its
/// arguments and thread-safe (runs are evaluated in parallel).
using RunFunction = std::function<sim::WorldOutcome(const stack::StackParams&, const sim::WorldParams&, std::uint64_t)>;

/// Everything the closed-loop fit needs besides the base stack and the scenarios.
struct ClosedLoopOptions {
  std::vector<ParamSpec> params;      ///< what is fitted (>= 1)
  OutcomeWeights weights{};
  LossKind loss = LossKind::Huber;
  double loss_scale_m = 0.3;          ///< Huber/Cauchy scale a [m] > 0 (rho(s) changes at s = a^2)
  std::uint64_t train_seed = 1;       ///< run i of every scenario uses seed train_seed + i
  int train_runs = 8;                 ///< runs per scenario >= 1
  int max_iterations = 10;            ///< Ceres iterations >= 0
  double relative_step_size = 0.05;   ///< NumericDiffOptions::relative_step_size (0, 0.3]
  double function_tolerance = 1e-3;   ///< Ceres relative cost-change stop > 0
  double initial_trust_region_radius = 1.0;  ///< Ceres LM initial radius > 0
  int threads = 1;                    ///< Ceres num_threads (runs in parallel) >= 1
  /// The run (empty: sim::run_world). Tests substitute a toy with a known optimum.
  RunFunction run;
  /// Keys prefix + "." + field (params: prefix + ".params[i]").
  void validate(std::string_view prefix) const;
};

/// One Ceres iteration (IterationCallback): cost = 0.5 sum_blocks rho(|r|^2).
struct IterationRecord {
  int iteration = 0;
  double cost = 0.0;
  double cost_change = 0.0;
  double gradient_max_norm = 0.0;
  double step_norm = 0.0;
  double trust_region_radius = 0.0;
  bool step_is_successful = false;
  std::vector<double> values;  ///< parameter values after the iteration
  long runs_simulated = 0;     ///< closed-loop runs so far (cache hits not counted)
};

/// Result of tune_closed_loop.
struct ClosedLoopResult {
  std::vector<double> initial_values, final_values;  ///< per ParamSpec [key units]
  double initial_cost = 0.0, final_cost = 0.0;       ///< Ceres cost (0.5 sum rho)
  int iterations = 0;                                ///< successful + unsuccessful steps
  bool usable = false;                               ///< Ceres' IsSolutionUsable()
  std::string termination;                           ///< Ceres termination message
  std::string brief_report, full_report;             ///< Ceres Summary reports
  std::vector<IterationRecord> trace;                ///< iteration 0 = the start
  long runs_simulated = 0;
  stack::StackParams tuned;                          ///< base with final_values
};

/// Called after every Ceres iteration (from the solver's thread).
using IterationProgress = std::function<void(const IterationRecord&)>;

/// Fits options.params of `base` on scenarios x training seeds (file comment). The start is
/// the base's values (moved Coordinates::kStartMargin inside the box if they are not); a
/// parameter Ceres does not move keeps its start value bit for bit. Throws InvalidParameter for bad
/// options (keys "tune.closed_loop.*").
ClosedLoopResult tune_closed_loop(const stack::StackParams& base, const std::vector<Scenario>& scenarios,
                                  const ClosedLoopOptions& options, const IterationProgress& progress = {});

/// The objective on a run set, for reports: cost 0.5 sum rho(|r|^2) with the options' loss and
/// weights, and the Monte-Carlo summary of each scenario.
struct ScenarioSetStats {
  double cost = 0.0;
  std::vector<sim::MonteCarloSummary> per_scenario;  ///< in scenario order
  sim::MonteCarloSummary all;                        ///< every run of every scenario
  std::vector<sim::WorldOutcome> outcomes;           ///< scenario-major order
};

/// Flies `stack` on every scenario with seeds seed .. seed + runs - 1 (run_monte_carlo on
/// `threads` threads; options.run, when set, sequentially) and scores the runs like the fit does:
/// score_scenarios(fly_scenarios(stack, scenarios, seed, 0, runs, ...), options).
ScenarioSetStats evaluate_scenarios(const stack::StackParams& stack, const std::vector<Scenario>& scenarios,
                                    std::uint64_t seed, int runs, const ClosedLoopOptions& options,
                                    int threads, const sim::MonteCarloProgress& progress = {});

/// The runs [begin, end) of every scenario (run i with seed seed + i), as evaluate_scenarios flies
/// them: result[s][i - begin] is run i of scenario s (sim::run_monte_carlo_range on `threads`
/// threads; options.run, when set, sequentially). A shard of a held-out validation flies its
/// range with this; the outcomes do not depend on the range or the thread count.
/// Requires 0 <= begin <= end.
std::vector<std::vector<sim::WorldOutcome>> fly_scenarios(const stack::StackParams& stack,
                                                          const std::vector<Scenario>& scenarios, std::uint64_t seed,
                                                          int begin, int end, const ClosedLoopOptions& options,
                                                          int threads, const sim::MonteCarloProgress& progress = {});

/// Scores the outcomes of every scenario (per_scenario[s] in run order) like the fit does: cost
/// 0.5 sum rho(|r|^2) with options.loss and options.weights, summed in scenario-major run order
/// (so the same outcomes give the same double however they were computed), the summary of each
/// scenario and of all runs (sim::summarize). Pure.
ScenarioSetStats score_scenarios(const std::vector<std::vector<sim::WorldOutcome>>& per_scenario,
                                 const ClosedLoopOptions& options);

/// 0.5 rho(s) of one block with squared norm s, as Ceres' HuberLoss/CauchyLoss compute it.
double block_cost(double squared_norm, LossKind loss, double scale_m);

}  // namespace ffibvs::tune
