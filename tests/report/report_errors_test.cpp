// write_report's errors and detect_run_kind: no Python with matplotlib needed.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "formats/log_format.hpp"
#include "report/report.hpp"
#include "test_util.hpp"

namespace ffibvs::report {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }

TEST(WriteReport, FailingScriptShowsItsNameStatusAndStderr) {
  const auto d = test::scratch_dir();
  const fs::path run = d / "ds";
  test::write_file(run / "meta.json", R"({"seed": 1, "config": ""})");
  // A valid (tiny) dataset: write_report reads it as replay does before it runs the script.
  test::write_file(run / "uav_nav.csv",
                   "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_rad\n"
                   "0,0,1,2,-10,0.5,0,0,0,0,0\n0.1,0.1,1.05,2,-10,0.5,0,0,0,0,0\n");
  test::write_file(run / "ship_nav.csv",
                   "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,source\n"
                   "0,0.05,0,0,0,5,0,0,0,sim\n0.1,0.15,0.5,0,0,5,0,0,0,sim\n");
  std::string commands, tick = "0,Rendezvous,GpsGuidance,0";
  for (const auto c : io::logfmt::kCommandsColumns) {
    if (!commands.empty()) commands += ',';
    commands += c;
  }
  for (std::size_t i = 4; i < io::logfmt::kCommandsColumns.size(); ++i) tick += ",0";
  test::write_file(run / "commands.csv", commands + "\n" + tick + "\n");
  test::write_file(d / "plots" / "report_plots.py", "");
  // The "python" runs the script path it is given; this one fails like a traceback would.
  const auto py = d / "py";
  test::write_file(py, "#!/bin/sh\necho 'Traceback: ValueError: boom' >&2\nexit 5\n", true);
  ReportOptions o;
  o.run_dir = run;
  o.plots_dir = d / "plots";
  try {
    write_report(o, PythonFound{py.string(), "--python", "fake"});
    FAIL() << "a failing script was not reported";
  } catch (const InputError& e) {
    FAIL() << "wrong error type: " << e.what();
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, "report_plots.py")) << m;
    EXPECT_TRUE(contains(m, "exit status 5")) << m;
    EXPECT_TRUE(contains(m, "ValueError: boom")) << m;
  }
}

TEST(RateClaims, StatesTheBoundAndTheRunsNeeded) {
  // 82/200 (reports/paper_ss4): 95 % Clopper–Pearson [34.1 %, 48.2 %]; runs needed for 99 % with
  // 0 / 1 / 5 failures: 368 / 555 / 1164 (docs/statistics.md §4).
  const std::string md = rate_claims_markdown(82, 200);
  EXPECT_TRUE(contains(md, "## What these runs support")) << md;
  EXPECT_TRUE(contains(md, "82 successes in 200 runs: the success rate is at least 34.1 % with 97.5 % confidence")) << md;
  EXPECT_TRUE(contains(md, "[34.1 %, 48.2 %]")) << md;
  EXPECT_TRUE(contains(md, "| 99 % | 368 | 555 | 1164 |")) << md;
  EXPECT_TRUE(contains(md, "| 99.5 % | 736 | 1113 | 2331 |")) << md;
  EXPECT_EQ(rate_claims_markdown(0, 0), "");
  EXPECT_EQ(rate_claims_markdown(5, 3), "");
}

TEST(DetectRunKind, ByMarkerFiles) {
  const auto d = test::scratch_dir();
  test::write_file(d / "sim" / "summary.json", "{}");
  test::write_file(d / "sim" / "runs.csv", "run\n");
  test::write_file(d / "ds" / "meta.json", "{}");
  test::write_file(d / "ds" / "commands.csv", "t_s\n");
  test::write_file(d / "replay" / "replay.csv", "t_s\n");
  test::write_file(d / "replay" / "scores.json", "{}");
  test::write_file(d / "batch" / "scores.json", "[]");
  test::write_file(d / "batch" / "batch.csv", "log\n");
  test::write_file(d / "tune" / "report.json", "{}");
  test::write_file(d / "tune" / "trace.csv", "iter\n");
  test::write_file(d / "half" / "summary.json", "{}");  // runs.csv missing: not a sim output
  EXPECT_EQ(detect_run_kind(d / "sim"), RunKind::Sim);
  EXPECT_EQ(detect_run_kind(d / "ds"), RunKind::Dataset);
  EXPECT_EQ(detect_run_kind(d / "replay"), RunKind::Replay);
  EXPECT_EQ(detect_run_kind(d / "tune"), RunKind::Tune);
  EXPECT_EQ(detect_run_kind(d / "half"), RunKind::Unknown);
  EXPECT_EQ(detect_run_kind(d / "batch"), RunKind::Unknown);
  EXPECT_EQ(detect_run_kind(d / "absent"), RunKind::Unknown);
}

TEST(WriteReport, NotARunDirectoryIsAnInputError) {
  const auto d = test::scratch_dir();
  ReportOptions o;
  o.run_dir = d;
  const PythonFound py{"/usr/bin/python3", "test", ""};
  try {
    write_report(o, py);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "not a run directory")) << e.what();
  }
  o.run_dir = d / "absent";
  EXPECT_THROW(write_report(o, py), InputError);
  // A replay batch: reports are per log, and the message says so.
  test::write_file(d / "batch" / "batch.csv", "log\n");
  o.run_dir = d / "batch";
  try {
    write_report(o, py);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "batch of replays")) << e.what();
  }
}

}  // namespace
}  // namespace ffibvs::report
