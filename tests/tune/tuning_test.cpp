// Tests of lib/tune/tuning: a whole tuning as `ffibvs tune` runs it, without a process and with a
// toy closed loop (no simulator): the inputs and their errors, the outputs and how they agree.
#include "tune/tuning.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "io/params_io.hpp"

namespace ffibvs::tune {
namespace {

namespace fs = std::filesystem;

const std::string kBase = std::string(FFIBVS_SOURCE_DIR) + "/configs/paper_ss4.toml";

// A tune config in a fresh directory of the test's own.
fs::path write_tune_config(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / ("ffibvs_tuning_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "tune.toml") << "[tune]\nconfig = \"" << kBase << "\"\nthreads = 1\n" << body;
  return dir / "tune.toml";
}

const std::string kClosedLoop =
    "[tune.closed_loop]\ntrain_runs = 3\nheldout_seed = 1001\nheldout_runs = 2\nmax_iterations = 4\n"
    "[[tune.closed_loop.params]]\nkey = \"ibvs.k_per_px\"\nlower = 0.001\nupper = 0.1\n";

// A toy landing whose touchdown error grows with ln(k / 0.02) (closed_loop_test.cpp has the same
// kind), with a per-seed offset.
sim::WorldOutcome toy_run(const stack::StackParams& p, const sim::WorldParams&, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 0.02);
  sim::WorldOutcome o;
  o.seed = seed;
  o.touchdown = o.success = true;
  o.termination = sim::Termination::Touchdown;
  o.t_end_s = 100.0;
  o.td.touchdown_D_m = Vec2(0.5 * std::log(p.ibvs.k_per_px / 0.02) + g(rng), g(rng));
  o.td.error_m = o.td.touchdown_D_m.norm();
  return o;
}

TEST(LoadTuneSetup, ReadsTheBaseAndTheScenarios) {
  const TuneSetup s = load_tune_setup(write_tune_config("load", kClosedLoop));
  const stack::StackParams base = io::read_stack_params(io::Config::load(kBase));
  EXPECT_EQ(s.defaults.ibvs.k_per_px, base.ibvs.k_per_px);
  EXPECT_FALSE(s.base_text.empty());
  ASSERT_EQ(s.scenarios.size(), 1u);  // default: the base config's world
  EXPECT_EQ(s.scenarios[0].name, kBase);
  EXPECT_TRUE(s.datasets.empty());
  EXPECT_EQ(s.config.cl.train_runs, 3);
}

TEST(LoadTuneSetup, OverlappingSeedSetsAreNamedWithFileAndKey) {
  std::string body = kClosedLoop;
  body.replace(body.find("heldout_seed = 1001"), 19, "heldout_seed = 2");  // 2..3 within 1..3
  try {
    load_tune_setup(write_tune_config("overlap", body));
    FAIL() << "no error";
  } catch (const io::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("tune.toml:"), std::string::npos) << m;
    EXPECT_NE(m.find("tune.closed_loop.heldout_seed = 2: held-out seeds overlap the training seeds"), std::string::npos)
        << m;
  }
}

TEST(RunTuning, TheOutputsAgreeWithEachOtherAndTheTunedFileIsWrittenBeforeValidation) {
  TuneSetup s = load_tune_setup(write_tune_config("run", kClosedLoop));
  s.config.cl.run = toy_run;
  std::vector<std::string> log;
  int tuned_calls = 0;
  std::size_t tuned_at_line = 0;
  TuneOutputs partial;
  TuneHooks h;
  h.log = [&](const std::string& line) { log.push_back(line); };
  h.tuned = [&](const TuneOutputs& o) {
    ++tuned_calls;
    tuned_at_line = log.size();
    partial = o;
  };
  std::atomic<int> clock{0};
  h.now = [&] { return static_cast<double>(++clock); };
  const TuneOutputs out = run_tuning(s, "9.9.9", "tuned.toml", h);

  const nlohmann::json rep = nlohmann::json::parse(out.report_json);
  EXPECT_EQ(rep["tool_version"], "9.9.9");
  EXPECT_EQ(rep["base_config"], kBase);
  const auto& cl = rep["closed_loop"];
  ASSERT_EQ(cl["params"].size(), 1u);
  const double k_final = cl["params"][0]["final"].get<double>();
  EXPECT_EQ(cl["params"][0]["initial"].get<double>(), s.defaults.ibvs.k_per_px);
  EXPECT_LT(std::abs(std::log(k_final / 0.02)), std::abs(std::log(s.defaults.ibvs.k_per_px / 0.02)));  // toward the optimum

  // tuned.toml reads back the fitted value bit for bit; its header names it.
  const stack::StackParams back = io::read_stack_params(io::Config::parse(out.tuned_toml, "tuned.toml"));
  EXPECT_EQ(back.ibvs.k_per_px, k_final);
  EXPECT_NE(out.tuned_toml.find("# ffibvs tune 9.9.9: "), std::string::npos);

  // trace.csv: one row per iteration record, one column per parameter.
  std::istringstream tr(out.trace_csv);
  std::string header, line;
  std::getline(tr, header);
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "ibvs.k_per_px");
  int rows = 0;
  double last_k = 0;
  while (std::getline(tr, line)) {
    ++rows;
    last_k = std::stod(line.substr(line.rfind(',') + 1));
  }
  EXPECT_GE(rows, 2);
  EXPECT_NEAR(last_k, k_final, 1e-8 * k_final);

