// Every validate() rule of SourceParams / EstimatorParams: an invalid value throws
// InvalidParameter naming the full key; the documented edge values are accepted.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "estimation/ship_estimator.hpp"

namespace ffibvs::estimation {
namespace {

struct Rule {
  std::string field;
  std::function<void(SourceParams&)> break_it;
};

std::vector<Rule> source_rules() {
  const double nan = std::nan("");
  return {
      {"q_psd", [](SourceParams& p) { p.q_psd = -1.0; }},
      {"q_psd", [](SourceParams& p) { p.q_psd = INFINITY; }},
      {"q_psd", [=](SourceParams& p) { p.q_psd = nan; }},
      {"r_pos_m2", [](SourceParams& p) { p.r_pos_m2 = 0.0; }},
      {"r_pos_m2", [](SourceParams& p) { p.r_pos_m2 = INFINITY; }},
      {"r_vel_m2s2", [](SourceParams& p) { p.r_vel_m2s2 = -0.1; }},
      {"r_pseudo", [](SourceParams& p) { p.r_pseudo = 0.0; }},
      {"r_pseudo", [=](SourceParams& p) { p.r_pseudo = nan; }},
      {"timeout_s", [](SourceParams& p) { p.timeout_s = 0.0; }},
      {"timeout_s", [=](SourceParams& p) { p.timeout_s = nan; }},
      {"gate_nis", [](SourceParams& p) { p.gate_nis = -1.0; }},
      {"gate_nis", [=](SourceParams& p) { p.gate_nis = nan; }},
      {"init_pos_var_m2", [](SourceParams& p) { p.init_pos_var_m2 = 0.0; }},
      {"init_vel_var", [](SourceParams& p) { p.init_vel_var = -1.0; }},
      {"init_higher_var", [](SourceParams& p) { p.init_higher_var = INFINITY; }},
  };
}

std::string thrown_key(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidParameter& e) {
    return e.key();
  }
  return "<nothing thrown>";
}

TEST(EstimatorParams, DefaultsAreValid) {
  EXPECT_NO_THROW(EstimatorParams{}.validate("estimator"));
  EXPECT_NO_THROW(SourceParams::gps_defaults().validate("x"));
  EXPECT_NO_THROW(SourceParams::camera_defaults().validate("x"));
}

TEST(EstimatorParams, EveryInvalidSourceFieldNamesItsKey) {
  for (const char* src : {"gps", "camera"})
    for (const Rule& r : source_rules()) {
      EstimatorParams p;
      r.break_it(std::string(src) == "gps" ? p.gps : p.camera);
      const std::string want = std::string("estimator.") + src + "." + r.field;
      EXPECT_EQ(thrown_key([&] { p.validate("estimator"); }), want);
      // The estimator and the source filter validate on construction.
      EXPECT_EQ(thrown_key([&] { ShipEstimator e(p); }), want);
      SourceParams sp = SourceParams::gps_defaults();
      r.break_it(sp);
      EXPECT_EQ(thrown_key([&] { GpsFilter f(sp, "src"); }), "src." + r.field);
    }
}

TEST(EstimatorParams, InvalidFusionRuleNamesItsKey) {
  EstimatorParams p;
  p.fusion = static_cast<FusionRule>(7);
  EXPECT_EQ(thrown_key([&] { p.validate("estimator"); }), "estimator.fusion");
  p.fusion = static_cast<FusionRule>(-1);
  EXPECT_EQ(thrown_key([&] { p.validate("est"); }), "est.fusion");
}

TEST(EstimatorParams, DocumentedEdgeValuesAreAccepted) {
  SourceParams p;
  p.q_psd = 0.0;           // deterministic polynomial
  p.r_pseudo = INFINITY;   // pseudo-measurement off
  p.gate_nis = 0.0;        // no gate
  EXPECT_NO_THROW(p.validate("s"));
  p.gate_nis = INFINITY;   // no gate
  EXPECT_NO_THROW(p.validate("s"));
}

}  // namespace
}  // namespace ffibvs::estimation
