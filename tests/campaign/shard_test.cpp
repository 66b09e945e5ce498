// Deterministic shards and their merge without a process (lib/campaign/shard.hpp): the K/N
// option and the run ranges; outcomes.csv loses nothing; N = 1, 2, 7 shards of real landings,
// merged in shuffled order, give runs.csv byte for byte and every summary statistic of the
// one-machine batch; every bad shard set (missing, duplicated, partial, mismatched) is refused,
// naming the shard. The binary's end to end (sim --shard + merge vs sim) is
// tests/tools/shard_merge_test.sh.

#include "campaign/shard.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>

#include "../formats/input_error.hpp"
#include "core/error.hpp"
#include "io/config.hpp"
#include "io/monte_carlo_io.hpp"
#include "io/scenario_io.hpp"

namespace ffibvs::campaign {
namespace {
namespace fs = std::filesystem;

using test::input_error;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

TEST(Shard, ParseAcceptsKOfNAndRefusesTheRest) {
  const ShardSpec s = parse_shard("6/7", 10);
  EXPECT_EQ(s.index, 6);
  EXPECT_EQ(s.count, 7);
  EXPECT_EQ(parse_shard("0/1", 1).count, 1);
  EXPECT_HAS(input_error([] { parse_shard("3/2", 10); }), "--shard 3/2: K must be in 0..N-1 = 0..1");
  EXPECT_HAS(input_error([] { parse_shard("2/2", 10); }), "--shard 2/2: K must be in 0..N-1");
  EXPECT_HAS(input_error([] { parse_shard("0/0", 10); }), "--shard 0/0: N must be at least 1");
  for (const char* bad : {"a/b", "1", "1/", "/2", "-1/2", "1/-2", "+1/2", " 1/2", "1/2 ", "1/2/3", "1.0/2", ""})
    EXPECT_HAS(input_error([&] { parse_shard(bad, 10); }), "expected K/N") << bad;
  EXPECT_HAS(input_error([] { parse_shard("0/11", 10); }),
             "--shard 0/11: N = 11 shards for --runs 10: N must not exceed the runs");
  EXPECT_EQ(input_error([] { parse_shard("9/10", 10); }), "");
}

TEST(Shard, RangesAreTheBriefsFormulaAndPartitionTheRuns) {
  EXPECT_EQ(shard_range({0, 3}, 10).begin, 0);
  EXPECT_EQ(shard_range({0, 3}, 10).end, 3);
  EXPECT_EQ(shard_range({1, 3}, 10).begin, 3);
  EXPECT_EQ(shard_range({1, 3}, 10).end, 6);
  EXPECT_EQ(shard_range({2, 3}, 10).begin, 6);
  EXPECT_EQ(shard_range({2, 3}, 10).end, 10);
  for (int runs : {1, 2, 7, 10, 99, 1000, 1000000})
    for (int n : {1, 2, 3, 7, 100, 1000}) {
      if (n > runs) continue;
      int next = 0;
      for (int k = 0; k < n; ++k) {
        const RunRange r = shard_range({k, n}, runs);
        ASSERT_EQ(r.begin, next) << runs << " " << k << "/" << n;
        ASSERT_EQ(r.begin, static_cast<int>(static_cast<long long>(k) * runs / n));
        ASSERT_GE(r.size(), 1);  // N <= R: no shard is empty
        next = r.end;
      }
      EXPECT_EQ(next, runs);
    }
}

TEST(Shard, ConfigHashIsFnv1a64) {
  EXPECT_EQ(fnv1a64(""), 14695981039346656037ull);  // the FNV offset basis
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);   // published FNV-1a test vector
  EXPECT_EQ(config_hash("a"), "fnv1a64:af63dc4c8601ec8c");
  EXPECT_NE(config_hash("x = 1\n"), config_hash("x = 2\n"));
}

// Real landings of the calm test config (tests/data/calm.toml, ~20 ms each).
struct Calm {
  io::ScenarioConfig sc;
  std::string text;
};
const Calm& calm() {
  static const Calm c = [] {
    const io::Config cfg = io::Config::load(FFIBVS_SOURCE_DIR "/tests/data/calm.toml");
    return Calm{io::read_scenario_config(cfg), cfg.text()};
  }();
  return c;
}

// A fresh empty directory under the system's temp directory.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ffibvs_shard_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

ShardInfo info_of(int k, int n, int runs, std::uint64_t seed) {
  ShardInfo s;
  s.shard = {k, n};
  s.runs = runs;
  s.seed = seed;
  s.range = shard_range(s.shard, runs);
  s.config_file = "calm.toml";
  s.config_hash = config_hash(calm().text);
  s.tool_version = "0.1.0";
  s.build_id = build_id();
  s.threads = 1 + k % 2;
  s.wall_seconds = 0.5 + k;
  return s;
}

// What `ffibvs sim --shard` writes, marker last.
void write_shard(const fs::path& dir, const ShardInfo& s, const std::vector<sim::WorldOutcome>& outcomes) {
  fs::create_directories(dir);
  write_text(dir / kOutcomesFile, outcomes_csv(outcomes, s.range.begin));
  write_text(dir / kShardMarker, shard_json(s));
}

TEST(Shard, OutcomesCsvLosesNothing) {
  const sim::MonteCarloResult mc =
      sim::run_monte_carlo_range(calm().sc.stack, calm().sc.world, 4, 7, 20, 1);
  std::vector<sim::WorldOutcome> o = mc.outcomes;
  o[1].first_entry_s[2] = -0.0;  // values %.6f would not carry
  o[1].t_end_s = 0.1 + 0.2;
  o[2].td.error_m = 1e-300;
  const fs::path dir = fresh_dir("roundtrip");
  write_text(dir / "o.csv", outcomes_csv(o, 4));
  const std::vector<sim::WorldOutcome> back = read_outcomes_csv(dir / "o.csv", {4, 7}, 20);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(outcomes_csv(back, 4), outcomes_csv(o, 4));
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back[i].seed, 24 + i);
    EXPECT_EQ(back[i].termination, o[i].termination);
    EXPECT_EQ(back[i].t_end_s, o[i].t_end_s);
    EXPECT_EQ(back[i].td.error_m, o[i].td.error_m);
    EXPECT_EQ(back[i].td.vz_rel_mps, o[i].td.vz_rel_mps);
    EXPECT_EQ(back[i].state_at_end, o[i].state_at_end);
    EXPECT_EQ(back[i].visited_states, o[i].visited_states);
    EXPECT_EQ(back[i].cvode_steps, o[i].cvode_steps);
    for (std::size_t s = 0; s < o[i].first_entry_s.size(); ++s)
      EXPECT_EQ(std::signbit(back[i].first_entry_s[s]), std::signbit(o[i].first_entry_s[s]));
  }
  EXPECT_EQ(back[1].t_end_s, 0.1 + 0.2);
  // A state never entered has first entry +inf (calm: no run reaches Landing), carried as "inf".
  const std::size_t landing = static_cast<std::size_t>(mission::State::Landing);
  ASSERT_TRUE(std::isinf(o[0].first_entry_s[landing]));
  EXPECT_TRUE(std::isinf(back[0].first_entry_s[landing]));
  // Rows that are not the shard's runs, with their seeds, are refused naming file and line.
  EXPECT_HAS(input_error([&] { read_outcomes_csv(dir / "o.csv", {5, 8}, 20); }), "o.csv:2: column 'run'");
  EXPECT_HAS(input_error([&] { read_outcomes_csv(dir / "o.csv", {4, 7}, 21); }), "o.csv:2: column 'seed'");
  EXPECT_HAS(input_error([&] { read_outcomes_csv(dir / "o.csv", {4, 9}, 20); }), "3 rows for the shard's 5 runs");
  EXPECT_HAS(input_error([&] { read_outcomes_csv(dir / "o.csv", {4, 6}, 20); }), "o.csv:4: more rows");
}

