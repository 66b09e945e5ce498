// The world simulator (lib/sim/world.hpp, monte_carlo.hpp):
//  - touchdown is a CVODE root: within 1 ms of a bisection on the closed form (trimmed constant
//    descent onto a heaving, rolling, pitching deck); crossings outside the deck area are not
//    touchdowns (the UAV goes on into the sea);
//  - a closed-loop landing on a calm sea succeeds in the Landing state;
//  - determinism (same seed, same records; thread count does not change the Monte Carlo);
//  - latency delays delivery to the first tick >= t + L; dropouts produce no sample; link loss;
//  - fault windows triggered by a state entry, camera loss, NaN samples (never a NaN command);
//  - sources draw from independent streams; the step loop allocates nothing;
//  - root gating changes nothing (bit for bit);
//  - model B: the world's ship is the closed-form response of a linear vessel (tight and default
//    tolerances), and the closed loop runs;
//  - validate() keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>

#include "core/error.hpp"
#include "sim/monte_carlo.hpp"
#include "sim/world.hpp"

namespace {
std::atomic<long> g_news{0};
}

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace ffibvs;
using namespace ffibvs::sim;

namespace {

WorldParams calm_world() {
  WorldParams w;
  for (auto& d : w.ship_a.dof)
    for (auto& s : d) s.amplitude = 0.0;
  return w;
}

void no_gusts(WorldParams& w) {
  w.wind.gust_sigma_horizontal_mps = 0.0;
  w.wind.gust_sigma_vertical_mps = 0.0;
}

/// A ship that only heaves, rolls and pitches (one sinusoid each), at rest, pad at the motion
/// centre; the UAV starts 3 m above the pad trimmed for a 0.5 m/s descent.
WorldParams descent_world() {
  WorldParams w;
  for (auto& d : w.ship_a.dof)
    for (auto& s : d) s.amplitude = 0.0;
  w.ship_a.speed_mps = 0.0;
  w.ship_a.dof[kHeave][0] = Sinusoid{0.8, 5.0, 0.0};
  w.ship_a.dof[kRoll][0] = Sinusoid{deg2rad(8.0), 6.0, 0.0};
  w.ship_a.dof[kPitch][0] = Sinusoid{deg2rad(3.0), 4.0, 0.0};
  w.p_S_pad_m = Vec3(-5.0, 1.0, -2.0);
  w.p_start_from_pad_W_m = Vec3(0.3, -0.2, -3.0);
  w.v_start_W_mps = Vec3(0.0, 0.0, 0.5);
  no_gusts(w);
  return w;
}

/// Lowest leg height above the deck plane along its normal, from the closed forms.
double min_leg_height(const TableShipMotion& ship, const Vec3& p_S_pad, const Vec3& p0, const Vec3& v,
                      const QuadrotorParams& uav, double t) {
  const DeckState d = deck_from_ship(ship.state(t), p_S_pad);
  const Vec3 p = p0 + v * t;  // level, heading 0: legs are offsets in W
  double h = 1e300;
  for (const Vec3& l : uav.legs_B_m) h = std::min(h, -d.R_W_D.col(2).dot(p + l - d.p_W_pad_m));
  return h;
}

/// The stack as configs/default.toml sets it (the library's own level defaults are tighter:
/// with them IBVS levels rarely complete at sea state 4).
stack::StackParams stack_params() {
  stack::StackParams p;
  p.ibvs.k_per_px = 0.01;
  p.levels[0].desired_altitude_m = 7.0;
  p.mission.completion_threshold_px[0] = 30.0;
  p.levels[1].desired_altitude_m = 4.0;
  p.mission.completion_threshold_px[1] = 25.0;
  p.levels[2].desired_altitude_m = 1.5;
  p.mission.completion_threshold_px[2] = 30.0;
  p.p_B_cam_m = Vec3(0.0, 0.0, 0.1);
  p.estimator.gps.q_psd = 1.0;
  p.estimator.gps.r_pos_m2 = 25.0;
  p.estimator.gps.r_vel_m2s2 = 0.0025;
  p.estimator.camera.q_psd = 1.0;
  p.estimator.camera.r_pos_m2 = 0.04;
  return p;
}

/// Equal, or both NaN.
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

}  // namespace

TEST(WorldPlant, TouchdownRootMatchesBisectionOnTheClosedForm) {
  for (std::uint64_t seed : {1ull, 2ull, 3ull}) {
    const WorldParams w = descent_world();
    WorldPlant plant(w, seed);
    const Vec3 p0 = plant.uav().p_W_m;
    const PlantEvent ev = plant.advance_to(30.0);
    ASSERT_EQ(ev, PlantEvent::Touchdown) << "seed " << seed;
    const TouchdownInfo& td = plant.touchdown();

    // Reference: first zero of the lowest leg height, scanned at 1 ms, then bisected.
    const TableShipMotion ship(plant.ship_a_params());
    const auto h = [&](double t) { return min_leg_height(ship, w.p_S_pad_m, p0, w.v_start_W_mps, w.uav, t); };
    double lo = 0.0, hi = 0.0;
    ASSERT_GT(h(0.0), 0.0);
    for (double t = 1e-3; t < 30.0; t += 1e-3)
      if (h(t) <= 0.0) {
        lo = t - 1e-3;
        hi = t;
        break;
      }
    ASSERT_GT(hi, 0.0);
    for (int i = 0; i < 60; ++i) ((h(0.5 * (lo + hi)) > 0.0) ? lo : hi) = 0.5 * (lo + hi);
    EXPECT_NEAR(td.t_s, 0.5 * (lo + hi), 1e-3) << "seed " << seed;
    EXPECT_NEAR(plant.t_s(), td.t_s, 0.0);
    // The UAV went straight down: touchdown point = start offset seen in the deck plane.
    const DeckState d = deck_from_ship(ship.state(td.t_s), w.p_S_pad_m);
    const Vec3 r_D = d.R_W_D.transpose() * (p0 + w.v_start_W_mps * td.t_s - d.p_W_pad_m);
    EXPECT_NEAR(td.touchdown_D_m.x(), r_D.x(), 1e-6);
    EXPECT_NEAR(td.touchdown_D_m.y(), r_D.y(), 1e-6);
    EXPECT_NEAR(td.error_m, r_D.head<2>().norm(), 1e-6);
    EXPECT_NEAR(td.vz_rel_mps, 0.5 - d.v_W_pad_mps.z() -
                                   (d.R_W_D * body_rates_from_euler_rates(ship.state(td.t_s).attitude_rad,
                                                                          ship.state(td.t_s).euler_rates_radps))
                                       .cross(d.R_W_D * Vec3(r_D.x(), r_D.y(), 0.0)).z(),
                1e-6);
    EXPECT_NEAR(plant.leg_height_m(static_cast<std::size_t>(td.leg)), 0.0, 1e-6);
  }
}

