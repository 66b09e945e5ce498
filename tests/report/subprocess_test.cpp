// run_process and search_path: exit status, signals, both streams, literal arguments.
#include "report/subprocess.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace ffibvs::report {
namespace {

TEST(RunProcess, CapturesStdoutStderrAndExitStatus) {
  const ProcessResult r = run_process({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_TRUE(r.started);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status_text(), "exit status 3");
}

TEST(RunProcess, SuccessIsOk) {
  const ProcessResult r = run_process({"/bin/sh", "-c", "exit 0"});
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.exit_code, 0);
}

TEST(RunProcess, ReportsTheKillingSignal) {
  const ProcessResult r = run_process({"/bin/sh", "-c", "kill -9 $$"});
  EXPECT_TRUE(r.started);
  EXPECT_EQ(r.signal, 9);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status_text(), "killed by signal 9");
}

TEST(RunProcess, UnstartableProgramIsAResultNotAnException) {
  const ProcessResult r = run_process({"/nonexistent/ffibvs_no_such_program"});
  EXPECT_FALSE(r.started);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.status_text().find("could not start"), std::string::npos);
  EXPECT_NE(r.status_text().find("/nonexistent/ffibvs_no_such_program"), std::string::npos);
  EXPECT_THROW(run_process({}), std::invalid_argument);
}

TEST(RunProcess, ArgumentsArePassedLiterallyWithoutAShell) {
  const std::string evil = "x; echo injected $(echo sub) `echo tick` > /dev/null";
  const ProcessResult r = run_process({"/bin/echo", evil});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.out, evil + "\n");
}

TEST(RunProcess, LargeOutputOnBothStreamsDoesNotDeadlock) {
  // Far beyond a pipe buffer (64 KiB) on each stream, written in an order that deadlocks a
  // reader that drains stdout first.
  const ProcessResult r =
      run_process({"/bin/sh", "-c", "head -c 300000 /dev/zero >&2; head -c 200000 /dev/zero; head -c 100000 /dev/zero >&2"});
  ASSERT_TRUE(r.ok()) << r.status_text();
  EXPECT_EQ(r.out.size(), 200000u);
  EXPECT_EQ(r.err.size(), 400000u);
}

TEST(RunProcess, ExtraEnvironmentOverrides) {
  const ProcessResult r = run_process({"/bin/sh", "-c", "printf %s \"$FFIBVS_TEST_VAR\""}, {"FFIBVS_TEST_VAR=a=b c"});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.out, "a=b c");
}

TEST(SearchPath, FirstExecutableInPathOrder) {
  const auto d = test::scratch_dir();
  test::write_file(d / "a" / "tool", "#!/bin/sh\n", false);  // not executable: skipped
  test::write_file(d / "b" / "tool", "#!/bin/sh\n", true);
  test::write_file(d / "c" / "tool", "#!/bin/sh\n", true);
  const std::string path = (d / "a").string() + ":" + (d / "b").string() + ":" + (d / "c").string();
  EXPECT_EQ(search_path("tool", path), d / "b" / "tool");
  EXPECT_TRUE(search_path("tool", (d / "a").string()).empty());
  EXPECT_TRUE(search_path("absent", path).empty());
  EXPECT_EQ(search_path("/some/abs/python", path), std::filesystem::path("/some/abs/python"));
}

}  // namespace
}  // namespace ffibvs::report