  // Statistics of the defaults and the tuned stack on the training and the held-out seeds.
  EXPECT_EQ(rep["train"]["tuned"]["runs"], 3);
  EXPECT_EQ(rep["train"]["tuned"]["seed_first"], 1);
  EXPECT_EQ(rep["heldout"]["defaults"]["runs"], 2);
  EXPECT_EQ(rep["heldout"]["tuned"]["seed_first"], 1001);
  EXPECT_EQ(rep["heldout"]["tuned"]["seed_last"], 1002);
  EXPECT_LE(rep["heldout"]["tuned"]["touchdown_error_mean_m"].get<double>(),
            rep["heldout"]["defaults"]["touchdown_error_mean_m"].get<double>());
  EXPECT_EQ(rep["wall_seconds"].get<double>(), static_cast<double>(clock.load()));  // the last reading

  // The tuned files came once, final, before the statistics were computed.
  EXPECT_EQ(tuned_calls, 1);
  EXPECT_EQ(partial.tuned_toml, out.tuned_toml);
  EXPECT_EQ(partial.trace_csv, out.trace_csv);
  ASSERT_LT(tuned_at_line, log.size());
  EXPECT_EQ(log[tuned_at_line].rfind("ffibvs tune: statistics", 0), 0u) << log[tuned_at_line];

  // Without hooks: the same outputs but the wall times (no clock).
  const TuneOutputs quiet = run_tuning(s, "9.9.9", "tuned.toml");
  EXPECT_EQ(quiet.tuned_toml, out.tuned_toml);
  EXPECT_EQ(quiet.trace_csv, out.trace_csv);
  EXPECT_EQ(nlohmann::json::parse(quiet.report_json)["wall_seconds"].get<double>(), 0.0);
}

TEST(RunTuning, LikelihoodOnADatasetWritesItsCostTrace) {
  TuneSetup s = load_tune_setup(write_tune_config(
      "likelihood", "problems = [\"estimator_noise\"]\n[tune.estimator_noise]\nobjective = \"likelihood\"\n"
                    "max_iterations = 5\n[tune.closed_loop]\nheldout_runs = 0\n"));
  // A dataset of GPS samples drawn from the filter's own model (estimator_fit.hpp).
  estimation::SourceParams truth = s.defaults.estimator.gps;
  truth.q_psd *= 4.0;
  const NoiseSeries drawn = synthesize_series(NoiseSource::Gps, truth, 0.2, 400, 11);
  io::Dataset d;
  for (const NoiseStep& st : drawn.steps) {
    stack::Received<stack::ShipNavSample> r;
    r.t_rx_s = st.t_s;
    r.m.t_s = st.t_meas_s;
    r.m.p_W_m << st.p_NE_m, 0.0;
    r.m.v_W_mps << st.v_NE_mps, 0.0;
    d.ship_nav.push_back(r);
  }
  s.datasets = {d};
  const TuneOutputs out = run_tuning(s, "v", "tuned.toml");
  const nlohmann::json rep = nlohmann::json::parse(out.report_json);
  const auto& en = rep["estimator_noise"];
  EXPECT_EQ(en["objective"], "likelihood");
  EXPECT_LE(en["final_cost"].get<double>(), en["initial_cost"].get<double>());
  EXPECT_EQ(out.trace_csv, cost_trace_csv(en["cost_trace"].get<std::vector<double>>()));
  ASSERT_EQ(en["params"].size(), 3u);
  EXPECT_EQ(en["params"][0]["key"], "estimator.gps.q_psd");
  const stack::StackParams back = io::read_stack_params(io::Config::parse(out.tuned_toml, "tuned.toml"));
  EXPECT_EQ(back.estimator.gps.q_psd, en["params"][0]["final"].get<double>());
  EXPECT_FALSE(rep.contains("closed_loop"));
  EXPECT_FALSE(rep.contains("heldout"));
}

}  // namespace
}  // namespace ffibvs::tune
