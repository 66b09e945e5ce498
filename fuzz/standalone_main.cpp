// Standalone driver for the fuzz harnesses, for compilers without libFuzzer (the gcc CI build):
// runs every corpus file through the harness, then a fixed-seed, bounded series of simple byte
// mutations of them (bit flips, byte sets, "interesting" tokens, deletions, duplications,
// truncations, splices). No coverage feedback: this is a smoke test of the harnesses and of the
// loaders' contract, the real fuzzing is scripts/fuzz.sh (docs/hardening.md).
//
//   fuzz_smoke --harness NAME [--mutations N] [--seconds S] [--seed K] [--max-len L] PATH...
//
// PATH: corpus directories or files. Stops after N mutated inputs (default 2000) or S seconds
// (default 5), whichever comes first. A harness finding aborts (the CTest test fails); the input
// is written to fuzz-smoke-crash-<harness> in the working directory first.
//
// Built with FFIBVS_FUZZ_COMBINED, every harness registers under its name in one executable
// (fuzz/CMakeLists.txt); without it the driver calls LLVMFuzzerTestOneInput.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_common.hpp"

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

#ifdef FFIBVS_FUZZ_COMBINED
namespace ffibvs::fuzz {
static std::map<std::string, TargetFn>& registry() {
  static std::map<std::string, TargetFn> r;
  return r;
}
bool register_target(const char* name, TargetFn fn) {
  registry()[name] = fn;
  return true;
}
}  // namespace ffibvs::fuzz
#else
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
#endif

namespace {

// The input being run, saved when a harness aborts (SIGABRT from fuzz::die, a sanitizer, ...).
const Bytes* g_current = nullptr;
std::string g_crash_file;

void on_abort(int sig) {
  if (g_current && !g_crash_file.empty()) {
    if (std::FILE* f = std::fopen(g_crash_file.c_str(), "wb")) {
      std::fwrite(g_current->data(), 1, g_current->size(), f);
      std::fclose(f);
      std::fprintf(stderr, "fuzz_smoke: input written to %s (%zu bytes)\n", g_crash_file.c_str(), g_current->size());
    }
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

constexpr std::string_view kTokens[] = {
    ",", "\n", "\r\n", "-1", "0", "-0", "nan", "inf", "-inf", "1e308", "1e309", "4.9e-324", "0x1p3",
    "9223372036854775807", "-9223372036854775808", "18446744073709551616", "99999999999999999999",
    ",,,,,,,,", "\"", "'", "[", "]", "[[", "]]", "{", "}", "=", " = ", ".", "..", "#", "*", "*00", "$",
    "$GPGGA,", "$GPRMC,", "$GPVTG,", "$HEHDT,", "null", "true", "false", "\"\"", "[]", "{}", "\t", " ",
    "\xEF\xBB\xBF", std::string_view("\0", 1), "\xff", "t_s", "t_rx_s", "tag_id", "timestamp",
    "Rendezvous", "Start", "touchdown", "1979-05-27T07:32:00Z", "\\u0000", "\\", "+", "e", "E"};

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}
  std::size_t below(std::size_t n) { return n ? std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_) : 0; }

  Bytes mutate(const Bytes& in, const std::vector<Bytes>& pool, std::size_t max_len) {
    Bytes b = in;
    const std::size_t ops = 1 + below(4);
    for (std::size_t k = 0; k < ops; ++k) one(b, pool);
    if (b.size() > max_len) b.resize(max_len);
    return b;
  }

