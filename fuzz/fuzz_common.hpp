#pragma once
/// \file fuzz_common.hpp
/// What every harness of fuzz/ shares (docs/hardening.md):
///  - FFIBVS_FUZZ_TARGET(name): the harness entry point. It is libFuzzer's
///    LLVMFuzzerTestOneInput, unless the file is compiled into the combined standalone driver
///    (FFIBVS_FUZZ_COMBINED, fuzz/standalone_main.cpp), where each harness registers under its name.
///  - the contract under test: a loader returns or throws ffibvs::InputError (CsvError,
///    ConfigError); anything else escaping is a finding and aborts (libFuzzer records a crash);
///  - a per-process scratch directory (RAM-backed /dev/shm when available), removed at exit;
///  - the selector byte: harnesses that fuzz one of several files read the choice from byte 0.
/// Each harness lives in its own namespace, ffibvs::fuzz::h_<name>, so that the smoke build can
/// compile them all as one unity translation unit (tests/CMakeLists.txt).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <typeinfo>
#include <unistd.h>

#include "core/error.hpp"

namespace ffibvs::fuzz {

using TargetFn = int (*)(const std::uint8_t*, std::size_t);

#ifdef FFIBVS_FUZZ_COMBINED
/// Registry of the combined driver (defined in standalone_main.cpp).
bool register_target(const char* name, TargetFn fn);
#define FFIBVS_FUZZ_TARGET(name)                                                        \
  static int ffibvs_fuzz_##name(const std::uint8_t* data, std::size_t size);             \
  [[maybe_unused]] static const bool ffibvs_fuzz_registered_##name =                     \
      ::ffibvs::fuzz::register_target(#name, &ffibvs_fuzz_##name);                       \
  static int ffibvs_fuzz_##name(const std::uint8_t* data, std::size_t size)
#else
#define FFIBVS_FUZZ_TARGET(name) \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
#endif

/// Aborts with a message: a harness finding (or a broken harness set-up).
[[noreturn]] inline void die(const char* harness, const std::string& what) {
  std::fprintf(stderr, "fuzz %s: %s\n", harness, what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Runs f: returning or throwing ffibvs::InputError is fine; any other exception aborts.
template <class F>
void expect_loads_or_input_error(const char* harness, F&& f) {
  try {
    f();
  } catch (const InputError&) {
    // The documented failure: a message with file, line, column.
  } catch (const std::exception& e) {
    die(harness, std::string("contract violation: ") + typeid(e).name() + " escaped: " + e.what());
  } catch (...) {
    die(harness, "contract violation: a non-std exception escaped");
  }
}

/// A checked invariant of a successful load (documented guarantees of the loader).
inline void require(bool ok, const char* harness, const char* what) {
  if (!ok) die(harness, std::string("invariant broken after a successful load: ") + what);
}

/// Choice 0..n-1 from a selector byte: '0'..'9' stand for 0..9 (readable corpus files), any
/// other byte b for b % n.
inline unsigned selector(std::uint8_t b, unsigned n) {
  const unsigned v = (b >= '0' && b <= '9') ? static_cast<unsigned>(b - '0') : b;
  return v % n;
}

/// A directory unique to this process and harness, created on first use, removed at exit.
class ScratchDir {
 public:
  explicit ScratchDir(std::string_view harness) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path root = "/dev/shm";
    if (!fs::is_directory(root, ec) || access(root.c_str(), W_OK) != 0) root = fs::temp_directory_path(ec);
    if (ec) root = "/tmp";
    path_ = root / ("ffibvs_fuzz_" + std::string(harness) + "_" + std::to_string(getpid()));
    fs::remove_all(path_, ec);
    fs::create_directories(path_, ec);
    if (ec) die("scratch", "cannot create " + path_.string() + ": " + ec.message());
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(std::string_view name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Writes bytes to a file (replacing it).
inline void write_file(const std::filesystem::path& p, const void* data, std::size_t n) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) die("scratch", "cannot write " + p.string());
  if (n && std::fwrite(data, 1, n, f) != n) die("scratch", "short write " + p.string());
  std::fclose(f);
}
inline void write_file(const std::filesystem::path& p, std::string_view s) { write_file(p, s.data(), s.size()); }

/// Reads a whole file (harness set-up: base files from the source tree).
inline std::string read_file(const std::filesystem::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (!f) die("setup", "cannot read " + p.string());
  std::string s;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  std::fclose(f);
  return s;
}

}  // namespace ffibvs::fuzz
