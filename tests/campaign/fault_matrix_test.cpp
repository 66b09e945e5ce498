// The fault matrix without a process: the [fault] schema and its errors, arming, the expectation
// engine on outcomes with known counts, the crash path, and the two reports (docs/faults.md).

#include "campaign/fault_matrix.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

#include "io/config.hpp"

namespace ffibvs::campaign {
namespace {

using mission::State;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The InvalidParameter key of f(), or "" when it does not throw one.
template <class F>
std::string invalid_key(F&& f) {
  try {
    f();
  } catch (const InvalidParameter& e) {
    return e.key();
  }
  return "";
}

std::string config_error(const std::string& text) {
  try {
    read_fault_config(io::Config::parse(text, "f.toml"), "f.toml");
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FaultExpectations, EveryRangeRuleNamesItsKey) {
  EXPECT_EQ(invalid_key([] { FaultExpectations{}.validate("fault.expect"); }), "");
  const auto bad = [](auto set) {
    FaultExpectations e;
    set(e);
    return invalid_key([&] { e.validate("fault.expect"); });
  };
  EXPECT_EQ(bad([](FaultExpectations& e) { e.min_success_rate = 1.5; }), "fault.expect.min_success_rate");
  EXPECT_EQ(bad([](FaultExpectations& e) { e.min_touchdown_rate = -0.1; }), "fault.expect.min_touchdown_rate");
  EXPECT_EQ(bad([](FaultExpectations& e) { e.max_timeout_rate = std::nan(""); }), "fault.expect.max_timeout_rate");
  EXPECT_EQ(bad([](FaultExpectations& e) { e.max_error_mean_m = 0.0; }), "fault.expect.max_error_mean_m");
  EXPECT_EQ(bad([](FaultExpectations& e) { e.max_error_mean_m = std::nan(""); }), "fault.expect.max_error_mean_m");
  EXPECT_EQ(bad([](FaultExpectations& e) { e.min_armed_fraction = 2.0; }), "fault.expect.min_armed_fraction");
  EXPECT_EQ(bad([](FaultExpectations& e) { e.must_visit_fraction = -1.0; }), "fault.expect.must_visit_fraction");
  EXPECT_EQ(bad([](FaultExpectations& e) { e.min_reset_fraction = 1.01; }), "fault.expect.min_reset_fraction");
  EXPECT_EQ(bad([](FaultExpectations& e) { e.max_reset_fraction = -0.5; }), "fault.expect.max_reset_fraction");
}

TEST(FaultConfig, ReaderNamesFileLineAndKey) {
  EXPECT_EQ(config_error("[fault]\nname = \"x\"\n[fault.expect]\nmin_success_rate = 0.5\n"), "");
  EXPECT_NE(config_error("[fault.expect]\n\nmin_success_rate = 1.5\n")
                .find("f.toml:3: fault.expect.min_success_rate = 1.5: allowed [0, 1]"),
            std::string::npos);
  EXPECT_NE(config_error("[fault.expect]\nmax_error_mean_m = -1\n").find("f.toml:2: fault.expect.max_error_mean_m = -1: allowed > 0"),
            std::string::npos);
  EXPECT_NE(config_error("[fault.expect]\nmust_visit = [\"Hold\", \"Ibvs4\"]\n")
                .find("fault.expect.must_visit = \"Ibvs4\": allowed Rendezvous"),
            std::string::npos);
  EXPECT_NE(config_error("[fault]\nnmae = \"x\"\n").find("unknown key fault.nmae"), std::string::npos);
  EXPECT_NE(config_error("[fault.expect]\nmin_sucess_rate = 0.5\n").find("unknown key fault.expect.min_sucess_rate"),
            std::string::npos);
}

TEST(FaultConfig, DefaultsAndTheSimulatorsTables) {
  const FaultConfig f = read_fault_config(
      io::Config::parse("[world]\ntimeout_s = 77.0\n[vision.bands]\nmin_tag_px = 30\n[fault.expect]\n"
                        "must_not_visit = [\"landing\"]\n",
                        "dir/my_fault.toml"),
      "dir/my_fault.toml");
  EXPECT_EQ(f.name, "my_fault");  // the file's stem
  EXPECT_EQ(f.file, "dir/my_fault.toml");
  EXPECT_EQ(f.world.timeout_s, 77.0);
  EXPECT_TRUE(f.expect.no_nan_commands);
  ASSERT_EQ(f.expect.must_not_visit.size(), 1u);
  EXPECT_EQ(f.expect.must_not_visit[0], State::Landing);
  EXPECT_TRUE(f.expect.must_visit.empty());
}

TEST(FaultConfig, AShippedFaultConfigReads) {
  const std::string file = std::string(FFIBVS_SOURCE_DIR) + "/configs/faults/camera_lost_6s.toml";
  const FaultConfig f = read_fault_config(io::Config::load(file), file);
  EXPECT_EQ(f.name, "camera_lost_6s");
  EXPECT_FALSE(f.description.empty());
  EXPECT_EQ(fault_windows(f.world).size(), 1u);  // one camera dropout
}

TEST(FaultConfig, AnotherStackLaidOverItKeepsTheFaultButNotThePaperStacksExpectations) {
  // ffibvs faults --stack: the shipped ours stack over a shipped fault config.
  const std::string dir = std::string(FFIBVS_SOURCE_DIR) + "/configs/";
  const std::string file = dir + "faults/ship_gps_lost_landing.toml";
  const FaultConfig paper = read_fault_config(io::Config::load(file), file);
  const FaultConfig ours =
      read_fault_config(io::Config::load(file, {dir + "stacks/ours.toml"}), file, /*other_stack=*/true);
  EXPECT_EQ(paper.stack.estimator_model, stack::EstimatorModel::Paper);
  EXPECT_EQ(ours.stack.estimator_model, stack::EstimatorModel::Deck);
  EXPECT_TRUE(ours.stack.terminal_enabled);
  EXPECT_EQ(fault_windows(ours.world).size(), fault_windows(paper.world).size());  // the fault stays
  EXPECT_EQ(ours.world.ship_nav.dropouts.size(), 1u);
  EXPECT_EQ(ours.name, paper.name);
  // The paper's expectations (a Hold visit, rates) are not asserted for another stack.
  EXPECT_FALSE(paper.expect.must_visit.empty());
  EXPECT_TRUE(ours.expect.must_visit.empty());
  EXPECT_EQ(ours.expect.min_touchdown_rate, 0.0);
  EXPECT_EQ(ours.expect.max_timeout_rate, 1.0);
  EXPECT_EQ(ours.expect.no_nan_commands, paper.expect.no_nan_commands);
}

sim::WorldOutcome outcome(double t_end_s) {
  sim::WorldOutcome o;
  o.t_end_s = t_end_s;
  o.first_entry_s.fill(kInf);
  o.first_entry_s[static_cast<std::size_t>(State::Rendezvous)] = 0.0;
  o.visited_states = 1u << static_cast<unsigned>(State::Rendezvous);
  return o;
}

void enter(sim::WorldOutcome& o, State s, double t_s) {
  o.first_entry_s[static_cast<std::size_t>(s)] = t_s;
  o.visited_states |= 1u << static_cast<unsigned>(s);
}

TEST(FaultArmed, AWindowArmsARunWhenItOpensBeforeTheEnd) {
  const sim::TimeWindow after_ibvs2{0.5, 2.5, State::Ibvs2};
  sim::WorldOutcome o = outcome(10.4);
  enter(o, State::Ibvs2, 9.9);  // opens at 10.4: not before the end
  EXPECT_FALSE(fault_armed(o, {after_ibvs2}));
  o.t_end_s = 10.41;
  EXPECT_TRUE(fault_armed(o, {after_ibvs2}));
  EXPECT_FALSE(fault_armed(outcome(1e6), {after_ibvs2}));  // Ibvs2 never entered: never opens
  EXPECT_TRUE(fault_armed(outcome(1.0), {}));              // a whole-run fault arms every run
  const sim::TimeWindow absolute{5.0, 8.0, std::nullopt};
  EXPECT_FALSE(fault_armed(outcome(5.0), {absolute}));
  EXPECT_TRUE(fault_armed(outcome(5.1), {absolute}));
  EXPECT_TRUE(fault_armed(outcome(5.1), {after_ibvs2, absolute}));  // any window
  // The window's own opening time is what contains() uses.
  EXPECT_EQ(after_ibvs2.start_s(o.first_entry_s), 9.9 + 0.5);
  EXPECT_TRUE(after_ibvs2.contains(after_ibvs2.start_s(o.first_entry_s), o.first_entry_s));
  EXPECT_FALSE(after_ibvs2.contains(std::nextafter(after_ibvs2.start_s(o.first_entry_s), 0.0), o.first_entry_s));
  EXPECT_TRUE(after_ibvs2.contains(after_ibvs2.end_s(o.first_entry_s), o.first_entry_s));
}

TEST(FaultWindows, EveryKindOfWindowIsListed) {
  sim::WorldParams w;
  w.ship_nav.dropouts = {{1, 2, std::nullopt}};
  w.ship_nav.nan_windows = {{3, 4, std::nullopt}};
  w.uav_nav.dropouts = {{5, 6, std::nullopt}};
  w.camera.dropouts = {{7, 8, std::nullopt}};
  w.camera.nan_corner_windows = {{9, 10, std::nullopt}};
  w.camera.occlusions = {sim::TagOcclusion{-1, 11, 12, State::Ibvs1}};
  const auto v = fault_windows(w);
  ASSERT_EQ(v.size(), 6u);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(v[i].t0_s, 1.0 + 2.0 * static_cast<double>(i));
  EXPECT_EQ(v[5].after, State::Ibvs1);
}

// Four runs of a fault armed after Ibvs1 (t0 = 1 s): runs 0-2 enter Ibvs1 at 10 s and end at 30 s
// (armed), run 3 never does (not armed). Run 0: success with a 0.4 m touchdown; run 1: touchdown
// 1.6 m, not a success, visits Hold, resets; run 2: timeout, visits Hold, 3 NaN commands; run 3:
// timeout.
FaultConfig four_run_fault() {
  FaultConfig f;
  f.name = "toy";
  f.file = "toy.toml";
  f.world.camera.dropouts = {{1.0, 3.0, State::Ibvs1}};
  return f;
}
std::vector<sim::WorldOutcome> four_runs() {
  std::vector<sim::WorldOutcome> v(4, outcome(30.0));
  for (int i = 0; i < 3; ++i) enter(v[static_cast<std::size_t>(i)], State::Ibvs1, 10.0);
  v[0].termination = sim::Termination::Touchdown;
  v[0].touchdown = v[0].success = true;
  v[0].td.error_m = 0.4;
  v[1].termination = sim::Termination::Touchdown;
  v[1].touchdown = true;
  v[1].td.error_m = 1.6;
  enter(v[1], State::Hold, 12.0);
  v[1].resets = 2;
  v[2].termination = sim::Termination::Timeout;
  enter(v[2], State::Hold, 13.0);
  v[2].nonfinite_commands = 3;
  v[3].termination = sim::Termination::Timeout;
  for (std::size_t i = 0; i < v.size(); ++i) v[i].seed = 1 + i;
  return v;
}

const ExpectationCheck* find_check(const FaultResult& r, const std::string& what) {
  for (const auto& c : r.checks)
    if (c.what == what) return &c;
  return nullptr;
}

TEST(EvaluateFault, CountsAndChecksOfKnownOutcomes) {
  FaultConfig f = four_run_fault();
  FaultExpectations& e = f.expect;
  e.no_nan_commands = true;
  e.min_armed_fraction = 0.75;  // 3/4: met exactly
  e.min_success_rate = 0.3;     // 1/4 = 25 %: violated
  e.min_touchdown_rate = 0.5;   // 2/4: met exactly
  e.max_timeout_rate = 0.5;     // 2/4: met exactly
  e.max_error_mean_m = 0.9;     // mean 1.0: violated
  e.must_visit = {State::Hold};
  e.must_visit_fraction = 0.6;  // 2/3 armed: met
  e.must_not_visit = {State::Landing};
  e.min_reset_fraction = 0.5;   // 1/3 armed: violated
  e.max_reset_fraction = 0.34;  // 1/3: met
  const FaultResult r = evaluate_fault(f, four_runs(), {}, 4, true);
  EXPECT_EQ(r.runs(), 4);
  EXPECT_EQ(r.armed, 3);
  EXPECT_EQ(r.nan_command_ticks, 3);
  EXPECT_EQ(r.nan_command_runs, 1);
  EXPECT_EQ(r.visits[static_cast<std::size_t>(State::Hold)], 2);
  EXPECT_EQ(r.visits[static_cast<std::size_t>(State::Rendezvous)], 3);
  EXPECT_EQ(r.resets, 1);
  EXPECT_EQ(r.summary.successes, 1);
  EXPECT_EQ(r.summary.touchdowns, 2);
  EXPECT_DOUBLE_EQ(r.summary.touchdown_error_mean_m, 1.0);

  struct Want {
    const char* what;
    bool ok;
    const char* measured;
  };
  const Want want[] = {
      {"never a crash (no run throws)", true, "0 crashed"},
      {"no NaN command", false, "3 non-finite commands in 1 runs"},
      {"fault fired in >= 75 % of runs", true, "3/4"},
      {"success rate >= 30 %", false, "25 %"},
      {"touchdown rate >= 50 %", true, "50 %"},
      {"timeout rate <= 50 %", true, "50 %"},
      {"touchdown error mean <= 0.900 m", false, "1.000 m"},
      {"visits Hold in >= 60 % of armed runs", true, "2/3"},
      {"never visits Landing", true, "0/3"},
      {"reset to Rendezvous in >= 50 % of armed runs", false, "1/3"},
      {"reset to Rendezvous in <= 34 % of armed runs", true, "1/3"},
  };
  ASSERT_EQ(r.checks.size(), std::size(want));
  for (std::size_t i = 0; i < r.checks.size(); ++i) {
    EXPECT_EQ(r.checks[i].what, want[i].what);
    EXPECT_EQ(r.checks[i].ok, want[i].ok) << want[i].what;
    EXPECT_EQ(r.checks[i].measured, want[i].measured) << want[i].what;
  }
  EXPECT_FALSE(r.ok);

  // Without rate checks only the behavioural ones remain; the NaN check can be switched off.
  f.expect.no_nan_commands = false;
  f.expect.min_reset_fraction = 0.0;
  const FaultResult b = evaluate_fault(f, four_runs(), {}, 4, false);
  EXPECT_EQ(find_check(b, "success rate >= 30 %"), nullptr);
  EXPECT_EQ(find_check(b, "no NaN command"), nullptr);
  EXPECT_EQ(b.checks.size(), 5u);
  EXPECT_TRUE(b.ok);
}

TEST(EvaluateFault, NoCheckByDefaultButCrashesAndNanCommands) {
  const FaultResult r = evaluate_fault(four_run_fault(), four_runs(), {"seed 9: boom"}, 5, true);
  ASSERT_EQ(r.checks.size(), 2u);
  EXPECT_EQ(r.checks[0].measured, "1 crashed");
  EXPECT_FALSE(r.checks[0].ok);
  EXPECT_FALSE(r.checks[1].ok);  // run 2's NaN commands
  EXPECT_EQ(r.runs(), 5);
  // A state check over no armed run fails rather than passing vacuously.
  FaultConfig f = four_run_fault();
  f.expect.no_nan_commands = false;
  f.expect.must_visit = {State::Hold};
  std::vector<sim::WorldOutcome> unarmed{outcome(30.0)};
  const FaultResult u = evaluate_fault(f, unarmed, {}, 1, true);
  ASSERT_NE(find_check(u, "visits Hold in >= 100 % of armed runs"), nullptr);
  EXPECT_FALSE(find_check(u, "visits Hold in >= 100 % of armed runs")->ok);
}

TEST(RunFault, ARunThatThrowsIsACrashNamedByItsSeed) {
  FaultConfig f = four_run_fault();
  f.world.timeout_s = -1.0;  // every run throws InvalidParameter
  FaultMatrixOptions o;
  o.runs = 2;
  o.seed = 7;
  const FaultResult r = run_fault(f, o);
  EXPECT_TRUE(r.outcomes.empty());
  ASSERT_EQ(r.crashes.size(), 2u);
  EXPECT_EQ(r.crashes[0].rfind("seed 7: ", 0), 0u) << r.crashes[0];
  EXPECT_NE(r.crashes[1].find("seed 8: world.timeout_s"), std::string::npos) << r.crashes[1];
  EXPECT_EQ(r.runs(), 2);
  EXPECT_FALSE(r.ok);
}

TEST(FaultReports, JsonHoldsTheCountsAndTheChecks) {
  FaultConfig f = four_run_fault();
  f.expect.must_visit = {State::Hold};
  std::vector<FaultResult> rs{evaluate_fault(f, four_runs(), {}, 4, true)};
  FaultMatrixOptions o;
  o.runs = 4;
  o.command = "ffibvs faults --config toy.toml";
  const nlohmann::json j = nlohmann::json::parse(fault_matrix_json(rs, o));
  EXPECT_EQ(j["command"], o.command);
  EXPECT_EQ(j["ok"], false);
  const auto& fj = j["faults"][0];
  EXPECT_EQ(fj["name"], "toy");
  EXPECT_EQ(fj["runs"], 4);
  EXPECT_EQ(fj["armed_runs"], 3);
  EXPECT_EQ(fj["successes"], 1);
  EXPECT_DOUBLE_EQ(fj["success_rate"].get<double>(), 0.25);
  EXPECT_EQ(fj["armed_runs_visiting"]["Hold"], 2);
  EXPECT_EQ(fj["checks"].size(), rs[0].checks.size());
  EXPECT_FALSE(fj.contains("per_run"));
  o.per_run = true;
  const nlohmann::json p = nlohmann::json::parse(fault_matrix_json(rs, o));
  ASSERT_EQ(p["faults"][0]["per_run"].size(), 4u);
  EXPECT_EQ(p["faults"][0]["per_run"][1]["touchdown_error_m"], 1.6);
  EXPECT_TRUE(p["faults"][0]["per_run"][2]["touchdown_error_m"].is_null());
}

TEST(FaultReports, MarkdownStatesTheSuccessCriteriaOfTheConfigsRun) {
  // A config that changes world.success shows its own numbers, not the defaults.
  const FaultConfig strict = read_fault_config(
      io::Config::parse("[world.success]\nmax_error_m = 0.75\nmax_vz_rel_mps = 0.9\n", "strict.toml"), "strict.toml");
  FaultMatrixOptions o;
  o.runs = 4;
  o.command = "ffibvs faults";
  const std::string md = fault_matrix_markdown({evaluate_fault(strict, four_runs(), {}, 4, true)}, o);
  EXPECT_NE(md.find("Success: on the pad (≤ 0.75 m) at |vz_rel| ≤ 0.9 m/s.\n"), std::string::npos) << md;
  EXPECT_EQ(md.find("1.35"), std::string::npos);

  // The defaults, with the Landing state required.
  FaultConfig landing = four_run_fault();
  landing.world.success.require_landing_state = true;
  EXPECT_EQ(success_criteria_text(landing.world.success), "on the pad (≤ 1.35 m) at |vz_rel| ≤ 1.5 m/s, in the Landing state");

  // Two faults with different criteria: each section states its own.
  FaultConfig plain = four_run_fault();
  plain.name = "plain";
  const std::string two = fault_matrix_markdown(
      {evaluate_fault(strict, four_runs(), {}, 4, true), evaluate_fault(plain, four_runs(), {}, 4, true)}, o);
  EXPECT_NE(two.find("Success: the `world.success` criteria of each fault's config, stated in its section.\n"),
            std::string::npos);
  const auto s1 = two.find("## strict"), s2 = two.find("## plain");
  ASSERT_NE(s1, std::string::npos);
  ASSERT_NE(s2, std::string::npos);
  EXPECT_NE(two.find("Success: on the pad (≤ 0.75 m) at |vz_rel| ≤ 0.9 m/s.", s1), std::string::npos);
  EXPECT_LT(two.find("Success: on the pad (≤ 0.75 m)", s1), s2);
  EXPECT_NE(two.find("Success: on the pad (≤ 1.35 m) at |vz_rel| ≤ 1.5 m/s.", s2), std::string::npos);
}

TEST(FaultReports, MarkdownTableRow) {
  FaultMatrixOptions o;
  o.runs = 4;
  o.seed = 3;
  o.command = "ffibvs faults --config toy.toml";
  const std::string md = fault_matrix_markdown({evaluate_fault(four_run_fault(), four_runs(), {}, 4, true)}, o);
  EXPECT_NE(md.find("Generated by `ffibvs faults --config toy.toml` (docs/faults.md): 4 runs per fault, seeds 3–6."),
            std::string::npos);
  // runs, armed, success, touchdowns, timeouts, sea, error mean/max, Hold, Rising, reset, Landing, NaN, crashes.
  EXPECT_NE(md.find("| toy | 4 | 3 | 25 % | 2 | 2 | 0 | 1.000 | 1.600 | 67 % | 0 % | 33 % | 0 % | 3 | 0 | "
                    "**1 violated** |"),
            std::string::npos)
      << md;
}

}  // namespace
}  // namespace ffibvs::campaign