// N = 1, 2, 7 shards of 14 landings, each run by run_monte_carlo_range and merged in shuffled
// order: runs.csv byte for byte, every statistic of summary.json, the same as one batch.
TEST(Shard, MergeOfAnyShardCountEqualsOneMachine) {
  constexpr int kRuns = 14;
  constexpr std::uint64_t kSeed = 31;
  const sim::MonteCarloResult one = sim::run_monte_carlo(calm().sc.stack, calm().sc.world, kRuns, kSeed, 2);
  ASSERT_GT(one.summary.touchdowns, 2);  // the statistics are not all NaN
  ASSERT_GT(one.summary.successes, 0);
  ASSERT_LT(one.summary.successes, kRuns);
  const std::string runs_csv = io::runs_csv(one.outcomes);
  const nlohmann::json stats = io::summary_json(one.summary, /*with_timing=*/false);
  std::mt19937 shuffle_rng(5);
  for (const int n : {1, 2, 7}) {
    const fs::path root = fresh_dir("merge_" + std::to_string(n));
    std::vector<fs::path> dirs;
    double wall = 0.0;
    for (int k = 0; k < n; ++k) {
      const ShardInfo s = info_of(k, n, kRuns, kSeed);
      const sim::MonteCarloResult part =
          sim::run_monte_carlo_range(calm().sc.stack, calm().sc.world, s.range.begin, s.range.end, kSeed, 1);
      dirs.push_back(root / "k");
      dirs.back() += std::to_string(k);
      write_shard(dirs.back(), s, part.outcomes);
      wall += s.wall_seconds;
    }
    std::shuffle(dirs.begin(), dirs.end(), shuffle_rng);
    const ShardSet set = read_shards(dirs);
    EXPECT_EQ(set.info.shard.index, 0);
    EXPECT_EQ(io::runs_csv(set.outcomes), runs_csv) << n << " shards";
    const sim::MonteCarloSummary m = merged_summary(set);
    EXPECT_EQ(io::summary_json(m, false), stats) << n << " shards";
    EXPECT_EQ(m.sim_seconds, one.summary.sim_seconds);
    EXPECT_EQ(m.touchdown_error_std_m, one.summary.touchdown_error_std_m);
    EXPECT_EQ(m.touchdown_error_q_m.p95, one.summary.touchdown_error_q_m.p95);
    EXPECT_DOUBLE_EQ(m.wall_seconds, wall);  // the machine fields: the shards' sum
    EXPECT_EQ(set.threads_max, n > 1 ? 2 : 1);

    // And through the output directory, as ffibvs merge writes it.
    io::OutputDir out = io::OutputDir::open(root / "merged", {"sim", "summary.json", false});
    write_merged(set, m, out);
    std::ifstream in(root / "merged" / "runs.csv", std::ios::binary);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), runs_csv);
    std::ifstream js(root / "merged" / "summary.json");
    nlohmann::json j = nlohmann::json::parse(js);
    EXPECT_EQ(j["seed"], kSeed);
    EXPECT_EQ(j["config_file"], "calm.toml");
    for (const char* machine : {"wall_seconds", "realtime_factor", "threads", "sim_seconds", "seed", "config_file",
                                "tool_version"})
      j.erase(machine);
    EXPECT_EQ(j, stats);
  }
}

