#pragma once
// Helpers of the report tests: scratch directories and small executable scripts.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace ffibvs::report::test {

/// A fresh directory under the system temp dir, named after the running test.
inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto d = std::filesystem::temp_directory_path() /
                 (std::string("ffibvs_report_") + info->test_suite_name() + "_" + info->name() + "_" +
                  std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Writes `text` to `file`; with `executable`, chmod 0755.
inline void write_file(const std::filesystem::path& file, const std::string& text, bool executable = false) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << text;
  if (executable) ::chmod(file.c_str(), 0755);
}

/// A "python" that fails the import check the way a Python without matplotlib does.
inline std::filesystem::path fake_python_without_matplotlib(const std::filesystem::path& dir,
                                                             const std::string& name = "python3") {
  const auto p = dir / name;
  write_file(p, "#!/bin/sh\necho \"ModuleNotFoundError: No module named 'matplotlib'\" >&2\nexit 1\n", true);
  return p;
}

}  // namespace ffibvs::report::test