TEST(WorldPlant, CrossingTheDeckPlaneOutsideTheDeckIsNotATouchdown) {
  WorldParams w = descent_world();
  w.p_start_from_pad_W_m = Vec3(0.0, 8.0, -3.0);  // 8 m to starboard: beyond the 5 m half width
  WorldPlant plant(w, 4);
  const PlantEvent ev = plant.advance_to(60.0);
  EXPECT_EQ(ev, PlantEvent::Sea);
  EXPECT_NEAR(plant.uav().p_W_m.z(), plant.sea_z_W_m(), 1e-6);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_LT(plant.leg_height_m(i), 0.0);  // it did cross
}

TEST(WorldPlant, InputIsHeldAndTrimmedStartIsSteady) {
  WorldParams w = calm_world();
  no_gusts(w);
  w.v_start_W_mps = Vec3(5.14, 0.0, 0.0);
  WorldPlant plant(w, 1);
  const Vec3 p0 = plant.uav().p_W_m;
  EXPECT_EQ(plant.advance_to(10.0), PlantEvent::None);
  EXPECT_NEAR((plant.uav().p_W_m - p0 - Vec3(51.4, 0, 0)).norm(), 0.0, 1e-6);
  QuadrotorInput u = plant.input();
  u.command_W = Vec4(5.14, 0.0, -1.0, 0.0);  // climb at 1 m/s
  plant.set_input(u);
  EXPECT_EQ(plant.advance_to(20.0), PlantEvent::None);
  EXPECT_NEAR(plant.uav().v_W_mps.z(), -1.0, 1e-3);
}

TEST(World, CalmSeaClosedLoopLandingSucceedsInTheLandingState) {
  const WorldParams w = calm_world();
  WorldRecord rec;
  const WorldOutcome o = run_world(stack_params(), w, 7, &rec);
  ASSERT_EQ(o.termination, Termination::Touchdown) << "ended " << to_string(o.termination) << " at " << o.t_end_s;
  EXPECT_TRUE(o.in_landing_state);
  EXPECT_LT(o.td.error_m, 0.3);
  EXPECT_TRUE(o.success);
  EXPECT_GT(o.td.vz_rel_mps, 0.0);
  EXPECT_LT(o.td.vz_rel_mps, 1.0);
  // The whole procedure was flown.
  bool seen[7] = {};
  for (const auto& tr : rec.transitions) seen[static_cast<int>(tr.state)] = true;
  for (auto s : {mission::State::Rendezvous, mission::State::Ibvs1, mission::State::Ibvs2,
                 mission::State::Ibvs3, mission::State::Landing})
    EXPECT_TRUE(seen[static_cast<int>(s)]) << mission::to_string(s);
  EXPECT_EQ(rec.ticks.size(), static_cast<std::size_t>(o.ticks));
  EXPECT_GT(o.t_landing_state_s, 0.0);
}

TEST(World, SameSeedGivesIdenticalRecordsAndAnotherSeedDoesNot) {
  const WorldParams w;  // sea state 4, stern pad, gusts, all sensor errors
  WorldParams shorter = w;
  shorter.timeout_s = 40.0;
  WorldRecord a, b, c;
  const WorldOutcome oa = run_world(stack_params(), shorter, 11, &a);
  const WorldOutcome ob = run_world(stack_params(), shorter, 11, &b);
  run_world(stack_params(), shorter, 12, &c);
  ASSERT_EQ(a.ticks.size(), b.ticks.size());
  for (std::size_t k = 0; k < a.ticks.size(); ++k) {
    ASSERT_EQ(a.ticks[k].uav.p_W_m, b.ticks[k].uav.p_W_m) << k;
    ASSERT_EQ(a.ticks[k].step.command_W, b.ticks[k].step.command_W) << k;
    ASSERT_EQ(a.ticks[k].deck.p_W_pad_m, b.ticks[k].deck.p_W_pad_m) << k;
  }
  ASSERT_EQ(a.camera.size(), b.camera.size());
  for (std::size_t k = 0; k < a.camera.size(); ++k) {
    ASSERT_EQ(a.camera[k].m.count, b.camera[k].m.count);
    for (int i = 0; i < a.camera[k].m.count; ++i)
      ASSERT_EQ(a.camera[k].m.detections[static_cast<std::size_t>(i)].corners_px[0],
                b.camera[k].m.detections[static_cast<std::size_t>(i)].corners_px[0]);
  }
  ASSERT_EQ(a.ship_nav.size(), b.ship_nav.size());
  for (std::size_t k = 0; k < a.ship_nav.size(); ++k) ASSERT_EQ(a.ship_nav[k].m.p_W_m, b.ship_nav[k].m.p_W_m);
  EXPECT_EQ(oa.t_end_s, ob.t_end_s);
  EXPECT_EQ(oa.cvode_steps, ob.cvode_steps);
  // Another seed: other phases, other noise.
  EXPECT_NE(a.ticks[50].deck.p_W_pad_m, c.ticks[50].deck.p_W_pad_m);
  EXPECT_NE(a.uav_nav[5].m.p_W_m, c.uav_nav[5].m.p_W_m);
}