// A valid set of 7 fake shards (outcomes with the right seeds; no simulation) to break.
struct FakeSet {
  fs::path root;
  std::vector<fs::path> dirs;
};
FakeSet fake_set(const std::string& name, int n = 7, int runs = 20, std::uint64_t seed = 3) {
  FakeSet f{fresh_dir(name), {}};
  for (int k = 0; k < n; ++k) {
    const ShardInfo s = info_of(k, n, runs, seed);
    std::vector<sim::WorldOutcome> o(static_cast<std::size_t>(s.range.size()));
    for (int i = 0; i < s.range.size(); ++i) o[static_cast<std::size_t>(i)].seed = seed + s.range.begin + i;
    f.dirs.push_back(f.root / ("shard" + std::to_string(k)));
    write_shard(f.dirs.back(), s, o);
  }
  return f;
}

TEST(Shard, MergeRefusesMissingShardsListingThem) {
  FakeSet f = fake_set("missing");
  EXPECT_EQ(input_error([&] { read_shards(f.dirs); }), "");
  std::vector<fs::path> some = f.dirs;
  some.erase(some.begin() + 5);
  some.erase(some.begin() + 2);
  EXPECT_HAS(input_error([&] { read_shards(some); }), "2 of 7 shards missing (K = 2, 5)");
  EXPECT_HAS(input_error([] { read_shards({}); }), "no shard directory given");
}

