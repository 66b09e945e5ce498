// Tests of lib/tune/closed_loop: residuals, losses, and the Ceres fit on a toy "closed loop"
// with a known optimum (the real simulator is substituted through ClosedLoopOptions::run).
#include "tune/closed_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <random>

namespace ffibvs::tune {
namespace {

constexpr double kTrueK = 0.02;      // [1/px]
constexpr double kTrueC0 = 40.0;     // [px]

// A smooth toy landing: the touchdown point moves with ln(k / k*) along x_D and with
// (c0 - c0*) along y_D, plus a per-seed offset of a few centimetres (the seed's "sea").
sim::WorldOutcome toy_run(const stack::StackParams& p, const sim::WorldParams&, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 0.03);
  sim::WorldOutcome o;
  o.seed = seed;
  o.touchdown = true;
  o.success = true;
  o.termination = sim::Termination::Touchdown;
  o.t_end_s = 100.0;
  o.td.touchdown_D_m = Vec2(0.5 * std::log(p.ibvs.k_per_px / kTrueK) + g(rng), (p.ibvs.c0_px - kTrueC0) / 100.0 + g(rng));
  o.td.error_m = o.td.touchdown_D_m.norm();
  return o;
}

ClosedLoopOptions toy_options() {
  ClosedLoopOptions o;
  o.params = {{"ibvs.k_per_px", 0.001, 0.1, true}, {"ibvs.c0_px", -100.0, 100.0, false}};
  o.train_runs = 6;
  o.max_iterations = 30;
  o.function_tolerance = 1e-10;
  o.relative_step_size = 0.05;
  o.run = toy_run;
  o.threads = 2;
  return o;
}

std::vector<Scenario> one_scenario() { return {Scenario{"toy", sim::WorldParams{}}}; }

stack::StackParams start() {
  stack::StackParams p;
  p.ibvs.k_per_px = 0.005;
  p.ibvs.c0_px = -50.0;
  return p;
}

TEST(RunResiduals, ScoresEachOutcomeKind) {
  OutcomeWeights w;
  sim::WorldOutcome o;
  o.touchdown = true;
  o.success = true;
  o.td.touchdown_D_m = Vec2(0.1, -0.2);
  o.t_end_s = 100.0;
  auto r = run_residuals(o, w);
  EXPECT_EQ(r[0], 0.1);
  EXPECT_EQ(r[1], -0.2);
  EXPECT_EQ(r[2], 0.0);
  EXPECT_EQ(r[3], 0.0);
  EXPECT_EQ(r[4], 0.0);
  o.success = false;
  o.risings = 1;
  o.resets = 1;
  o.t_end_s = w.time_ref_s + 50.0;
  r = run_residuals(o, w);
  EXPECT_EQ(r[2], w.fail_penalty_m);
  EXPECT_DOUBLE_EQ(r[3], 2.0 * w.abort_penalty_m);
  EXPECT_DOUBLE_EQ(r[4], 50.0 * w.time_weight_m_per_s);
  o.touchdown = false;  // timeout: no touchdown point
  r = run_residuals(o, w);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[1], 0.0);
}

TEST(BlockCost, MatchesHuberAndCauchyDefinitions) {
  EXPECT_DOUBLE_EQ(block_cost(0.04, LossKind::Huber, 0.3), 0.02);            // quadratic zone
  EXPECT_DOUBLE_EQ(block_cost(1.0, LossKind::Huber, 0.3), 0.5 * (0.6 - 0.09));  // linear zone
  EXPECT_DOUBLE_EQ(block_cost(1.0, LossKind::Cauchy, 0.5), 0.5 * 0.25 * std::log(5.0));
  EXPECT_DOUBLE_EQ(block_cost(2.0, LossKind::None, 0.5), 1.0);
}

