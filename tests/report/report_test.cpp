// write_report on a small simulated run made here through the library: every expected figure,
// each of its size and not blank (checked by scripts/plots/png_stats.py, independent of the
// plotting code), the paper's numbers beside ours, and clear errors for bad inputs.
#include "report/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "formats/log_format.hpp"
#include "io/config.hpp"
#include "io/dataset_writer.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"
#include "report/subprocess.hpp"
#include "sim/monte_carlo.hpp"
#include "test_util.hpp"

namespace ffibvs::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kDefaultConfig = FFIBVS_SOURCE_DIR "/configs/default.toml";

// A figure is blank when it is uniform (variance ~0) or holds only grey axes, ticks and text
// (no coloured pixel): empty axes measure variance ~0.0066 and coloured fraction 0, the
// report's figures variance > 0.014 and coloured fraction > 0.04.
constexpr double kMinVariance = 0.003;
constexpr double kMinColoredFraction = 0.01;

bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The search runs each candidate (a matplotlib import): do it once per process.
std::optional<PythonFound> python_or_skip_reason(std::string& reason) {
  static const PythonSearch s = [] {
    const char* path = std::getenv("PATH");
    const char* env = std::getenv("FFIBVS_PYTHON");
    return find_python({"", env ? env : "", path ? path : ""});
  }();
  if (!s.found) reason = s.error_message();
  return s.found;
}