TEST(Shard, MergeRefusesADuplicatedShardNamingBoth) {
  FakeSet f = fake_set("dup");
  std::vector<fs::path> twice = f.dirs;
  twice.push_back(f.dirs[3]);
  EXPECT_HAS(input_error([&] { read_shards(twice); }),
             f.dirs[3].string() + ": duplicated shard 3/7: " + f.dirs[3].string() + " is shard 3 too");
  const fs::path copy = f.root / "copy_of_4";
  fs::copy(f.dirs[4], copy, fs::copy_options::recursive);
  std::vector<fs::path> with_copy = f.dirs;
  with_copy.push_back(copy);
  EXPECT_HAS(input_error([&] { read_shards(with_copy); }),
             copy.string() + ": duplicated shard 4/7: " + f.dirs[4].string());
}

TEST(Shard, MergeRefusesAPartialShard) {
  FakeSet f = fake_set("partial");
  fs::remove(f.dirs[2] / kShardMarker);  // killed before its marker
  EXPECT_HAS(input_error([&] { read_shards(f.dirs); }), f.dirs[2].string() + ": partial shard: no shard.json");
  f = fake_set("partial");
  write_text(f.dirs[6] / "outcomes.csv.partial", "run\n");  // a leftover temporary
  EXPECT_HAS(input_error([&] { read_shards(f.dirs); }),
             f.dirs[6].string() + ": partial shard: leftover outcomes.csv.partial");
  f = fake_set("partial");
  fs::create_directories(f.dirs[0] / "run_0001.partial");
  EXPECT_HAS(input_error([&] { read_shards(f.dirs); }), f.dirs[0].string() + ": partial shard: leftover run_0001.partial");
  f = fake_set("partial");
  // shard.json promises the datasets of runs < 3: shard 0 (runs 0..1) has run_0000 only.
  ShardInfo s0 = info_of(0, 7, 20, 3), s1 = info_of(1, 7, 20, 3);
  s0.record = s1.record = 3;
  for (ShardInfo* s : {&s0, &s1}) {
    write_text(f.dirs[static_cast<std::size_t>(s->shard.index)] / kShardMarker, shard_json(*s));
  }
  for (std::size_t k = 2; k < 7; ++k) {
    ShardInfo s = info_of(static_cast<int>(k), 7, 20, 3);
    s.record = 3;
    write_text(f.dirs[k] / kShardMarker, shard_json(s));
  }
  fs::create_directories(f.dirs[0] / "run_0000");
  fs::create_directories(f.dirs[1] / "run_0002");
  EXPECT_HAS(input_error([&] { read_shards(f.dirs); }), f.dirs[0].string() + ": partial shard: no dataset run_0001");
  fs::create_directories(f.dirs[0] / "run_0001");
  EXPECT_EQ(input_error([&] { read_shards(f.dirs); }), "");
  // A truncated outcomes.csv (no final newline) names the file.
  std::ifstream in(f.dirs[4] / kOutcomesFile, std::ios::binary);
  std::string text(std::istreambuf_iterator<char>(in), {});
  in.close();
  write_text(f.dirs[4] / kOutcomesFile, text.substr(0, text.size() - 5));
  EXPECT_HAS(input_error([&] { read_shards(f.dirs); }), (f.dirs[4] / kOutcomesFile).string());
  EXPECT_HAS(input_error([&] { read_shards({f.root / "nowhere"}); }), "nowhere: not a shard directory (no such directory)");
}