TEST(TuneClosedLoop, FindsTheKnownOptimumAndLowersTheCost) {
  const ClosedLoopResult r = tune_closed_loop(start(), one_scenario(), toy_options());
  ASSERT_TRUE(r.usable) << r.full_report;
  EXPECT_LT(r.final_cost, 0.1 * r.initial_cost);
  // Noise of 3 cm per run and 6 runs: the least-squares optimum is within ~0.03/sqrt(6)/0.5
  // = 0.025 of ln k* and ~1.2 px of c0* (1 sigma); 3-4 sigma tolerances.
  EXPECT_NEAR(std::log(r.final_values[0] / kTrueK), 0.0, 0.1);
  EXPECT_NEAR(r.final_values[1], kTrueC0, 5.0);
  EXPECT_EQ(r.tuned.ibvs.k_per_px, r.final_values[0]);
  EXPECT_EQ(r.tuned.ibvs.c0_px, r.final_values[1]);
  ASSERT_GE(r.trace.size(), 2u);
  EXPECT_EQ(r.trace.front().iteration, 0);
  EXPECT_DOUBLE_EQ(r.trace.front().cost, r.initial_cost);
  EXPECT_GT(r.runs_simulated, 6);
}

TEST(TuneClosedLoop, StaysInsideItsBoundsWhenTheOptimumIsOutside) {
  // Every evaluation Ceres asks for (trust-region candidates and numeric-difference probes) is
  // recorded: the coordinate map must keep all of them inside the box.
  struct Seen {
    std::mutex m;
    double k_min = INFINITY, k_max = -INFINITY, c_min = INFINITY, c_max = -INFINITY;
    long n = 0;
  };
  auto seen = std::make_shared<Seen>();
  ClosedLoopOptions o = toy_options();
  o.params[0] = {"ibvs.k_per_px", 0.001, 0.01, true};  // k* = 0.02 is above the box
  o.params[1] = {"ibvs.c0_px", -100.0, 0.0, false};     // c0* = 40 is above the box
  o.run = [seen](const stack::StackParams& p, const sim::WorldParams& w, std::uint64_t seed) {
    {
      std::lock_guard<std::mutex> lock(seen->m);
      seen->k_min = std::min(seen->k_min, p.ibvs.k_per_px);
      seen->k_max = std::max(seen->k_max, p.ibvs.k_per_px);
      seen->c_min = std::min(seen->c_min, p.ibvs.c0_px);
      seen->c_max = std::max(seen->c_max, p.ibvs.c0_px);
      ++seen->n;
    }
    return toy_run(p, w, seed);
  };
  const ClosedLoopResult r = tune_closed_loop(start(), one_scenario(), o);
  ASSERT_TRUE(r.usable);
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_LE(r.final_values[0], 0.01);
  EXPECT_GT(r.final_values[0], 0.009);  // pushed against the upper bound (sigmoid saturating)
  EXPECT_LE(r.final_values[1], 0.0);
  EXPECT_GT(r.final_values[1], -10.0);
  for (const IterationRecord& it : r.trace) {
    EXPECT_LE(it.values[0], 0.01);
    EXPECT_GE(it.values[0], 0.001);
    EXPECT_LE(it.values[1], 0.0);
    EXPECT_GE(it.values[1], -100.0);
  }
  EXPECT_EQ(seen->n, r.runs_simulated);
  EXPECT_GE(seen->k_min, 0.001);
  EXPECT_LE(seen->k_max, 0.01);
  EXPECT_GE(seen->c_min, -100.0);
  EXPECT_LE(seen->c_max, 0.0);
}

TEST(TuneClosedLoop, ParameterTheCostIgnoresKeepsItsExactStartValue) {
  // The toy does not depend on lambda_3: its Jacobian column is zero, Ceres never moves it, and
  // the result must carry the base value bit for bit (no round-off of the coordinate map).
  ClosedLoopOptions o = toy_options();
  o.params.push_back({"ibvs.level3.lambda", 0.1, 3.0, true});
  o.params.push_back({"ibvs.level2.lambda", 0.1, 3.0, true});
  stack::StackParams p = start();
  p.levels[2].lambda = 0.7;
  p.levels[1].lambda = 0.1 + 2.9 / 3.0;  // not a round number
  const ClosedLoopResult r = tune_closed_loop(p, one_scenario(), o);
  ASSERT_TRUE(r.usable) << r.full_report;
  EXPECT_LT(r.final_cost, 0.1 * r.initial_cost);
  EXPECT_EQ(r.initial_values[2], 0.7);
  EXPECT_EQ(r.final_values[2], 0.7);
  EXPECT_EQ(r.tuned.levels[2].lambda, 0.7);
  EXPECT_EQ(r.final_values[3], p.levels[1].lambda);
  EXPECT_EQ(r.tuned.levels[1].lambda, p.levels[1].lambda);
  for (const IterationRecord& it : r.trace) EXPECT_EQ(it.values[2], 0.7);
}

