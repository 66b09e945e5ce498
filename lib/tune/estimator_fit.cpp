#include "tune/estimator_fit.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <random>

#include "core/error.hpp"

namespace ffibvs::tune {

namespace {

constexpr int kOrder = 5;
using KF2 = estimation::DerivativeChainKF<kOrder, 2>;
constexpr int N = KF2::N;

template <class Filter, class Meas>
void run_filter(const NoiseSeries& s, const estimation::SourceParams& p, std::vector<double>& out) {
  Filter f(p, "estimator.source");
  for (const NoiseStep& st : s.steps) {
    if (st.has_measurement) {
      Meas m;
      m.t_s = st.t_meas_s;
      m.p_NE_m = st.p_NE_m;
      if constexpr (std::is_same_v<Meas, estimation::PositionVelocityMeasurement>) m.v_NE_mps = st.v_NE_mps;
      f.add(m);
    }
    f.step(st.t_s);
    if (!st.has_truth) continue;
    if (f.initialised()) {
      out.push_back(f.x(0)[1] - st.v_true_NE_mps[0]);
      out.push_back(f.x(1)[1] - st.v_true_NE_mps[1]);
    } else {
      out.push_back(0.0);
      out.push_back(0.0);
    }
  }
}

template <int M>
double nll_loop(const NoiseSeries& s, const estimation::SourceParams& p) {
  constexpr double kLog2Pi = 1.8378770664093453;
  KF2 kf;
  bool init = false;
  double t = 0.0, nll = 0.0;
  Eigen::Matrix<double, M, N> H = Eigen::Matrix<double, M, N>::Zero();
  for (int k = 0; k < M; ++k) H(k, k) = 1.0;
  Eigen::Matrix<double, M, M> R = Eigen::Matrix<double, M, M>::Zero();
  R(0, 0) = p.r_pos_m2;
  if constexpr (M > 1) R(1, 1) = p.r_vel_m2s2;
  Eigen::Matrix<double, 1, N> Hp = Eigen::Matrix<double, 1, N>::Zero();
  Hp(0, N - 1) = 1.0;
  const bool pseudo = std::isfinite(p.r_pseudo);
  for (const NoiseStep& st : s.steps) {
    if (!st.has_measurement) continue;
    Eigen::Matrix<double, M, 2> z;
    z.row(0) = st.p_NE_m.transpose();
    if constexpr (M > 1) z.row(1) = st.v_NE_mps.transpose();
    if (!init) {
      KF2::Mat P0 = KF2::Mat::Zero();
      P0(0, 0) = p.init_pos_var_m2;
      P0(1, 1) = p.init_vel_var;
      for (int k = 2; k < N; ++k) P0(k, k) = p.init_higher_var;
      KF2::State x0 = KF2::State::Zero();
      x0.template topRows<M>() = z;
      kf.reset(x0, P0);
      t = st.t_meas_s;
      init = true;
      continue;
    }
    const double dt = st.t_meas_s - t;
    if (!(dt > 0.0)) continue;  // out of order or repeated: the filter rejects it too
    kf.predict(dt, p.q_psd);
    t = st.t_meas_s;
    const Eigen::Matrix<double, M, M> S = H * kf.P() * H.transpose() + R;
    const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
    if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
    const Eigen::Matrix<double, M, 2> y = z - H * kf.x();
    const double logdet = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
    const double maha = (y.array() * llt.solve(y).array()).sum();  // both axes
    nll += 0.5 * (maha + 2.0 * logdet + 2.0 * M * kLog2Pi);
    kf.template update<M>(z, H, R);
    if (pseudo) kf.template update<1>(Eigen::Matrix<double, 1, 2>::Zero(), Hp,
                                      Eigen::Matrix<double, 1, 1>::Constant(p.r_pseudo));
  }
  return nll;
}

double& field(estimation::SourceParams& p, const std::string& name) {
  if (name == "q_psd") return p.q_psd;
  if (name == "r_pos_m2") return p.r_pos_m2;
  if (name == "r_vel_m2s2") return p.r_vel_m2s2;
  return p.r_pseudo;
}

// Log coordinates with an offset, u = 10 + ln(v / v_start): Ceres' relative step 1e-4 is then
// ~1e-3 in ln v (0.1 %), whatever the magnitude of v.
constexpr double kOffset = 10.0;
constexpr double kRelStep = 1e-4;

struct Mapping {
  estimation::SourceParams start;
  std::vector<std::string> names;
  estimation::SourceParams apply(const double* u) const {
    estimation::SourceParams p = start;
    for (std::size_t i = 0; i < names.size(); ++i) {
      double& v = field(p, names[i]);
      v = v * std::exp(u[i] - kOffset);
    }
    return p;
  }
};

struct VelocityFunctor {
  const std::vector<NoiseSeries>* data;
  const Mapping* map;
  bool operator()(double const* const* parameters, double* residuals) const {
    const estimation::SourceParams p = map->apply(parameters[0]);
    std::vector<double> r;
    for (const NoiseSeries& s : *data) {
      if (s.source == NoiseSource::Gps)
        run_filter<estimation::GpsFilter, estimation::PositionVelocityMeasurement>(s, p, r);
      else
        run_filter<estimation::CameraFilter, estimation::PositionMeasurement>(s, p, r);
    }
    for (std::size_t i = 0; i < r.size(); ++i) residuals[i] = r[i];
    return true;
  }
};

class NllFunction : public ceres::FirstOrderFunction {
 public:
  NllFunction(const std::vector<NoiseSeries>& d, const Mapping& m) : d_(d), m_(m) {}
  int NumParameters() const override { return static_cast<int>(m_.names.size()); }
  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    *cost = value(u);
    if (!std::isfinite(*cost)) return false;
    if (gradient) {
      std::vector<double> x(u, u + NumParameters());
      for (int i = 0; i < NumParameters(); ++i) {
        const double h = 1e-4;  // ln units; the NLL is smooth in log space
        x[i] = u[i] + h;
        const double fp = value(x.data());
        x[i] = u[i] - h;
        const double fm = value(x.data());
        x[i] = u[i];
        gradient[i] = (fp - fm) / (2.0 * h);
      }
    }
    return true;
  }
  double value(const double* u) const {
    const estimation::SourceParams p = m_.apply(u);
    double nll = 0.0;
    for (const NoiseSeries& s : d_) nll += negative_log_likelihood(s, p);
    return nll;
  }

