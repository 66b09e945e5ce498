#include "tune/tune_io.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <toml++/toml.h>

#include "formats/json_number.hpp"

namespace ffibvs::tune {

namespace {

std::uint64_t read_seed(const io::Config& c, std::string_view key, std::uint64_t fallback) {
  if (!c.has(key)) return fallback;
  const double v = c.number(key, 0.0);
  if (!(v >= 0.0 && v < 9.0e15 && v == std::floor(v)))
    c.fail(key, check::fmt(v) + ": allowed an integer in [0, 9e15)");
  return static_cast<std::uint64_t>(v);
}

int read_int(const io::Config& c, std::string_view key, int fallback, int lo, int hi) {
  const int v = c.integer(key, fallback);
  if (v < lo || v > hi) c.fail(key, std::to_string(v) + ": allowed [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::vector<std::string> read_strings(const io::Config& c, std::string_view key, std::vector<std::string> fallback) {
  const std::size_t n = c.array_size(key);
  if (!c.has(key)) return fallback;
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(c.string(std::string(key) + "[" + std::to_string(i) + "]", ""));
  return out;
}

// Log space by default for a known positive-scale key (an unknown key is reported by validate).
bool default_log_space(const std::string& key) {
  for (const TunableKey& k : tunable_keys())
    if (key == k.key) return k.positive_scale;
  return false;
}

}  // namespace

TuneConfig read_tune_config(const io::Config& c, const std::filesystem::path& dir) {
  TuneConfig t;
  if (!c.has("tune.config")) c.fail("tune.config", "(missing): the base config file to tune is required");
  t.base_config = dir / c.string("tune.config", "");
  t.threads = read_int(c, "tune.threads", t.threads, 1, 256);
  const std::vector<std::string> problems = read_strings(c, "tune.problems", {"closed_loop"});
  t.closed_loop = t.estimator_noise = false;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    if (problems[i] == "closed_loop") t.closed_loop = true;
    else if (problems[i] == "estimator_noise") t.estimator_noise = true;
    else c.fail("tune.problems[" + std::to_string(i) + "]",
                "\"" + problems[i] + "\": allowed one of estimator_noise, closed_loop");
  }
  if (!t.closed_loop && !t.estimator_noise) c.fail("tune.problems", "[]: allowed a non-empty list of estimator_noise, closed_loop");

  // [tune.estimator_noise]
  const std::string en = "tune.estimator_noise";
  enum class Obj { Fused, Nis, Likelihood };
  const Obj obj = c.choice(en + ".objective", Obj::Fused,
                           {{"fused_velocity_error", Obj::Fused}, {"nis_consistency", Obj::Nis},
                            {"likelihood", Obj::Likelihood}});
  t.noise_likelihood = obj == Obj::Likelihood;
  t.stack_noise.objective = obj == Obj::Nis ? StackNoiseObjective::NisConsistency : StackNoiseObjective::FusedVelocityError;
  t.stack_noise.keys = read_strings(c, en + ".keys", t.stack_noise.keys);
  t.noise.fit = read_strings(c, en + ".fit", t.noise.fit);
  t.noise.range = t.stack_noise.range = c.number(en + ".range", t.stack_noise.range);
  t.noise.max_iterations = t.stack_noise.max_iterations =
      read_int(c, en + ".max_iterations", t.stack_noise.max_iterations, 1, 100000);
  t.stack_noise.nis_window = read_int(c, en + ".nis_window", t.stack_noise.nis_window, 5, 1000000);
  t.stack_noise.threads = t.threads;
  for (const std::string& d : read_strings(c, en + ".datasets", {})) t.datasets.push_back(dir / d);
  t.noise_seed = read_seed(c, en + ".record_seed", t.noise_seed);
  t.noise_runs = read_int(c, en + ".record_runs", t.noise_runs, 1, 100000);
  if (t.estimator_noise) {
    if (t.noise_likelihood) c.validated([&] { t.noise.validate(en, NoiseSource::Gps); });
    else c.validated([&] { t.stack_noise.validate(en); });
  }

