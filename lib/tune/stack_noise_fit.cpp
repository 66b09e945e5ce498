#include "tune/stack_noise_fit.hpp"

#include <ceres/ceres.h>

#include <cmath>

#include "tune/tunable.hpp"

namespace ffibvs::tune {

namespace {

constexpr double kOffset = 10.0;  // u = 10 + ln(v / v_start): see estimator_fit.cpp
constexpr double kRelStep = 1e-3;  // ~1 % in ln v: replay is exact, but gating/timeouts are not smooth

void nis_residuals(const std::vector<replay::NisSample>& s, int window, std::vector<double>& out) {
  const int windows = static_cast<int>(s.size()) / window;
  for (int w = 0; w < windows; ++w) {
    double sum = 0.0;
    int dof = 0;
    for (int i = 0; i < window; ++i) {
      const replay::NisSample& n = s[static_cast<std::size_t>(w * window + i)];
      sum += n.nis;
      dof += n.dof;
    }
    out.push_back(dof > 0 ? (sum / dof - 1.0) * std::sqrt(0.5 * dof) : 0.0);
  }
}

struct Mapping {
  stack::StackParams base;
  std::vector<std::string> keys;
  std::vector<double> start;
  stack::StackParams apply(const double* u) const {
    stack::StackParams p = base;
    for (std::size_t i = 0; i < keys.size(); ++i) stack_value(p, keys[i]) = start[i] * std::exp(u[i] - kOffset);
    return p;
  }
};

struct DatasetFunctor {
  const replay::Dataset* d;
  const Mapping* map;
  const StackNoiseFitOptions* o;
  int n_residuals;
  bool operator()(double const* const* parameters, double* residuals) const {
    const std::vector<double> r = stack_noise_residuals(map->apply(parameters[0]), *d, *o);
    for (int i = 0; i < n_residuals; ++i) residuals[i] = i < static_cast<int>(r.size()) ? r[static_cast<std::size_t>(i)] : 0.0;
    return true;
  }
};

struct CostTrace : public ceres::IterationCallback {
  std::vector<double>* trace;
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    trace->push_back(s.cost);
    return ceres::SOLVER_CONTINUE;
  }
};

}  // namespace

void StackNoiseFitOptions::validate(std::string_view prefix) const {
  if (keys.empty()) throw InvalidParameter(check::join_key(prefix, "keys"), "[]", "at least one key");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string& k = keys[i];
    if (k.rfind("estimator.", 0) != 0 || k.find("timeout") != std::string::npos)
      throw InvalidParameter(std::string(prefix) + ".keys[" + std::to_string(i) + "]", "\"" + k + "\"",
                             "estimator.{gps,camera}.{q_psd,r_pos_m2,r_pseudo}, estimator.gps.r_vel_m2s2");
    tunable_key(k);
    for (std::size_t j = 0; j < i; ++j)
      if (keys[j] == k)
        throw InvalidParameter(std::string(prefix) + ".keys[" + std::to_string(i) + "]", "\"" + k + "\"", "each key once");
  }
  if (!(range > 1.0 && std::isfinite(range)))
    throw InvalidParameter(check::join_key(prefix, "range"), check::fmt(range), "(1, inf)");
  if (max_iterations < 1)
    throw InvalidParameter(check::join_key(prefix, "max_iterations"), std::to_string(max_iterations), "[1, inf)");
  if (nis_window < 5)
    throw InvalidParameter(check::join_key(prefix, "nis_window"), std::to_string(nis_window), "[5, inf)");
  if (threads < 1) throw InvalidParameter(check::join_key(prefix, "threads"), std::to_string(threads), "[1, 256]");
}

std::vector<double> stack_noise_residuals(const stack::StackParams& stack, const replay::Dataset& d,
                                          const StackNoiseFitOptions& o) {
  const replay::EstimatorReplay r = replay::run_estimator_only(stack, stack.estimator, d);
  std::vector<double> out;
  if (o.objective == StackNoiseObjective::FusedVelocityError) {
    for (const replay::EstimatorTick& t : r.ticks) {
      if (!t.has_truth) continue;
      const bool ok = t.est.valid;
      out.push_back(ok ? t.est.fused.v_NE_mps[0] - t.v_true_NE_mps[0] : 0.0);
      out.push_back(ok ? t.est.fused.v_NE_mps[1] - t.v_true_NE_mps[1] : 0.0);
    }
  } else {
    nis_residuals(r.gps_nis, o.nis_window, out);
    nis_residuals(r.camera_nis, o.nis_window, out);
  }
  return out;
}

StackNoiseFitResult fit_stack_noise(const stack::StackParams& base, const std::vector<replay::Dataset>& data,
                                    const StackNoiseFitOptions& o) {
  o.validate("tune.estimator_noise");
  if (data.empty()) throw InvalidParameter("tune.estimator_noise.data", "(none)", "at least one dataset");
  Mapping map{base, o.keys, {}};
  for (const std::string& k : o.keys) {
    const double v = stack_value(base, k);
    if (!(v > 0.0 && std::isfinite(v)))
      throw InvalidParameter(k, check::fmt(v), "(0, inf): a finite positive start for a log-space fit");
    map.start.push_back(v);
  }
  const int n = static_cast<int>(o.keys.size());
  std::vector<double> u(static_cast<std::size_t>(n), kOffset);
  std::vector<std::unique_ptr<DatasetFunctor>> functors;
  ceres::Problem problem;
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = kRelStep;
  for (const replay::Dataset& d : data) {
    auto f = std::make_unique<DatasetFunctor>();
    f->d = &d;
    f->map = &map;
    f->o = &o;
    // The residual count is fixed by the start (NIS windows can change with gating: padded/cut).
    f->n_residuals = static_cast<int>(stack_noise_residuals(base, d, o).size());
    if (f->n_residuals == 0) continue;
    auto* cost = new ceres::DynamicNumericDiffCostFunction<DatasetFunctor, ceres::CENTRAL>(
        f.get(), ceres::DO_NOT_TAKE_OWNERSHIP, nd);
    cost->AddParameterBlock(n);
    cost->SetNumResiduals(f->n_residuals);
    problem.AddResidualBlock(cost, nullptr, u.data());
    functors.push_back(std::move(f));
  }
  if (functors.empty())
    throw InvalidParameter("tune.estimator_noise.objective", "(no residuals)",
                           "datasets with truth (fused_velocity_error) or with updates (nis_consistency)");
  for (int i = 0; i < n; ++i) {
    problem.SetParameterLowerBound(u.data(), i, kOffset - std::log(o.range));
    problem.SetParameterUpperBound(u.data(), i, kOffset + std::log(o.range));
  }
  StackNoiseFitResult res;
  res.initial = base.estimator;
  res.initial_values = map.start;
  CostTrace cb;
  cb.trace = &res.trace;
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = o.threads;
  so.logging_type = ceres::SILENT;
  so.callbacks.push_back(&cb);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.initial_cost = summary.initial_cost;
  res.final_cost = summary.final_cost;
  res.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  res.usable = summary.IsSolutionUsable();
  res.brief_report = summary.BriefReport();
  res.full_report = summary.FullReport();
  const stack::StackParams fitted = map.apply(u.data());
  res.fitted = fitted.estimator;
  for (const std::string& k : o.keys) res.final_values.push_back(stack_value(fitted, k));
  return res;
}

}  // namespace ffibvs::tune
