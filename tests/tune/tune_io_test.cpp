// Tests of lib/tune/tune_io: the tuned-config writer (round trip through the readers `ffibvs
// sim` uses) and the tune-config reader's errors.
#include "tune/tune_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "formats/dataset_reader.hpp"
#include "io/dataset_from_world.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"

namespace ffibvs::tune {
namespace {

std::string slurp(const std::string& f) {
  std::ifstream s(f);
  std::ostringstream o;
  o << s.rdbuf();
  return o.str();
}

const std::string kBase = std::string(FFIBVS_SOURCE_DIR) + "/configs/paper_ss4.toml";

TEST(TunedConfigText, ReadsBackWithTheTunedValuesAndNothingElseChanged) {
  const std::string base = slurp(kBase);
  ASSERT_FALSE(base.empty());
  // Values that do not print exactly in few digits, a key present in the base, one absent from
  // it (ibvs.level3 has no max), and one in a table the base lacks entirely.
  const std::vector<std::pair<std::string, double>> v = {
      {"ibvs.k_per_px", 0.0123456789012345},
      {"ibvs.c0_px", -17.3333333333333},
      {"ibvs.level3.lambda", 1.0 / 3.0},
      {"estimator.gps.q_psd", 2.5e-7},
      {"mission.guidance.kp_vertical_per_s", 0.7071067811865476},
  };
  const std::string text = tuned_config_text(base, kBase, v, "tuned for a test\nsecond line");
  EXPECT_EQ(text.rfind("# tuned for a test\n# second line\n", 0), 0u);
  const io::Config c = io::Config::parse(text, "tuned.toml");
  const stack::StackParams p = io::read_stack_params(c);
  const sim::WorldParams w = io::read_world_params(c);
  c.touch("demo");
  c.touch("scenario");
  EXPECT_NO_THROW(c.reject_unknown());
  EXPECT_EQ(p.ibvs.k_per_px, v[0].second);  // bit-exact
  EXPECT_EQ(p.ibvs.c0_px, v[1].second);
  EXPECT_EQ(p.levels[2].lambda, v[2].second);
  EXPECT_EQ(p.estimator.gps.q_psd, v[3].second);
  EXPECT_EQ(p.mission.guidance.kp_vertical_per_s, v[4].second);

  // Everything else as in the base.
  const io::Config b = io::Config::parse(base, kBase);
  const stack::StackParams pb = io::read_stack_params(b);
  const sim::WorldParams wb = io::read_world_params(b);
  EXPECT_EQ(p.levels[0].lambda, pb.levels[0].lambda);
  EXPECT_EQ(p.levels[2].desired_altitude_m, pb.levels[2].desired_altitude_m);
  EXPECT_EQ(p.estimator.gps.r_pos_m2, pb.estimator.gps.r_pos_m2);
  EXPECT_EQ(p.estimator.camera.q_psd, pb.estimator.camera.q_psd);
  EXPECT_EQ(p.mission.landing_descent_rate_mps, pb.mission.landing_descent_rate_mps);
  EXPECT_EQ(p.camera.fx_px, pb.camera.fx_px);
  EXPECT_EQ(p.mount, pb.mount);
  EXPECT_EQ(w.p_S_pad_m, wb.p_S_pad_m);
  EXPECT_EQ(w.timeout_s, wb.timeout_s);
  EXPECT_EQ(w.ship_nav.gps.sigma_vel_mps, wb.ship_nav.gps.sigma_vel_mps);
  EXPECT_EQ(w.wind.gust_sigma_horizontal_mps, wb.wind.gust_sigma_horizontal_mps);
  EXPECT_EQ(w.camera.camera.latency_s, wb.camera.camera.latency_s);
}

TEST(TunedConfigText, RejectsAPathThroughAValue) {
  EXPECT_THROW(tuned_config_text("[ibvs]\nk_per_px = 0.01\n", "x.toml", {{"ibvs.k_per_px.x", 1.0}}, ""),
               io::ConfigError);
  EXPECT_THROW(tuned_config_text("[ibvs\n", "x.toml", {}, ""), io::ConfigError);
}

// The error message of reading `text` as a tune config ("" when it reads).
std::string error_of(const std::string& text) {
  try {
    read_tune_config(io::Config::parse(text, "t.toml"), ".");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const std::string kGood =
    "[tune]\nconfig = \"base.toml\"\nthreads = 2\n"
    "[tune.closed_loop]\ntrain_runs = 4\nheldout_runs = 10\n"
    "[[tune.closed_loop.params]]\nkey = \"ibvs.k_per_px\"\nlower = 0.001\nupper = 0.1\n";

TEST(ReadTuneConfig, ReadsAGoodFile) {
  EXPECT_EQ(error_of(kGood), "");
  const TuneConfig t = read_tune_config(io::Config::parse(kGood, "t.toml"), "/d");
  EXPECT_EQ(t.base_config, std::filesystem::path("/d/base.toml"));
  ASSERT_EQ(t.scenarios.size(), 1u);
  EXPECT_EQ(t.scenarios[0], t.base_config);
  ASSERT_EQ(t.cl.params.size(), 1u);
  EXPECT_TRUE(t.cl.params[0].log_space);  // default for a positive scale
  EXPECT_EQ(t.cl.train_runs, 4);
  EXPECT_EQ(t.cl.threads, 2);
  EXPECT_TRUE(t.closed_loop);
  EXPECT_FALSE(t.estimator_noise);
}

TEST(ReadTuneConfig, BadKeysAndValuesAreNamedWithLineAndRange) {
  // Unknown key, with file and line.
  EXPECT_NE(error_of(kGood + "[tune.estimator_noise]\nrecord_run = 3\n").find("t.toml:12: unknown key tune.estimator_noise.record_run"),
            std::string::npos);
  // Out-of-range bound: key, value, allowed range.
  std::string s = kGood;
  s.replace(s.find("lower = 0.001"), 13, "lower = -0.5");
  EXPECT_NE(error_of(s).find("t.toml:9: tune.closed_loop.params[0].lower = -0.5: allowed (0, inf)"), std::string::npos)
      << error_of(s);
  s = kGood;
  s.replace(s.find("ibvs.k_per_px"), 13, "ibvs.k_per_py");
  EXPECT_NE(error_of(s).find("tune.closed_loop.params[0].key = \"ibvs.k_per_py\": allowed one of"), std::string::npos);
  EXPECT_NE(error_of(kGood + "[tune.closed_loop.weights]\nfail_penalty_m = -1\n").find("tune.closed_loop.weights.fail_penalty_m = -1"),
            std::string::npos);
  EXPECT_NE(error_of("[tune]\nthreads = 1\n").find("tune.config"), std::string::npos);
  s = kGood;
  s.replace(s.find("threads = 2"), 11, "threads = 0");
  EXPECT_NE(error_of(s).find("tune.threads = 0: allowed [1, 256]"), std::string::npos);
  EXPECT_NE(error_of(kGood + "[tune.closed_loop.x]\n").find("unknown key tune.closed_loop.x"), std::string::npos);
  s = kGood;
  s.replace(s.find("threads = 2"), 11, "problems = [\"closed\"]");
  EXPECT_NE(error_of(s).find("tune.problems[0] = \"closed\": allowed one of estimator_noise, closed_loop"),
            std::string::npos);
  s = kGood;
  s.replace(s.find("upper = 0.1"), 11, "");
  EXPECT_NE(error_of(s).find("tune.closed_loop.params[0].upper = (missing)"), std::string::npos);
  EXPECT_NE(error_of(kGood + "[tune.closed_loop]\n").find("TOML syntax error"), std::string::npos);  // duplicate table
}

stack::Received<stack::ShipNavSample> ship_sample(double t_rx_s, double t_s, double p) {
  stack::Received<stack::ShipNavSample> r;
  r.t_rx_s = t_rx_s;
  r.m.t_s = t_s;
  r.m.p_W_m = Vec3(p, p + 1, p + 2);
  r.m.v_W_mps = Vec3(p + 3, p + 4, p + 5);
  return r;
}

TEST(GpsSeries, EverySampleAtItsReceptionTimeWithInterpolatedTruth) {
  io::Dataset d;
  for (int k = 0; k < 3; ++k) {  // truth linear in t: v = (5 + 10 t, 1 - 2 t)
    io::TruthRow r;
    r.t_s = 0.1 * k;
    r.v_W_pad_mps = Vec3(5.0 + 10.0 * r.t_s, 1.0 - 2.0 * r.t_s, 7.0);
    d.truth.push_back(r);
  }
  d.ship_nav = {ship_sample(0.05, 0.03, 1.0), ship_sample(0.1, 0.08, 2.0), ship_sample(0.1, 0.09, 3.0),
                ship_sample(0.25, 0.2, 4.0)};
  const NoiseSeries s = gps_series(d);
  EXPECT_EQ(s.source, NoiseSource::Gps);
  ASSERT_EQ(s.steps.size(), 4u);  // two samples received at one time: both kept, in order
  for (std::size_t i = 0; i < 4; ++i) {
    const double p = 1.0 + static_cast<double>(i);
    EXPECT_TRUE(s.steps[i].has_measurement);
    EXPECT_EQ(s.steps[i].t_s, d.ship_nav[i].t_rx_s);
    EXPECT_EQ(s.steps[i].t_meas_s, d.ship_nav[i].m.t_s);
    EXPECT_EQ(s.steps[i].p_NE_m, Vec2(p, p + 1));
    EXPECT_EQ(s.steps[i].v_NE_mps, Vec2(p + 3, p + 4));
  }
  ASSERT_TRUE(s.steps[0].has_truth);  // between rows: interpolated, exact for a linear truth
  EXPECT_NEAR(s.steps[0].v_true_NE_mps.x(), 5.5, 1e-12);
  EXPECT_NEAR(s.steps[0].v_true_NE_mps.y(), 0.9, 1e-12);
  ASSERT_TRUE(s.steps[1].has_truth);  // on a row: that row
  EXPECT_EQ(s.steps[1].v_true_NE_mps, d.truth[1].v_W_pad_mps.head<2>());
  EXPECT_EQ(s.steps[2].v_true_NE_mps, d.truth[1].v_W_pad_mps.head<2>());
  EXPECT_FALSE(s.steps[3].has_truth);  // after the last row

  d.truth.clear();  // a recorded log: measurements only
  for (const NoiseStep& st : gps_series(d).steps) EXPECT_FALSE(st.has_truth);
}

TEST(GpsSeries, ASimulatedRunGivesItsDeliveredSamplesAndTheTickTruth) {
  sim::WorldRecord rec;
  for (int k = 0; k < 3; ++k) {
    sim::TickRecord t;
    t.t_s = 0.1 * k;
    t.deck.v_W_pad_mps = Vec3(5.0 + k, 1.0, 0.0);
    rec.ticks.push_back(t);
  }
  sim::Delivered<stack::ShipNavSample> a, b;
  a.t_delivered_s = 0.1;
  a.t_rx_s = 0.1;
  a.m.t_s = 0.05;
  a.m.p_W_m = Vec3(1, 2, 3);
  b = a;
  b.m.t_s = 0.08;
  b.m.p_W_m = Vec3(7, 8, 9);
  rec.ship_nav = {a, b};
  const NoiseSeries s = gps_series(io::dataset_from_world(rec));
  ASSERT_EQ(s.steps.size(), 2u);
  EXPECT_EQ(s.steps[0].t_meas_s, 0.05);
  EXPECT_EQ(s.steps[1].t_meas_s, 0.08);
  EXPECT_EQ(s.steps[1].p_NE_m, Vec2(7, 8));
  ASSERT_TRUE(s.steps[1].has_truth);
  EXPECT_EQ(s.steps[1].v_true_NE_mps, Vec2(6.0, 1.0));  // the tick at t_rx
}

TEST(TraceCsv, ClosedLoopRowsAndCostRows) {
  IterationRecord r;
  r.iteration = 2;
  r.cost = 1.0 / 3.0;
  r.cost_change = -0.25;
  r.gradient_max_norm = 12.5;
  r.step_norm = 0.125;
  r.trust_region_radius = 4.0;
  r.step_is_successful = true;
  r.values = {0.0123456789012, -17.5};
  r.runs_simulated = 96;
  const std::vector<ParamSpec> params{{"ibvs.k_per_px", 0.001, 0.1, true}, {"ibvs.c0_px", -150.0, 300.0, false}};
  EXPECT_EQ(closed_loop_trace_csv({r}, params),
            "iteration,cost,cost_change,gradient_max_norm,step_norm,trust_region_radius,step_is_successful,"
            "runs_simulated,ibvs.k_per_px,ibvs.c0_px\n"
            "2,0.333333333,-0.25,12.5,0.125,4,1,96,0.0123456789,-17.5\n");
  EXPECT_EQ(cost_trace_csv({}), "iteration,cost\n");
  EXPECT_EQ(cost_trace_csv({2.5, 0.1, std::nan("")}), "iteration,cost\n0,2.5\n1,0.1\n2,null\n");
}

}  // namespace
}  // namespace ffibvs::tune