TEST(Shard, MergeRefusesAMismatchedShardNamingItAndTheField) {
  const auto refused = [](const std::string& name, auto change) {
    FakeSet f = fake_set("mismatch_" + name);
    ShardInfo s = info_of(5, 7, 20, 3);
    change(s);
    write_text(f.dirs[5] / kShardMarker, shard_json(s));
    return input_error([&] { read_shards(f.dirs); });
  };
  const std::string d5 = (fs::temp_directory_path() / "ffibvs_shard_test_mismatch_").string();
  std::string e = refused("config", [](ShardInfo& s) { s.config_hash = config_hash("other = 1\n"); });
  EXPECT_HAS(e, d5 + "config/shard5: mismatched shard");
  EXPECT_HAS(e, "config hash fnv1a64:");
  EXPECT_HAS(refused("seed", [](ShardInfo& s) { s.seed = 4; }), "seed 4 vs 3");
  // The same config by another path: the datasets' meta.json would name both.
  EXPECT_HAS(refused("path", [](ShardInfo& s) { s.config_file = "./calm.toml"; }), "--config ./calm.toml vs calm.toml");
  EXPECT_HAS(refused("version", [](ShardInfo& s) { s.tool_version = "0.0.9"; }), "tool_version 0.0.9 vs 0.1.0");
  EXPECT_HAS(refused("build", [](ShardInfo& s) { s.build_id = "clang 17 x86_64"; }), "build_id clang 17 x86_64 vs");
  EXPECT_HAS(refused("record", [](ShardInfo& s) { s.record = 2; }), "--record 2 vs 0");
  EXPECT_HAS(refused("camera", [](ShardInfo& s) { s.camera = "images"; }), "--camera images vs features");
  // Another R or N moves the range: a shard of 21 runs, or of 8 shards, with its own range.
  EXPECT_HAS(refused("runs", [](ShardInfo& s) {
               s.runs = 21;
               s.range = shard_range(s.shard, 21);
             }),
             "runs 21 vs 20");
  EXPECT_HAS(refused("count", [](ShardInfo& s) {
               s.shard.count = 8;
               s.range = shard_range(s.shard, 20);
             }),
             "shard count N 8 vs 7");
  EXPECT_HAS(refused("range", [](ShardInfo& s) { s.range.end += 1; }),
             "mismatched shard: runs [14, 18) are not shard 5/7 of 20 runs");
  EXPECT_HAS(refused("verb", [](ShardInfo& s) { s.verb = "replay"; }),
             "a shard of ffibvs replay, not of ffibvs sim, faults or tune");
  EXPECT_HAS(refused("verb_tune", [](ShardInfo& s) {
               s.verb = "tune";
               s.scenarios = {"a.toml"};
             }),
             "verb tune vs sim");  // a tune validation shard among sim shards
  // A shard.json that is not one names the file and the field.
  FakeSet f = fake_set("badjson");
  write_text(f.dirs[1] / kShardMarker, "{\"verb\": \"sim\"}");
  EXPECT_HAS(input_error([&] { read_shards(f.dirs); }), "shard1/shard.json: field 'shard_index' missing");
}