#define REQUIRE_PYTHON(py)                                        \
  std::string skip_reason_;                                       \
  const auto py##_opt = python_or_skip_reason(skip_reason_);      \
  if (!py##_opt) GTEST_SKIP() << "no matplotlib: " << skip_reason_; \
  const PythonFound& py = *py##_opt

/// A small `ffibvs sim`-like output: 3 runs of the default (paper) scenario, run 0 recorded.
/// runs.csv and summary.json carry the columns and keys the sim verb writes (tools/verbs/sim.cpp);
/// the CLI test Report.Cli.SimEndToEnd covers the verb's own files.
fs::path make_sim_output(const fs::path& dir) {
  const io::Config c = io::Config::load(kDefaultConfig);
  const stack::StackParams sp = io::read_stack_params(c);
  const sim::WorldParams wp = io::read_world_params(c);
  const sim::MonteCarloResult mc = sim::run_monte_carlo(sp, wp, 3, 1, 1);
  std::string csv =
      "run,seed,termination,success,touchdown,in_landing_state,t_end_s,t_touchdown_s,"
      "touchdown_x_D_m,touchdown_y_D_m,touchdown_error_m,vz_rel_mps,holds,risings,resets\n";
  char buf[512];
  for (std::size_t i = 0; i < mc.outcomes.size(); ++i) {
    const auto& r = mc.outcomes[i];
    std::snprintf(buf, sizeof buf, "%zu,%llu,%s,%d,%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d,%d\n", i,
                  static_cast<unsigned long long>(r.seed), sim::to_string(r.termination), r.success, r.touchdown,
                  r.in_landing_state, r.t_end_s, r.touchdown ? r.td.t_s : NAN,
                  r.touchdown ? r.td.touchdown_D_m.x() : NAN, r.touchdown ? r.td.touchdown_D_m.y() : NAN,
                  r.touchdown ? r.td.error_m : NAN, r.touchdown ? r.td.vz_rel_mps : NAN, r.holds, r.risings,
                  r.resets);
    csv += buf;
  }
  fs::create_directories(dir);
  io::write_file_atomic(dir / "runs.csv", csv);
  sim::WorldRecord rec;
  const sim::WorldOutcome r0 = sim::run_world(sp, wp, 1, &rec);
  io::write_world_dataset(dir / "run_0000", rec, r0,
                          io::DatasetMeta{"sim", "test", 1, kDefaultConfig, read_text(kDefaultConfig)});
  const auto& m = mc.summary;
  const auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j{{"runs", m.runs}, {"successes", m.successes}, {"success_rate", m.success_rate},
         {"touchdowns", m.touchdowns}, {"touchdowns_in_landing_state", m.touchdowns_in_landing},
         {"sea", m.sea}, {"deck_collisions", m.deck_collisions}, {"timeouts", m.timeouts},
         {"touchdown_error_mean_m", num(m.touchdown_error_mean_m)}, {"touchdown_error_std_m", num(m.touchdown_error_std_m)},
         {"touchdown_error_max_m", num(m.touchdown_error_max_m)},
         {"touchdown_vz_rel_max_mps", num(m.touchdown_vz_rel_max_mps)},
         {"mean_time_to_land_s", num(m.mean_time_to_land_s)}, {"sim_seconds", m.sim_seconds},
         {"wall_seconds", m.wall_seconds}, {"realtime_factor", m.realtime_factor}, {"seed", 1},
         {"config_file", kDefaultConfig}, {"tool_version", "test"}};
  io::write_file_atomic(dir / "summary.json", j.dump(2));
  return dir;
}

/// Pixel statistics of PNG files, by file name, from scripts/plots/png_stats.py.
std::map<std::string, json> png_stats(const PythonFound& py, const fs::path& dir, const std::vector<std::string>& files) {
  std::vector<std::string> argv{py.path, (default_plots_dir() / "png_stats.py").string()};
  for (const auto& f : files) argv.push_back((dir / f).string());
  const ProcessResult r = run_process(argv);
  EXPECT_TRUE(r.ok()) << r.status_text() << "\n" << r.err;
  std::map<std::string, json> out;
  if (!r.ok()) return out;
  const json parsed = json::parse(r.out);  // named: a range-for over a temporary's member dangles
  for (const auto& s : parsed.at("files"))
    out[fs::path(s.at("file").get<std::string>()).filename().string()] = s;
  return out;
}

// Expected figures and their sizes in pixels.
const std::map<std::string, std::pair<int, int>> kRunFigures{
    {"ship_motion.png", {900, 720}}, {"altitude.png", {900, 450}},     {"horizontal_error.png", {900, 560}},
    {"timeline.png", {900, 450}},    {"ship_velocity.png", {900, 560}}, {"nis.png", {900, 560}}};
const std::map<std::string, std::pair<int, int>> kMonteCarloFigures{{"touchdowns.png", {720, 720}},
                                                                    {"histograms.png", {900, 640}}};

void expect_figures(const PythonFound& py, const ReportResult& r, const fs::path& out,
                    std::map<std::string, std::pair<int, int>> expected) {
  std::vector<std::string> names;
  for (const auto& f : r.figures) names.push_back(f.file);
  for (const auto& [name, size] : expected)
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name << " not in the report";
  EXPECT_EQ(names.size(), expected.size());
  const auto stats = png_stats(py, out, names);
  for (const auto& [name, size] : expected) {
    ASSERT_TRUE(stats.count(name)) << name;
    const json& s = stats.at(name);
    EXPECT_EQ(s.at("width").get<int>(), size.first) << name;
    EXPECT_EQ(s.at("height").get<int>(), size.second) << name;
    EXPECT_GT(s.at("variance").get<double>(), kMinVariance) << name << " is blank";
    EXPECT_GT(s.at("colored_fraction").get<double>(), kMinColoredFraction) << name << " has no data drawn";
  }
  const std::string md = read_text(r.markdown);
  for (const auto& f : r.figures) EXPECT_TRUE(contains(md, "](" + f.file + ")")) << f.file << " not linked";
}

TEST(PngStats, BlankAndEmptyAxesFiguresFailTheCheck) {
  // The check must be able to fail: a uniform PNG and a figure with empty axes are rejected.
  REQUIRE_PYTHON(py);
  const auto d = test::scratch_dir();
  const ProcessResult r = run_process(
      {py.path, "-c",
       "import sys, matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot as plt\n"
       "f = plt.figure(figsize=(9, 4.5), dpi=100); f.savefig(sys.argv[1] + '/white.png')\n"
       "f = plt.figure(figsize=(9, 4.5), dpi=100); f.subplots(2, 1); f.savefig(sys.argv[1] + '/axes.png')\n",
       d.string()});
  ASSERT_TRUE(r.ok()) << r.err;
  const auto s = png_stats(py, d, {"white.png", "axes.png"});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.at("white.png").at("width").get<int>(), 900);
  EXPECT_EQ(s.at("white.png").at("height").get<int>(), 450);
  EXPECT_LT(s.at("white.png").at("variance").get<double>(), kMinVariance);
  EXPECT_LT(s.at("axes.png").at("colored_fraction").get<double>(), kMinColoredFraction);
}

