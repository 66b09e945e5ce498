// The held-out validation of ffibvs tune in shards (lib/campaign/heldout_shard.hpp), without a
// process, on real landings (2 scenarios x 6 held-out seeds x 2 stacks): N = 1, 2, 3 shards, each
// flying only its range, merged in shuffled order, give report.json's `heldout` section of one
// machine bit for bit (every statistic, the cost); a shard of another tuned config, a tuned or tune
// config changed after the shards, a missing, duplicated or partial shard and a sim shard among
// them are refused, naming the shard or the file; a tune config without a held-out validation is
// refused naming its key. The binary's end to end is tests/tools/tune_shard_test.sh.

#include "campaign/heldout_shard.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>

#include "../formats/input_error.hpp"
#include "core/error.hpp"
#include "io/config.hpp"

namespace ffibvs::campaign {
namespace {
namespace fs = std::filesystem;

using test::input_error;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

const std::string kSrc = FFIBVS_SOURCE_DIR;
constexpr int kRuns = 6;
constexpr std::uint64_t kSeed = 1001;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ffibvs_heldout_shard_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file, std::ios::binary) << text; }

// A tune config (calm sea and paper_ss4 scenarios, 6 held-out seeds) and a tuned config with
// ibvs.k_per_px scaled by `k_scale`, in dir.
struct Fixture {
  fs::path tune, tuned;
};
Fixture fixture(const fs::path& dir, double k_scale = 0.7, const std::string& extra = "") {
  Fixture f{dir / "tune.toml", dir / "tuned.toml"};
  write_text(f.tune, "[tune]\nconfig = \"" + kSrc + "/tests/data/calm.toml\"\nthreads = 2\n" + extra +
                         "[tune.closed_loop]\nscenarios = [\"" + kSrc + "/tests/data/calm.toml\", \"" + kSrc +
                         "/configs/paper_ss4.toml\"]\ntrain_runs = 2\nheldout_seed = " + std::to_string(kSeed) +
                         "\nheldout_runs = " + std::to_string(kRuns) +
                         "\n[[tune.closed_loop.params]]\nkey = \"ibvs.k_per_px\"\nlower = 0.001\nupper = 0.1\n");
  const tune::TuneSetup s = tune::load_tune_setup(f.tune);
  write_text(f.tuned, tune::tuned_config_text(s.base_text, "calm.toml",
                                              {{"ibvs.k_per_px", s.defaults.ibvs.k_per_px * k_scale}}, "test"));
  return f;
}

// Shard k of n of v into dir (as `ffibvs tune --validate-only --shard k/n` writes it).
void write_shard(const HeldoutValidation& v, int k, int n, const fs::path& dir, double wall = 0.5) {
  const ShardSpec s{k, n};
  const HeldoutRuns r = fly_heldout(v, shard_range(s, kRuns), 1);
  io::OutputDir out = io::OutputDir::open(dir, {"tune", kShardMarker, false});
  write_heldout_shard(heldout_shard_info(v, s, "9.9.9", 1 + k % 2, wall + k), r, out);
}

// The shards 0..n-1 of v in root/shard<k>.
std::vector<fs::path> write_shards(const HeldoutValidation& v, int n, const fs::path& root) {
  std::vector<fs::path> dirs;
  for (int k = 0; k < n; ++k) {
    dirs.push_back(root / ("shard" + std::to_string(k)));
    write_shard(v, k, n, dirs.back());
  }
  return dirs;
}

nlohmann::json without_wall(nlohmann::json j) {
  j.erase("wall_seconds");
  return j;
}

