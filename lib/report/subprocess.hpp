#pragma once
/// \file subprocess.hpp
/// Runs a program with an argument vector (posix_spawn, no shell, so no quoting or injection) and
/// captures its standard output and standard error. stdin is /dev/null.

#include <filesystem>
#include <string>
#include <vector>

namespace ffibvs::report {

/// What a finished (or unstartable) child process did.
struct ProcessResult {
  bool started = false;     ///< false: the program could not be started (see start_error)
  std::string start_error;  ///< why it could not be started (strerror of posix_spawn)
  int exit_code = -1;       ///< exit status when it exited normally, else -1
  int signal = 0;           ///< signal number when it was killed by one, else 0
  std::string out;          ///< everything it wrote to stdout
  std::string err;          ///< everything it wrote to stderr

  /// Started, exited normally, with status 0.
  bool ok() const { return started && signal == 0 && exit_code == 0; }
  /// One line: "exit status 3", "killed by signal 9" or "could not start: ...".
  std::string status_text() const;
};

/// Runs argv[0] (an absolute or relative path, not searched in PATH) with arguments argv[1..],
/// in the current environment plus `extra_env` ("NAME=value" entries, which override), waits for
/// it and returns what it did. Never throws for a failing child; throws std::invalid_argument
/// for an empty argv.
ProcessResult run_process(const std::vector<std::string>& argv,
                          const std::vector<std::string>& extra_env = {});

/// The executable file `name` resolves to in the colon-separated directory list `path_env`
/// (like execvp: a name with a '/' is taken as is), or an empty path if none is executable.
std::filesystem::path search_path(const std::string& name, const std::string& path_env);

}  // namespace ffibvs::report
