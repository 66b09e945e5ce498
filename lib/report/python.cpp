#include "report/python.hpp"

#include "core/error.hpp"
#include "report/subprocess.hpp"

namespace ffibvs::report {

namespace {

constexpr const char* kCheck =
    "import sys, matplotlib, numpy; "
    "print('python %d.%d.%d, matplotlib %s, numpy %s' % (sys.version_info[:3] + "
    "(matplotlib.__version__, numpy.__version__)))";

// Last non-empty line of s, trimmed (a traceback's last line names the missing module).
std::string last_line(const std::string& s) {
  std::size_t end = s.find_last_not_of(" \r\n\t");
  if (end == std::string::npos) return "";
  const std::size_t begin = s.find_last_of('\n', end);
  return s.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

// Runs the import check on one candidate; fills `found` on success.
bool try_candidate(const std::string& origin, const std::string& name, const std::string& path_env,
                   PythonSearch& s) {
  const std::filesystem::path exe = search_path(name, path_env);
  if (exe.empty()) {
    s.tried.push_back({origin, "", "'" + name + "' not found on PATH"});
    return false;
  }
  const ProcessResult r = run_process({exe.string(), "-c", kCheck});
  if (r.ok()) {
    s.found = PythonFound{exe.string(), origin, last_line(r.out)};
    s.tried.push_back({origin, exe.string(), "ok"});
    return true;
  }
  std::string why = r.status_text();
  const std::string detail = last_line(r.err);
  if (!detail.empty()) why += ": " + detail;
  s.tried.push_back({origin, exe.string(), why});
  return false;
}

}  // namespace

PythonSearch find_python(const PythonQuery& q) {
  PythonSearch s;
  if (!q.flag.empty()) {
    try_candidate("--python", q.flag, q.path_env, s);
    return s;
  }
  if (!q.env.empty()) {
    try_candidate("FFIBVS_PYTHON", q.env, q.path_env, s);
    return s;
  }
  if (try_candidate("python3 on PATH", "python3", q.path_env, s)) return s;
  try_candidate("/usr/bin/python3", "/usr/bin/python3", q.path_env, s);
  return s;
}

std::string PythonSearch::error_message() const {
  std::string m = "no Python with matplotlib and numpy found (reports need them); tried:\n";
  for (const auto& t : tried)
    m += "  " + t.origin + (t.path.empty() ? "" : " (" + t.path + ")") + ": " + t.outcome + "\n";
  m += "fix: install them for the system Python (apt-get install python3-matplotlib python3-numpy), "
       "or point FFIBVS_PYTHON (or --python) at an interpreter that has them";
  return m;
}

PythonFound require_python(const PythonQuery& q) {
  PythonSearch s = find_python(q);
  if (!s.found) throw InputError(s.error_message());
  return *s.found;
}

}  // namespace ffibvs::report