TEST(WriteReport, SweepHasHeatMapsAndTheCellsTable) {
  // A sweep.json written here by hand (docs/sweep.md): a 2 x 2 x 2 grid, so the third axis gives
  // two panels per heat map; cell i has i + 1 successes in 8 runs.
  REQUIRE_PYTHON(py);
  const auto d = test::scratch_dir();
  const fs::path run = d / "sweep";
  fs::create_directories(run);
  json sw{{"sweep_file", "s.toml"}, {"base", "/b.toml"}, {"form", "grid"}, {"runs", 8}, {"seed", 5}, {"seed_last", 12},
          {"shards", 1}};
  sw["axes"] = json::array({json{{"key", "world.ship_b.sea_state"}, {"values", {4, 5}}, {"values_toml", {"4", "5"}}},
                            json{{"key", "world.ship_b.spectrum"}, {"values", {"ittc", "jonswap"}},
                                 {"values_toml", {"\"ittc\"", "\"jonswap\""}}},
                            json{{"key", "world.wind.gust_tau_s"}, {"values", {1.0, 3.0}}, {"values_toml", {"1.0", "3.0"}}}});
  sw["cells"] = json::array();
  for (int i = 0; i < 8; ++i) {
    const int a = i / 4, b = (i / 2) % 2, c = i % 2;
    char name[16];
    std::snprintf(name, sizeof name, "cell_%04d", i);
    json cell{{"name", name}, {"index", i}, {"grid", {a, b, c}}, {"seed", 5}, {"seed_last", 12}, {"runs", 8},
              {"successes", i + 1}, {"success_rate", (i + 1) / 8.0}, {"success_rate_ci95", {0.01 * i, 0.5 + 0.05 * i}},
              {"touchdown_error_mean_m", 0.1 * (i + 1)}, {"touchdown_error_p95_m", 0.2 * (i + 1)},
              {"touchdown_vz_rel_p95_mps", 0.3 + 0.1 * i}, {"touchdowns", 8 - i}, {"timeouts", i}};
    cell["assignments_toml"] = {{"world.ship_b.sea_state", a ? "5" : "4"},
                                {"world.ship_b.spectrum", b ? "\"jonswap\"" : "\"ittc\""},
                                {"world.wind.gust_tau_s", c ? "3.0" : "1.0"}};
    sw["cells"].push_back(cell);
  }
  { std::ofstream(run / "sweep.json") << sw.dump(2); }
  ASSERT_EQ(detect_run_kind(run), RunKind::Sweep);
  ReportOptions o;
  o.run_dir = run;
  const ReportResult r = write_report(o, py);
  EXPECT_EQ(r.kind, RunKind::Sweep);
  // sweep_heatmap.py: width 260 + panels * (140 + 120 * columns) = 1020, height 220 + 70 * rows
  // = 360, each rounded up to a multiple of 25.
  const std::pair<int, int> size{1025, 375};
  expect_figures(py, r, run / "report",
                 {{"sweep_1_success_rate.png", size}, {"sweep_2_touchdown_error_mean_m.png", size},
                  {"sweep_3_touchdown_vz_rel_p95_mps.png", size}});
  const std::string md = read_text(r.markdown);
  EXPECT_TRUE(contains(md, "| cell | `world.ship_b.sea_state` | `world.ship_b.spectrum` | `world.wind.gust_tau_s` |")) << md;
  EXPECT_TRUE(contains(md, "| cell_0005 | 5 | \"ittc\" | 3.0 | 6/8 | 75.0 % [5.0, 75.0] | 3 | 0.600 | 1.200 | 0.80 | 5 |"))
      << md;
  EXPECT_TRUE(contains(md, "weakest cell, by the lower end of its interval, is cell_0000")) << md;
  EXPECT_TRUE(contains(md, "seeds 5 to 12 in every cell")) << md;
}