  // [tune.closed_loop]
  const std::string cl = "tune.closed_loop";
  for (const std::string& s : read_strings(c, cl + ".scenarios", {})) t.scenarios.push_back(dir / s);
  if (t.scenarios.empty()) t.scenarios.push_back(t.base_config);
  ClosedLoopOptions& o = t.cl;
  o.train_seed = read_seed(c, cl + ".train_seed", o.train_seed);
  o.train_runs = read_int(c, cl + ".train_runs", o.train_runs, 1, 100000);
  t.heldout_seed = read_seed(c, cl + ".heldout_seed", t.heldout_seed);
  t.heldout_runs = read_int(c, cl + ".heldout_runs", t.heldout_runs, 0, 1000000);
  o.max_iterations = read_int(c, cl + ".max_iterations", o.max_iterations, 0, 10000);
  o.relative_step_size = c.number(cl + ".relative_step_size", o.relative_step_size);
  o.function_tolerance = c.number(cl + ".function_tolerance", o.function_tolerance);
  o.initial_trust_region_radius = c.number(cl + ".initial_trust_region_radius", o.initial_trust_region_radius);
  o.loss = c.choice(cl + ".loss", o.loss,
                    {{"huber", LossKind::Huber}, {"cauchy", LossKind::Cauchy}, {"none", LossKind::None}});
  o.loss_scale_m = c.number(cl + ".loss_scale_m", o.loss_scale_m);
  o.weights.fail_penalty_m = c.number(cl + ".weights.fail_penalty_m", o.weights.fail_penalty_m);
  o.weights.abort_penalty_m = c.number(cl + ".weights.abort_penalty_m", o.weights.abort_penalty_m);
  o.weights.time_ref_s = c.number(cl + ".weights.time_ref_s", o.weights.time_ref_s);
  o.weights.time_weight_m_per_s = c.number(cl + ".weights.time_weight_m_per_s", o.weights.time_weight_m_per_s);
  const std::size_t np = c.array_size(cl + ".params");
  for (std::size_t i = 0; i < np; ++i) {
    const std::string pre = cl + ".params[" + std::to_string(i) + "]";
    ParamSpec p;
    p.key = c.string(pre + ".key", "");
    if (!c.has(pre + ".lower")) c.fail(pre + ".lower", "(missing): every parameter needs bounds");
    if (!c.has(pre + ".upper")) c.fail(pre + ".upper", "(missing): every parameter needs bounds");
    p.lower = c.number(pre + ".lower", 0.0);
    p.upper = c.number(pre + ".upper", 0.0);
    p.log_space = c.boolean(pre + ".log", default_log_space(p.key));
    o.params.push_back(p);
  }
  o.threads = t.threads;
  if (t.closed_loop) c.validated([&] { o.validate(cl); });
  c.reject_unknown();
  return t;
}

std::string tuned_config_text(std::string_view base_text, const std::string& source_name,
                              const std::vector<std::pair<std::string, double>>& values,
                              const std::string& header) {
  toml::table root;
  try {
    root = toml::parse(base_text, source_name);
  } catch (const toml::parse_error& e) {
    throw io::ConfigError(source_name + ":" + std::to_string(e.source().begin.line) +
                          ": TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& [key, value] : values) {
    toml::table* t = &root;
    std::size_t start = 0;
    for (;;) {
      const std::size_t dot = key.find('.', start);
      const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      if (dot == std::string::npos) {
        t->insert_or_assign(part, value);
        break;
      }
      auto [it, inserted] = t->insert(part, toml::table{});
      toml::table* next = it->second.as_table();
      if (!next) throw io::ConfigError(source_name + ": " + key + ": " + part + " is not a table");
      t = next;
      start = dot + 1;
    }
  }
  std::ostringstream out;
  std::istringstream h(header);
  for (std::string line; std::getline(h, line);) out << "# " << line << "\n";
  out << toml::toml_formatter(root) << "\n";
  return out.str();
}

NoiseSeries gps_series(const io::Dataset& d) {
  NoiseSeries s;
  s.source = NoiseSource::Gps;
  s.steps.reserve(d.ship_nav.size());
  std::size_t j = 0;  // truth rows j-1, j bracket the step time (rows and steps are in time order)
  for (const auto& r : d.ship_nav) {
    NoiseStep st;
    st.t_s = r.t_rx_s;
    st.has_measurement = true;
    st.t_meas_s = r.m.t_s;
    st.p_NE_m = r.m.p_W_m.head<2>();
    st.v_NE_mps = r.m.v_W_mps.head<2>();
    while (j < d.truth.size() && d.truth[j].t_s < st.t_s) ++j;
    if (j < d.truth.size() && d.truth[j].t_s == st.t_s) {
      st.has_truth = true;
      st.v_true_NE_mps = d.truth[j].v_W_pad_mps.head<2>();
    } else if (j > 0 && j < d.truth.size()) {
      const io::TruthRow &a = d.truth[j - 1], &b = d.truth[j];
      const double w = (st.t_s - a.t_s) / (b.t_s - a.t_s);
      st.has_truth = true;
      st.v_true_NE_mps = ((1.0 - w) * a.v_W_pad_mps + w * b.v_W_pad_mps).head<2>();
    }
    s.steps.push_back(st);
  }
  return s;
}

std::string closed_loop_trace_csv(const std::vector<IterationRecord>& trace, const std::vector<ParamSpec>& params) {
  std::string csv =
      "iteration,cost,cost_change,gradient_max_norm,step_norm,trust_region_radius,step_is_successful,runs_simulated";
  for (const auto& p : params) csv += "," + p.key;
  csv += "\n";
  char buf[256];
  for (const auto& r : trace) {
    std::snprintf(buf, sizeof buf, "%d,%.9g,%.9g,%.6g,%.6g,%.6g,%d,%ld", r.iteration, r.cost, r.cost_change,
                  r.gradient_max_norm, r.step_norm, r.trust_region_radius, r.step_is_successful ? 1 : 0,
                  r.runs_simulated);
    csv += buf;
    for (double v : r.values) {
      std::snprintf(buf, sizeof buf, ",%.9g", v);
      csv += buf;
    }
    csv += "\n";
  }
  return csv;
}

std::string cost_trace_csv(const std::vector<double>& costs) {
  std::string csv = "iteration,cost\n";
  for (std::size_t i = 0; i < costs.size(); ++i)
    csv += std::to_string(i) + "," + io::json_number(costs[i]).dump() + "\n";
  return csv;
}

}  // namespace ffibvs::tune
