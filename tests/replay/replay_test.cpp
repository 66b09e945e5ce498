// Replay reproduces the closed loop: the same LandingStack fed by the same rule (stack/feed.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "formats/dataset_reader.hpp"
#include "io/dataset_from_world.hpp"
#include "io/dataset_writer.hpp"
#include "formats/log_format.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "replay/replay.hpp"
#include "replay/replay_io.hpp"
#include "sim/world.hpp"

namespace ffibvs::replay {
namespace {

namespace fs = std::filesystem;

struct SimRun {
  stack::StackParams sp;
  sim::WorldParams wp;
  sim::WorldRecord rec;
  sim::WorldOutcome out;
};

const SimRun& sim_run() {
  static const SimRun r = [] {
    SimRun s;
    s.wp.timeout_s = 60.0;
    s.out = sim::run_world(s.sp, s.wp, 7, &s.rec);
    return s;
  }();
  return r;
}

// The key test: in memory, replay gives the closed loop's commands and estimates bit for bit.
TEST(RunReplay, ReproducesClosedLoopFromWorldRecord) {
  const SimRun& s = sim_run();
  ASSERT_GT(s.rec.ticks.size(), 100u);
  const Dataset d = io::dataset_from_world(s.rec, &s.out);
  const ReplayResult r = run_replay(s.sp, d);
  ASSERT_EQ(r.steps.size(), s.rec.ticks.size());
  int ibvs_ticks = 0;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const stack::StackStep& a = r.steps[k].step;
    const stack::StackStep& b = s.rec.ticks[k].step;
    ASSERT_EQ(a.t_s, b.t_s);
    ASSERT_EQ(a.mission.state, b.mission.state) << "tick " << k;
    for (int i = 0; i < 4; ++i) ASSERT_NEAR(a.command_W[i], b.command_W[i], 1e-9) << "tick " << k;
    ASSERT_EQ(a.estimate.valid, b.estimate.valid);
    if (a.estimate.valid) {
      ASSERT_NEAR((a.estimate.fused.p_NE_m - b.estimate.fused.p_NE_m).norm(), 0.0, 1e-9);
      ASSERT_NEAR((a.estimate.fused.v_NE_mps - b.estimate.fused.v_NE_mps).norm(), 0.0, 1e-9);
    }
    ibvs_ticks += a.ibvs_active;
  }
  EXPECT_GT(ibvs_ticks, 0) << "the run should reach IBVS for the test to cover the camera path";
  EXPECT_EQ(r.scores.commands_compared, static_cast<int>(r.steps.size()));
  EXPECT_EQ(r.scores.state_mismatches, 0);
  EXPECT_LE(r.scores.command_max_abs_diff.maxCoeff(), 1e-9);
}

// Through the files: the dataset writer, the CSV reader, replay: commands.csv reproduced to its
// printed precision (17 digits, i.e. exactly).
TEST(RunReplay, ReproducesLoggedCommandsFromWrittenDataset) {
  const SimRun& s = sim_run();
  const fs::path dir = fs::temp_directory_path() / "ffibvs_replay_test_ds";
  fs::remove_all(dir);
  io::write_world_dataset(dir, s.rec, s.out, io::DatasetMeta{});
  const Dataset d = io::read_dataset(dir);
  EXPECT_TRUE(d.has_ship_nav);
  EXPECT_EQ(d.ship_nav.size(), s.rec.ship_nav.size());
  EXPECT_EQ(d.camera.size(), s.rec.camera.size());
  const ReplayResult r = run_replay(s.sp, d);
  ASSERT_EQ(r.scores.commands_compared, static_cast<int>(s.rec.ticks.size()));
  EXPECT_EQ(r.scores.state_mismatches, 0);
  EXPECT_EQ(r.scores.command_max_abs_diff.maxCoeff(), 0.0);
  fs::remove_all(dir);
}

// Non-default latencies, not multiples of the 0.1 s tick: frames (0.07 s) and UAV samples
// (0.03 s) arrive between ticks and in an order the tie rule alone cannot recover from the tick
// (a tick's frame, exposed 0.1 s before, arrives after the UAV sample taken 0.1 s before it), so
// the files must hold the true arrival times for the replay to give the simulator's feed order.
TEST(RunReplay, ReproducesLoggedCommandsWithNonDefaultLatencies) {
  SimRun s;
  s.wp.timeout_s = 60.0;
  s.wp.camera.camera.latency_s = 0.07;
  s.wp.uav_nav.gps.latency_s = 0.03;
  s.wp.link.latency_s = 0.13;
  s.out = sim::run_world(s.sp, s.wp, 7, &s.rec);
  ASSERT_GT(s.rec.ticks.size(), 100u);
  int ibvs_ticks = 0;
  for (const auto& tk : s.rec.ticks) ibvs_ticks += tk.step.ibvs_active;
  EXPECT_GT(ibvs_ticks, 0) << "the run should reach IBVS for the test to cover the camera path";
  const fs::path dir = fs::temp_directory_path() / "ffibvs_replay_test_latency_ds";
  fs::remove_all(dir);
  io::write_world_dataset(dir, s.rec, s.out, io::DatasetMeta{});
  const Dataset d = io::read_dataset(dir);
  fs::remove_all(dir);
  ASSERT_EQ(d.camera.size(), s.rec.camera.size());
  ASSERT_EQ(d.uav_nav.size(), s.rec.uav_nav.size());
  int rx_wrong = 0;  // frames whose t_rx_s is not the true arrival time, printed exactly
  for (const auto& f : d.camera) rx_wrong += f.t_rx_s != f.m.t_s + 0.07;
  EXPECT_EQ(rx_wrong, 0);
  const ReplayResult r = run_replay(s.sp, d);
  ASSERT_EQ(r.scores.commands_compared, static_cast<int>(s.rec.ticks.size()));
  EXPECT_EQ(r.scores.state_mismatches, 0);
  EXPECT_EQ(r.scores.command_max_abs_diff.maxCoeff(), 0.0);
  // In memory (dataset_from_world) too.
  const ReplayResult m = run_replay(s.sp, io::dataset_from_world(s.rec, &s.out));
  EXPECT_EQ(m.scores.state_mismatches, 0);
  EXPECT_EQ(m.scores.command_max_abs_diff.maxCoeff(), 0.0);
}

// A changed controller setting shows up as a command difference (the score can fail).
TEST(RunReplay, ChangedSettingGivesCommandDifference) {
  const SimRun& s = sim_run();
  const Dataset d = io::dataset_from_world(s.rec, &s.out);
  stack::StackParams changed = s.sp;
  changed.mission.rendezvous_height_m += 2.0;
  const ReplayResult r = run_replay(changed, d);
  EXPECT_GT(r.scores.command_max_abs_diff.maxCoeff(), 0.1);
}

// Camera-only: without ship GPS the GPS filter never runs and the scores say so.
TEST(RunReplay, CameraOnlyWithoutShipNav) {
  const SimRun& s = sim_run();
  Dataset d = io::dataset_from_world(s.rec, &s.out);
  d.has_ship_nav = false;
  d.ship_nav.clear();
  const ReplayResult r = run_replay(s.sp, d);
  EXPECT_TRUE(r.scores.camera_only);
  EXPECT_EQ(r.scores.gps.updates, 0);
  for (const auto& x : r.steps) EXPECT_FALSE(x.step.estimate.gps.initialised);
  EXPECT_GT(r.scores.camera.updates, 0);
}

// An imported ship log without altitude or heading on some epochs (NMEA: empty d_m and
// heading_rad) replays and scores: every ship sample still reaches the GPS filter (NE), and the
// estimate is as good as with the complete log.
TEST(RunReplay, ShipNavWithEmptyDownAndHeadingCellsReplaysAndScores) {
  const SimRun& s = sim_run();
  const fs::path dir = fs::temp_directory_path() / "ffibvs_replay_test_empty_cells";
  fs::remove_all(dir);
  io::write_world_dataset(dir, s.rec, s.out, io::DatasetMeta{});
  const Dataset full = io::read_dataset(dir);
  {  // blank d_m (column 4) on odd rows and heading_rad (column 8) on rows divisible by 3
    std::ifstream in(dir / io::logfmt::kShipNavFile);
    std::string line, text;
    std::getline(in, line);
    text = line + "\n";
    for (int row = 0; std::getline(in, line); ++row) {
      std::vector<std::string> cells;
      std::size_t at = 0;
      for (std::size_t c; (c = line.find(',', at)) != std::string::npos; at = c + 1) cells.push_back(line.substr(at, c - at));
      cells.push_back(line.substr(at));
      ASSERT_EQ(cells.size(), io::logfmt::kShipNavColumns.size());
      if (row % 2 == 1) cells[4].clear();
      if (row % 3 == 0) cells[8].clear();
      for (std::size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + cells[i];
      text += "\n";
    }
    in.close();
    std::ofstream(dir / io::logfmt::kShipNavFile, std::ios::binary) << text;
  }
  const Dataset d = io::read_dataset(dir);
  fs::remove_all(dir);
  ASSERT_EQ(d.ship_nav.size(), full.ship_nav.size());
  ASSERT_TRUE(std::isnan(d.ship_nav[1].m.p_W_m.z()));
  ASSERT_TRUE(std::isnan(d.ship_nav[0].m.heading_rad));
  const ReplayResult a = run_replay(s.sp, full), b = run_replay(s.sp, d);
  ASSERT_TRUE(b.scores.has_truth);
  EXPECT_EQ(b.scores.truth_ticks, a.scores.truth_ticks);
  EXPECT_EQ(b.scores.gps.updates, a.scores.gps.updates);  // no ship sample lost
  EXPECT_GT(b.scores.gps.updates, 100);
  ASSERT_TRUE(b.scores.pos_rmse_NE_m.allFinite());
  EXPECT_LT(b.scores.pos_rmse_NE_m.norm(), a.scores.pos_rmse_NE_m.norm() + 0.5);
  EXPECT_LT(b.scores.vel_rmse_NE_mps.norm(), a.scores.vel_rmse_NE_mps.norm() + 0.2);
  for (const auto& x : b.steps) ASSERT_TRUE(x.step.command_W.allFinite()) << x.step.t_s;
}

// issue 19 item 4: a ship log that ends long before the replay (here: the first 20 s kept, no
// camera) is dead-reckoned; replay marks the estimate invalid once its sigma passes
// estimator.valid_sigma_m (est_valid = 0, empty estimate cells) and scores only the valid ticks.
TEST(RunReplay, AnEstimateBeyondTheCovarianceBoundIsInvalidAndNotScored) {
  const SimRun& s = sim_run();
  Dataset d = io::dataset_from_world(s.rec, &s.out);
  d.camera.clear();
  std::erase_if(d.ship_nav, [](const auto& x) { return x.m.t_s > 20.0; });
  const ReplayResult r = run_replay(s.sp, d);
  ASSERT_GT(r.steps.back().step.t_s, 40.0);
  int valid = 0;
  for (const auto& x : r.steps) {
    const auto& e = x.step.estimate;
    const double var = std::max(e.fused.P_p_m2(0, 0), e.fused.P_p_m2(1, 1));
    if (e.gps.initialised) {
      ASSERT_EQ(e.valid, var <= s.sp.estimator.valid_sigma_m * s.sp.estimator.valid_sigma_m) << x.step.t_s;
    }
    valid += e.valid;
  }
  EXPECT_FALSE(r.steps.back().step.estimate.valid);
  EXPECT_GT(valid, 150);
  EXPECT_EQ(r.scores.truth_ticks, valid);
  EXPECT_LT(r.scores.pos_rmse_NE_m.norm(), 100.0);
  const std::string csv = replay_csv(r);
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  std::vector<std::string> cells;
  std::size_t at = 0;
  for (std::size_t c; (c = last.find(',', at)) != std::string::npos; at = c + 1) cells.push_back(last.substr(at, c - at));
  ASSERT_GT(cells.size(), 10u);
  EXPECT_EQ(cells[8], "0");  // est_valid
  EXPECT_EQ(cells[9], "");   // est_n_m
}

// issue 19 item 8: a dataset with the ship's GPS/INS alone (what `import nmea` gives) replays the
// estimator alone and scores what the data allows: GPS NIS and, with truth, the estimate's
// errors; the controller's numbers are not available. Here from a simulated run's files without
// uav_nav.csv, detections.csv, commands.csv and events.csv.
TEST(RunReplay, ShipNavAloneReplaysTheEstimatorAndScoresWhatTheDataAllows) {
  const SimRun& s = sim_run();
  const fs::path dir = fs::temp_directory_path() / "ffibvs_replay_test_ship_only";
  fs::remove_all(dir);
  io::write_world_dataset(dir, s.rec, s.out, io::DatasetMeta{});
  for (const auto f : {io::logfmt::kUavNavFile, io::logfmt::kDetectionsFile, io::logfmt::kCommandsFile,
                       io::logfmt::kEventsFile})
    fs::remove(dir / f);
  EXPECT_THROW(io::read_dataset(dir), InputError);  // the default still needs uav_nav.csv
  const Dataset d = io::read_dataset(dir, io::DatasetNeeds{false, false});
  fs::remove_all(dir);
  ASSERT_FALSE(d.has_uav_nav);
  ASSERT_FALSE(d.has_detections);
  ASSERT_TRUE(d.has_ship_nav);
  const ReplayResult r = run_replay(s.sp, d);
  const Scores& sc = r.scores;
  EXPECT_TRUE(sc.estimator_only);
  EXPECT_EQ(sc.mode(), "estimator_only");
  EXPECT_EQ(sc.gps.updates, static_cast<int>(d.ship_nav.size()) - 1);  // the first initialises
  EXPECT_EQ(sc.camera.updates, 0);
  ASSERT_GT(sc.truth_ticks, 100);
  EXPECT_LT(sc.vel_rmse_NE_mps.norm(), 1.0);
  EXPECT_LT(sc.pos_rmse_NE_m.norm(), 5.0);
  // The GPS filter does not depend on the UAV, the camera or the controller: its estimate is the
  // full replay's, bit for bit, at every tick.
  const ReplayResult full = run_replay(s.sp, io::dataset_from_world(s.rec, &s.out));
  ASSERT_EQ(full.steps.size(), r.steps.size());
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const auto &a = r.steps[k].step.estimate.gps, &b = full.steps[k].step.estimate.gps;
    ASSERT_EQ(a.initialised, b.initialised) << k;
    ASSERT_EQ(a.estimate.p_NE_m, b.estimate.p_NE_m) << k;
    ASSERT_EQ(a.estimate.v_NE_mps, b.estimate.v_NE_mps) << k;
  }
  EXPECT_TRUE(std::isnan(sc.time_in_state_s[0]));
  EXPECT_TRUE(std::isnan(sc.t_landing_state_s));
  EXPECT_EQ(sc.commands_compared, 0);
  for (const auto& x : r.steps) ASSERT_EQ(x.step.command_W, Vec4::Zero());  // nothing to steer
  const std::string j = scores_json({sc});
  EXPECT_NE(j.find("\"mode\": \"estimator_only\""), std::string::npos);
  EXPECT_NE(batch_csv({sc, sc}).find(",estimator_only,"), std::string::npos);
  // The same replay from the in-memory dataset gives the same estimates (the files are exact).
  Dataset m = io::dataset_from_world(s.rec, &s.out);
  m.uav_nav.clear();
  m.camera.clear();
  m.commands.clear();
  const ReplayResult rm = run_replay(s.sp, m);
  ASSERT_EQ(rm.steps.size(), r.steps.size());
  EXPECT_EQ(rm.scores.pos_rmse_NE_m, sc.pos_rmse_NE_m);
  // Ours estimates the pad relative to the UAV: without UAV navigation it is refused, saying why.
  stack::StackParams deck = s.sp;
  deck.estimator_model = stack::EstimatorModel::Deck;
  try {
    run_replay(deck, d);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ffibvs import px4 --uav"), std::string::npos) << e.what();
  }
}

// Estimator-only replay (for tuning): the same estimates as the full replay, every update's NIS,
// and a different estimator setting changes the NIS.
TEST(RunEstimatorOnly, MatchesFullReplayAndSeesNoiseSettings) {
  const SimRun& s = sim_run();
  const Dataset d = io::dataset_from_world(s.rec, &s.out);
  const ReplayResult full = run_replay(s.sp, d);
  const EstimatorReplay e = run_estimator_only(s.sp, s.sp.estimator, d);
  ASSERT_EQ(e.ticks.size(), full.steps.size());
  for (std::size_t k = 0; k < e.ticks.size(); ++k) {
    ASSERT_EQ(e.ticks[k].est.valid, full.steps[k].step.estimate.valid);
    ASSERT_EQ(e.ticks[k].est.fused.v_NE_mps, full.steps[k].step.estimate.fused.v_NE_mps);
  }
  EXPECT_EQ(static_cast<int>(e.gps_nis.size()), full.scores.gps.updates);
  EXPECT_EQ(static_cast<int>(e.camera_nis.size()), full.scores.camera.updates);
  EXPECT_DOUBLE_EQ(e.gps.mean, full.scores.gps.mean);
  EXPECT_DOUBLE_EQ(e.vel_rmse_NE_mps.x(), full.scores.vel_rmse_NE_mps.x());
  estimation::EstimatorParams bigger = s.sp.estimator;
  bigger.gps.r_vel_m2s2 *= 100.0;  // 10x the velocity noise std: the GPS NIS must fall
  const EstimatorReplay b = run_estimator_only(s.sp, bigger, d);
  EXPECT_LT(b.gps.mean, 0.5 * e.gps.mean);
}

TEST(RunReplay, GridTicksMatchWorldTicks) {
  const SimRun& s = sim_run();
  Dataset d = io::dataset_from_world(s.rec, &s.out);
  ReplayOptions o;
  o.ticks = TickSource::Grid;
  o.t_end_s = s.rec.ticks.back().t_s;
  const std::vector<double> t = replay_ticks(d, o);
  ASSERT_EQ(t.size(), s.rec.ticks.size());
  for (std::size_t k = 0; k < t.size(); ++k) EXPECT_EQ(t[k], s.rec.ticks[k].t_s);
  d.commands.clear();
  o.ticks = TickSource::Logged;
  EXPECT_THROW(replay_ticks(d, o), std::invalid_argument);
}

// Without an end time, grid ticks run to the first tick at or after the last reception (which may
// fall between ticks), so the last measurement reaches the stack.
TEST(RunReplay, GridTicksWithoutEndCoverTheLastReception) {
  const SimRun& s = sim_run();
  Dataset d = io::dataset_from_world(s.rec, &s.out);
  ReplayOptions o;
  o.ticks = TickSource::Grid;
  const double last = d.last_rx_s();
  const std::vector<double> t = replay_ticks(d, o);
  ASSERT_FALSE(t.empty());
  EXPECT_GE(t.back(), last - stack::kFeedTolerance_s);
  EXPECT_LT(t.back(), last + 1.0 / o.control_rate_hz);
  if (t.size() >= 2) {
    EXPECT_LT(t[t.size() - 2], last - stack::kFeedTolerance_s);
  }
}

TEST(ReplayOptions, ValidateNamesKey) {
  const auto key_of = [](ReplayOptions o) {
    try {
      o.validate("replay");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string();
  };
  ReplayOptions o;
  o.control_rate_hz = 0.0;
  EXPECT_EQ(key_of(o), "replay.control_rate_hz");
  o = {};
  o.band_probability = 1.0;
  EXPECT_EQ(key_of(o), "replay.band_probability");
  o = {};
  o.t_end_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(key_of(o), "replay.t_end_s");
  o = {};
  o.max_span_s = 0.0;
  EXPECT_EQ(key_of(o), "replay.max_span_s");
  o = {};
  o.max_gap_s = std::nan("");
  EXPECT_EQ(key_of(o), "replay.max_gap_s");
}

// Grid ticks are bounded (issue 17 item 1): a reception far after the others, or a log spanning
// more than max_span_s, is refused naming the stream and the row, before any tick is made.
TEST(RunReplay, GridTicksRefuseAGapOrASpanBeyondTheBounds) {
  const SimRun& s = sim_run();
  Dataset d = io::dataset_from_world(s.rec, &s.out);
  ReplayOptions o;
  o.ticks = TickSource::Grid;
  EXPECT_NO_THROW((void)replay_ticks(d, o));  // a real run is within the defaults
  const auto message = [&](const Dataset& x, const ReplayOptions& opt) {
    try {
      (void)replay_ticks(x, opt);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Dataset far = d;
  far.ship_nav.push_back(far.ship_nav.back());
  far.ship_nav.back().m.t_s = far.ship_nav.back().t_rx_s = 1e5;
  const std::string row = "ship_nav.csv row " + std::to_string(far.ship_nav.size()) + " (t_rx_s = 100000)";
  std::string m = message(far, o);
  EXPECT_NE(m.find(row + ": "), std::string::npos) << m;
  EXPECT_NE(m.find("more than max_gap_s = 60 s"), std::string::npos) << m;
  o.max_gap_s = 1e6;
  m = message(far, o);
  EXPECT_NE(m.find(row + ": the log spans 100000 s from t = 0, more than max_span_s = 14400 s"), std::string::npos) << m;
  // A first measurement long after t = 0 is a gap too.
  Dataset late = d;
  late.uav_nav.clear();
  late.camera.clear();
  for (auto& x : late.ship_nav) x.m.t_s += 100.0, x.t_rx_s += 100.0;
  ReplayOptions grid;
  grid.ticks = TickSource::Grid;
  m = message(late, grid);
  EXPECT_NE(m.find("ship_nav.csv row 1 "), std::string::npos) << m;
  EXPECT_NE(m.find("without any measurement since t = 0"), std::string::npos) << m;
}

TEST(ReplayCsv, HeaderAndRowWidth) {
  const SimRun& s = sim_run();
  const ReplayResult r = run_replay(s.sp, io::dataset_from_world(s.rec, &s.out));
  const std::string csv = replay_csv(r);
  std::size_t lines = 0, pos = 0;
  while ((pos = csv.find('\n', pos)) != std::string::npos) ++lines, ++pos;
  EXPECT_EQ(lines, r.steps.size() + 1);
  const std::string first = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(static_cast<std::size_t>(std::count(first.begin(), first.end(), ',')) + 1,
            io::logfmt::kReplayColumns.size());
  const std::string row = csv.substr(first.size() + 1, csv.find('\n', first.size() + 1) - first.size() - 1);
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), std::count(first.begin(), first.end(), ','));
}

// Ours (configs/ours_ss4.toml: the deck estimator on the paper's world), one simulated landing
// replayed from its record: the deck keys are scored against the sim's truth, and the forecast
// beats the baselines at h = 2 s; the paper's stack on the same log has no deck keys.
/// One ours_ss4 landing (seed 9000), simulated once for the tests below.
const SimRun& ours_run() {
  static const SimRun r = [] {
    const io::Config c = io::Config::load(fs::path(FFIBVS_SOURCE_DIR) / "configs" / "ours_ss4.toml");
    SimRun s;
    s.sp = io::read_stack_params(c);
    s.wp = io::read_world_params(c);
    s.out = sim::run_world(s.sp, s.wp, 9000, &s.rec);
    return s;
  }();
  return r;
}

TEST(RunReplay, OursSs4LandingScoresTheDeckForecastAgainstTruth) {
  const SimRun& run = ours_run();
  const stack::StackParams& sp = run.sp;
  ASSERT_EQ(sp.estimator_model, stack::EstimatorModel::Deck);
  const Dataset d = io::dataset_from_world(run.rec, &run.out, "ours_ss4_9000");
  const ReplayResult r = run_replay(sp, d);
  const Scores& s = r.scores;
  ASSERT_TRUE(s.deck_active);
  ASSERT_TRUE(s.deck_has_truth);
  for (std::size_t i = 0; i < kDeckForecastHorizons_s.size(); ++i) {
    SCOPED_TRACE(i);
    const DeckForecastScore& f = s.deck_forecast[i];
    EXPECT_GT(f.ticks, 100);
    EXPECT_GT(f.rmse_m, 0.0);
    EXPECT_LT(f.rmse_m, f.persistence_rmse_m);  // the forecast knows more than "no motion"
    EXPECT_GE(f.coverage_95, 0.8);  // a 95 % interval near its name (0.97 / 0.98 / 0.96 here)
    EXPECT_LE(f.coverage_95, 1.0);
  }
  // Issue 18's target on model A: at 2 s at most 0.3 x the constant-velocity baseline (0.08 here).
  EXPECT_LT(s.deck_forecast[1].rmse_m, 0.3 * s.deck_forecast[1].const_velocity_rmse_m);
  // The horizons shrink the scored set (t + h inside the log).
  EXPECT_GT(s.deck_forecast[0].ticks, s.deck_forecast[2].ticks);
  EXPECT_GT(s.deck_attitude_ticks, 100);
  // With the INS/MRU attitude (in memory: dataset_from_world keeps it): 0.07 / 0.10 deg here.
  EXPECT_LT(s.deck_roll_rmse_deg, 0.5);
  EXPECT_LT(s.deck_pitch_rmse_deg, 0.5);
  EXPECT_GT(s.deck_vd_ticks, 100);
  EXPECT_LT(s.deck_vd_rmse_mps, 0.2);
  const std::string j = scores_json({s});
  EXPECT_NE(j.find("\"deck_forecast\": {"), std::string::npos);
  // The same log through the paper's stack: no deck estimator, no deck keys.
  const Scores paper = run_replay(stack::StackParams{}, d).scores;
  EXPECT_FALSE(paper.deck_active);
  for (const char* k : {"\"deck_forecast\"", "\"deck_attitude_rmse_deg\"", "\"deck_vd\""})
    EXPECT_EQ(scores_json({paper}).find(k), std::string::npos) << k;
}

// Issue 18 item 1: ship_nav.csv carries the deck INS/MRU's roll and pitch, so a replay of an ours
// dataset from its files gives the simulation's deck estimate at every tick, bit for bit (it
// estimated the attitude from the camera alone before: replayed roll rmse 1.45 deg against 0.067
// deg in memory). The same files without the two columns (a file of the old format) give another
// estimate: the check can fail.
TEST(RunReplay, OursSs4DatasetFilesReproduceTheSimulatedDeckEstimate) {
  const SimRun& run = ours_run();
  ASSERT_GT(run.rec.ticks.size(), 100u);
  const fs::path dir = fs::temp_directory_path() / "ffibvs_replay_test_ours_ins";
  fs::remove_all(dir);
  io::write_world_dataset(dir, run.rec, run.out, io::DatasetMeta{});
  const Dataset d = io::read_dataset(dir);
  // The INS attitude round-trips exactly (17 digits), the sim fills every sample (INS enabled).
  ASSERT_EQ(d.ship_nav.size(), run.rec.ship_nav.size());
  int ins_samples = 0;
  for (std::size_t i = 0; i < d.ship_nav.size(); ++i) {
    const auto& a = d.ship_nav[i].m;
    const auto& b = run.rec.ship_nav[i].m;
    ASSERT_EQ(std::isnan(a.roll_rad), std::isnan(b.roll_rad)) << "row " << i;
    if (std::isnan(b.roll_rad)) continue;
    ASSERT_EQ(a.roll_rad, b.roll_rad) << "row " << i;
    ASSERT_EQ(a.pitch_rad, b.pitch_rad) << "row " << i;
    ++ins_samples;
  }
  EXPECT_EQ(ins_samples, static_cast<int>(d.ship_nav.size()));

  const ReplayResult r = run_replay(run.sp, d);
  ASSERT_EQ(r.steps.size(), run.rec.ticks.size());
  int attitude_ticks = 0;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const stack::StackStep& a = r.steps[k].step;
    const stack::StackStep& b = run.rec.ticks[k].step;
    ASSERT_TRUE(a.deck_active);
    ASSERT_EQ(a.deck.attitude_valid, b.deck.attitude_valid) << "tick " << k;
    ASSERT_EQ(a.deck.roll_rad, b.deck.roll_rad) << "tick " << k;
    ASSERT_EQ(a.deck.pitch_rad, b.deck.pitch_rad) << "tick " << k;
    ASSERT_EQ(a.deck.d_pad_m, b.deck.d_pad_m) << "tick " << k;
    attitude_ticks += a.deck.attitude_valid;
  }
  EXPECT_GT(attitude_ticks, 100);
  EXPECT_EQ(r.scores.state_mismatches, 0);
  EXPECT_EQ(r.scores.command_max_abs_diff.maxCoeff(), 0.0);
  EXPECT_LT(r.scores.deck_roll_rmse_deg, 0.5);  // with the INS (0.07 deg in memory)

  // The old format: the two columns cut off the same file.
  {
    std::ifstream in(dir / io::logfmt::kShipNavFile);
    std::string text, line;
    while (std::getline(in, line)) {
      for (int k = 0; k < 2; ++k) line.erase(line.rfind(','));
      text += line + '\n';
    }
    in.close();
    std::ofstream(dir / io::logfmt::kShipNavFile, std::ios::binary) << text;
  }
  const Dataset old = io::read_dataset(dir);
  fs::remove_all(dir);
  ASSERT_EQ(old.ship_nav.size(), d.ship_nav.size());
  for (const auto& x : old.ship_nav) ASSERT_TRUE(std::isnan(x.m.roll_rad) && std::isnan(x.m.pitch_rad));
  const ReplayResult o = run_replay(run.sp, old);
  int differ = 0;
  for (std::size_t k = 0; k < o.steps.size() && k < run.rec.ticks.size(); ++k)
    differ += o.steps[k].step.deck.roll_rad != run.rec.ticks[k].step.deck.roll_rad;
  EXPECT_GT(differ, 100);
  EXPECT_GT(o.scores.deck_roll_rmse_deg, r.scores.deck_roll_rmse_deg);
}

// The fused pad estimate's NEES (scores' nees_mean), closed form: per axis (dp, dv) through
// [[P_p, P_pv], [P_pv, P_v]]; a degenerate axis gives NaN.
TEST(PadNees, ClosedFormAndDegenerateCovariance) {
  estimation::PadEstimate e;
  e.p_NE_m = Vec2(2.0, 0.0);
  e.v_NE_mps = Vec2(0.0, 1.0);
  e.P_p_m2 = Eigen::Matrix2d::Identity() * 4.0;
  e.P_v_m2s2 = Eigen::Matrix2d::Identity();
  e.P_pv_m2s = Eigen::Matrix2d::Zero();
  EXPECT_DOUBLE_EQ(replay::pad_nees(e, Vec2::Zero(), Vec2::Zero()), 2.0);  // 2^2/4 + 1^2/1
  // Correlated axis: north with P_pv = 1 (det 4*1 - 1 = 3): x = (2, 0) -> x^T P^-1 x = 4 * 1/3.
  e.P_pv_m2s(0, 0) = 1.0;
  EXPECT_NEAR(replay::pad_nees(e, Vec2::Zero(), Vec2::Zero()), 4.0 / 3.0 + 1.0, 1e-12);
  e.P_v_m2s2(1, 1) = 0.0;  // east velocity variance 0: not positive definite
  EXPECT_TRUE(std::isnan(replay::pad_nees(e, Vec2::Zero(), Vec2::Zero())));
}

}  // namespace
}  // namespace ffibvs::replay