TEST(WriteReport, SimRunHasEveryFigureAndThePapersNumbers) {
  REQUIRE_PYTHON(py);
  const auto d = test::scratch_dir();
  const fs::path run = make_sim_output(d / "sim");
  ASSERT_EQ(detect_run_kind(run), RunKind::Sim);
  ReportOptions o;
  o.run_dir = run;
  const ReportResult r = write_report(o, py);
  EXPECT_EQ(r.kind, RunKind::Sim);
  EXPECT_EQ(r.markdown, run / "report" / "report.md");
  EXPECT_TRUE(r.paper_scenario);  // configs/default.toml is the paper's scenario
  auto expected = kRunFigures;
  expected.insert(kMonteCarloFigures.begin(), kMonteCarloFigures.end());
  expect_figures(py, r, run / "report", expected);
  const std::string md = read_text(r.markdown);
  EXPECT_TRUE(contains(md, "| touchdown error, mean [m] |")) << md;
  EXPECT_TRUE(contains(md, "| 0.52 |")) << md;
  EXPECT_TRUE(contains(md, "| 0.15 |")) << md;
  EXPECT_TRUE(contains(md, "| 0.77 |")) << md;
  EXPECT_TRUE(contains(md, "| ship speed [m/s] | 5.14 | 5.14 |")) << md;
  // The pad layout the script drew: every tag of the paper's pad.
  const std::string pad = read_text(run / "report" / "data" / "pad.csv");
  EXPECT_TRUE(contains(pad, "id,level,slot,x_D_m,y_D_m,size_m\n"));
  EXPECT_EQ(std::count(pad.begin(), pad.end(), '\n'), 10);
}

TEST(WriteReport, NotThePapersScenarioHasNoPaperColumn) {
  REQUIRE_PYTHON(py);
  const auto d = test::scratch_dir();
  io::Config c = io::Config::parse(read_text(kDefaultConfig) + "\n[world]\nship_model = \"waves\"\n", "waves.toml");
  const stack::StackParams sp = io::read_stack_params(c);
  const sim::WorldParams wp = io::read_world_params(c);
  sim::WorldRecord rec;
  const sim::WorldOutcome out = sim::run_world(sp, wp, 3, &rec);
  const std::string text = read_text(kDefaultConfig) + "\n[world]\nship_model = \"waves\"\n";
  io::write_world_dataset(d / "ds", rec, out, io::DatasetMeta{"sim", "test", 3, "waves.toml", text});
  ASSERT_EQ(detect_run_kind(d / "ds"), RunKind::Dataset);
  ReportOptions o;
  o.run_dir = d / "ds";
  o.out_dir = d / "rep";
  const ReportResult r = write_report(o, py);
  EXPECT_EQ(r.kind, RunKind::Dataset);
  EXPECT_FALSE(r.paper_scenario);
  expect_figures(py, r, d / "rep", kRunFigures);
  const std::string md = read_text(r.markdown);
  EXPECT_FALSE(contains(md, "paper (simulation")) << md;
  EXPECT_TRUE(contains(md, "## Outcome")) << md;
}


/// A replay.csv with every column of io::logfmt::kReplayColumns: a ship doing 5 m/s north with a
/// 1 m/s sway oscillation, estimates off by a small error, NIS with chi-square-like values.
void write_replay_csv(const fs::path& file) {
  std::string s;
  for (const auto& c : io::logfmt::kReplayColumns) s += (s.empty() ? "" : ",") + std::string(c);
  s += "\n";
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  const char* states[] = {"Rendezvous", "Ibvs1", "Ibvs2", "Ibvs3", "Landing"};
  for (int k = 0; k < 600; ++k) {
    const double t = 0.1 * k;
    std::map<std::string, std::string> v;
    const auto f = [](double x) { return std::to_string(x); };
    const double vn = 5.0 + 0.3 * std::sin(0.5 * t), ve = std::sin(0.8 * t);
    v["t_s"] = f(t);
    v["state"] = states[std::min(4, k / 120)];
    v["velocity_source"] = "IbvsFeedForward";
    v["ibvs_level"] = std::to_string(std::min(3, k / 120));
    v["cmd_vn_mps"] = f(vn + 0.2 * n01(rng));
    v["cmd_ve_mps"] = f(ve + 0.2 * n01(rng));
    v["cmd_vd_mps"] = f(0.3);
    v["cmd_yaw_rate_radps"] = f(0.01 * n01(rng));
    v["log_cmd_vn_mps"] = v["cmd_vn_mps"];
    v["log_cmd_ve_mps"] = v["cmd_ve_mps"];
    v["log_cmd_vd_mps"] = v["cmd_vd_mps"];
    v["log_cmd_yaw_rate_radps"] = v["cmd_yaw_rate_radps"];
    v["est_valid"] = "1";
    v["est_vn_mps"] = f(vn + 0.05 * n01(rng));
    v["est_ve_mps"] = f(ve + 0.05 * n01(rng));
    v["est_var_vn_m2s2"] = v["est_var_ve_m2s2"] = f(0.0025);
    v["gps_vn_mps"] = f(vn + 0.08 * n01(rng));
    v["gps_ve_mps"] = f(ve + 0.08 * n01(rng));
    v["true_vn_mps"] = f(vn);
    v["true_ve_mps"] = f(ve);
    double chi4 = 0, chi2 = 0;
    for (int i = 0; i < 4; ++i) chi4 += std::pow(n01(rng), 2);
    for (int i = 0; i < 2; ++i) chi2 += std::pow(n01(rng), 2);
    v["nis_gps"] = f(chi4);
    v["nis_gps_dof"] = "4";
    if (k >= 120) {
      v["nis_cam"] = f(chi2);
      v["nis_cam_dof"] = "2";
    }
    v["vis1"] = v["vis2"] = v["vis3"] = "1";
    std::string row;
    for (const auto& c : io::logfmt::kReplayColumns) row += (row.empty() ? "" : ",") + v[std::string(c)];
    s += row + "\n";
  }
  test::write_file(file, s);
}

