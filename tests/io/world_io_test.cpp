// The simulator's files (lib/io/world_io, dataset_writer; lib/sim/synth, recorded_motion):
//  - configs/paper_ss4, ss4_waves, ss5_8mps load with no unknown key and run a short landing;
//  - model C: a track written from model A at 10 Hz (synth -> ship_track.csv -> reader) reproduces
//    model A's deck motion within the interpolation error bounds derived below, in the
//    interpolant and inside the world's plant;
//  - the ship-track reader rejects empty cells, non-numbers, missing columns and time going
//    backwards, naming file, line and column;
//  - determinism: the same seed writes byte-identical dataset files, another seed does not;
//  - synth draws the same ship GPS/INS samples (errors, losses, delivery ticks) as the world;
//  - datasets are written under .partial and renamed; an existing dataset is never overwritten;
//  - validate() keys of the new parameters.
#include <limits>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "../formats/input_error.hpp"
#include "io/config.hpp"
#include "io/dataset_writer.hpp"
#include "formats/log_format.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "sim/synth.hpp"

using namespace ffibvs;
using namespace ffibvs::sim;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = FFIBVS_SOURCE_DIR;

/// A fresh, empty scratch directory for one test.
fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ffibvs_test_io_world_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& f, const std::string& text) {
  std::ofstream(f, std::ios::binary) << text;
}

using ffibvs::test::input_error;