TEST(HeldoutShard, MergeOfAnyShardCountEqualsOneTuningsHeldoutSection) {
  const Fixture f = fixture(fresh_dir("equal"));
  const HeldoutValidation v = load_heldout_validation(f.tune, f.tuned);
  ASSERT_NE(v.tuned.ibvs.k_per_px, v.setup.defaults.ibvs.k_per_px);
  // One machine: what run_tuning computes for report.json's heldout section.
  const tune::TuneConfig& t = v.setup.config;
  const tune::ScenarioSetStats d = tune::evaluate_scenarios(v.setup.defaults, v.setup.scenarios, kSeed, kRuns, t.cl, 2);
  const tune::ScenarioSetStats u = tune::evaluate_scenarios(v.tuned, v.setup.scenarios, kSeed, kRuns, t.cl, 2);
  const nlohmann::json one = tune::heldout_json(d, u, kSeed, kRuns, t.scenarios);
  ASSERT_GT(d.all.touchdowns, 2);  // the statistics are not all NaN
  ASSERT_NE(d.cost, u.cost);       // the two stacks differ: a swap would be seen
  ASSERT_EQ(one["tuned"]["per_scenario"].size(), 2u);
  EXPECT_EQ(one["tuned"]["runs"], 2 * kRuns);

  // The unsharded --validate-only.
  const nlohmann::json whole =
      nlohmann::json::parse(heldout_result_json(v, fly_heldout(v, {0, kRuns}, 2), "9.9.9", 2, 1.5));
  EXPECT_EQ(without_wall(whole["heldout"]), one);
  EXPECT_EQ(whole["heldout"]["wall_seconds"], 1.5);
  EXPECT_EQ(whole["tuned_config"], f.tuned.string());

  std::mt19937 rng(7);
  for (const int n : {1, 2, 3}) {
    std::vector<fs::path> dirs = write_shards(v, n, fresh_dir("equal_" + std::to_string(n)));
    std::shuffle(dirs.begin(), dirs.end(), rng);
    const ShardSet set = read_shards(dirs);
    const nlohmann::json m = nlohmann::json::parse(merged_heldout_json(set));
    EXPECT_EQ(without_wall(m["heldout"]), one) << n << " shards";
    EXPECT_EQ(m["heldout"]["tuned"]["cost"].get<double>(), u.cost) << n;  // bit for bit
    EXPECT_EQ(m["heldout"]["defaults"]["cost"].get<double>(), d.cost) << n;
    // Machine fields: wall time the shards' sum (0.5 + k each), threads the largest.
    EXPECT_DOUBLE_EQ(m["heldout"]["wall_seconds"].get<double>(), 0.5 * n + n * (n - 1) / 2.0) << n;
    EXPECT_EQ(m["threads"], n > 1 ? 2 : 1);
    EXPECT_EQ(m["tool_version"], "9.9.9");
    EXPECT_EQ(m["tune_config"], f.tune.string());
  }
}

TEST(HeldoutShard, AShardOfAnotherTunedConfigIsRefusedNamingIt) {
  const fs::path root = fresh_dir("other_tuned");
  const Fixture f = fixture(root);
  const HeldoutValidation v = load_heldout_validation(f.tune, f.tuned);
  std::vector<fs::path> dirs = write_shards(v, 3, root);
  // Shard 1 again with another tuned config (same tune config, same seeds).
  const fs::path other = root / "other.toml";
  const tune::TuneSetup s = tune::load_tune_setup(f.tune);
  write_text(other, tune::tuned_config_text(s.base_text, "calm.toml", {{"ibvs.k_per_px", 0.01}}, "other"));
  fs::remove_all(dirs[1]);
  write_shard(load_heldout_validation(f.tune, other), 1, 3, dirs[1]);
  const std::string e = input_error([&] { read_shards(dirs); });
  EXPECT_HAS(e, dirs[1].string() + ": mismatched shard");
  EXPECT_HAS(e, "tuned config " + other.string() + " vs " + f.tuned.string());
  EXPECT_HAS(e, "tuned config hash");

  // The same path with other contents: only the hash tells.
  const fs::path copy = root / "copy.toml";
  fs::copy_file(f.tuned, copy);
  const std::vector<fs::path> again = write_shards(load_heldout_validation(f.tune, copy), 3, root / "again");
  fs::copy_file(other, copy, fs::copy_options::overwrite_existing);
  fs::remove_all(again[2]);
  write_shard(load_heldout_validation(f.tune, copy), 2, 3, again[2]);
  const std::string e2 = input_error([&] { read_shards(again); });
  EXPECT_HAS(e2, again[2].string() + ": mismatched shard");
  EXPECT_HAS(e2, "tuned config hash");
  EXPECT_EQ(e2.find("tuned config " + copy.string()), std::string::npos) << e2;  // the same path
}

