#include "tune/closed_loop.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>

#include "core/error.hpp"

namespace ffibvs::tune {

void OutcomeWeights::validate(std::string_view prefix) const {
  check::non_negative(prefix, "fail_penalty_m", fail_penalty_m);
  check::non_negative(prefix, "abort_penalty_m", abort_penalty_m);
  check::positive(prefix, "time_ref_s", time_ref_s);
  check::non_negative(prefix, "time_weight_m_per_s", time_weight_m_per_s);
}

void ClosedLoopOptions::validate(std::string_view prefix) const {
  if (params.empty())
    throw InvalidParameter(check::join_key(prefix, "params"), "(none)", "at least one parameter");
  for (std::size_t i = 0; i < params.size(); ++i) {
    params[i].validate(std::string(prefix) + ".params[" + std::to_string(i) + "]");
    for (std::size_t j = 0; j < i; ++j)
      if (params[j].key == params[i].key)
        throw InvalidParameter(std::string(prefix) + ".params[" + std::to_string(i) + "].key",
                               "\"" + params[i].key + "\"", "each key once");
  }
  weights.validate(check::join_key(prefix, "weights"));
  check::positive(prefix, "loss_scale_m", loss_scale_m);
  if (train_runs < 1)
    throw InvalidParameter(check::join_key(prefix, "train_runs"), std::to_string(train_runs), "[1, inf)");
  if (max_iterations < 0)
    throw InvalidParameter(check::join_key(prefix, "max_iterations"), std::to_string(max_iterations),
                           "[0, inf)");
  check::open(prefix, "relative_step_size", relative_step_size, 0.0, 0.3 + 1e-12);
  check::positive(prefix, "function_tolerance", function_tolerance);
  check::positive(prefix, "initial_trust_region_radius", initial_trust_region_radius);
  if (threads < 1)
    throw InvalidParameter(check::join_key(prefix, "threads"), std::to_string(threads), "[1, 256]");
}

std::array<double, kResidualsPerRun> run_residuals(const sim::WorldOutcome& o, const OutcomeWeights& w) {
  std::array<double, kResidualsPerRun> r{};
  if (o.touchdown) {
    r[0] = o.td.touchdown_D_m.x();
    r[1] = o.td.touchdown_D_m.y();
  }
  r[2] = o.success ? 0.0 : w.fail_penalty_m;
  r[3] = w.abort_penalty_m * static_cast<double>(o.risings + o.resets);
  r[4] = w.time_weight_m_per_s * std::max(0.0, o.t_end_s - w.time_ref_s);
  return r;
}

double block_cost(double s, LossKind loss, double a) {
  const double a2 = a * a;
  switch (loss) {
    case LossKind::None: return 0.5 * s;
    case LossKind::Huber: return 0.5 * (s <= a2 ? s : 2.0 * a * std::sqrt(s) - a2);
    case LossKind::Cauchy: return 0.5 * a2 * std::log1p(s / a2);
  }
  return 0.5 * s;
}

namespace {

ceres::LossFunction* make_loss(LossKind k, double a) {
  switch (k) {
    case LossKind::None: return nullptr;
    case LossKind::Huber: return new ceres::HuberLoss(a);
    case LossKind::Cauchy: return new ceres::CauchyLoss(a);
  }
  return nullptr;
}

// One run (scenario, seed) as a function of the Ceres coordinates. The last evaluated point is
// cached: Ceres evaluates the cost at a candidate and, if it is accepted, the Jacobian there,
// whose central difference starts from the same point. Ceres evaluates a block on one thread at
// a time; the lock only makes that explicit.
struct RunFunctor {
  const stack::StackParams* base;
  const sim::WorldParams* world;
  const Coordinates* coords;
  const OutcomeWeights* weights;
  const RunFunction* run;
  std::uint64_t seed;
  std::atomic<long>* runs;
  mutable std::mutex m;
  mutable std::vector<double> last_u;
  mutable std::array<double, kResidualsPerRun> last_r{};