WorldParams short_world(double timeout_s) {
  WorldParams w;
  w.timeout_s = timeout_s;
  return w;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Configs

TEST(WorldConfigs, PaperAndSeaStateConfigsLoadAndRunAShortLanding) {
  for (const char* name : {"paper_ss4", "ss4_waves", "ss5_8mps"}) {
    SCOPED_TRACE(name);
    const io::Config c = io::Config::load(kSource / "configs" / (std::string(name) + ".toml"));
    const stack::StackParams sp = io::read_stack_params(c);
    WorldParams wp = io::read_world_params(c);
    c.touch("demo");
    c.touch("scenario");
    EXPECT_NO_THROW(c.reject_unknown());
    EXPECT_EQ(wp.ship_model, std::string(name) == "paper_ss4" ? ShipModel::TableA : ShipModel::WavesB);
    EXPECT_DOUBLE_EQ(wp.p_start_from_pad_W_m.head<2>().norm(), std::hypot(48.0, 48.0));  // 67.9 m
    EXPECT_DOUBLE_EQ(wp.p_start_from_pad_W_m.z(), -16.2);
    wp.timeout_s = 4.0;
    const WorldOutcome o = run_world(sp, wp, 1);
    EXPECT_EQ(o.termination, Termination::Timeout);
    EXPECT_EQ(o.ticks, 41);  // t = 0, 0.1, ..., 4.0
    EXPECT_GT(o.ship_samples_delivered, 30);
  }
  // The sea states differ where they should.
  const auto b = [](const char* n) {
    return io::read_world_params(io::Config::load(kSource / "configs" / n)).ship_b;
  };
  EXPECT_DOUBLE_EQ(b("ss4_waves.toml").speed_mps, 5.14);
  EXPECT_DOUBLE_EQ(b("ss5_8mps.toml").speed_mps, 8.0);
  EXPECT_DOUBLE_EQ(b("ss4_waves.toml").sea.hs_m, 1.88);
  EXPECT_DOUBLE_EQ(b("ss5_8mps.toml").sea.hs_m, 3.25);
}

TEST(WorldConfigs, PaperSeed9957RunsPastTheDeckPlaneSweepingUpThroughTheUav) {
  // paper_ss4 seed 9957: 20 ms after the start, 68 m from the pad, the infinite deck plane sweeps
  // up through two of the UAV's legs, the second with a root function that round-off holds at
  // exactly 0; CVODE reported that rising crossing and then stopped the run with CV_ILL_INPUT
  // ("root found at and very near t"). Only falling crossings are events now; the run goes on to
  // its touchdown (157.4 s, in Hold).
  const io::Config c = io::Config::load(kSource / "configs" / "paper_ss4.toml");
  WorldOutcome o;
  ASSERT_NO_THROW(o = run_world(io::read_stack_params(c), io::read_world_params(c), 9957));
  EXPECT_EQ(o.termination, Termination::Touchdown);
  EXPECT_GT(o.t_end_s, 100.0);
}

TEST(WorldConfigs, PaperSeedsWhoseFallingPlaneCrossingCvodeRefusedToRestartFromRunOn) {
  // Found by the 10^5-landing Slurm campaign (reports/cluster): 8 seeds of paper_ss4 stopped at
  // t < 0.13 s with CV_ILL_INPUT ("root found at and very near t") on restarting after a falling
  // crossing of the deck's plane far outside the deck (not a contact); seed 38212 at 21 us. The
  // plant re-initialises CVODE at the same (t, y) and goes on: it lands (93 s, error 0.40 m).
  const io::Config c = io::Config::load(kSource / "configs" / "paper_ss4.toml");
  WorldOutcome o;
  ASSERT_NO_THROW(o = run_world(io::read_stack_params(c), io::read_world_params(c), 38212));
  EXPECT_EQ(o.termination, Termination::Touchdown);
  EXPECT_GT(o.t_end_s, 10.0);
}

TEST(WorldConfigs, OursConfigsAreTheirWorldWithTheOursStackAndLand) {
  // configs/ours_X.toml = base [X.toml, stacks/ours.toml]: the world of X, the stack of ours; on
  // fixed seeds each lands softly in the terminal phase (the acceptance study over 1000 seeds is
  // reports/ours_vs_paper).
  for (const auto& [world, ours] : {std::pair{"paper_ss4", "ours_ss4"}, {"ss4_waves", "ours_ss4_waves"},
                                    {"ss5_8mps", "ours_ss5_8mps"}}) {
    SCOPED_TRACE(ours);
    const io::Config c = io::Config::load(kSource / "configs" / (std::string(ours) + ".toml"));
    const stack::StackParams sp = io::read_stack_params(c);
    const WorldParams wp = io::read_world_params(c);
    const WorldParams paper_world = io::read_world_params(io::Config::load(kSource / "configs" / (std::string(world) + ".toml")));
    EXPECT_EQ(sp.estimator_model, stack::EstimatorModel::Deck);
    EXPECT_TRUE(sp.terminal_enabled);
    EXPECT_EQ(sp.mission.final_ibvs_level, 1);
    EXPECT_EQ(wp.ship_model, paper_world.ship_model);
    EXPECT_EQ(wp.p_start_from_pad_W_m, paper_world.p_start_from_pad_W_m);
    EXPECT_EQ(wp.timeout_s, paper_world.timeout_s);
    for (std::uint64_t seed : {9000u, 9001u}) {
      const WorldOutcome o = run_world(sp, wp, seed);
      EXPECT_TRUE(o.success) << "seed " << seed;
      EXPECT_EQ(o.termination, Termination::Touchdown);
      EXPECT_TRUE(o.in_landing_state);
      EXPECT_LE(std::abs(o.td.vz_rel_mps), 1.0);
      EXPECT_LE(o.td.error_m, 0.5);
      EXPECT_GE(o.commits, 1);           // it landed from a committed descent
      EXPECT_LE(o.wave_offs, o.commits);  // each wave-off ends a commit
    }
  }
  // The paper's stack has no terminal phase: nothing to count.
  const io::Config paper = io::Config::load(kSource / "configs" / "paper_ss4.toml");
  WorldParams wp = io::read_world_params(paper);
  wp.timeout_s = 20.0;
  const WorldOutcome o = run_world(io::read_stack_params(paper), wp, 9000);
  EXPECT_EQ(o.commits, 0);
  EXPECT_EQ(o.wave_offs, 0);
}

TEST(WorldConfigs, OursWithTheShipGpsLostFliesTheMeasuredPadWhenTheCameraGoesNearTheDeck) {
  // configs/faults/ship_gps_lost_landing.toml under ours: camera-only from IBVS 1 on. On these
  // seeds the camera's pose goes in the last half metre; the deck estimator's free prediction then
  // ran away (the commanded velocity reached 14 m/s) and each landed off the pad at ~3 m/s until
  // the terminal phase flew the pad's constant-velocity extrapolation instead
  // (stack.terminal.pad_hold_after_s, docs/terminal-phase.md "When nothing measures the pad").
  const io::Config c = io::Config::load(kSource / "configs" / "faults" / "ship_gps_lost_landing.toml",
                                        {kSource / "configs" / "stacks" / "ours.toml"});
  const stack::StackParams sp = io::read_stack_params(c);
  const WorldParams wp = io::read_world_params(c);
  EXPECT_EQ(sp.terminal.pad_hold_after_s, 0.15);
  stack::StackParams no_hold = sp;
  no_hold.terminal.pad_hold_after_s = std::numeric_limits<double>::infinity();
  for (std::uint64_t seed : {20063u, 20221u, 20242u}) {
    SCOPED_TRACE(seed);
    const WorldOutcome o = run_world(sp, wp, seed);
    EXPECT_TRUE(o.success);
    EXPECT_EQ(o.termination, Termination::Touchdown);
    EXPECT_LE(std::abs(o.td.vz_rel_mps), 1.0);
    EXPECT_LE(o.td.error_m, 0.5);
    const WorldOutcome free = run_world(no_hold, wp, seed);
    EXPECT_FALSE(free.success);
    EXPECT_GT(std::abs(free.td.vz_rel_mps), 1.5);
  }
}

TEST(WorldConfigs, RecordedModelNeedsATrackFile) {
  const io::Config c = io::Config::parse("[world]\nship_model = \"recorded\"\n", "r.toml");
  const std::string m = input_error([&] { (void)io::read_world_params(c); });
  EXPECT_NE(m.find("world.ship_c.file"), std::string::npos) << m;
  const fs::path d = scratch("missing_track");
  const io::Config c2 = io::Config::parse("[world]\nship_model = \"recorded\"\n[world.ship_c]\nfile = \"nope.csv\"\n",
                                          (d / "r.toml").string());
  const std::string m2 = input_error([&] { (void)io::read_world_params(c2); });
  EXPECT_NE(m2.find("nope.csv"), std::string::npos) << m2;
}

TEST(WorldConfigs, ShipModelNamesReadBackAsTheirModel) {
  for (ShipModel m : {ShipModel::TableA, ShipModel::WavesB}) {
    const io::Config c =
        io::Config::parse("[world]\nship_model = \"" + std::string(io::ship_model_name(m)) + "\"\n", "m.toml");
    EXPECT_EQ(io::read_world_params(c).ship_model, m) << io::ship_model_name(m);
  }
  EXPECT_STREQ(io::ship_model_name(ShipModel::RecordedC), "recorded");  // the name the test above reads
  const std::string m = input_error(
      [] { (void)io::read_world_params(io::Config::parse("[world]\nship_model = \"tabel\"\n", "m.toml")); });
  EXPECT_NE(m.find("allowed one of table, waves, recorded"), std::string::npos) << m;
}

// ---------------------------------------------------------------------------------------------
// Model C

namespace {

/// sum_k A_k w_k^n over one DOF's Table-1 sinusoids: a bound on |d^n x / dt^n|.
double deriv_bound(const std::array<Sinusoid, 3>& s, int n) {
  double m = 0.0;
  for (const Sinusoid& c : s) m += c.amplitude * std::pow(2.0 * kPi / c.period_s, n);
  return m;
}

/// Writes model A (run seed `seed`) sampled at 10 Hz for `duration` s as ship_track.csv via synth
/// and reads it back: the path a recorded trial takes.
std::vector<ShipTrackSample> model_a_track(const WorldParams& w, std::uint64_t seed, double duration,
                                           const fs::path& dir) {
  const SynthRecord rec = run_synth(w, SynthParams{duration, 10.0}, seed);
  io::write_synth_dataset(dir, rec, io::DatasetMeta{"synth", "test", seed, "", ""}, io::SynthMeta{duration, "table"});
  return io::read_ship_track_csv(dir / io::logfmt::kShipTrackFile);
}

}  // namespace

TEST(RecordedShipMotion, TrackSampledAt10HzFromModelAReproducesItsDeckMotion) {
  const WorldParams w;  // Table 1, stern pad (-20, 0, -3) m, 5.14 m/s
  const std::uint64_t seed = 11;
  const double T = 60.0, h = 0.1;
  const fs::path dir = scratch("model_c") / "ds";
  const RecordedShipMotion c(model_a_track(w, seed, T, dir));
  ASSERT_EQ(c.size(), 601u);
  TableMotionParams a = w.ship_a;
  a.randomize_phases(stream_seed(seed, RandomStream::ShipPhases));
  const TableShipMotion ref(a);

  // Error bounds (M_n = sum A w^n over Table 1's sinusoids bounds the n-th derivative):
  //  position, cubic Hermite with exact slopes: |e| <= h^4/384 M4, |e'| <= sqrt(3)/216 h^3 M4;
  //  angles, cubic spline (interior, end effects decay as 0.27^k over k knots: 2 s skipped):
  //    |e| <= 5/384 h^4 M4, |e'| <= h^3/24 M4 (Hall & Meyer 1976);
  //  pad = p + R(angles) p_S: |e_pad| <= |e_p| + |p_S| sum|e_angle|;
  //  v_pad = v + R (omega x p_S), omega = T(angles) rates, rows of T have 1-norm <= 2:
  //    |e_vpad| <= |e_v| + |p_S| (2 sum|e_rate| + (2 sum M1_angle) sum|e_angle|).
  double ep = 0, ev = 0, ea = 0, er = 0, m1a = 0;
  for (int d = 0; d < kDofs; ++d) {
    const auto& s = a.dof[static_cast<std::size_t>(d)];
    if (d < kRoll) {
      ep += std::pow(h, 4) / 384.0 * deriv_bound(s, 4);
      ev += std::sqrt(3.0) / 216.0 * std::pow(h, 3) * deriv_bound(s, 4);
    } else {
      ea += 5.0 / 384.0 * std::pow(h, 4) * deriv_bound(s, 4);
      er += std::pow(h, 3) / 24.0 * deriv_bound(s, 4);
      m1a += deriv_bound(s, 1);
    }
  }
  const double arm = w.p_S_pad_m.norm();
  const double tol_pad = ep + arm * ea;
  const double tol_vpad = ev + arm * (2.0 * er + 2.0 * m1a * ea);
  // A linear interpolant's error (h^2/8 M2, roll alone, times the arm) would be ~20x tol_pad:
  // the test can tell a smooth interpolant from a crude one.
  EXPECT_GT(h * h / 8.0 * deriv_bound(a.dof[kRoll], 2) * arm, 10.0 * tol_pad);

  double max_dp = 0, max_dv = 0, max_da = 0;
  for (double t = 2.0; t <= T - 2.0; t += 0.0137) {
    const DeckState dc = deck_from_ship(c.state(t), w.p_S_pad_m);
    const DeckState da = deck_from_ship(ref.state(t), w.p_S_pad_m);
    max_dp = std::max(max_dp, (dc.p_W_pad_m - da.p_W_pad_m).norm());
    max_dv = std::max(max_dv, (dc.v_W_pad_mps - da.v_W_pad_mps).norm());
    max_da = std::max(max_da, std::abs(dc.attitude_rad.roll - da.attitude_rad.roll) +
                                  std::abs(dc.attitude_rad.pitch - da.attitude_rad.pitch) +
                                  std::abs(dc.attitude_rad.yaw - da.attitude_rad.yaw));
  }
  EXPECT_LE(max_dp, tol_pad) << "bound " << tol_pad;
  EXPECT_LE(max_dv, tol_vpad) << "bound " << tol_vpad;
  EXPECT_LE(max_da, ea);
  EXPECT_GT(max_dp, 0.0);  // it is an interpolant, not the closed form
  // At the samples the interpolant is exact (to the CSV's round trip).
  EXPECT_NEAR((c.state(30.0).p_W_m - ref.state(30.0).p_W_m).norm(), 0.0, 1e-12);
}

TEST(RecordedShipMotion, WorldUnderModelCFollowsTheTrack) {
  WorldParams w = short_world(20.0);
  const std::uint64_t seed = 4;
  const fs::path dir = scratch("model_c_world") / "ds";
  auto track = std::make_shared<const RecordedShipMotion>(model_a_track(w, seed, 25.0, dir));
  WorldParams wc = w;
  wc.ship_model = ShipModel::RecordedC;
  wc.ship_c = track;
  WorldPlant pa(w, seed), pc(wc, seed);
  for (double t = 1.0; t <= 20.0; t += 1.0) {
    pa.advance_to(t);
    pc.advance_to(t);
    EXPECT_LT((pc.deck().p_W_pad_m - pa.deck().p_W_pad_m).norm(), 2e-3) << t;
    EXPECT_NEAR(pc.deck().attitude_rad.roll, pa.deck().attitude_rad.roll, 1e-4) << t;
  }
  // The closed loop runs on it, and a track shorter than the timeout is refused.
  EXPECT_EQ(run_world(stack::StackParams{}, wc, seed).termination, Termination::Timeout);
  wc.timeout_s = 30.0;
  try {
    wc.validate("world");
    FAIL() << "a 25 s track for a 30 s run was accepted";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "world.ship_c.file");
  }
}