 private:
  const std::vector<NoiseSeries>& d_;
  const Mapping& m_;
};

struct CostTrace : public ceres::IterationCallback {
  std::vector<double>* trace;
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    trace->push_back(s.cost);
    return ceres::SOLVER_CONTINUE;
  }
};

}  // namespace

std::vector<double> velocity_errors(const NoiseSeries& s, const estimation::SourceParams& p) {
  std::vector<double> r;
  if (s.source == NoiseSource::Gps)
    run_filter<estimation::GpsFilter, estimation::PositionVelocityMeasurement>(s, p, r);
  else
    run_filter<estimation::CameraFilter, estimation::PositionMeasurement>(s, p, r);
  return r;
}

double negative_log_likelihood(const NoiseSeries& s, const estimation::SourceParams& p) {
  p.validate("estimator.source");
  return s.source == NoiseSource::Gps ? nll_loop<2>(s, p) : nll_loop<1>(s, p);
}

NoiseSeries synthesize_series(NoiseSource source, const estimation::SourceParams& truth, double dt_s,
                              int steps, std::uint64_t seed, double v0_north_mps) {
  truth.validate("truth");
  check::positive("", "dt_s", dt_s);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  // Exact discretisation: w ~ N(0, Q(dt, q)), Q factored by its eigen-decomposition (it is
  // badly conditioned, ~dt^11 .. dt, for a Cholesky).
  const KF2::Mat Q = KF2::process_noise(dt_s, truth.q_psd);
  const Eigen::SelfAdjointEigenSolver<KF2::Mat> es(Q);
  const KF2::Mat Lq = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  const KF2::Mat F = KF2::transition(dt_s);
  KF2::State x = KF2::State::Zero();
  x(1, 0) = v0_north_mps;
  NoiseSeries s;
  s.source = source;
  s.steps.reserve(static_cast<std::size_t>(steps));
  const double sp = std::sqrt(truth.r_pos_m2), sv = std::sqrt(truth.r_vel_m2s2);
  for (int k = 0; k < steps; ++k) {
    if (k > 0) {
      KF2::State w;
      for (int a = 0; a < 2; ++a) {
        Eigen::Matrix<double, N, 1> e;
        for (int i = 0; i < N; ++i) e[i] = g(rng);
        w.col(a) = Lq * e;
      }
      x = (F * x + w).eval();
    }
    NoiseStep st;
    st.t_s = k * dt_s;
    st.has_measurement = true;
    st.t_meas_s = st.t_s;
    for (int a = 0; a < 2; ++a) {
      st.p_NE_m[a] = x(0, a) + sp * g(rng);
      st.v_NE_mps[a] = source == NoiseSource::Gps ? x(1, a) + sv * g(rng) : 0.0;
      st.v_true_NE_mps[a] = x(1, a);
    }
    st.has_truth = true;
    s.steps.push_back(st);
  }
  return s;
}