// Faults shards: the outcomes of the runs that finished and the crashes, per fault config; the
// merge reloads each config (which must hash as in the shards) and evaluates all its runs as one
// ffibvs faults does: faults.json equal to the one-machine one, a crash included.
TEST(Shard, FaultShardsMergeIntoOneFaultMatrix) {
  const std::string file = FFIBVS_SOURCE_DIR "/configs/faults/nan_ship_gps.toml";
  const io::Config cfg = io::Config::load(file);
  const FaultConfig fault = read_fault_config(cfg, file);
  constexpr int kRuns = 9;
  constexpr std::uint64_t kSeed = 40;
  const FaultRuns all = run_fault_runs(fault, 0, kRuns, kSeed, 2);
  ASSERT_EQ(all.outcomes.size(), static_cast<std::size_t>(kRuns));
  // Pretend run 4 crashed: its outcome leaves the list, its message joins the crashes.
  FaultRuns whole = all;
  whole.outcomes.erase(whole.outcomes.begin() + 4);
  whole.crashed_runs = {4};
  whole.crashes = {"seed 44: CvodeError: test"};
  FaultMatrixOptions one;
  one.runs = kRuns;
  one.seed = kSeed;
  one.per_run = true;
  one.command = "ffibvs faults --config " + file + " --runs 9 --seed 40";
  const std::vector<FaultResult> expected{evaluate_fault(fault, whole.outcomes, whole.crashes, kRuns, true)};

  const fs::path root = fresh_dir("faults");
  std::vector<fs::path> dirs;
  for (int k = 0; k < 2; ++k) {
    ShardInfo s = info_of(k, 2, kRuns, kSeed);
    s.verb = "faults";
    s.command = one.command;
    s.per_run = true;
    FaultShardEntry e{file, config_hash(cfg.text()), {}, {}};
    std::vector<sim::WorldOutcome> part;
    for (int i = s.range.begin; i < s.range.end; ++i)
      if (i == 4) {
        e.crashed_runs.push_back(4);
        e.crashes.push_back(whole.crashes[0]);
      } else {
        part.push_back(all.outcomes[static_cast<std::size_t>(i)]);
      }
    s.faults.push_back(e);
    dirs.push_back(root / (k == 0 ? "a" : "b"));
    fs::create_directories(dirs.back());
    write_text(dirs.back() / fault_outcomes_name(0), outcomes_csv(part, s.range.begin, e.crashed_runs));
    write_text(dirs.back() / kShardMarker, shard_json(s));
  }
  const ShardSet set = read_shards({dirs[1], dirs[0]});
  ASSERT_EQ(set.fault_runs.size(), 1u);
  EXPECT_EQ(set.fault_runs[0].crashes, whole.crashes);
  EXPECT_EQ(outcomes_csv(set.fault_runs[0].outcomes, 0, {4}), outcomes_csv(whole.outcomes, 0, {4}));
  FaultMatrixOptions merged;
  const std::vector<FaultResult> results = merged_fault_results(set, merged);
  EXPECT_EQ(fault_matrix_json(results, merged), fault_matrix_json(expected, one));
  EXPECT_EQ(fault_matrix_markdown(results, merged), fault_matrix_markdown(expected, one));
  EXPECT_FALSE(results[0].ok);  // the crash is a violated expectation, as on one machine

  // A shard whose crash list and outcomes disagree is refused naming the file and line.
  std::ifstream in(dirs[1] / kShardMarker);  // shard 1: runs 4..8, run 4 crashed
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j["faults"][0]["crashes"] = nlohmann::json::array();
  write_text(dirs[1] / kShardMarker, j.dump());
  EXPECT_HAS(input_error([&] { read_shards(dirs); }), "fault_000.outcomes.csv:");
  // A sim shard does not merge with faults shards.
  const fs::path sim_dir = root / "sim";
  write_shard(sim_dir, info_of(0, 2, kRuns, kSeed), std::vector<sim::WorldOutcome>(4));
  EXPECT_HAS(input_error([&] { read_shards({dirs[0], sim_dir}); }), "verb sim vs faults");
}

}  // namespace
}  // namespace ffibvs::campaign