// Runs seeds 1..n under x and under y, expects the same landings bit for bit (outcome, CVODE steps,
// touchdown, every 97th tick's UAV and pad positions) and returns the number of touchdowns.
namespace {
int expect_identical_landings(const WorldParams& x, const WorldParams& y, std::uint64_t n) {
  int touchdowns = 0;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    WorldRecord ra, rb;
    const WorldOutcome a = run_world(stack_params(), x, seed, &ra);
    const WorldOutcome b = run_world(stack_params(), y, seed, &rb);
    EXPECT_EQ(a.termination, b.termination) << seed;
    EXPECT_EQ(a.t_end_s, b.t_end_s) << seed;
    EXPECT_EQ(a.cvode_steps, b.cvode_steps) << seed;
    EXPECT_EQ(a.td.t_s, b.td.t_s) << seed;
    EXPECT_EQ(a.td.p_D_m, b.td.p_D_m) << seed;
    EXPECT_EQ(a.td.vz_rel_mps, b.td.vz_rel_mps) << seed;
    EXPECT_EQ(ra.ticks.size(), rb.ticks.size()) << seed;
    for (std::size_t k = 0; k < std::min(ra.ticks.size(), rb.ticks.size()); k += 97) {
      EXPECT_EQ(ra.ticks[k].uav.p_W_m, rb.ticks[k].uav.p_W_m) << seed << " tick " << k;
      EXPECT_EQ(ra.ticks[k].deck.p_W_pad_m, rb.ticks[k].deck.p_W_pad_m) << seed << " tick " << k;
    }
    touchdowns += a.termination == Termination::Touchdown;
  }
  return touchdowns;
}
}  // namespace

// Root gating (WorldParams::root_gating) only skips evaluating root functions that a bound
// proves positive: CVODE's steps do not depend on g, so the runs are identical bit for bit, for
// model A and model B, over whole landings (touchdowns included).
TEST(World, RootGatingChangesNothing) {
  for (const ShipModel model : {ShipModel::TableA, ShipModel::WavesB}) {
    WorldParams on;
    on.ship_model = model;
    WorldParams off = on;
    off.root_gating = false;
    EXPECT_GE(expect_identical_landings(on, off, 4), 3);  // the comparison covered real contacts
  }
}

// ffibvs' serial vector kernels (CvodeOptions::fast_vector_ops) do SUNDIALS' arithmetic: whole
// landings, models A and B, are identical bit for bit with SUNDIALS' own kernels.
TEST(World, FastVectorOpsChangeNothing) {
  for (const ShipModel model : {ShipModel::TableA, ShipModel::WavesB}) {
    WorldParams fast;
    fast.ship_model = model;
    WorldParams stock = fast;
    stock.cvode.fast_vector_ops = false;
    EXPECT_GE(expect_identical_landings(fast, stock, 3), 2);
  }
}

TEST(MonteCarlo, ThreadCountDoesNotChangeTheResults) {
  WorldParams w;
  w.timeout_s = 120.0;
  const MonteCarloResult one = run_monte_carlo(stack_params(), w, 6, 100, 1);
  int calls = 0, last = 0;
  const MonteCarloResult three = run_monte_carlo(stack_params(), w, 6, 100, 3, [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 6);
    EXPECT_GT(done, last);
    last = done;
  });
  EXPECT_EQ(calls, 6);
  ASSERT_EQ(one.outcomes.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(one.outcomes[i].seed, 100 + i);
    EXPECT_EQ(one.outcomes[i].termination, three.outcomes[i].termination);
    EXPECT_EQ(one.outcomes[i].t_end_s, three.outcomes[i].t_end_s);
    EXPECT_TRUE(same(one.outcomes[i].td.error_m, three.outcomes[i].td.error_m));
  }
  const MonteCarloSummary &s1 = one.summary, &s3 = three.summary;
  EXPECT_EQ(s1.runs, 6);
  EXPECT_EQ(s1.successes, s3.successes);
  EXPECT_EQ(s1.touchdowns, s3.touchdowns);
  EXPECT_TRUE(same(s1.touchdown_error_mean_m, s3.touchdown_error_mean_m));
  EXPECT_TRUE(same(s1.touchdown_error_std_m, s3.touchdown_error_std_m));
  EXPECT_TRUE(same(s1.touchdown_error_max_m, s3.touchdown_error_max_m));
  EXPECT_TRUE(same(s1.sim_seconds, s3.sim_seconds));
  EXPECT_EQ(s1.wall_seconds, 0.0);  // no clock given
  // The summary is the statistics of the outcomes.
  double sum = 0;
  int n = 0;
  for (const auto& o : one.outcomes)
    if (o.touchdown) sum += o.td.error_m, ++n;
  ASSERT_GT(n, 0);
  EXPECT_NEAR(s1.touchdown_error_mean_m, sum / n, 1e-12);
  // A clock is read twice.
  double fake = 10.0;
  const MonteCarloResult timed = run_monte_carlo(stack_params(), w, 1, 100, 1, {}, [&] { return fake += 2.0; });
  EXPECT_DOUBLE_EQ(timed.summary.wall_seconds, 2.0);
  EXPECT_DOUBLE_EQ(timed.summary.realtime_factor, timed.summary.sim_seconds / 2.0);
}

