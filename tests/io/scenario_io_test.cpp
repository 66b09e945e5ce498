// The one scenario schema (io::read_scenario_config; docs/verbs.md, "One config"): every shipped
// scenario config reads, every table's unknown keys and out-of-range values are refused with
// file, line and key (the using verb's own rules), a tune config is named as such; and config
// files that are not files (a directory, a FIFO, a device) or start with a BOM are named so.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "io/scenario_io.hpp"

using namespace ffibvs;
using namespace ffibvs::io;
namespace fs = std::filesystem;

namespace {

std::string config_error(const std::string& text) {
  try {
    (void)read_scenario_config(Config::parse(text, "s.toml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string load_error(const fs::path& p) {
  try {
    (void)Config::load(p);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ScenarioConfig, EveryShippedScenarioConfigReads) {
  int n = 0;
  for (const char* dir : {"configs", "configs/faults"})
    for (const auto& e : fs::directory_iterator(fs::path(FFIBVS_SOURCE_DIR) / dir)) {
      if (e.path().extension() != ".toml") continue;
      const Config c = Config::load(e.path());
      if (c.has("tune")) continue;  // tune configs: ffibvs tune (tests/tune)
      EXPECT_NO_THROW((void)read_scenario_config(c)) << e.path();
      ++n;
    }
  EXPECT_GE(n, 20);
}

TEST(ScenarioConfig, EveryTableRefusesAnUnknownKeyNamingLineAndKey) {
  for (const char* t : {"[ibvs]\nlamda = 3\n", "[world.cvode]\nrtoll = 1e-6\n", "[vision.detector]\nroi_margin = 2\n",
                        "[demo]\nrun = 3\n", "[fault.expect]\nmin_sucess_rate = 0.5\n", "[scenario.ship]\nspeed = 1\n",
                        "[fault]\nnmae = \"x\"\n"}) {
    const std::string e = config_error(std::string("# a scenario\n") + t);
    EXPECT_NE(e.find("s.toml:3: unknown key "), std::string::npos) << t << " -> " << e;
  }
}

TEST(ScenarioConfig, TheUsingVerbsRulesApplyToEveryTable) {
  EXPECT_NE(config_error("[demo]\nruns = -3\n").find("s.toml:2: demo.runs = -3: allowed [1, 100000]"),
            std::string::npos);
  EXPECT_NE(config_error("[demo]\nseed = -1\n").find("demo.seed = -1"), std::string::npos);
  EXPECT_NE(config_error("[pad]\ndictionary = \"DICT_BOGUS\"\n").find("s.toml:2: pad.dictionary"),
            std::string::npos);
  EXPECT_NE(config_error("[world.cvode]\nmax_step_s = 1e-300\n").find("s.toml:2: world.cvode.max_step_s = 1e-300"),
            std::string::npos);
  EXPECT_NE(config_error("[world.cvode]\nrtol = 1e-300\n").find("world.cvode.rtol"), std::string::npos);
  EXPECT_NE(config_error("[vision.print]\ndpi = -1\n").find("vision.print.dpi"), std::string::npos);
  EXPECT_NE(config_error("[fault.expect]\nmin_success_rate = 1.5\n").find("fault.expect.min_success_rate"),
            std::string::npos);
  EXPECT_NE(config_error("[tune]\nconfig = \"x.toml\"\n").find("this is a tune config"), std::string::npos);
  EXPECT_EQ(config_error("[demo]\nruns = 3\n[fault]\nname = \"f\"\n[vision.bands]\nmin_tag_px = 30\n"), "");
}

TEST(DemoParams, ValidateNamesTheKey) {
  const auto key_of = [](DemoParams d) {
    try {
      d.validate("demo");
    } catch (const InvalidParameter& e) {
      return e.key();
    }
    return std::string();
  };
  EXPECT_EQ(key_of({}), "");
  EXPECT_EQ(key_of({0, 1}), "demo.runs");
  EXPECT_EQ(key_of({100001, 1}), "demo.runs");
  EXPECT_EQ(key_of({1, -1}), "demo.seed");
  EXPECT_EQ(key_of({1, 2147483648LL}), "demo.seed");
}

TEST(ScenarioConfig, AModelCConfigReadAwayFromItsTrackSkipsTheTrack) {
  const std::string text = "[world]\nship_model = \"recorded\"\n[world.ship_c]\nfile = \"track.csv\"\n";
  EXPECT_NE(config_error(text).find("world.ship_c.file"), std::string::npos);  // no track.csv beside s.toml
  ScenarioReadOptions o;
  o.load_ship_track = false;
  EXPECT_NO_THROW((void)read_scenario_config(Config::parse(text, "meta.json[config]"), o));
}

TEST(ConfigLoad, NamesADirectoryAFifoADeviceAndABom) {
  const fs::path d = fs::temp_directory_path() / "ffibvs_scenario_io_test";
  fs::remove_all(d);
  fs::create_directories(d);
  EXPECT_NE(load_error(d).find(": is a directory, not a config file"), std::string::npos);
  const fs::path fifo = d / "pipe.toml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(load_error(fifo).find(": is a FIFO (named pipe), not a config file"), std::string::npos);
  EXPECT_NE(load_error("/dev/zero").find("/dev/zero: is a character device, not a config file"), std::string::npos);
  EXPECT_NE(load_error(d / "none.toml").find(": no such config file"), std::string::npos);
  std::ofstream(d / "bom.toml", std::ios::binary) << "\xEF\xBB\xBF[ibvs]\nk_per_px = 0.1\n";
  EXPECT_NE(load_error(d / "bom.toml").find("bom.toml:1: starts with a UTF-8 byte order mark (BOM)"),
            std::string::npos);
  fs::remove_all(d);
}