TEST(RecordedShipMotion, InterpolatesAcrossYawWrapAndValidates) {
  std::vector<ShipTrackSample> s(5);
  for (int i = 0; i < 5; ++i) {
    s[static_cast<std::size_t>(i)].t_s = 100.0 + i;  // any time origin
    s[static_cast<std::size_t>(i)].attitude_rad.yaw = wrap_pi(3.0 + 0.1 * i);  // crosses +pi
  }
  const RecordedShipMotion c(s);
  EXPECT_DOUBLE_EQ(c.duration_s(), 4.0);
  EXPECT_NEAR(c.state(1.5).attitude_rad.yaw, 3.15, 1e-9);  // linear data: the spline is exact
  EXPECT_NEAR(c.state(1.5).euler_rates_radps.z(), 0.1, 1e-9);
  s[3].t_s = s[2].t_s;
  try {
    RecordedShipMotion bad(s);
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "world.ship_c.samples[3].t_s");
  }
  s.resize(3);
  try {
    RecordedShipMotion bad(s);
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "world.ship_c.samples");
  }
}

TEST(ReadShipTrackCsv, RejectsBadCellsNamingFileLineAndColumn) {
  const fs::path d = scratch("track_csv");
  const std::string head = "t_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_rad\n";
  const std::string row1 = "0,0,0,0,5,0,0,0,0,0\n", row2 = "0.1,0.5,0,0,5,0,0,0,0,0\n",
                    row3 = "0.2,1,0,0,5,0,0,0,0,0\n", row4 = "0.3,1.5,0,0,5,0,0,0,0,0\n";
  const auto msg = [&](const std::string& name, const std::string& text) {
    write(d / name, text);
    return input_error([&] { (void)io::read_ship_track_csv(d / name); });
  };
  // Good file, columns in another order plus an extra one.
  write(d / "ok.csv", "extra,yaw_rad,pitch_rad,roll_rad,vd_mps,ve_mps,vn_mps,d_m,e_m,n_m,t_s\n"
                      "x,0.5,0,0,0,0,5,-3,0,0,0\nx,0.5,0,0,0,0,5,-3,0,0.5,0.1\n"
                      "x,0.5,0,0,0,0,5,-3,0,1,0.2\nx,0.5,0,0,0,0,5,-3,0,1.5,0.3\n");
  const auto ok = io::read_ship_track_csv(d / "ok.csv");
  ASSERT_EQ(ok.size(), 4u);
  EXPECT_DOUBLE_EQ(ok[2].p_W_m.x(), 1.0);
  EXPECT_DOUBLE_EQ(ok[2].p_W_m.z(), -3.0);
  EXPECT_DOUBLE_EQ(ok[2].attitude_rad.yaw, 0.5);

  std::string m = msg("empty.csv", head + row1 + "0.1,0.5,,0,5,0,0,0,0,0\n" + row3 + row4);
  EXPECT_NE(m.find("empty.csv:3"), std::string::npos) << m;
  EXPECT_NE(m.find("column 'e_m'"), std::string::npos) << m;
  EXPECT_NE(m.find("empty"), std::string::npos) << m;
  m = msg("text.csv", head + row1 + row2 + "0.2,1,0,0,5,0,0,0,0,abc\n" + row4);
  EXPECT_NE(m.find("text.csv:4"), std::string::npos) << m;
  EXPECT_NE(m.find("column 'yaw_rad'"), std::string::npos) << m;
  m = msg("trailing.csv", head + row1 + row2 + "0.2,1m,0,0,5,0,0,0,0,0\n" + row4);
  EXPECT_NE(m.find("column 'n_m'"), std::string::npos) << m;
  m = msg("back.csv", head + row1 + row2 + "0.05,1,0,0,5,0,0,0,0,0\n" + row4);
  EXPECT_NE(m.find("back.csv:4"), std::string::npos) << m;
  EXPECT_NE(m.find("column 't_s'"), std::string::npos) << m;
  m = msg("nocol.csv", "t_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad\n0,0,0,0,0,0,0,0,0\n");
  EXPECT_NE(m.find("yaw_rad"), std::string::npos) << m;
  EXPECT_NE(m.find("nocol.csv"), std::string::npos) << m;
  m = msg("short.csv", head + row1 + "0.1,0.5,0,0\n" + row3 + row4);
  EXPECT_NE(m.find("short.csv"), std::string::npos) << m;
  EXPECT_NE(m.find("3"), std::string::npos) << m;
  m = msg("few.csv", head + row1 + row2);
  EXPECT_NE(m.find("at least 4"), std::string::npos) << m;
}