  bool operator()(double const* const* parameters, double* residuals) const {
    const double* u = parameters[0];
    std::lock_guard<std::mutex> lock(m);
    if (!last_u.empty() && std::equal(last_u.begin(), last_u.end(), u)) {
      std::copy(last_r.begin(), last_r.end(), residuals);
      return true;
    }
    sim::WorldOutcome o;
    try {
      const stack::StackParams p = coords->apply(*base, u);
      o = *run ? (*run)(p, *world, seed) : sim::run_world(p, *world, seed);
    } catch (const InvalidParameter&) {
      throw;  // a bug in the bounds: do not hide it
    } catch (const std::exception&) {
      o = sim::WorldOutcome{};  // integration failure: scored as an unsuccessful run
      o.seed = seed;
    }
    runs->fetch_add(1);
    last_r = run_residuals(o, *weights);
    last_u.assign(u, u + coords->size());
    std::copy(last_r.begin(), last_r.end(), residuals);
    return true;
  }
};

class TraceCallback : public ceres::IterationCallback {
 public:
  TraceCallback(const Coordinates& c, const std::vector<double>& u, const std::atomic<long>& runs,
                std::vector<IterationRecord>& trace, const IterationProgress& progress)
      : c_(c), u_(u), runs_(runs), trace_(trace), progress_(progress) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    IterationRecord r;
    r.iteration = s.iteration;
    r.cost = s.cost;
    r.cost_change = s.cost_change;
    r.gradient_max_norm = s.gradient_max_norm;
    r.step_norm = s.step_norm;
    r.trust_region_radius = s.trust_region_radius;
    r.step_is_successful = s.step_is_successful;
    for (std::size_t i = 0; i < c_.size(); ++i) r.values.push_back(c_.to_value(i, u_[i]));
    r.runs_simulated = runs_.load();
    trace_.push_back(r);
    if (progress_) progress_(r);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const Coordinates& c_;
  const std::vector<double>& u_;
  const std::atomic<long>& runs_;
  std::vector<IterationRecord>& trace_;
  const IterationProgress& progress_;
};

}  // namespace

ClosedLoopResult tune_closed_loop(const stack::StackParams& base, const std::vector<Scenario>& scenarios,
                                  const ClosedLoopOptions& options, const IterationProgress& progress) {
  options.validate("tune.closed_loop");
  if (scenarios.empty())
    throw InvalidParameter("tune.closed_loop.scenarios", "(none)", "at least one scenario");
  base.validate("");
  std::vector<double> start;
  for (const ParamSpec& p : options.params) start.push_back(stack_value(base, p.key));
  const Coordinates coords(options.params, options.relative_step_size, start);
  const std::size_t n = coords.size();

  ClosedLoopResult res;
  // Every parameter starts at u = kStartU, where the map returns the start value exactly (the
  // base value, or the margin point when the base value lies outside the box).
  std::vector<double> u(n, Coordinates::kStartU);
  for (std::size_t i = 0; i < n; ++i) res.initial_values.push_back(coords.start_value(i));

  std::atomic<long> runs{0};
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = options.relative_step_size;
  ceres::Problem::Options po;
  ceres::Problem problem(po);
  std::vector<std::unique_ptr<RunFunctor>> functors;  // owned here (DO_NOT_TAKE_OWNERSHIP)
  for (const Scenario& sc : scenarios) {
    sc.world.validate("world");
    for (int i = 0; i < options.train_runs; ++i) {
      auto f = std::make_unique<RunFunctor>();
      f->base = &base;
      f->world = &sc.world;
      f->coords = &coords;
      f->weights = &options.weights;
      f->run = &options.run;
      f->seed = options.train_seed + static_cast<std::uint64_t>(i);
      f->runs = &runs;
      auto* cost = new ceres::DynamicNumericDiffCostFunction<RunFunctor, ceres::CENTRAL>(
          f.get(), ceres::DO_NOT_TAKE_OWNERSHIP, nd);
      cost->AddParameterBlock(static_cast<int>(n));
      cost->SetNumResiduals(kResidualsPerRun);
      problem.AddResidualBlock(cost, make_loss(options.loss, options.loss_scale_m), u.data());
      functors.push_back(std::move(f));
    }
  }
  // No Ceres bounds: the coordinate map keeps every u inside the value bounds (tunable.hpp), so
  // Ceres runs plain Levenberg-Marquardt, which answers a cost-raising step by shrinking its
  // trust region, not by the projected line search it runs when bounds are set.

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = 1e-10;
  so.parameter_tolerance = 1e-4;
  so.initial_trust_region_radius = options.initial_trust_region_radius;
  so.num_threads = options.threads;
  so.update_state_every_iteration = true;  // the callback reads u
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  TraceCallback cb(coords, u, runs, res.trace, progress);
  so.callbacks.push_back(&cb);

  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  res.initial_cost = summary.initial_cost;
  res.final_cost = summary.final_cost;
  res.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  res.usable = summary.IsSolutionUsable();
  res.termination = summary.message;
  res.brief_report = summary.BriefReport();
  res.full_report = summary.FullReport();
  res.runs_simulated = runs.load();
  for (std::size_t i = 0; i < n; ++i) res.final_values.push_back(coords.to_value(i, u[i]));
  res.tuned = coords.apply(base, u.data());
  return res;
}

ScenarioSetStats evaluate_scenarios(const stack::StackParams& stack, const std::vector<Scenario>& scenarios,
                                    std::uint64_t seed, int runs, const ClosedLoopOptions& options,
                                    int threads, const sim::MonteCarloProgress& progress) {
  return score_scenarios(fly_scenarios(stack, scenarios, seed, 0, runs, options, threads, progress), options);
}

std::vector<std::vector<sim::WorldOutcome>> fly_scenarios(const stack::StackParams& stack,
                                                          const std::vector<Scenario>& scenarios, std::uint64_t seed,
                                                          int begin, int end, const ClosedLoopOptions& options,
                                                          int threads, const sim::MonteCarloProgress& progress) {
  std::vector<std::vector<sim::WorldOutcome>> out;
  for (const Scenario& sc : scenarios) {
    std::vector<sim::WorldOutcome> outs;
    if (options.run) {
      for (int i = begin; i < end; ++i) outs.push_back(options.run(stack, sc.world, seed + static_cast<std::uint64_t>(i)));
    } else {
      outs = sim::run_monte_carlo_range(stack, sc.world, begin, end, seed, threads, progress).outcomes;
    }
    out.push_back(std::move(outs));
  }
  return out;
}

ScenarioSetStats score_scenarios(const std::vector<std::vector<sim::WorldOutcome>>& per_scenario,
                                 const ClosedLoopOptions& options) {
  ScenarioSetStats st;
  for (const std::vector<sim::WorldOutcome>& outs : per_scenario) {
    st.per_scenario.push_back(sim::summarize(outs));
    for (const sim::WorldOutcome& o : outs) {
      const auto r = run_residuals(o, options.weights);
      double s = 0.0;
      for (double x : r) s += x * x;
      st.cost += block_cost(s, options.loss, options.loss_scale_m);
      st.outcomes.push_back(o);
    }
  }
  st.all = sim::summarize(st.outcomes);
  return st;
}

}  // namespace ffibvs::tune
