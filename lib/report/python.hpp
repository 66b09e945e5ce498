#pragma once
/// \file python.hpp
/// Finds a Python interpreter that can import matplotlib and numpy, by running each candidate.
///
/// Order: an explicit override (the `--python` flag, else the FFIBVS_PYTHON environment
/// variable) is the only candidate when given; otherwise `python3` on PATH, then
/// /usr/bin/python3. The first that imports both modules wins. (On machines with pyenv, the
/// `python3` on PATH often lacks matplotlib while the system /usr/bin/python3 has it.)

#include <optional>
#include <string>
#include <vector>

namespace ffibvs::report {

/// Inputs of the search. The caller reads the environment (keeps this function pure of it).
struct PythonQuery {
  std::string flag;      ///< value of --python ("" = not given)
  std::string env;       ///< value of FFIBVS_PYTHON ("" = not set)
  std::string path_env;  ///< value of PATH
};

/// One candidate that was tried and why it failed (or "ok").
struct PythonTried {
  std::string origin;   ///< "--python", "FFIBVS_PYTHON", "python3 on PATH", "/usr/bin/python3"
  std::string path;     ///< what was run ("" if the name is not on PATH)
  std::string outcome;  ///< "ok" or the failure: not found, exit status and stderr's last line
};

/// The interpreter found.
struct PythonFound {
  std::string path;     ///< executable to run
  std::string origin;   ///< which candidate it was (see PythonTried::origin)
  std::string version;  ///< "python 3.x.y, matplotlib a.b.c, numpy d.e.f"
};

/// Result of the search: `found`, or every failed candidate in `tried`.
struct PythonSearch {
  std::optional<PythonFound> found;
  std::vector<PythonTried> tried;
  /// Multi-line message for a failed search: what was tried, and how to fix it.
  std::string error_message() const;
};

/// Tries the candidates of `q` in order (each one is run with a short import check).
PythonSearch find_python(const PythonQuery& q);

/// find_python, throwing InputError(error_message()) when nothing was found.
PythonFound require_python(const PythonQuery& q);

}  // namespace ffibvs::report
