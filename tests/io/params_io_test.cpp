#include <gtest/gtest.h>

#include "io/params_io.hpp"

using namespace ffibvs;
using namespace ffibvs::io;

namespace {
std::string error_of(const std::string& toml) {
  try {
    const Config c = Config::parse(toml, "p.toml");
    (void)read_stack_params(c);
    (void)read_kinematic_scenario(c);
    c.reject_unknown();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ReadStackParams, BundledDefaultConfigLoadsCleanly) {
  const Config c = Config::load(FFIBVS_SOURCE_DIR "/configs/default.toml");
  const stack::StackParams s = read_stack_params(c);
  (void)read_kinematic_scenario(c);
  c.touch("demo");
  EXPECT_NO_THROW(c.reject_unknown());
  EXPECT_NEAR(s.camera.fx_px, 1024.0 / std::tan(0.895), 1e-9);
  EXPECT_DOUBLE_EQ(s.levels[0].side_m, 2.2);  // from the pad, not from [ibvs]
  EXPECT_DOUBLE_EQ(s.levels[1].side_m, 0.68);
}

TEST(ReadStackParams, ValuesReachTheirStructs) {
  const Config c = Config::parse(
      "[ibvs]\nk_per_px = 0.02\ndepth = \"altitude\"\n[ibvs.level2]\nlambda = 0.8\n"
      "[estimator]\nfusion = \"covariance_intersection\"\n[estimator.camera]\nr_pos_m2 = 0.5\n"
      "[mission]\nrendezvous_height_m = 12\n[camera]\nfx_px = 900\nwidth_px = 1000\nheight_px = 800\n"
      "mount = \"gimbal_level\"\n",
      "v.toml");
  const stack::StackParams s = read_stack_params(c);
  EXPECT_DOUBLE_EQ(s.ibvs.k_per_px, 0.02);
  EXPECT_EQ(s.ibvs.depth, ibvs::DepthSource::Altitude);
  EXPECT_DOUBLE_EQ(s.levels[1].lambda, 0.8);
  EXPECT_EQ(s.estimator.fusion, estimation::FusionRule::CovarianceIntersection);
  EXPECT_DOUBLE_EQ(s.estimator.camera.r_pos_m2, 0.5);
  EXPECT_DOUBLE_EQ(s.mission.rendezvous_height_m, 12);
  EXPECT_DOUBLE_EQ(s.camera.fx_px, 900);
  EXPECT_DOUBLE_EQ(s.camera.fy_px, 900);
  EXPECT_DOUBLE_EQ(s.camera.cx_px, 500);
  EXPECT_EQ(s.mount, stack::CameraMount::GimbalLevel);
  EXPECT_NO_THROW(c.reject_unknown());
}

TEST(ReadStackParams, BadValuesNameFileLineKeyValueAndRange) {
  EXPECT_EQ(error_of("[ibvs.level1]\n\nlambda = -0.5\n"),
            "p.toml:3: ibvs.level1.lambda = -0.5: allowed (0, inf)");
  EXPECT_EQ(error_of("[camera]\nhfov_rad = 3.2\n"), "p.toml:2: camera.hfov_rad = 3.2: allowed (0, 3.141592654)");
  EXPECT_EQ(error_of("[camera]\nfx_px = 0\n"), "p.toml:2: camera.fx_px = 0: allowed (0, inf)");
  EXPECT_NE(error_of("[estimator.gps]\nr_pos_m2 = nan\n").find("p.toml:2: estimator.gps.r_pos_m2 = nan"),
            std::string::npos);
  EXPECT_NE(error_of("[estimator]\nfusion = \"average\"\n").find("allowed one of paper, bar_shalom_campo"),
            std::string::npos);
  EXPECT_NE(error_of("[mission]\nlevel_complete_s = -3\n").find("mission.level_complete_s"), std::string::npos);
  EXPECT_NE(error_of("[camera]\nhfov_rad = 1.7\nfx_px = 800\n").find("give one"), std::string::npos);
}

TEST(ReadStackParams, UnknownKeysAndWrongTypesAreRejected) {
  EXPECT_EQ(error_of("[ibvs]\nlamda = 0.5\n"), "p.toml:2: unknown key ibvs.lamda");
  EXPECT_NE(error_of("[ibvs]\nk_per_px = \"big\"\n").find("expected a number"), std::string::npos);
  EXPECT_NE(error_of("[scenario]\np_S_pad_m = [1, 2]\n").find("expected 3"), std::string::npos);
}

TEST(ReadStackParams, PadFromConfigIsValidated) {
  std::string pad;
  const double h1 = 1.1, h2 = 0.34;
  const double sg[4][2] = {{1, -1}, {1, 1}, {-1, 1}, {-1, -1}};
  int id = 10;
  for (int l = 1; l <= 2; ++l)
    for (int s = 0; s < 4; ++s) {
      const double h = l == 1 ? h1 : h2;
      pad += "[[pad.tags]]\nid = " + std::to_string(id++) + "\nlevel = " + std::to_string(l) +
             "\nslot = " + std::to_string(s) + "\ncentre_D_m = [" + std::to_string(sg[s][0] * h) + ", " +
             std::to_string(sg[s][1] * h) + "]\nsize_m = " + (l == 1 ? "0.4" : "0.15") + "\n";
    }
  const std::string centre = "[[pad.tags]]\nid = 30\nlevel = 3\nslot = 0\ncentre_D_m = [0, 0]\nsize_m = 0.25\n";
  EXPECT_EQ(error_of(pad + centre), "");
  const std::string dup = "[[pad.tags]]\nid = 10\nlevel = 3\nslot = 0\ncentre_D_m = [0, 0]\nsize_m = 0.25\n";
  EXPECT_NE(error_of(pad + dup).find("pad.tags[8].id = 10"), std::string::npos) << error_of(pad + dup);
}