// ---------------------------------------------------------------------------------------------
// Determinism, synth, atomic datasets

TEST(WriteWorldDataset, SameSeedWritesIdenticalFilesAndAnotherSeedDoesNot) {
  const fs::path d = scratch("determinism");
  const WorldParams w = short_world(30.0);
  const stack::StackParams sp{};
  const auto write_run = [&](std::uint64_t seed, const std::string& name) {
    WorldRecord rec;
    const WorldOutcome o = run_world(sp, w, seed, &rec);
    io::write_world_dataset(d / name, rec, o, io::DatasetMeta{"sim", "test", seed, "x.toml", "text"});
  };
  write_run(7, "a");
  write_run(7, "b");
  write_run(8, "c");
  for (const std::string_view f : {io::logfmt::kShipNavFile, io::logfmt::kUavNavFile, io::logfmt::kDetectionsFile,
                                   io::logfmt::kCommandsFile, io::logfmt::kEventsFile, io::logfmt::kTruthFile,
                                   io::logfmt::kTouchdownFile, io::logfmt::kMetaFile}) {
    SCOPED_TRACE(std::string(f));
    const std::string a = slurp(d / "a" / f);
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, slurp(d / "b" / f));
  }
  EXPECT_NE(slurp(d / "a" / io::logfmt::kShipNavFile), slurp(d / "c" / io::logfmt::kShipNavFile));
  EXPECT_NE(slurp(d / "a" / io::logfmt::kTruthFile), slurp(d / "c" / io::logfmt::kTruthFile));
  // Headers are the documented column lists.
  const std::string truth = slurp(d / "a" / io::logfmt::kTruthFile);
  EXPECT_EQ(truth.substr(0, truth.find('\n')).find("t_s,pad_n_m,pad_e_m,pad_d_m"), 0u);
}