TEST(HeldoutShard, ConfigsChangedAfterTheShardsAreRefusedNamingTheFile) {
  const fs::path root = fresh_dir("changed");
  const Fixture f = fixture(root);
  const HeldoutValidation v = load_heldout_validation(f.tune, f.tuned);
  const std::vector<fs::path> dirs = write_shards(v, 2, root);
  EXPECT_EQ(input_error([&] { merged_heldout_json(read_shards(dirs)); }), "");
  const std::string tuned_text = [&] {
    std::ifstream in(f.tuned, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  write_text(f.tuned, tuned_text + "# edited\n");  // any change of the text, even a comment
  std::string e = input_error([&] { merged_heldout_json(read_shards(dirs)); });
  EXPECT_HAS(e, f.tuned.string() + ": changed since the shards ran");
  EXPECT_HAS(e, "shard 0: " + dirs[0].string());
  write_text(f.tuned, tuned_text);
  // The tune config: other weights give another cost from the same outcomes.
  {
    std::ifstream in(f.tune, std::ios::binary);
    const std::string t(std::istreambuf_iterator<char>(in), {});
    write_text(f.tune, t + "[tune.closed_loop.weights]\nfail_penalty_m = 1.0\n");
  }
  e = input_error([&] { merged_heldout_json(read_shards(dirs)); });
  EXPECT_HAS(e, f.tune.string() + ": changed since the shards ran");
}

TEST(HeldoutShard, MissingDuplicatedPartialAndForeignShardsAreRefused) {
  const fs::path root = fresh_dir("refusals");
  const Fixture f = fixture(root);
  const HeldoutValidation v = load_heldout_validation(f.tune, f.tuned);
  std::vector<fs::path> dirs = write_shards(v, 3, root);
  EXPECT_HAS(input_error([&] { read_shards({dirs[0], dirs[2]}); }), "1 of 3 shards missing (K = 1)");
  EXPECT_HAS(input_error([&] { read_shards({dirs[0], dirs[1], dirs[2], dirs[1]}); }),
             dirs[1].string() + ": duplicated shard 1/3");
  // Partial: an outcome file cut after its header, a leftover .partial, no marker.
  const fs::path cut = dirs[2] / heldout_outcomes_name(true, 1);
  const std::string header = [&] {
    std::ifstream in(cut);
    std::string h;
    std::getline(in, h);
    return h;
  }();
  write_text(cut, header + "\n");
  EXPECT_HAS(input_error([&] { read_shards(dirs); }), cut.string());
  write_text(dirs[1] / "x.partial", "");
  EXPECT_HAS(input_error([&] { read_shards(dirs); }), dirs[1].string() + ": partial shard: leftover x.partial");
  fs::remove(dirs[1] / "x.partial");
  fs::remove(dirs[0] / kShardMarker);
  EXPECT_HAS(input_error([&] { read_shards(dirs); }), dirs[0].string() + ": partial shard: no shard.json");
  // A sim shard among tune shards.
  write_shard(v, 0, 3, dirs[0] = root / "again0");
  ShardInfo sim_info = heldout_shard_info(v, {1, 3}, "9.9.9", 1, 0.0);
  sim_info.verb = "sim";
  const fs::path sim_dir = root / "sim1";
  fs::create_directories(sim_dir);
  write_text(sim_dir / kShardMarker, shard_json(sim_info));
  EXPECT_HAS(input_error([&] { read_shards({dirs[0], sim_dir, dirs[2]}); }), "verb sim vs tune");
}

TEST(HeldoutShard, ATuneConfigWithoutAValidationIsRefusedNamingTheKey) {
  const fs::path dir = fresh_dir("none");
  Fixture f = fixture(dir);
  std::ifstream in(f.tune, std::ios::binary);
  std::string t(std::istreambuf_iterator<char>(in), {});
  in.close();
  t.replace(t.find("heldout_runs = 6"), 16, "heldout_runs = 0");
  write_text(f.tune, t);
  try {
    load_heldout_validation(f.tune, f.tuned);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "tune.toml");
    EXPECT_HAS(e.what(), "tune.closed_loop.heldout_runs = 0: no held-out validation to run");
  }
}

}  // namespace
}  // namespace ffibvs::campaign