TEST(MonteCarlo, SummaryIntervalAndQuantilesOfConstructedOutcomes) {
  // 10 runs: 8 touchdowns with errors 0.1 .. 0.8 m (given in reverse) and vz_rel alternating in
  // sign with |vz_rel| = 0.2 .. 1.6 m/s; 6 successes. Type-7 quantiles over the 8 touchdowns:
  // h = 7p -> p50 = x[3.5], p95 = x[6.65], p99 = x[6.93].
  std::vector<WorldOutcome> v(10);
  for (int i = 0; i < 8; ++i) {
    WorldOutcome& o = v[static_cast<std::size_t>(i)];
    o.touchdown = true;
    o.termination = Termination::Touchdown;
    o.td.error_m = 0.1 * (8 - i);
    o.td.vz_rel_mps = (i % 2 ? -0.2 : 0.2) * (i + 1);
    o.success = i < 6;
  }
  v[8].termination = v[9].termination = Termination::Timeout;
  v[2].wave_offs = 3;
  v[9].wave_offs = 1;
  const MonteCarloSummary s = summarize(v);
  EXPECT_EQ(s.successes, 6);
  EXPECT_EQ(s.wave_offs, 4);  // over all runs, touchdown or not
  EXPECT_EQ(s.runs_with_wave_off, 2);
  // 6/10 at 95 %: [0.26238, 0.87844] (R: binom.test(6, 10)$conf.int = 0.2623781 0.8784477).
  EXPECT_NEAR(s.success_rate_ci95.low, 0.2623781, 5e-8);
  EXPECT_NEAR(s.success_rate_ci95.high, 0.8784477, 5e-8);
  EXPECT_NEAR(s.touchdown_error_q_m.p50, 0.45, 1e-12);
  EXPECT_NEAR(s.touchdown_error_q_m.p95, 0.7 + 0.65 * 0.1, 1e-12);
  EXPECT_NEAR(s.touchdown_error_q_m.p99, 0.7 + 0.93 * 0.1, 1e-12);
  EXPECT_NEAR(s.touchdown_vz_rel_q_mps.p50, 0.9, 1e-12);  // of |vz_rel|: 0.2 .. 1.6
  EXPECT_NEAR(s.touchdown_vz_rel_q_mps.p95, 1.4 + 0.65 * 0.2, 1e-12);
  EXPECT_NEAR(s.touchdown_vz_rel_q_mps.p99, 1.4 + 0.93 * 0.2, 1e-12);
  // Without touchdowns the quantiles are NaN; without runs the interval is [0, 1].
  const MonteCarloSummary none = summarize(std::vector<WorldOutcome>(3));
  EXPECT_TRUE(std::isnan(none.touchdown_error_q_m.p95));
  EXPECT_TRUE(std::isnan(none.touchdown_vz_rel_q_mps.p99));
  EXPECT_EQ(none.success_rate_ci95.low, 0.0);
  EXPECT_NEAR(none.success_rate_ci95.high, 1.0 - std::pow(0.025, 1.0 / 3.0), 1e-12);
  const MonteCarloSummary empty = summarize({});
  EXPECT_EQ(empty.success_rate_ci95.low, 0.0);
  EXPECT_EQ(empty.success_rate_ci95.high, 1.0);
}

TEST(World, LatencyDelaysDeliveryToTheFirstTickAfterIt) {
  WorldParams w;
  w.timeout_s = 30.0;
  w.camera.camera.latency_s = 0.25;
  w.uav_nav.gps.latency_s = 0.15;
  w.uav_nav.gps.rate_hz = 7.0;  // off the tick grid
  w.ship_nav.gps.latency_s = 0.0;
  w.link.latency_s = 0.0;
  WorldRecord rec;
  run_world(stack_params(), w, 3, &rec);
  const double dt = 1.0 / w.control_rate_hz;
  const auto first_tick_after = [&](double t) { return std::ceil((t - 1e-9) / dt) * dt; };
  ASSERT_GT(rec.camera.size(), 100u);
  // t_rx_s: the true arrival time (sample time + latency, exactly as the feed computes it);
  // t_delivered_s: the first control tick at or after it.
  for (const auto& d : rec.camera) {
    EXPECT_EQ(d.t_rx_s, d.m.t_s + 0.25);
    EXPECT_NEAR(d.t_delivered_s, first_tick_after(d.m.t_s + 0.25), 1e-9);
    EXPECT_GE(d.t_delivered_s - d.m.t_s, 0.25 - 1e-9);
    EXPECT_LT(d.t_delivered_s - d.t_rx_s, dt - 1e-9);
  }
  ASSERT_GT(rec.uav_nav.size(), 100u);
  int uav_between_ticks = 0;
  for (const auto& d : rec.uav_nav) {
    EXPECT_EQ(d.t_rx_s, d.m.t_s + 0.15);
    EXPECT_NEAR(d.t_delivered_s, first_tick_after(d.m.t_s + 0.15), 1e-9);
    uav_between_ticks += d.t_delivered_s - d.t_rx_s > 1e-6;  // 7 Hz + 0.15 s: mostly off the grid
  }
  EXPECT_GT(uav_between_ticks, static_cast<int>(rec.uav_nav.size()) / 2);
  for (const auto& d : rec.ship_nav) {  // zero latency: received at the sample time, same tick
    EXPECT_EQ(d.t_rx_s, d.m.t_s);
    EXPECT_NEAR(d.t_delivered_s, d.m.t_s, 1e-9);
  }
  // Samples carry their own time stamps, on their own grids.
  EXPECT_NEAR(rec.uav_nav[3].m.t_s, 3.0 / 7.0, 1e-12);
}