TEST(WriteReport, ReplayOutputHasVelocityNisAndCommands) {
  REQUIRE_PYTHON(py);
  const auto d = test::scratch_dir();
  write_replay_csv(d / "rep" / "replay.csv");
  test::write_file(d / "rep" / "scores.json",
                   R"({"mode": "gps_and_camera", "ticks": 600, "vel_rmse_n_mps": 0.05,)"
                   R"( "nis_gps": {"updates": 600, "dof": 4, "mean": 4.0, "in_band_fraction": 0.95}})");
  ASSERT_EQ(detect_run_kind(d / "rep"), RunKind::Replay);
  ReportOptions o;
  o.run_dir = d / "rep";
  const ReportResult r = write_report(o, py);
  EXPECT_EQ(r.kind, RunKind::Replay);
  expect_figures(py, r, d / "rep" / "report",
                 {{"replay_velocity.png", {900, 560}}, {"replay_nis.png", {900, 560}}, {"replay_commands.png", {900, 720}}});
  const std::string md = read_text(r.markdown);
  EXPECT_TRUE(contains(md, "| `nis_gps.mean` | 4 |")) << md;
  EXPECT_TRUE(contains(md, "| `mode` | gps_and_camera |")) << md;
}

TEST(WriteReport, TuneOutputHasConvergence) {
  REQUIRE_PYTHON(py);
  const auto d = test::scratch_dir();
  // The header tools/verbs/tune.cpp writes, then one column per tuned key.
  std::string trace =
      "iteration,cost,cost_change,gradient_max_norm,step_norm,trust_region_radius,step_is_successful,"
      "runs_simulated,ibvs.k_per_px,estimator.gps.q_psd\n";
  for (int i = 0; i < 8; ++i) {
    char b[256];
    std::snprintf(b, sizeof b, "%d,%.6g,%.6g,1,1,1e4,%d,%d,%.6g,%.6g\n", i, 10.0 * std::exp(-0.6 * i) + 1.0, -0.5,
                  i == 3 ? 0 : 1, 20 * (i + 1), 0.01 * (1 + 0.2 * i), 1.0 / (1 + i));
    trace += b;
  }
  test::write_file(d / "tune" / "trace.csv", trace);
  test::write_file(d / "tune" / "report.json",
                   R"({"closed_loop": {"initial_cost": 11.0, "final_cost": 1.1, "iterations": 7,)"
                   R"( "ceres_full_report": "long\ntext"}})");
  test::write_file(d / "tune" / "tuned.toml", "[ibvs]\nk_per_px = 0.024\n");
  ASSERT_EQ(detect_run_kind(d / "tune"), RunKind::Tune);
  ReportOptions o;
  o.run_dir = d / "tune";
  const ReportResult r = write_report(o, py);
  EXPECT_EQ(r.kind, RunKind::Tune);
  expect_figures(py, r, d / "tune" / "report", {{"tune_convergence.png", {900, 640}}});
  const std::string md = read_text(r.markdown);
  EXPECT_TRUE(contains(md, "| `closed_loop.final_cost` | 1.1 |")) << md;
  EXPECT_FALSE(contains(md, "ceres_full_report")) << md;
  EXPECT_TRUE(contains(md, "tuned.toml")) << md;
}

}  // namespace
}  // namespace ffibvs::report
