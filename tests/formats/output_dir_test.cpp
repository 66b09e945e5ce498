// The output policy of every verb (io::OutputDir, io::OutputFiles; docs/verbs.md, "Outputs"):
// refusal without force, exactly the earlier manifest removed with force, the marker removed
// first and written last, .partial leftovers cleaned, a hostile manifest refused.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "formats/output_dir.hpp"
#include "input_error.hpp"

using namespace ffibvs;
using namespace ffibvs::io;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ffibvs_output_dir_test_" + name);
  fs::remove_all(d);
  return d;
}

void put(const fs::path& f, const std::string& text) {
  fs::create_directories(f.parent_path());
  std::ofstream(f, std::ios::binary) << text;
}

std::string get(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Every path under d, relative ("a", "a/b"), the manifests included.
std::set<std::string> tree(const fs::path& d) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(d)) out.insert(fs::relative(e.path(), d).generic_string());
  return out;
}

using ffibvs::test::input_error;

OutputDir::Spec sim_spec(bool force) { return {"sim", "summary.json", force}; }

/// An earlier complete "sim" output: runs.csv, run_0000/ (built by another writer), the marker.
void earlier_sim(const fs::path& d, int datasets) {
  OutputDir o = OutputDir::open(d, sim_spec(false));
  o.write("runs.csv", "old runs\n");
  for (int i = 0; i < datasets; ++i) put(o.add("run_000" + std::to_string(i)) / "meta.json", "{}\n");
  o.commit("old summary\n");
}

}  // namespace

TEST(OutputDir, WritesFilesThenTheMarkerAndListsThemInTheManifest) {
  const fs::path d = fresh("write");
  earlier_sim(d, 2);
  EXPECT_EQ(get(d / "summary.json"), "old summary\n");
  EXPECT_EQ(tree(d), (std::set<std::string>{".ffibvs-sim.manifest", "runs.csv", "run_0000", "run_0000/meta.json",
                                            "run_0001", "run_0001/meta.json", "summary.json"}));
  const std::string m = get(d / OutputDir::manifest_name("sim"));
  EXPECT_NE(m.find("\nsummary.json\nruns.csv\nrun_0000\nrun_0001\n"), std::string::npos) << m;
}

TEST(OutputDir, RefusesANonEmptyDirectoryWithoutForceAndTouchesNothing) {
  const fs::path d = fresh("refuse");
  earlier_sim(d, 1);
  const auto before = tree(d);
  const std::string e = input_error([&] { (void)OutputDir::open(d, sim_spec(false)); });
  EXPECT_NE(e.find("not empty (holds an earlier sim output); use --force"), std::string::npos) << e;
  // A directory with someone else's file is refused too (item 9: no mixing).
  const fs::path other = fresh("refuse_other");
  put(other / "notes.txt", "mine\n");
  EXPECT_NE(input_error([&] { (void)OutputDir::open(other, sim_spec(false)); }).find("not empty;"),
            std::string::npos);
  EXPECT_EQ(tree(d), before);
  // A file where the directory should be.
  const fs::path file = fresh("refuse_file");
  put(file, "x");
  EXPECT_NE(input_error([&] { (void)OutputDir::open(file, sim_spec(true)); }).find("is a file, not a directory"),
            std::string::npos);
  // A path that cannot be created (under a file) is refused by open(), before the verb computes.
  const std::string sub = (file / "a" / "b").string();
  EXPECT_EQ(input_error([&] { (void)OutputDir::open(file / "a" / "b", sim_spec(true)); }),
            sub + ": cannot be created: " + file.string() + " is a file, not a directory");
  EXPECT_EQ(input_error([&] { (void)OutputFiles::open({file / "a" / "d.csv"}, {"--out"}, true); }),
            "--out " + (file / "a" / "d.csv").string() + ": cannot be created: " + file.string() +
                " is a file, not a directory");
  EXPECT_EQ(input_error([&] { (void)OutputDir::open(fresh("refuse_absent") / "a" / "b", sim_spec(false)); }), "");
}

TEST(OutputDir, ForceRemovesExactlyTheEarlierManifestAndNothingElse) {
  const fs::path d = fresh("force");
  earlier_sim(d, 6);
  put(d / "notes.txt", "the user's\n");
  put(d / "run_0004.partial" / "x.csv", "half");  // an interrupted dataset of the earlier run
  OutputDir o = OutputDir::open(d, sim_spec(true));
  EXPECT_TRUE(fs::exists(d / "summary.json"));  // open() removes nothing
  o.write("runs.csv", "new runs\n");             // first write: begin() cleans
  put(o.add("run_0000") / "meta.json", "{\"new\": 1}\n");
  EXPECT_FALSE(fs::exists(d / "summary.json"));  // the old marker went first
  o.commit("new summary\n");
  // Item 11: a --force rerun with 1 dataset into 6 keeps no stale one; the user's file stays.
  EXPECT_EQ(tree(d), (std::set<std::string>{".ffibvs-sim.manifest", "notes.txt", "runs.csv", "run_0000",
                                            "run_0000/meta.json", "summary.json"}));
  EXPECT_EQ(get(d / "runs.csv"), "new runs\n");
  EXPECT_EQ(get(d / "notes.txt"), "the user's\n");
}