TEST(World, DropoutWindowsProduceNoSamplesAndLinkLossDropsAShare) {
  WorldParams w;
  w.timeout_s = 40.0;
  w.ship_nav.dropouts = {TimeWindow{10.0, 15.0}};
  w.uav_nav.dropouts = {TimeWindow{20.0, 22.5}, TimeWindow{30.0, 30.0}};
  w.link.loss_probability = 0.0;
  WorldRecord rec;
  run_world(stack_params(), w, 5, &rec);
  int before = 0, after = 0;
  for (const auto& d : rec.ship_nav) {
    EXPECT_FALSE(d.m.t_s >= 10.0 && d.m.t_s <= 15.0) << d.m.t_s;
    before += d.m.t_s < 10.0;
    after += d.m.t_s > 15.0;
  }
  EXPECT_EQ(before, 100);  // 10 Hz, t = 0 .. 9.9
  EXPECT_GT(after, 200);
  for (const auto& d : rec.uav_nav) {
    EXPECT_FALSE(d.m.t_s >= 20.0 && d.m.t_s <= 22.5) << d.m.t_s;
    EXPECT_NE(d.m.t_s, 30.0);
  }
  EXPECT_EQ(rec.uav_nav.size(), 401u - 26u - 1u);

  WorldParams lossy = w;
  lossy.ship_nav.dropouts.clear();
  lossy.link.loss_probability = 0.5;
  WorldRecord r2;
  run_world(stack_params(), lossy, 5, &r2);
  // 401 samples, p = 0.5: 5 sigma = 50.
  EXPECT_NEAR(static_cast<double>(r2.ship_nav.size()), 200.5, 50.0);
}

TEST(World, SourcesDrawFromIndependentStreams) {
  // Changing the camera's rate changes the flight, but not the UAV receiver's own error draws
  // nor the ship phases: UAV GPS error = sample - truth at the same tick.
  WorldParams a;
  a.timeout_s = 30.0;
  WorldParams b = a;
  b.camera.camera.rate_hz = 20.0;
  b.camera.camera.pixel_noise_px = 2.0;
  WorldRecord ra, rb;
  run_world(stack_params(), a, 9, &ra);
  run_world(stack_params(), b, 9, &rb);
  ASSERT_EQ(ra.uav_nav.size(), rb.uav_nav.size());
  ASSERT_EQ(ra.ticks.size(), rb.ticks.size());
  bool flights_differ = false;
  for (std::size_t k = 0; k < ra.uav_nav.size(); ++k) {
    ASSERT_EQ(ra.uav_nav[k].m.t_s, ra.ticks[k].t_s);  // 10 Hz, zero latency: one per tick
    const Vec3 ea = ra.uav_nav[k].m.p_W_m - ra.ticks[k].uav.p_W_m;
    const Vec3 eb = rb.uav_nav[k].m.p_W_m - rb.ticks[k].uav.p_W_m;
    EXPECT_NEAR((ea - eb).norm(), 0.0, 1e-9) << k;
    EXPECT_EQ(ra.ticks[k].deck.p_W_pad_m, rb.ticks[k].deck.p_W_pad_m);
    flights_differ |= ra.ticks[k].uav.p_W_m != rb.ticks[k].uav.p_W_m;
  }
  EXPECT_TRUE(flights_differ);
  EXPECT_NE(stream_seed(9, RandomStream::Camera), stream_seed(9, RandomStream::UavGps));
  EXPECT_NE(stream_seed(9, RandomStream::Camera), stream_seed(10, RandomStream::Camera));
}

TEST(World, OccludedTagsAreNotDeliveredAndFullOcclusionMeansHold) {
  WorldParams w = calm_world();
  w.timeout_s = 45.0;
  w.camera.occlusions = {TagOcclusion{-1, 25.0, 26.5}};  // everything, 1.5 s, during IBVS
  WorldRecord rec;
  const WorldOutcome o = run_world(stack_params(), w, 7, &rec);
  for (const auto& d : rec.camera)
    if (d.m.t_s >= 25.0 && d.m.t_s <= 26.5) {
      EXPECT_EQ(d.m.count, 0);
    }
  EXPECT_GE(o.holds, 1);
  bool hold_in_window = false;
  for (const auto& tr : rec.transitions)
    hold_in_window |= tr.state == mission::State::Hold && tr.t_s >= 25.0 && tr.t_s <= 26.6;
  EXPECT_TRUE(hold_in_window);
}

TEST(World, StepLoopAllocatesNothing) {
  // Setup allocates; the loop must not: a run twice as long allocates exactly as much.
  WorldParams w;
  const auto allocations = [&](double T) {
    WorldParams x = w;
    x.timeout_s = T;
    const long before = g_news.load();
    const WorldOutcome o = run_world(stack_params(), x, 21, nullptr);
    EXPECT_EQ(o.termination, Termination::Timeout);
    return g_news.load() - before;
  };
  const long n20 = allocations(20.0), n40 = allocations(40.0);
  EXPECT_GT(n20, 0);
  EXPECT_EQ(n20, n40);
  // With a record the buffers are reserved up front: still no growth with time.
  const auto with_record = [&](double T) {
    WorldParams x = w;
    x.timeout_s = T;
    WorldRecord rec;
    const long before = g_news.load();
    run_world(stack_params(), x, 21, &rec);
    return g_news.load() - before;
  };
  EXPECT_EQ(with_record(20.0), with_record(40.0));
}

