// Tests of lib/tune/stack_noise_fit: the estimator-noise fit through replay of simulated runs.
#include "tune/stack_noise_fit.hpp"

#include <gtest/gtest.h>

#include "io/config.hpp"
#include "formats/dataset_reader.hpp"
#include "io/dataset_from_world.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"

namespace ffibvs::tune {
namespace {

struct SimData {
  stack::StackParams stack;
  std::vector<replay::Dataset> data;
};

SimData sim_data(int runs) {
  const io::Config c = io::Config::load(std::string(FFIBVS_SOURCE_DIR) + "/configs/paper_ss4.toml");
  SimData s{io::read_stack_params(c), {}};
  const sim::WorldParams w = io::read_world_params(c);
  for (int i = 0; i < runs; ++i) {
    sim::WorldRecord rec;
    const sim::WorldOutcome o = sim::run_world(s.stack, w, 500 + static_cast<std::uint64_t>(i), &rec);
    s.data.push_back(io::dataset_from_world(rec, &o));
  }
  return s;
}

// Starting with a GPS q 100x too small (the fused velocity then lags the ship's surge/sway),
// the fit on the fused velocity error must lower that error and raise q.
TEST(FitStackNoise, FusedVelocityErrorLowersTheError) {
  SimData s = sim_data(2);
  s.stack.estimator.gps.q_psd = 0.01;
  s.stack.estimator.camera.q_psd = 0.01;
  StackNoiseFitOptions o;
  o.keys = {"estimator.gps.q_psd", "estimator.camera.q_psd"};
  o.max_iterations = 6;
  o.threads = 2;
  const StackNoiseFitResult r = fit_stack_noise(s.stack, s.data, o);
  ASSERT_TRUE(r.usable) << r.full_report;
  EXPECT_LT(r.final_cost, 0.9 * r.initial_cost) << r.brief_report;
  EXPECT_GT(r.fitted.gps.q_psd, 0.01);
  EXPECT_EQ(r.initial_values[0], 0.01);
  EXPECT_EQ(r.final_values[0], r.fitted.gps.q_psd);
  EXPECT_LE(r.fitted.gps.q_psd, 0.01 * o.range * (1 + 1e-9));
  // Residuals are what the fit minimises: 0.5 |r|^2 at the start is the initial cost.
  double c0 = 0.0;
  for (const auto& d : s.data)
    for (double e : stack_noise_residuals(s.stack, d, o)) c0 += 0.5 * e * e;
  EXPECT_NEAR(c0, r.initial_cost, 1e-9 * c0);
}

TEST(FitStackNoise, NisResidualsAreStandardisedWindowMeans) {
  SimData s = sim_data(1);
  StackNoiseFitOptions o;
  o.objective = StackNoiseObjective::NisConsistency;
  o.nis_window = 20;
  const std::vector<double> r = stack_noise_residuals(s.stack, s.data[0], o);
  const replay::EstimatorReplay er = replay::run_estimator_only(s.stack, s.stack.estimator, s.data[0]);
  ASSERT_EQ(r.size(), er.gps_nis.size() / 20 + er.camera_nis.size() / 20);
  ASSERT_GE(er.gps_nis.size(), 20u);
  double sum = 0.0;
  int dof = 0;
  for (int i = 0; i < 20; ++i) {
    sum += er.gps_nis[static_cast<std::size_t>(i)].nis;
    dof += er.gps_nis[static_cast<std::size_t>(i)].dof;
  }
  EXPECT_NEAR(r[0], (sum / dof - 1.0) * std::sqrt(0.5 * dof), 1e-12);
}

TEST(StackNoiseFitOptions, BadOptionsNameTheKey) {
  const auto key_of = [](const StackNoiseFitOptions& o) {
    try {
      o.validate("tune.estimator_noise");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string("(none)");
  };
  StackNoiseFitOptions o;
  EXPECT_EQ(key_of(o), "(none)");
  o.keys = {"ibvs.k_per_px"};
  EXPECT_EQ(key_of(o), "tune.estimator_noise.keys[0]");
  o.keys = {"estimator.gps.q_psd", "estimator.gps.q_psd"};
  EXPECT_EQ(key_of(o), "tune.estimator_noise.keys[1]");
  o = StackNoiseFitOptions{};
  o.nis_window = 2;
  EXPECT_EQ(key_of(o), "tune.estimator_noise.nis_window");
  o = StackNoiseFitOptions{};
  o.range = 0.5;
  EXPECT_EQ(key_of(o), "tune.estimator_noise.range");
}

}  // namespace
}  // namespace ffibvs::tune