void NoiseFitOptions::validate(std::string_view prefix, NoiseSource source) const {
  if (fit.empty()) throw InvalidParameter(check::join_key(prefix, "fit"), "[]", "at least one field");
  for (std::size_t i = 0; i < fit.size(); ++i) {
    const std::string& f = fit[i];
    const bool ok = f == "q_psd" || f == "r_pos_m2" || f == "r_pseudo" ||
                    (f == "r_vel_m2s2" && source == NoiseSource::Gps);
    if (!ok)
      throw InvalidParameter(std::string(prefix) + ".fit[" + std::to_string(i) + "]", "\"" + f + "\"",
                             source == NoiseSource::Gps ? "q_psd, r_pos_m2, r_vel_m2s2, r_pseudo"
                                                        : "q_psd, r_pos_m2, r_pseudo (camera)");
    for (std::size_t j = 0; j < i; ++j)
      if (fit[j] == f)
        throw InvalidParameter(std::string(prefix) + ".fit[" + std::to_string(i) + "]", "\"" + f + "\"",
                               "each field once");
  }
  if (!(range > 1.0 && std::isfinite(range)))
    throw InvalidParameter(check::join_key(prefix, "range"), check::fmt(range), "(1, inf)");
  if (max_iterations < 1)
    throw InvalidParameter(check::join_key(prefix, "max_iterations"), std::to_string(max_iterations),
                           "[1, inf)");
}

NoiseFitResult fit_source_noise(const std::vector<NoiseSeries>& data, const estimation::SourceParams& initial,
                                const NoiseFitOptions& options) {
  if (data.empty())
    throw InvalidParameter("tune.estimator_noise.data", "(none)", "at least one series");
  const NoiseSource source = data.front().source;
  options.validate("tune.estimator_noise", source);
  initial.validate("tune.estimator_noise.initial");
  for (const std::string& f : options.fit) {
    const double v = field(const_cast<estimation::SourceParams&>(initial), f);
    if (!(v > 0.0 && std::isfinite(v)))
      throw InvalidParameter("estimator." + std::string(source == NoiseSource::Gps ? "gps." : "camera.") + f,
                             check::fmt(v), "(0, inf): a finite positive start for a log-space fit");
  }
  Mapping map{initial, options.fit};
  const int n = static_cast<int>(options.fit.size());
  std::vector<double> u(static_cast<std::size_t>(n), kOffset);
  NoiseFitResult res;
  res.initial = initial;
  CostTrace cb;
  cb.trace = &res.trace;
  if (options.objective == NoiseObjective::Likelihood) {
    ceres::GradientProblem problem(new NllFunction(data, map));
    ceres::GradientProblemSolver::Options so;
    so.line_search_direction_type = ceres::LBFGS;
    so.max_num_iterations = options.max_iterations;
    so.logging_type = ceres::SILENT;
    so.function_tolerance = 1e-10;
    so.callbacks.push_back(&cb);
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(so, problem, u.data(), &summary);
    res.initial_cost = summary.initial_cost;
    res.final_cost = summary.final_cost;
    res.iterations = static_cast<int>(summary.iterations.size()) - 1;
    res.usable = summary.IsSolutionUsable();
    res.brief_report = summary.BriefReport();
    res.full_report = summary.FullReport();
  } else {
    int residuals = 0;
    for (const NoiseSeries& s : data)
      for (const NoiseStep& st : s.steps) residuals += st.has_truth ? 2 : 0;
    if (residuals == 0)
      throw InvalidParameter("tune.estimator_noise.objective", "\"velocity_error\"",
                             "likelihood (the data carry no truth)");
    ceres::NumericDiffOptions nd;
    nd.relative_step_size = kRelStep;
    VelocityFunctor f{&data, &map};
    auto* cost = new ceres::DynamicNumericDiffCostFunction<VelocityFunctor, ceres::CENTRAL>(
        &f, ceres::DO_NOT_TAKE_OWNERSHIP, nd);
    cost->AddParameterBlock(n);
    cost->SetNumResiduals(residuals);
    ceres::Problem problem;
    problem.AddResidualBlock(cost, nullptr, u.data());
    for (int i = 0; i < n; ++i) {
      problem.SetParameterLowerBound(u.data(), i, kOffset - std::log(options.range));
      problem.SetParameterUpperBound(u.data(), i, kOffset + std::log(options.range));
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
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
  }
  res.fitted = map.apply(u.data());
  return res;
}

}  // namespace ffibvs::tune