namespace {

/// Largest deviations of a recorded model-B ship from the closed form, over the ticks.
struct ModelBErrors {
  double heave_m = 0, roll_rad = 0, pitch_rad = 0;   // integrated DOFs
  double heave_rate_mps = 0, roll_rate_radps = 0;    // and their rates
  double horizontal_m = 0, yaw_rad = 0;              // closed-form DOFs and the mean path
  double heave_rms_m = 0;                            // size of the motion
};

/// The closed-form model-B ship of a LINEAR vessel (no quadratic damping) started on its
/// linear steady state, against the world's record of run `seed`. Written here from the
/// equations of docs/ship-model.md, not from the library's assembly of them: per wave component
/// i (amplitude a, encounter frequency w_e, phase) and DOF j in heave, roll, pitch,
///   x_j(t) = sum_i Re(H_j(w_e) G_j a exp(i (w_e t + phase))),
///   H_j(w) = 1 / (C_j - (M_j + A_j) w^2 + i B_j w)  (G_j: Froude-Krylov gain, tested elsewhere);
/// surge, sway, yaw = sum_k (Hs / 1.875) a_k sin(2 pi t / T_k + phi_k) (Table 1, drawn phases);
/// p_W = p0 + (U t + surge) (cos psi0, sin psi0, 0) + sway (-sin psi0, cos psi0, 0) + heave e_z.
ModelBErrors model_b_errors(const WorldParams& w, std::uint64_t seed, const WorldRecord& rec) {
  WaveMotionParams b = run_ship_b_params(w.ship_b, seed);
  b.draw_horizontal_phases();
  const WaveField sea(WaveSpectrum(b.sea), b.waves, b.speed_mps);
  const auto dof = ShipDynamics::coefficients(b.vessel);
  using C = std::complex<double>;
  std::vector<std::array<C, 3>> response;  // H_j G_j a per component
  for (const WaveComponent& c : sea.components()) {
    const auto G = ShipDynamics::froude_krylov_gain(c, b.vessel);
    std::array<C, 3> r{};
    for (std::size_t j = 0; j < 3; ++j) {
      const DofCoefficients& k = dof[j];
      const double we = c.omega_e_radps;
      r[j] = c.amplitude_m * G[j] / C(k.stiffness - (k.inertia + k.added) * we * we, k.damping * we);
    }
    response.push_back(r);
  }
  const double scale = b.sea.hs_m / 1.875;
  const auto table = [&](const std::array<Sinusoid, 3>& s, double t, double& rate) {
    double x = 0;
    rate = 0;
    for (const Sinusoid& c : s) {
      x += scale * c.amplitude * std::sin(2 * kPi / c.period_s * t + c.phase_rad);
      rate += scale * c.amplitude * 2 * kPi / c.period_s * std::cos(2 * kPi / c.period_s * t + c.phase_rad);
    }
    return x;
  };
  ModelBErrors e;
  for (const TickRecord& r : rec.ticks) {
    const double t = r.t_s;
    std::array<double, 3> x{}, xd{};
    for (std::size_t i = 0; i < response.size(); ++i) {
      const WaveComponent& c = sea.components()[i];
      const C rot = std::polar(1.0, c.omega_e_radps * t + c.phase_rad);
      for (std::size_t j = 0; j < 3; ++j) {
        x[j] += (response[i][j] * rot).real();
        xd[j] += (C(0.0, c.omega_e_radps) * response[i][j] * rot).real();
      }
    }
    double d_surge, d_sway, d_yaw;
    const double surge = table(b.surge, t, d_surge), sway = table(b.sway, t, d_sway);
    const double yaw = table(b.yaw, t, d_yaw);
    const double ch = std::cos(b.heading_rad), sh = std::sin(b.heading_rad);
    const double along = b.speed_mps * t + surge;
    const Vec3 p(b.p0_W_m.x() + along * ch - sway * sh, b.p0_W_m.y() + along * sh + sway * ch,
                 b.p0_W_m.z() + x[0]);
    const Vec3 v((b.speed_mps + d_surge) * ch - d_sway * sh, (b.speed_mps + d_surge) * sh + d_sway * ch, xd[0]);
    e.heave_m = std::max(e.heave_m, std::abs(r.ship.p_W_m.z() - p.z()));
    e.roll_rad = std::max(e.roll_rad, std::abs(r.ship.attitude_rad.roll - x[1]));
    e.pitch_rad = std::max(e.pitch_rad, std::abs(r.ship.attitude_rad.pitch - x[2]));
    e.heave_rate_mps = std::max(e.heave_rate_mps, std::abs(r.ship.v_W_mps.z() - v.z()));
    e.roll_rate_radps = std::max(e.roll_rate_radps, std::abs(r.ship.euler_rates_radps.x() - xd[1]));
    e.horizontal_m = std::max({e.horizontal_m, (r.ship.p_W_m - p).head<2>().norm(),
                               (r.ship.v_W_mps - v).head<2>().norm()});
    e.yaw_rad = std::max({e.yaw_rad, std::abs(r.ship.attitude_rad.yaw - (b.heading_rad + yaw)),
                          std::abs(r.ship.euler_rates_radps.z() - d_yaw)});
    e.heave_rms_m += x[0] * x[0];
  }
  e.heave_rms_m = std::sqrt(e.heave_rms_m / static_cast<double>(rec.ticks.size()));
  return e;
}

}  // namespace

// Model B in the world is checked against physics, not against another copy of itself: a linear
// vessel in an irregular sea has a closed-form steady-state response (model_b_errors), which the
// world's embedded, scaled integration (restarted at every control tick) must follow to its
// tolerance; the closed-form DOFs and the mean path must be exact.
TEST(World, ModelBShipIsTheClosedFormResponseOfALinearVessel) {
  WorldParams w;
  w.ship_model = ShipModel::WavesB;
  w.ship_b.vessel.roll_quadratic_damping = 0.0;  // linear: the closed form is exact
  w.ship_b.heading_rad = 0.3;                     // exercise the mean path's rotation
  w.ship_b.p0_W_m = Vec3(100.0, -40.0, 0.0);
  // Tight tolerances, 60 s: the integration error becomes negligible.
  WorldParams tight = w;
  tight.timeout_s = 60.0;
  tight.cvode.rtol = 1e-10;
  tight.cvode.atol = 1e-8;
  WorldRecord rec;
  run_world(stack_params(), tight, 13, &rec);
  ASSERT_GT(rec.ticks.size(), 500u);
  const ModelBErrors et = model_b_errors(tight, 13, rec);
  EXPECT_GT(et.heave_rms_m, 0.1);  // a real sea
  EXPECT_LT(et.heave_m, 1e-5);
  EXPECT_LT(et.roll_rad, 1e-6);
  EXPECT_LT(et.pitch_rad, 1e-6);
  EXPECT_LT(et.heave_rate_mps, 1e-5);
  EXPECT_LT(et.roll_rate_radps, 1e-6);
  EXPECT_LT(et.horizontal_m, 1e-9);
  EXPECT_LT(et.yaw_rad, 1e-12);
  // Default tolerances: a whole landing, and 300 s of flight far from the ship (the accuracy
  // docs/simulator.md states).
  const WorldOutcome o = run_world(stack_params(), w, 13, &rec);
  EXPECT_NE(o.termination, Termination::DeckCollision);
  EXPECT_GT(o.ticks, 300);  // it flew the approach at least
  WorldParams far = w;
  far.p_start_from_pad_W_m = Vec3(-3000.0, 0.0, -16.2);
  WorldRecord rec_far;
  EXPECT_EQ(run_world(stack_params(), far, 13, &rec_far).termination, Termination::Timeout);
  for (const auto* r : {&rec, &rec_far}) {
    const ModelBErrors e = model_b_errors(w, 13, *r);
    EXPECT_LT(e.heave_m, 1e-3);
    EXPECT_LT(e.roll_rad, 1.5e-4);
    EXPECT_LT(e.pitch_rad, 1.5e-4);
    EXPECT_LT(e.horizontal_m, 1e-9);
    EXPECT_LT(e.yaw_rad, 1e-12);
    std::printf("model B against the closed form, default tolerances, %zu ticks: heave %.2g m, roll %.2g rad, "
                "pitch %.2g rad, heave rate %.2g m/s, roll rate %.2g rad/s\n", r->ticks.size(), e.heave_m,
                e.roll_rad, e.pitch_rad, e.heave_rate_mps, e.roll_rate_radps);
  }
}