TEST(RunSynth, ShipNavEqualsTheWorldsForTheSameSeed) {
  WorldParams w = short_world(40.0);
  w.link.loss_probability = 0.2;      // exercise the loss stream's alignment
  w.ship_nav.gps.rate_hz = 5.0;       // off the 10 Hz default
  w.link.latency_s = 0.13;            // delivery on the next control tick
  const std::uint64_t seed = 21;
  WorldRecord rec;
  const WorldOutcome o = run_world(stack::StackParams{}, w, seed, &rec);
  const SynthRecord s = run_synth(w, SynthParams{40.0, 10.0}, seed);
  std::size_t n = 0;
  for (const auto& m : s.ship_nav)
    if (m.t_delivered_s <= o.t_end_s) ++n;
  ASSERT_EQ(rec.ship_nav.size(), n);
  // 200 samples delivered by t = 40 s, 20 % lost: 160 +- 4 binomial sigmas (5.7 each).
  EXPECT_NEAR(static_cast<double>(n), 160.0, 4.0 * std::sqrt(200 * 0.2 * 0.8));
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = rec.ship_nav[i];
    const auto& b = s.ship_nav[i];
    EXPECT_EQ(a.t_delivered_s, b.t_delivered_s) << i;
    EXPECT_EQ(a.m.t_s, b.m.t_s) << i;
    EXPECT_EQ(a.m.p_W_m, b.m.p_W_m) << i;
    EXPECT_EQ(a.m.v_W_mps, b.m.v_W_mps) << i;
    EXPECT_EQ(a.m.heading_rad, b.m.heading_rad) << i;
  }
  // Truth at 10 Hz: the world's tick truth at the same times.
  ASSERT_GE(s.truth.size(), rec.ticks.size());
  for (std::size_t i = 0; i < rec.ticks.size(); i += 37) {
    EXPECT_EQ(s.truth[i].t_s, rec.ticks[i].t_s);
    EXPECT_EQ(s.truth[i].deck.p_W_pad_m, rec.ticks[i].deck.p_W_pad_m);
  }
}

