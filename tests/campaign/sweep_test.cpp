// Sweeps (lib/campaign/sweep.hpp, docs/sweep.md): the expansion (grid order, seeds, list form),
// the refusals with the sweep file's line, the Slurm task mapping (in C++ and in the emitted bash),
// and a local `ffibvs sweep` whose cell outputs equal a direct Monte Carlo of the same config.

#include "campaign/sweep.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "io/monte_carlo_io.hpp"
#include "sim/monte_carlo.hpp"

namespace ffibvs::campaign {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = FFIBVS_SOURCE_DIR;
const fs::path kBinary = FFIBVS_BINARY;

fs::path fresh_dir(const std::string& name) {
  std::string t = (fs::path(::testing::TempDir()) / ("sweep_" + name + "_XXXXXX")).string();
  if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp " + t);
  return t;
}

void write(const fs::path& f, const std::string& text) {
  fs::create_directories(f.parent_path());
  std::ofstream o(f, std::ios::binary);
  o << text;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The message of the ConfigError f throws ("" if none).
template <class F>
std::string config_error(F&& f) {
  try {
    f();
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kGrid = R"([sweep]
base = "b.toml"
runs = 7
seed = 100
shards = 3
[[sweep.axis]]
key = "world.ship_b.sea_state"
values = [3, 4, 5]
[[sweep.axis]]
key = "world.wind.mean_W_mps"
values = [[0.0, 0.0, 0.0], [-8.0, 0, 1.5]]
)";

TEST(Sweep, GridExpandsInOrderLastAxisFastestWithSeedsRecorded) {
  const SweepSpec s = parse_sweep(kGrid, "g.toml", "/abs/dir");
  EXPECT_TRUE(s.grid);
  EXPECT_EQ(s.base, fs::path("/abs/dir/b.toml"));
  ASSERT_EQ(s.axes.size(), 2u);
  ASSERT_EQ(s.cells.size(), 6u);  // 3 x 2
  const char* ss[] = {"3", "3", "4", "4", "5", "5"};
  const char* wind[] = {"[0.0, 0.0, 0.0]", "[-8.0, 0, 1.5]"};
  for (int i = 0; i < 6; ++i) {
    const SweepCell& c = s.cells[static_cast<std::size_t>(i)];
    EXPECT_EQ(c.index, i);
    ASSERT_EQ(c.assignments.size(), 2u);
    EXPECT_EQ(c.assignments[0].key, "world.ship_b.sea_state");
    EXPECT_EQ(c.assignments[0].value.toml, ss[i]) << "cell " << i;
    EXPECT_EQ(c.assignments[1].value.toml, wind[i % 2]) << "cell " << i;  // last axis fastest
    EXPECT_EQ(c.seed, 100u);  // common random numbers: every cell on seeds 100..106
    EXPECT_EQ(c.runs, 7);
    EXPECT_EQ(grid_coordinates(s, i), (std::vector<int>{i / 2, i % 2}));
  }
  EXPECT_EQ(s.cells[3].name(), "cell_0003");
  EXPECT_EQ(cell_config_text(s, s.cells[3]),
            "# cell_0003 of the sweep g.toml (ffibvs sweep; seeds 100..106)\n"
            "base = \"/abs/dir/b.toml\"\n"
            "world.ship_b.sea_state = 4\n"
            "world.wind.mean_W_mps = [-8.0, 0, 1.5]\n");
  EXPECT_EQ(cell_assignment_at_line(s.cells[3], 4), 1);
  EXPECT_EQ(cell_assignment_at_line(s.cells[3], 2), -1);

  // sweep.json records the seeds and the assignments of every cell.
  std::vector<nlohmann::json> sums(6, nlohmann::json{{"runs", 7}, {"successes", 7}, {"success_rate", 1.0}});
  const nlohmann::json j = nlohmann::json::parse(sweep_json(s, sums));
  EXPECT_EQ(j["seed"], 100u);
  EXPECT_EQ(j["seed_last"], 106u);
  EXPECT_EQ(j["cells"][5]["assignments"]["world.wind.mean_W_mps"], (nlohmann::json{-8.0, 0, 1.5}));
  EXPECT_EQ(j["cells"][5]["seed"], 100u);
  EXPECT_EQ(j["cells"][5]["grid"], (nlohmann::json{2, 1}));
  const std::string csv = sweep_csv(s, sums);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);  // header + 6 cells
  EXPECT_NE(csv.find("cell_0001,3,\"[-8.0, 0, 1.5]\",100,106,7,7,1.000000"), std::string::npos) << csv;
}

TEST(Sweep, ListOfCellsKeepsTheFileOrder) {
  const SweepSpec s = parse_sweep(R"([sweep]
base = "/x/b.toml"
runs = 2
[[sweep.cell]]
world.ship_b.sea_state = 6
world.ship_b.speed_mps = 2.0
[[sweep.cell]]
world.ship_b.spectrum = "jonswap"
world.ship_b.sea_state = 3
)",
                                  "l.toml", "/");
  EXPECT_FALSE(s.grid);
  ASSERT_EQ(s.cells.size(), 2u);
  ASSERT_EQ(s.cells[1].assignments.size(), 2u);
  EXPECT_EQ(s.cells[1].assignments[0].key, "world.ship_b.spectrum");  // file order, not key order
  EXPECT_EQ(s.cells[1].assignments[0].value.toml, "\"jonswap\"");
  EXPECT_EQ(s.cells[1].assignments[1].value.line, 9);
  EXPECT_EQ(s.cells[0].seed, 1u);  // the default seed
  // Pseudo-axes for the heat maps: keys and values in order of first appearance.
  ASSERT_EQ(s.axes.size(), 3u);
  EXPECT_EQ(s.axes[0].key, "world.ship_b.sea_state");
  ASSERT_EQ(s.axes[0].values.size(), 2u);
  EXPECT_EQ(s.axes[0].values[1].toml, "3");
  EXPECT_EQ(s.axes[2].key, "world.ship_b.spectrum");
}

TEST(Sweep, BadSweepFilesAreRefusedWithTheirLine) {
  const auto err = [](const std::string& body) {
    return config_error([&] { (void)parse_sweep("[sweep]\nbase = \"b.toml\"\n" + body, "s.toml", "/"); });
  };
  EXPECT_NE(err("runs = 3\n[[sweep.axis]]\nkey = \"world.ship_b.sea_state\"\nvalues = []\n")
                .find("s.toml:6: world.ship_b.sea_state: values = []"), std::string::npos);
  EXPECT_NE(err("runs = 0\n[[sweep.axis]]\nkey = \"a.b\"\nvalues = [1]\n").find("s.toml:3: sweep.runs = 0"),
            std::string::npos);
  EXPECT_NE(err("runs = 3\nshards = 4\n[[sweep.axis]]\nkey = \"a.b\"\nvalues = [1]\n").find("s.toml:4: sweep.shards = 4"),
            std::string::npos);
  EXPECT_NE(err("runs = 3\n[[sweep.axis]]\nkey = \"a.b\"\nvalues = [1]\n[[sweep.axis]]\nkey = \"a.b\"\nvalues = [2]\n")
                .find("s.toml:8: a.b: swept twice (also line 5)"), std::string::npos);
  EXPECT_NE(err("runs = 3\n[[sweep.axis]]\nkey = \"a.b\"\nvalues = [1]\n[[sweep.axis]]\nkey = \"a.b.c\"\nvalues = [2]\n")
                .find("s.toml:8: a.b.c: overlaps a.b"), std::string::npos);
  EXPECT_NE(err("runs = 3\n[[sweep.axis]]\nkey = \"a.b\"\nvalues = [1, 1]\n").find("s.toml:6: a.b: value 1 given twice"),
            std::string::npos);
  EXPECT_NE(err("runs = 3\n[[sweep.axis]]\nkey = \"pad.tags[0].id\"\nvalues = [1]\n").find("s.toml:5: key = \"pad.tags[0].id\""),
            std::string::npos);
  EXPECT_NE(err("runs = 3\nrun = 4\n[[sweep.axis]]\nkey = \"a\"\nvalues = [1]\n").find("s.toml:4: unknown key sweep.run"),
            std::string::npos);
  EXPECT_NE(err("runs = 3\n").find("s.toml:1: no [[sweep.axis]]"), std::string::npos);
  EXPECT_NE(err("runs = 3\n[[sweep.axis]]\nkey = \"a\"\nvalues = [1]\n[[sweep.cell]]\nb = 2\n").find("[[sweep.cell]] and"),
            std::string::npos);
  EXPECT_NE(err("runs = 3\n[[sweep.cell]]\n").find("s.toml:4: [[sweep.cell]] 0 sets no key"), std::string::npos);
  EXPECT_EQ(err("runs = 3\n[[sweep.axis]]\nkey = \"a\"\nvalues = [1]\n"), "");  // the control: a good one passes
}

/// A sweep file over configs/paper_ss4.toml written into dir (returns its path).
fs::path sweep_over_paper(const fs::path& dir, const std::string& axes, int runs = 3) {
  const fs::path f = dir / "sweep.toml";
  write(f, "[sweep]\nbase = \"" + (kSource / "configs/paper_ss4.toml").string() + "\"\nruns = " + std::to_string(runs) +
               "\nseed = 40\n" + axes);
  return f;
}

TEST(Sweep, KeysTheScenarioSchemaRefusesAreReportedAtTheSweepLine) {
  const fs::path d = fresh_dir("refuse");
  // Line 6: an axis whose key does not exist (world.ship.sea_state: the ship is world.ship_a/ship_b).
  const SweepSpec unknown = load_sweep(sweep_over_paper(
      d, "[[sweep.axis]]\nkey = \"world.ship.sea_state\"\nvalues = [3, 4]\n"));
  const std::string m1 = config_error([&] { check_sweep_cells(unknown); });
  EXPECT_NE(m1.find((d / "sweep.toml").string() + ":6: unknown key world.ship.sea_state [cell_0000: "
                                                  "world.ship.sea_state = 3]"), std::string::npos) << m1;
  // A wrong type (line 7, the values line) and a value out of the reader's range.
  const SweepSpec typed = load_sweep(sweep_over_paper(
      d, "[[sweep.axis]]\nkey = \"world.ship_a.speed_mps\"\nvalues = [1.0, \"fast\"]\n"));
  const std::string m2 = config_error([&] { check_sweep_cells(typed); });
  EXPECT_NE(m2.find("sweep.toml:7: world.ship_a.speed_mps = a string: expected a number [cell_0001: "
                    "world.ship_a.speed_mps = \"fast\"]"), std::string::npos) << m2;
  const SweepSpec range = load_sweep(sweep_over_paper(
      d, "[[sweep.axis]]\nkey = \"world.control_rate_hz\"\nvalues = [10.0, -1.0]\n"));
  const std::string m3 = config_error([&] { check_sweep_cells(range); });
  EXPECT_NE(m3.find("sweep.toml:7: world.control_rate_hz = -1"), std::string::npos) << m3;
  EXPECT_NE(m3.find("[cell_0001: world.control_rate_hz = -1.0]"), std::string::npos) << m3;
  // The control: real keys with good values pass.
  const SweepSpec good = load_sweep(sweep_over_paper(
      d, "[[sweep.axis]]\nkey = \"world.ship_a.speed_mps\"\nvalues = [3.0, 5.14]\n"));
  EXPECT_EQ(config_error([&] { check_sweep_cells(good); }), "");
}

TEST(Sweep, AFaultAxisOfInlineTablesGivesRealCellConfigs) {
  // A fault as an axis: an array of inline tables per value (docs/config.md, fault windows).
  const fs::path d = fresh_dir("fault");
  const SweepSpec s = load_sweep(sweep_over_paper(
      d, "[[sweep.axis]]\nkey = \"world.camera.dropouts\"\n"
         "values = [[], [{ after = \"Ibvs2\", t0_s = 0.5, t1_s = 6.5 }]]\n"));
  ASSERT_EQ(s.cells.size(), 2u);
  EXPECT_EQ(s.cells[1].assignments[0].value.toml, "[{ after = \"Ibvs2\", t0_s = 0.5, t1_s = 6.5 }]");
  const fs::path f = d / "cell_0001.toml";
  write(f, cell_config_text(s, s.cells[1]));
  const io::ScenarioConfig sc = load_cell_config(s, s.cells[1], f);
  ASSERT_EQ(sc.world.camera.dropouts.size(), 1u);
  EXPECT_DOUBLE_EQ(sc.world.camera.dropouts[0].t1_s, 6.5);
  write(d / "cell_0000.toml", cell_config_text(s, s.cells[0]));
  EXPECT_TRUE(load_cell_config(s, s.cells[0], d / "cell_0000.toml").world.camera.dropouts.empty());
}

TEST(Sweep, TheVerbRefusesABadCellBeforeWritingAnything) {
  const fs::path d = fresh_dir("verbbad");
  const fs::path sweep = sweep_over_paper(d, "[[sweep.axis]]\nkey = \"world.ship_a.speed_mps\"\nvalues = [1.0]\n"
                                             "[[sweep.axis]]\nkey = \"world.ship_a.sped_mps\"\nvalues = [2.0]\n");
  const int rc = std::system((kBinary.string() + " sweep --config " + sweep.string() + " --out " + (d / "out").string() +
                              " > " + (d / "err.txt").string() + " 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_NE(slurp(d / "err.txt").find("sweep.toml:9: unknown key world.ship_a.sped_mps"), std::string::npos)
      << slurp(d / "err.txt");
  EXPECT_FALSE(fs::exists(d / "out"));  // nothing written
}

TEST(Sweep, SlurmTasksCoverEveryCellAndShardOnce) {
  const SweepSpec s = parse_sweep(kGrid, "g.toml", "/abs");  // 6 cells x 3 shards
  ASSERT_EQ(slurm_task_count(s), 18);
  std::set<std::pair<int, int>> seen;
  for (int t = 0; t < slurm_task_count(s); ++t) {
    const SlurmTask k = slurm_task(t, s.shards);
    EXPECT_GE(k.cell, 0);
    EXPECT_LT(k.cell, 6);
    EXPECT_GE(k.shard, 0);
    EXPECT_LT(k.shard, 3);
    EXPECT_TRUE(seen.insert({k.cell, k.shard}).second) << "task " << t << " repeats a pair";
  }
  EXPECT_EQ(seen.size(), 18u);

  // The emitted script computes the same mapping: run it for every task id with a stub ffibvs
  // that prints its arguments.
  const fs::path d = fresh_dir("slurm");
  const fs::path stub = d / "ffibvs-stub";
  write(stub, "#!/bin/sh\necho \"$@\"\n");
  fs::permissions(stub, fs::perms::owner_all);
  SlurmOptions o;
  o.ffibvs = stub;
  o.sweep_file = "/abs/g.toml";
  o.out_dir = d / "out";
  o.partition = "short";
  o.time = "00:10:00";
  o.cpus = 2;
  const std::string sb = slurm_array_script(s, o);
  EXPECT_NE(sb.find("\n#SBATCH --array=0-17\n"), std::string::npos) << sb;
  EXPECT_NE(sb.find("\n#SBATCH --partition=short\n"), std::string::npos);
  EXPECT_NE(sb.find("\n#SBATCH --time=00:10:00\n"), std::string::npos);
  EXPECT_NE(sb.find("\n#SBATCH --cpus-per-task=2\n"), std::string::npos);
  write(d / "sweep.sbatch", sb);
  for (int t = 0; t < 18; ++t) {
    const std::string cmd = "SLURM_ARRAY_TASK_ID=" + std::to_string(t) + " SLURM_CPUS_PER_TASK=2 bash " +
                            (d / "sweep.sbatch").string() + " > " + (d / "args.txt").string();
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const SlurmTask k = slurm_task(t, 3);
    char cell[32], shard[64];
    std::snprintf(cell, sizeof cell, "cell_%04d", k.cell);
    std::snprintf(shard, sizeof shard, "shard_%03d", k.shard);
    const std::string out = (o.out_dir / "shards" / cell / shard).string();
    EXPECT_EQ(slurp(d / "args.txt"), "sim --config " + (o.out_dir / "cells" / cell).string() + ".toml --runs 7 --seed 100 "
                                     "--shard " + std::to_string(k.shard) + "/3 --threads 2 --record 0 --force --out " +
                                         out + "\n")
        << "task " << t;
  }
  // The merge job merges the shards of every cell, then collects.
  const std::string mj = slurm_merge_script(s, o);
  write(d / "merge.sbatch", mj);
  ASSERT_EQ(std::system(("bash " + (d / "merge.sbatch").string() + " > " + (d / "merge.txt").string()).c_str()), 0);
  const std::string merged = slurp(d / "merge.txt");
  const std::string sh = (o.out_dir / "shards").string();
  EXPECT_NE(merged.find("merge " + sh + "/cell_0005/shard_000 " + sh + "/cell_0005/shard_001 " + sh +
                        "/cell_0005/shard_002 --out " + (o.out_dir / "cell_0005").string() + "\n"),
            std::string::npos) << merged;
  EXPECT_NE(merged.find("sweep --config /abs/g.toml --collect " + o.out_dir.string() + "\n"), std::string::npos);
  EXPECT_EQ(std::count(merged.begin(), merged.end(), '\n'), 7);  // 6 merges + the collect
  const std::string sub = slurm_submit_script(o);
  EXPECT_NE(sub.find("jid=$(sbatch --parsable sweep.sbatch)"), std::string::npos);
  EXPECT_NE(sub.find("--dependency=afterok:$jid merge.sbatch"), std::string::npos);
}

TEST(Sweep, LocalSweepWritesWhatADirectMonteCarloGives) {
  const fs::path d = fresh_dir("local");
  const fs::path sweep =
      sweep_over_paper(d, "[[sweep.axis]]\nkey = \"world.ship_a.speed_mps\"\nvalues = [2.0, 5.14]\n", 3);
  const fs::path out = d / "out";
  const std::string cmd = kBinary.string() + " sweep --config " + sweep.string() + " --out " + out.string() +
                          " --threads 2 > " + (d / "stdout.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(d / "stdout.txt");
  const char* speeds[] = {"2.0", "5.14"};
  for (int i = 0; i < 2; ++i) {
    // The expectation is built independently of the sweep code: a config written by hand.
    const fs::path hand = d / ("hand_" + std::to_string(i) + ".toml");
    write(hand, "base = \"" + (kSource / "configs/paper_ss4.toml").string() + "\"\nworld.ship_a.speed_mps = " +
                    speeds[i] + "\n");
    const io::ScenarioConfig sc = io::read_scenario_config(io::Config::load(hand));
    const sim::MonteCarloResult mc = sim::run_monte_carlo(sc.stack, sc.world, 3, 40, 1);
    char cell[32];
    std::snprintf(cell, sizeof cell, "cell_%04d", i);
    EXPECT_EQ(slurp(out / cell / "runs.csv"), io::runs_csv(mc.outcomes)) << cell;
    const auto sum = nlohmann::json::parse(slurp(out / cell / "summary.json"));
    EXPECT_EQ(sum["successes"], mc.summary.successes);
    EXPECT_EQ(sum["seed"], 40u);
    EXPECT_TRUE(fs::is_regular_file(out / "cells" / (std::string(cell) + ".toml")));
  }
  const auto sj = nlohmann::json::parse(slurp(out / "sweep.json"));
  ASSERT_EQ(sj["cells"].size(), 2u);
  EXPECT_EQ(sj["cells"][1]["assignments"]["world.ship_a.speed_mps"], 5.14);

  // --collect with only the cell directories present gives the same sweep.json and sweep.csv.
  const fs::path merged = d / "merged";
  fs::create_directories(merged);
  for (const char* c : {"cell_0000", "cell_0001"}) fs::copy(out / c, merged / c, fs::copy_options::recursive);
  const std::string col = kBinary.string() + " sweep --config " + sweep.string() + " --collect " + merged.string() +
                          " > " + (d / "collect.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(col.c_str()), 0) << slurp(d / "collect.txt");
  EXPECT_EQ(slurp(merged / "sweep.json"), slurp(out / "sweep.json"));
  EXPECT_EQ(slurp(merged / "sweep.csv"), slurp(out / "sweep.csv"));

  // A cell run on other seeds is refused by --collect, naming its summary.
  const fs::path other = d / "other";
  fs::create_directories(other);
  for (const char* c : {"cell_0000", "cell_0001"}) fs::copy(out / c, other / c, fs::copy_options::recursive);
  auto bad = nlohmann::json::parse(slurp(other / "cell_0001" / "summary.json"));
  bad["seed"] = 41;
  write(other / "cell_0001" / "summary.json", bad.dump(2));
  const std::string col2 = kBinary.string() + " sweep --config " + sweep.string() + " --collect " + other.string() +
                           " > " + (d / "collect2.txt").string() + " 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(col2.c_str())), 2);
  EXPECT_NE(slurp(d / "collect2.txt").find("cell_0001/summary.json: seed = 41"), std::string::npos)
      << slurp(d / "collect2.txt");
}

TEST(Sweep, SlurmScriptsRunByHandEqualTheLocalSweep) {
  // The whole --slurm path without Slurm: every array task of sweep.sbatch run by bash with its
  // SLURM_ARRAY_TASK_ID, then merge.sbatch (ffibvs merge per cell, then --collect), against a
  // local sweep of the same file. Needs `ffibvs merge` (issue 16 item 1).
  const fs::path d = fresh_dir("byhand");
  ASSERT_EQ(std::system((kBinary.string() + " --help > " + (d / "help.txt").string() + " 2>&1").c_str()), 0);
  if (slurp(d / "help.txt").find("\n  merge ") == std::string::npos)
    GTEST_SKIP() << "this ffibvs has no merge verb (sim --shard / ffibvs merge not built in)";
  const fs::path sweep = sweep_over_paper(
      d, "shards = 3\n[[sweep.axis]]\nkey = \"world.ship_a.speed_mps\"\nvalues = [2.0, 5.14]\n", 5);
  const fs::path local = d / "local", slurm = d / "slurm";
  const std::string log = " >> " + (d / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system((kBinary.string() + " sweep --config " + sweep.string() + " --out " + local.string() +
                         " --threads 1" + log).c_str()), 0) << slurp(d / "log.txt");
  ASSERT_EQ(std::system((kBinary.string() + " sweep --config " + sweep.string() + " --out " + slurm.string() +
                         " --slurm" + log).c_str()), 0) << slurp(d / "log.txt");
  EXPECT_NE(slurp(slurm / "sweep.sbatch").find("\n#SBATCH --array=0-5\n"), std::string::npos);
  for (int t = 0; t < 6; ++t)
    ASSERT_EQ(std::system(("SLURM_ARRAY_TASK_ID=" + std::to_string(t) + " bash " + (slurm / "sweep.sbatch").string() +
                           log).c_str()), 0) << "task " << t << "\n" << slurp(d / "log.txt");
  ASSERT_EQ(std::system(("bash " + (slurm / "merge.sbatch").string() + log).c_str()), 0) << slurp(d / "log.txt");
  for (const char* c : {"cell_0000", "cell_0001"})
    EXPECT_EQ(slurp(slurm / c / "runs.csv"), slurp(local / c / "runs.csv")) << c;
  EXPECT_EQ(slurp(slurm / "sweep.csv"), slurp(local / "sweep.csv"));
  auto a = nlohmann::json::parse(slurp(slurm / "sweep.json"));
  auto b = nlohmann::json::parse(slurp(local / "sweep.json"));
  a.erase("sweep_file");  // the merge job names the sweep file by its absolute path
  b.erase("sweep_file");
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace ffibvs::campaign