TEST(OutputDir, AnInterruptedRunLeavesAManifestThatForceCleans) {
  const fs::path d = fresh("interrupted");
  {
    OutputDir o = OutputDir::open(d, sim_spec(false));
    o.write("runs.csv", "r\n");
    put(fs::path(o.add("run_0000").string() + ".partial") / "ship_nav.csv", "half");  // killed mid-dataset
  }  // no commit: the "process" died here
  EXPECT_FALSE(fs::exists(d / "summary.json"));
  EXPECT_NE(input_error([&] { (void)OutputDir::open(d, sim_spec(false)); }), "");
  OutputDir o = OutputDir::open(d, sim_spec(true));
  o.begin();
  EXPECT_EQ(tree(d), (std::set<std::string>{".ffibvs-sim.manifest"}));
}

TEST(OutputDir, AHostileManifestIsRefusedNamingItsLine) {
  const fs::path d = fresh("hostile");
  const fs::path victim = fresh("hostile_victim");
  put(victim / "precious.txt", "keep\n");
  put(d / OutputDir::manifest_name("sim"), "# ffibvs sim\nruns.csv\n../ffibvs_output_dir_test_hostile_victim\n");
  const std::string e = input_error([&] { (void)OutputDir::open(d, sim_spec(true)); });
  EXPECT_NE(e.find(".ffibvs-sim.manifest:3: \"../ffibvs_output_dir_test_hostile_victim\": not a path inside"),
            std::string::npos)
      << e;
  put(d / OutputDir::manifest_name("sim"), "/etc/passwd\n");
  EXPECT_NE(input_error([&] { (void)OutputDir::open(d, sim_spec(true)); }), "");
  EXPECT_TRUE(fs::exists(victim / "precious.txt"));
  // Nor through a symbolic link inside it.
  fs::remove_all(d);
  fs::create_directories(d);
  fs::create_directory_symlink(victim, d / "link");
  put(d / OutputDir::manifest_name("sim"), "link/precious.txt\n");
  OutputDir via_link = OutputDir::open(d, sim_spec(true));
  EXPECT_NE(input_error([&] { via_link.begin(); }).find("leads out of the directory"), std::string::npos);
  EXPECT_TRUE(fs::exists(victim / "precious.txt"));
  fs::remove_all(d);
  // A last line without its newline (killed while appending) is ignored, not half-used.
  put(d / OutputDir::manifest_name("sim"), "runs.csv\nrun_00");
  put(d / "run_00", "not ours\n");
  OutputDir o = OutputDir::open(d, sim_spec(true));
  o.begin();
  EXPECT_TRUE(fs::exists(d / "run_00"));
}

TEST(OutputDir, SharedDirectoriesRefuseOnlyTheDeclaredFiles) {
  const fs::path d = fresh("shared");
  put(d / "ship_nav.csv", "from nmea\n");
  put(d / "import.json", "{}\n");
  const auto spec = [](bool force) {
    return OutputDir::Spec{"import px4", "", force, OutputDir::Sharing::Shared, {"uav_nav.csv", "touchdown.json"}};
  };
  {
    OutputDir o = OutputDir::open(d, spec(false));  // other streams are fine
    o.write("uav_nav.csv", "uav 1\n");
    o.write("touchdown.json", "{}\n");
    o.update("import.json", "{\"origin\": 1}\n");
  }
  EXPECT_NE(input_error([&] { (void)OutputDir::open(d, spec(false)); }).find("uav_nav.csv: exists; use --force"),
            std::string::npos);
  {
    OutputDir o = OutputDir::open(d, spec(true));
    o.write("uav_nav.csv", "uav 2\n");  // this import found no touchdown: the old one goes
  }
  EXPECT_EQ(get(d / "uav_nav.csv"), "uav 2\n");
  EXPECT_FALSE(fs::exists(d / "touchdown.json"));
  EXPECT_EQ(get(d / "ship_nav.csv"), "from nmea\n");       // another import's stream: kept
  EXPECT_EQ(get(d / "import.json"), "{\"origin\": 1}\n");  // shared: never removed
}

TEST(OutputDir, AdoptMovesABuiltDirectoryInWithTheMarkerLast) {
  const fs::path d = fresh("adopt");
  const fs::path built = fresh("adopt_built");
  put(built / "meta.json", "{}\n");
  put(built / "ship_nav.csv", "s\n");
  OutputDir o = OutputDir::open(d, {"synth", "meta.json", false});
  o.adopt(built);
  EXPECT_FALSE(fs::exists(built));
  EXPECT_EQ(tree(d), (std::set<std::string>{".ffibvs-synth.manifest", "meta.json", "ship_nav.csv"}));
}

TEST(OutputFiles, EveryFileIsCheckedBeforeAnyIsWritten) {
  const fs::path d = fresh("files");
  put(d / "pad.toml", "old layout\n");
  fs::create_directories(d / "sub");
  EXPECT_NE(input_error([&] { (void)OutputFiles::open({d / "pad.png", d / "pad.toml"}, {"--out", "--layout"}, false); })
                .find("--layout " + (d / "pad.toml").string() + ": exists; use --force"),
            std::string::npos);
  EXPECT_NE(input_error([&] { (void)OutputFiles::open({d / "sub"}, {"--out"}, true); }).find("is a directory"),
            std::string::npos);
  EXPECT_NE(input_error([&] { (void)OutputFiles::open({d / "a.png", d / "a.png"}, {"--out", "--layout"}, true); })
                .find("the same file as"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(d / "pad.png"));
  const OutputFiles f = OutputFiles::open({d / "pad.png", d / "new" / "pad.toml"}, {}, true);
  f.write(d / "pad.png", "png");
  f.write(d / "new" / "pad.toml", "layout");
  EXPECT_EQ(get(d / "new" / "pad.toml"), "layout");
  EXPECT_FALSE(fs::exists(d / "pad.png.partial"));
}