TEST(TuneClosedLoop, RerunGivesTheSameResult) {
  // Same options: bit-identical. Another thread count: the runs are identical, only Ceres' sum
  // of the block costs may be taken in another order (last-bit differences).
  ClosedLoopOptions o = toy_options();
  o.max_iterations = 5;
  const ClosedLoopResult a = tune_closed_loop(start(), one_scenario(), o);
  const ClosedLoopResult b = tune_closed_loop(start(), one_scenario(), o);
  EXPECT_EQ(a.final_values, b.final_values);
  EXPECT_EQ(a.final_cost, b.final_cost);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) EXPECT_EQ(a.trace[i].cost, b.trace[i].cost);
  o.threads = 1;
  const ClosedLoopResult c = tune_closed_loop(start(), one_scenario(), o);
  ASSERT_EQ(a.final_values.size(), c.final_values.size());
  for (std::size_t i = 0; i < a.final_values.size(); ++i)
    EXPECT_NEAR(a.final_values[i], c.final_values[i], 1e-9 * std::abs(a.final_values[i]) + 1e-12);
  EXPECT_NEAR(a.final_cost, c.final_cost, 1e-12 * a.final_cost);
}

TEST(TuneClosedLoop, EvaluateScenariosScoresLikeTheFit) {
  ClosedLoopOptions o = toy_options();
  o.max_iterations = 0;  // cost at the start only
  const ClosedLoopResult r = tune_closed_loop(start(), one_scenario(), o);
  const ScenarioSetStats s = evaluate_scenarios(start(), one_scenario(), o.train_seed, o.train_runs, o, 1);
  EXPECT_NEAR(s.cost, r.initial_cost, 1e-9 * r.initial_cost);
  EXPECT_EQ(s.all.runs, 6);
  EXPECT_EQ(s.all.successes, 6);
}

// What a sharded held-out validation relies on: the runs [b, e) of every scenario are the runs
// b..e-1 of the whole set (seed + i), and score_scenarios of the concatenation is
// evaluate_scenarios bit for bit; scenario order matters (per_scenario), not how it was flown.
TEST(TuneClosedLoop, FlownRangesConcatenateToTheWholeSetAndScoreLikeIt) {
  const ClosedLoopOptions o = toy_options();
  std::vector<Scenario> two = one_scenario();
  two.push_back(Scenario{"toy2", sim::WorldParams{}});
  constexpr std::uint64_t kSeed = 500;
  const ScenarioSetStats whole = evaluate_scenarios(start(), two, kSeed, 7, o, 1);
  std::vector<std::vector<sim::WorldOutcome>> parts(2);
  for (const auto& [b, e] : {std::pair{0, 3}, std::pair{3, 4}, std::pair{4, 7}}) {
    const auto r = fly_scenarios(start(), two, kSeed, b, e, o, 1);
    ASSERT_EQ(r.size(), 2u);
    for (std::size_t s = 0; s < 2; ++s) {
      ASSERT_EQ(r[s].size(), static_cast<std::size_t>(e - b));
      EXPECT_EQ(r[s].front().seed, kSeed + static_cast<std::uint64_t>(b));
      parts[s].insert(parts[s].end(), r[s].begin(), r[s].end());
    }
  }
  const ScenarioSetStats merged = score_scenarios(parts, o);
  EXPECT_EQ(merged.cost, whole.cost);
  EXPECT_EQ(merged.all.touchdown_error_mean_m, whole.all.touchdown_error_mean_m);
  EXPECT_EQ(merged.all.touchdown_error_std_m, whole.all.touchdown_error_std_m);
  ASSERT_EQ(merged.per_scenario.size(), 2u);
  EXPECT_EQ(merged.per_scenario[1].touchdown_error_mean_m, whole.per_scenario[1].touchdown_error_mean_m);
  EXPECT_EQ(merged.outcomes.size(), 14u);
  EXPECT_EQ(merged.all.runs, 14);
  // Other weights, same outcomes: another cost (the merge must score with the tune config's).
  ClosedLoopOptions w = o;
  w.loss = LossKind::None;
  EXPECT_NE(score_scenarios(parts, w).cost, merged.cost);
}

