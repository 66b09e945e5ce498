// find_python: override order, what is tried, and the error message of a failed search.
#include "report/python.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "test_util.hpp"

namespace ffibvs::report {
namespace {

bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }

TEST(FindPython, OverrideWithoutMatplotlibIsAClearError) {
  const auto d = test::scratch_dir();
  const auto fake = test::fake_python_without_matplotlib(d, "mypython");
  const PythonSearch s = find_python({fake.string(), "", "/usr/bin:/bin"});
  EXPECT_FALSE(s.found);
  ASSERT_EQ(s.tried.size(), 1u);  // an override is the only candidate: no silent fallback
  EXPECT_EQ(s.tried[0].origin, "--python");
  EXPECT_EQ(s.tried[0].path, fake.string());
  const std::string m = s.error_message();
  EXPECT_TRUE(contains(m, fake.string())) << m;
  EXPECT_TRUE(contains(m, "exit status 1")) << m;
  EXPECT_TRUE(contains(m, "No module named 'matplotlib'")) << m;
  EXPECT_TRUE(contains(m, "apt-get install python3-matplotlib")) << m;
  EXPECT_TRUE(contains(m, "FFIBVS_PYTHON")) << m;
  try {
    require_python({fake.string(), "", "/usr/bin:/bin"});
    FAIL() << "require_python accepted a python without matplotlib";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), m);
  }
}

TEST(FindPython, FlagBeatsEnvironmentWhichBeatsThePath) {
  const auto d = test::scratch_dir();
  const auto a = test::fake_python_without_matplotlib(d, "pa");
  const auto b = test::fake_python_without_matplotlib(d, "pb");
  PythonSearch s = find_python({a.string(), b.string(), "/usr/bin:/bin"});
  ASSERT_EQ(s.tried.size(), 1u);
  EXPECT_EQ(s.tried[0].origin, "--python");
  EXPECT_EQ(s.tried[0].path, a.string());
  s = find_python({"", b.string(), "/usr/bin:/bin"});
  ASSERT_EQ(s.tried.size(), 1u);
  EXPECT_EQ(s.tried[0].origin, "FFIBVS_PYTHON");
  EXPECT_EQ(s.tried[0].path, b.string());
}

TEST(FindPython, OverrideNameIsLookedUpOnPath) {
  const auto d = test::scratch_dir();
  test::fake_python_without_matplotlib(d, "pyname");
  const PythonSearch s = find_python({"pyname", "", d.string()});
  ASSERT_EQ(s.tried.size(), 1u);
  EXPECT_EQ(s.tried[0].path, (d / "pyname").string());
  const PythonSearch none = find_python({"ffibvs-no-such-python", "", d.string()});
  ASSERT_EQ(none.tried.size(), 1u);
  EXPECT_TRUE(contains(none.tried[0].outcome, "not found on PATH"));
}

TEST(FindPython, PathPythonWithoutMatplotlibFallsBackToUsrBin) {
  // The situation of pyenv machines: python3 on PATH lacks matplotlib.
  const auto d = test::scratch_dir();
  const auto fake = test::fake_python_without_matplotlib(d);
  const PythonSearch s = find_python({"", "", d.string()});
  ASSERT_EQ(s.tried.size(), 2u);
  EXPECT_EQ(s.tried[0].origin, "python3 on PATH");
  EXPECT_EQ(s.tried[0].path, fake.string());
  EXPECT_TRUE(contains(s.tried[0].outcome, "No module named 'matplotlib'"));
  EXPECT_EQ(s.tried[1].origin, "/usr/bin/python3");
  if (!s.found) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib here: " << s.error_message();
  EXPECT_EQ(s.found->path, "/usr/bin/python3");
  EXPECT_TRUE(contains(s.found->version, "matplotlib")) << s.found->version;
}

TEST(FindPython, NothingOnPathListsEveryCandidate) {
  const PythonSearch s = find_python({"", "", "/ffibvs/nonexistent"});
  ASSERT_GE(s.tried.size(), 2u);
  EXPECT_TRUE(contains(s.tried[0].outcome, "not found on PATH"));
  if (!s.found) {
    EXPECT_TRUE(contains(s.error_message(), "python3 on PATH"));
    EXPECT_TRUE(contains(s.error_message(), "/usr/bin/python3"));
  }
}

}  // namespace
}  // namespace ffibvs::report