 private:
  void one(Bytes& b, const std::vector<Bytes>& pool) {
    const std::size_t pos = below(b.size() + 1);
    switch (below(9)) {
      case 0:  // flip a bit
        if (!b.empty()) b[below(b.size())] ^= static_cast<std::uint8_t>(1u << below(8));
        break;
      case 1:  // set a byte
        if (!b.empty()) b[below(b.size())] = static_cast<std::uint8_t>(below(256));
        break;
      case 2:  // replace a byte by a structural character
        if (!b.empty()) b[below(b.size())] = static_cast<std::uint8_t>(",\n-.e09 \r\"[]=#*$"[below(16)]);
        break;
      case 3:
      case 4: {  // insert a token
        const std::string_view t = kTokens[below(std::size(kTokens))];
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(pos), t.begin(), t.end());
        break;
      }
      case 5: {  // delete a range
        const std::size_t n = std::min(b.size() - std::min(pos, b.size()), 1 + below(16));
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(pos), b.begin() + static_cast<std::ptrdiff_t>(pos + n));
        break;
      }
      case 6: {  // duplicate a range (e.g. a line)
        if (b.empty()) break;
        const std::size_t a = below(b.size()), n = std::min(b.size() - a, 1 + below(64));
        const Bytes chunk(b.begin() + static_cast<std::ptrdiff_t>(a), b.begin() + static_cast<std::ptrdiff_t>(a + n));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(pos), chunk.begin(), chunk.end());
        break;
      }
      case 7:  // truncate (keeps the selector byte)
        if (b.size() > 1) b.resize(1 + below(b.size() - 1));
        break;
      default: {  // splice: our head, another corpus file's tail
        const Bytes& o = pool[below(pool.size())];
        if (o.empty()) break;
        const std::size_t from = below(o.size());
        b.resize(std::min(pos, b.size()));
        b.insert(b.end(), o.begin() + static_cast<std::ptrdiff_t>(from), o.end());
        break;
      }
    }
  }
  std::mt19937_64 rng_;
};

Bytes read_bytes(const fs::path& p) {
  const std::string s = ffibvs::fuzz::read_file(p);
  return Bytes(s.begin(), s.end());
}

int usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s --harness NAME [--mutations N] [--seconds S] [--seed K] [--max-len L] PATH...\n",
               argv0);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string harness;
  long mutations = 2000;
  double seconds = 5.0;
  std::uint64_t seed = 1;
  std::size_t max_len = 8192;
  std::vector<fs::path> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) std::exit(usage(argv[0]));
      return argv[++i];
    };
    if (a == "--harness") harness = value();
    else if (a == "--mutations") mutations = std::atol(value());
    else if (a == "--seconds") seconds = std::atof(value());
    else if (a == "--seed") seed = std::strtoull(value(), nullptr, 10);
    else if (a == "--max-len") max_len = static_cast<std::size_t>(std::atol(value()));
    else if (a.size() > 1 && a[0] == '-') return usage(argv[0]);
    else paths.emplace_back(a);
  }
#ifdef FFIBVS_FUZZ_COMBINED
  const auto& reg = ffibvs::fuzz::registry();
  const auto it = reg.find(harness);
  if (it == reg.end()) {
    std::fprintf(stderr, "fuzz_smoke: unknown harness '%s'; known:", harness.c_str());
    for (const auto& [n, f] : reg) std::fprintf(stderr, " %s", n.c_str());
    std::fprintf(stderr, "\n");
    return 2;
  }
  const ffibvs::fuzz::TargetFn target = it->second;
#else
  const ffibvs::fuzz::TargetFn target = &LLVMFuzzerTestOneInput;
  if (harness.empty()) harness = "harness";
#endif

  std::vector<Bytes> corpus;
  for (const fs::path& p : paths) {
    if (fs::is_directory(p)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());  // a fixed order: the run is reproducible
      for (const auto& f : files) corpus.push_back(read_bytes(f));
    } else if (fs::is_regular_file(p)) {
      corpus.push_back(read_bytes(p));
    } else {
      std::fprintf(stderr, "fuzz_smoke: no such corpus path %s\n", p.c_str());
      return 2;
    }
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "fuzz_smoke: empty corpus\n");
    return 2;
  }

  g_crash_file = "fuzz-smoke-crash-" + harness;
  std::signal(SIGABRT, on_abort);
  std::signal(SIGSEGV, on_abort);
  const auto t0 = std::chrono::steady_clock::now();
  for (const Bytes& b : corpus) {
    g_current = &b;
    target(b.data(), b.size());
  }
  Mutator m(seed);
  long done = 0;
  for (; done < mutations; ++done) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds) break;
    const Bytes b = m.mutate(corpus[m.below(corpus.size())], corpus, max_len);
    g_current = &b;
    target(b.data(), b.size());
  }
  g_current = nullptr;
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("fuzz_smoke %s: %zu corpus inputs + %ld mutated inputs in %.2f s, no finding\n", harness.c_str(),
              corpus.size(), done, dt);
  return 0;
}
