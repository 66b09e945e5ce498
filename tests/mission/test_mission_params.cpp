// Tests of MissionParams / GuidanceParams: the paper's defaults and every validate() rule.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "mission/landing_state_machine.hpp"
#include "mission/mission_params.hpp"

namespace {

using ffibvs::InvalidParameter;
using ffibvs::mission::LandingStateMachine;
using ffibvs::mission::MissionParams;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Expects p.validate("mission") to throw InvalidParameter with exactly this key.
void expect_key(const MissionParams& p, const std::string& key) {
  try {
    p.validate("mission");
    ADD_FAILURE() << "no throw, expected key " << key;
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), key) << e.what();
  }
}

TEST(MissionParams, DefaultsAreThePapersNumbersAndValid) {
  const MissionParams p;
  EXPECT_EQ(p.rendezvous_height_m, 15.0);
  EXPECT_EQ(p.rendezvous_radius_m, 5.0);
  EXPECT_EQ(p.rendezvous_zone_height_m, 2.0);
  EXPECT_EQ(p.rendezvous_dwell_s, 3.0);
  EXPECT_EQ(p.hold_to_rising_s, 3.0);
  EXPECT_EQ(p.lost_reset_s, 5.0);
  EXPECT_EQ(p.level_complete_s, 3.0);
  EXPECT_EQ(p.rising_speed_mps, 1.0);
  EXPECT_NO_THROW(p.validate("mission"));
}

struct Field {
  std::string key;
  std::function<void(MissionParams&, double)> set;
  bool zero_allowed;  // durations may be 0; heights, speeds, gains, thresholds may not
};

std::vector<Field> fields() {
  std::vector<Field> f = {
      {"mission.rendezvous_height_m", [](MissionParams& p, double v) { p.rendezvous_height_m = v; }, false},
      {"mission.rendezvous_radius_m", [](MissionParams& p, double v) { p.rendezvous_radius_m = v; }, false},
      {"mission.rendezvous_zone_height_m", [](MissionParams& p, double v) { p.rendezvous_zone_height_m = v; }, false},
      {"mission.rendezvous_dwell_s", [](MissionParams& p, double v) { p.rendezvous_dwell_s = v; }, true},
      {"mission.hold_to_rising_s", [](MissionParams& p, double v) { p.hold_to_rising_s = v; }, true},
      {"mission.lost_reset_s", [](MissionParams& p, double v) { p.lost_reset_s = v; }, false},
      {"mission.level_complete_s", [](MissionParams& p, double v) { p.level_complete_s = v; }, true},
      {"mission.rising_speed_mps", [](MissionParams& p, double v) { p.rising_speed_mps = v; }, false},
      {"mission.landing_descent_rate_mps", [](MissionParams& p, double v) { p.landing_descent_rate_mps = v; }, false},
      {"mission.guidance.kp_horizontal_per_s", [](MissionParams& p, double v) { p.guidance.kp_horizontal_per_s = v; }, false},
      {"mission.guidance.kp_vertical_per_s", [](MissionParams& p, double v) { p.guidance.kp_vertical_per_s = v; }, false},
      {"mission.guidance.max_horizontal_speed_mps", [](MissionParams& p, double v) { p.guidance.max_horizontal_speed_mps = v; }, false},
      {"mission.guidance.max_vertical_speed_mps", [](MissionParams& p, double v) { p.guidance.max_vertical_speed_mps = v; }, false},
  };
  for (std::size_t i = 0; i < 3; ++i)
    f.push_back({"mission.completion_threshold_px[" + std::to_string(i) + "]",
                 [i](MissionParams& p, double v) { p.completion_threshold_px[i] = v; }, false});
  return f;
}

TEST(MissionParams, EveryFieldRejectsNegativeNaNAndInfinityWithItsKey) {
  for (const Field& f : fields()) {
    SCOPED_TRACE(f.key);
    for (double bad : {-1.0, -1e-9, kNaN, kInf, -kInf}) {
      MissionParams p;
      f.set(p, bad);
      expect_key(p, f.key);
    }
  }
}

TEST(MissionParams, ZeroIsRejectedExceptForDurations) {
  for (const Field& f : fields()) {
    SCOPED_TRACE(f.key);
    MissionParams p;
    f.set(p, 0.0);
    if (f.zero_allowed) {  // e.g. hold_to_rising_s = 0: Hold lasts one step
      EXPECT_NO_THROW(p.validate("mission"));
    } else {
      expect_key(p, f.key);
    }
  }
}

TEST(MissionParams, PositiveValuesAreAccepted) {
  for (const Field& f : fields()) {
    SCOPED_TRACE(f.key);
    MissionParams p;
    f.set(p, f.key == "mission.lost_reset_s" ? 7.5 : 0.25);
    EXPECT_NO_THROW(p.validate("mission"));
  }
}

TEST(MissionParams, LostResetMustExceedHoldToRising) {
  MissionParams p;
  p.hold_to_rising_s = 5.0;
  p.lost_reset_s = 5.0;  // equal: Rising could never be flown
  expect_key(p, "mission.lost_reset_s");
  p.lost_reset_s = 4.0;
  expect_key(p, "mission.lost_reset_s");
  p.lost_reset_s = 5.001;
  EXPECT_NO_THROW(p.validate("mission"));
}

TEST(MissionParams, PrefixIsUsedVerbatim) {
  MissionParams p;
  p.guidance.max_vertical_speed_mps = -2.0;
  try {
    p.validate("run.mission");
    FAIL() << "no throw";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "run.mission.guidance.max_vertical_speed_mps");
  }
  try {
    p.guidance.validate("");
    FAIL() << "no throw";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "max_vertical_speed_mps");
  }
}

TEST(MissionParams, LandingStateMachineConstructorValidates) {
  MissionParams p;
  p.completion_threshold_px[1] = kNaN;
  try {
    LandingStateMachine sm(p);
    FAIL() << "no throw";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.key(), "mission.completion_threshold_px[1]");
  }
}

}  // namespace