TEST(World, SuccessCriteria) {
  WorldOutcome o;
  o.touchdown = true;
  o.td.error_m = 0.5;
  o.td.vz_rel_mps = 1.0;
  SuccessCriteria c;
  EXPECT_TRUE(is_success(o, c));
  c.require_landing_state = true;
  EXPECT_FALSE(is_success(o, c));
  o.in_landing_state = true;
  EXPECT_TRUE(is_success(o, c));
  o.td.vz_rel_mps = -1.6;
  EXPECT_FALSE(is_success(o, c));
  o.td.vz_rel_mps = 1.0;
  o.td.error_m = 1.4;
  EXPECT_FALSE(is_success(o, c));
  o.td.error_m = 0.5;
  o.touchdown = false;
  EXPECT_FALSE(is_success(o, c));
}

TEST(World, FaultWindowsTriggeredByAStateEntryNanSamplesAndCameraLoss) {
  // Windows with a trigger state count from the stack's first entry into it (inactive before):
  // camera frames lost for 2 s, 0.5 s into Ibvs1 (Hold, then back); ship GPS samples NaN for 1 s
  // at 3 s into Ibvs1 (delivered as NaN, rejected by the stack: every command finite); the
  // outcome records first entries, visited states and non-finite commands.
  WorldParams w = calm_world();
  w.timeout_s = 60.0;
  w.camera.dropouts = {TimeWindow{0.5, 2.5, mission::State::Ibvs1}};
  w.ship_nav.nan_windows = {TimeWindow{3.0, 4.0, mission::State::Ibvs1}};
  WorldRecord rec;
  const WorldOutcome o = run_world(stack_params(), w, 7, &rec);
  using S = mission::State;
  const double t1 = o.first_entry_s[static_cast<std::size_t>(S::Ibvs1)];
  ASSERT_TRUE(std::isfinite(t1));
  EXPECT_EQ(o.first_entry_s[static_cast<std::size_t>(S::Rendezvous)], 0.0);
  for (const auto& tr : rec.transitions)
    if (tr.state == S::Ibvs1) {
      EXPECT_EQ(tr.t_s, t1);
      break;
    }
  int frames_in_window = 0, nan_samples = 0, frames_before = 0;
  for (const auto& d : rec.camera) {
    frames_in_window += d.m.t_s >= t1 + 0.5 - 1e-9 && d.m.t_s <= t1 + 2.5 + 1e-9;
    frames_before += d.m.t_s < t1;
  }
  EXPECT_EQ(frames_in_window, 0);
  EXPECT_GT(frames_before, 100);  // nothing lost before the trigger
  for (const auto& d : rec.ship_nav) {
    const bool in = d.m.t_s >= t1 + 3.0 - 1e-9 && d.m.t_s <= t1 + 4.0 + 1e-9;
    EXPECT_EQ(!d.m.p_W_m.allFinite(), in) << d.m.t_s;
    nan_samples += in && std::isnan(d.m.heading_rad) && !d.m.v_W_mps.allFinite();
  }
  EXPECT_GE(nan_samples, 10);
  EXPECT_EQ(o.nonfinite_commands, 0);
  for (const auto& tick : rec.ticks) ASSERT_TRUE(tick.step.command_W.allFinite()) << tick.t_s;
  EXPECT_GE(o.holds, 1);
  const auto visited = [&](S s) { return (o.visited_states >> static_cast<unsigned>(s)) & 1u; };
  EXPECT_TRUE(visited(S::Rendezvous) && visited(S::Ibvs1) && visited(S::Hold));
  bool hold_in_window = false;
  for (const auto& tr : rec.transitions) hold_in_window |= tr.state == S::Hold && tr.t_s > t1 + 0.5 && tr.t_s < t1 + 1.0;
  EXPECT_TRUE(hold_in_window);
  // A window whose trigger state is never entered never fires; synth-style contains() is false.
  WorldParams never = calm_world();
  never.timeout_s = 20.0;  // ends in Rendezvous
  never.camera.dropouts = {TimeWindow{0.0, 100.0, S::Landing}};
  const WorldOutcome o2 = run_world(stack_params(), never, 7);
  WorldParams plain = never;
  plain.camera.dropouts.clear();
  const WorldOutcome o3 = run_world(stack_params(), plain, 7);
  EXPECT_GT(o2.frames_delivered, 150);
  EXPECT_EQ(o2.frames_delivered, o3.frames_delivered);
  EXPECT_FALSE((TimeWindow{0.0, 100.0, S::Landing}.contains(5.0)));
  EXPECT_TRUE((TimeWindow{0.0, 100.0}.contains(5.0)));
}