TEST(WriteSynthDataset, WritesAtomicallyAndNeverOverwrites) {
  const fs::path d = scratch("synth_ds");
  WorldParams w;
  w.ship_model = ShipModel::WavesB;
  const SynthRecord s = run_synth(w, SynthParams{20.0, 5.0}, 3);
  EXPECT_EQ(s.truth.size(), 101u);
  io::write_synth_dataset(d / "ds", s, io::DatasetMeta{"synth", "test", 3, "c.toml", "cfg"},
                          io::SynthMeta{20.0, "waves"});
  EXPECT_FALSE(fs::exists(d / "ds.partial"));
  for (const std::string_view f : {io::logfmt::kShipNavFile, io::logfmt::kTruthFile, io::logfmt::kShipTrackFile,
                                   io::logfmt::kMetaFile})
    EXPECT_TRUE(fs::exists(d / "ds" / f)) << f;
  EXPECT_FALSE(fs::exists(d / "ds" / io::logfmt::kCommandsFile));
  const auto meta = nlohmann::json::parse(slurp(d / "ds" / io::logfmt::kMetaFile));
  EXPECT_EQ(meta["kind"], "synth");
  EXPECT_EQ(meta["seed"], 3);
  EXPECT_EQ(meta["ship_model"], "waves");
  EXPECT_EQ(meta["duration_s"], 20.0);
  // UAV truth columns are empty cells.
  const std::string truth = slurp(d / "ds" / io::logfmt::kTruthFile);
  const std::string row = truth.substr(truth.find('\n') + 1, truth.find('\n', truth.find('\n') + 1) - truth.find('\n') - 1);
  EXPECT_NE(row.find(",,,,,,,,,,"), std::string::npos) << row;
  // Never overwritten; a stale .partial of an interrupted run is replaced.
  EXPECT_NE(input_error([&] {
              io::write_synth_dataset(d / "ds", s, io::DatasetMeta{}, io::SynthMeta{});
            }).find("exists"),
            std::string::npos);
  fs::create_directories(d / "ds2.partial");
  write(d / "ds2.partial" / "junk", "x");
  io::write_synth_dataset(d / "ds2", s, io::DatasetMeta{}, io::SynthMeta{});
  EXPECT_FALSE(fs::exists(d / "ds2" / "junk"));
  EXPECT_FALSE(fs::exists(d / "ds2.partial"));
}

TEST(SynthParams, ValidateNamesTheKey) {
  const auto key_of = [](const SynthParams& p) {
    try {
      p.validate("synth");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string();
  };
  EXPECT_EQ(key_of(SynthParams{0.0, 10.0}), "synth.duration_s");
  EXPECT_EQ(key_of(SynthParams{10.0, -1.0}), "synth.truth_rate_hz");
  EXPECT_EQ(key_of(SynthParams{10.0, 10.0}), "");
  WorldParams w;
  w.ship_model = ShipModel::RecordedC;
  try {
    (void)run_synth(w, SynthParams{}, 1);
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "world.ship_c.file");
  }
}