TEST(ClosedLoopOptions, BadOptionsNameTheKey) {
  const auto key_of = [](const ClosedLoopOptions& o) {
    try {
      o.validate("tune.closed_loop");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("(none)");
  };
  ClosedLoopOptions o = toy_options();
  EXPECT_EQ(key_of(o), "(none)");
  o.params.push_back(o.params[0]);
  EXPECT_EQ(key_of(o), "tune.closed_loop.params[2].key");
  o = toy_options();
  o.params.clear();
  EXPECT_EQ(key_of(o), "tune.closed_loop.params");
  o = toy_options();
  o.loss_scale_m = 0.0;
  EXPECT_EQ(key_of(o), "tune.closed_loop.loss_scale_m");
  o = toy_options();
  o.train_runs = 0;
  EXPECT_EQ(key_of(o), "tune.closed_loop.train_runs");
  o = toy_options();
  o.relative_step_size = 0.5;
  EXPECT_EQ(key_of(o), "tune.closed_loop.relative_step_size");
  o = toy_options();
  o.weights.fail_penalty_m = -1.0;
  EXPECT_EQ(key_of(o), "tune.closed_loop.weights.fail_penalty_m");
  o = toy_options();
  o.params[1].lower = 200.0;
  EXPECT_EQ(key_of(o), "tune.closed_loop.params[1].upper");
}

}  // namespace
}  // namespace ffibvs::tune

// The real simulator on a small scenario set (paper_ss4's world, 3 seeds, k only, 2 Ceres
// iterations): Ceres accepts only cost-lowering steps, the values stay inside the bounds, and a
// rerun gives the same result bit for bit: common random numbers.
#include "io/config.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"

namespace ffibvs::tune {
namespace {

TEST(TuneClosedLoop, RealSimulatorSmallSetIsDeterministicAndBounded) {
  const io::Config c = io::Config::load(std::string(FFIBVS_SOURCE_DIR) + "/configs/paper_ss4.toml");
  const stack::StackParams base = io::read_stack_params(c);
  const std::vector<Scenario> sc = {Scenario{"paper_ss4", io::read_world_params(c)}};
  ClosedLoopOptions o;
  o.params = {{"ibvs.k_per_px", 0.002, 0.05, true}};
  o.train_runs = 3;
  o.max_iterations = 2;
  o.threads = 2;
  const ClosedLoopResult a = tune_closed_loop(base, sc, o);
  EXPECT_TRUE(a.usable) << a.full_report;
  EXPECT_LE(a.final_cost, a.initial_cost);
  EXPECT_GT(a.initial_cost, 0.0);
  for (const IterationRecord& it : a.trace) {
    EXPECT_GE(it.values[0], 0.002);
    EXPECT_LE(it.values[0], 0.05);
  }
  EXPECT_EQ(a.initial_values[0], 0.01);  // paper_ss4's k, inside the box
  const ClosedLoopResult b = tune_closed_loop(base, sc, o);
  EXPECT_EQ(a.final_values, b.final_values);
  EXPECT_EQ(a.final_cost, b.final_cost);
  EXPECT_EQ(a.runs_simulated, b.runs_simulated);
}

}  // namespace
}  // namespace ffibvs::tune