TEST(WorldParams, ValidateNamesTheKey) {
  const auto expect_key = [](const std::function<void(WorldParams&)>& f, const std::string& key) {
    WorldParams p;
    f(p);
    try {
      p.validate("world");
      ADD_FAILURE() << "no throw for " << key;
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.key(), key);
    }
  };
  WorldParams{}.validate("world");
  expect_key([](auto& p) { p.ship_model = static_cast<ShipModel>(7); }, "world.ship_model");
  expect_key([](auto& p) { p.ship_a.speed_mps = -1; }, "world.ship_a.speed_mps");
  expect_key([](auto& p) { p.ship_b.speed_mps = -1; }, "world.ship_b.speed_mps");
  expect_key([](auto& p) { p.p_S_pad_m.x() = NAN; }, "world.p_S_pad_m");
  expect_key([](auto& p) { p.deck_half_size_m.x() = 0; }, "world.deck_half_size_m[0]");
  expect_key([](auto& p) { p.deck_half_size_m.y() = -1; }, "world.deck_half_size_m[1]");
  expect_key([](auto& p) { p.freeboard_m = 0; }, "world.freeboard_m");
  expect_key([](auto& p) { p.uav.mass_kg = 0; }, "world.uav.mass_kg");
  expect_key([](auto& p) { p.wind.gust_tau_s = 0; }, "world.wind.gust_tau_s");
  expect_key([](auto& p) { p.p_start_from_pad_W_m.z() = INFINITY; }, "world.p_start_from_pad_W_m");
  expect_key([](auto& p) { p.start_yaw_rad = NAN; }, "world.start_yaw_rad");
  expect_key([](auto& p) { p.v_start_W_mps.x() = NAN; }, "world.v_start_W_mps");
  expect_key([](auto& p) { p.start_state = mission::State::Hold; }, "world.start_state");
  expect_key([](auto& p) { p.ship_nav.gps.rate_hz = 0; }, "world.ship_nav.gps.rate_hz");
  expect_key([](auto& p) { p.ship_nav.heading_noise_rad = -1; }, "world.ship_nav.heading_noise_rad");
  expect_key([](auto& p) { p.ship_nav.dropouts = {TimeWindow{5, 4}}; }, "world.ship_nav.dropouts[0].t1_s");
  expect_key([](auto& p) { p.ship_nav.dropouts = {TimeWindow{0, 1}, TimeWindow{NAN, 4}}; },
             "world.ship_nav.dropouts[1].t0_s");
  expect_key([](auto& p) { p.link.latency_s = -0.1; }, "world.link.latency_s");
  expect_key([](auto& p) { p.link.loss_probability = 1.5; }, "world.link.loss_probability");
  expect_key([](auto& p) { p.uav_nav.gps.sigma_vel_mps = -1; }, "world.uav_nav.gps.sigma_vel_mps");
  expect_key([](auto& p) { p.uav_nav.attitude_noise_rad = -1; }, "world.uav_nav.attitude_noise_rad");
  expect_key([](auto& p) { p.uav_nav.dropouts = {TimeWindow{3, 2}}; }, "world.uav_nav.dropouts[0].t1_s");
  expect_key([](auto& p) { p.gps_common_mode_fraction = 1.1; }, "world.gps_common_mode_fraction");
  expect_key([](auto& p) { p.camera.camera.pixel_noise_px = -1; }, "world.camera.camera.pixel_noise_px");
  expect_key([](auto& p) { p.camera.occlusions = {TagOcclusion{3, 2.0, 1.0}}; }, "world.camera.occlusions[0].t1_s");
  expect_key([](auto& p) { p.camera.dropouts = {TimeWindow{3, 2}}; }, "world.camera.dropouts[0].t1_s");
  expect_key([](auto& p) { p.camera.nan_corner_windows = {TimeWindow{NAN, 2}}; }, "world.camera.nan_corner_windows[0].t0_s");
  expect_key([](auto& p) { p.ship_nav.nan_windows = {TimeWindow{0, 1}, TimeWindow{3, 2}}; }, "world.ship_nav.nan_windows[1].t1_s");
  expect_key([](auto& p) { p.control_rate_hz = 0; }, "world.control_rate_hz");
  expect_key([](auto& p) { p.command_latency_s = -1; }, "world.command_latency_s");
  expect_key([](auto& p) { p.timeout_s = 0; }, "world.timeout_s");
  expect_key([](auto& p) { p.cvode.rtol = 0; }, "world.cvode.rtol");
  expect_key([](auto& p) { p.success.max_error_m = 0; }, "world.success.max_error_m");
  expect_key([](auto& p) { p.success.max_vz_rel_mps = -1; }, "world.success.max_vz_rel_mps");
  EXPECT_THROW(run_monte_carlo(stack_params(), WorldParams{}, 1, 0, 0), std::invalid_argument);
}

// A run that fails (here: a camera hook that throws, as a CVODE error would) is reported by its
// run index and seed, the lowest failing one of the batch, whatever the thread count; a shard
// names the global run. Bad parameters keep their type.
TEST(MonteCarlo, AFailingRunIsNamedByItsRunAndSeed) {
  WorldParams w;
  w.timeout_s = 5.0;
  w.camera.frame_hook = [](const CameraView&, std::mt19937_64&, pad::CameraFrame&) {
    throw std::runtime_error("camera hook failed");
  };
  for (const int threads : {1, 2}) {
    try {
      run_monte_carlo(stack_params(), w, 3, 42, threads);
      ADD_FAILURE() << "no throw";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "run 0 (seed 42): camera hook failed") << threads;
    }
  }
  try {
    run_monte_carlo_range(stack_params(), w, 5, 7, 42, 2);
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "run 5 (seed 47): camera hook failed");
  }
}
