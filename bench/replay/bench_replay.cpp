// Replay throughput: CSV parsing (CsvReader on csv.h + from_chars vs a naive iostream parser) and
// end-to-end replay (read_dataset + run_replay) of a simulated dataset. Counter "rows/s": data rows
// of every CSV read (navigation samples, detection rows, truth, commands, events).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "formats/csv_reader.hpp"
#include "formats/dataset_reader.hpp"
#include "formats/log_format.hpp"
#include "io/dataset_writer.hpp"
#include "replay/replay.hpp"

namespace fs = std::filesystem;
using namespace ffibvs;

namespace {

constexpr long kRows = 1'000'000;

// A uav_nav.csv with kRows rows of 17-digit numbers.
const fs::path& big_csv() {
  static const fs::path p = [] {
    const fs::path f = fs::temp_directory_path() / "ffibvs_bench_uav_nav.csv";
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n;
    std::string s;
    for (std::size_t i = 0; i < io::logfmt::kUavNavColumns.size(); ++i) {
      if (i) s.push_back(',');
      s.append(io::logfmt::kUavNavColumns[i]);
    }
    s += '\n';
    char buf[64];
    for (long r = 0; r < kRows; ++r) {
      const double t = 0.01 * static_cast<double>(r);
      std::snprintf(buf, sizeof buf, "%.17g,%.17g", t, t + 0.01);
      s += buf;
      for (int c = 0; c < 9; ++c) {
        std::snprintf(buf, sizeof buf, ",%.17g", n(rng));
        s += buf;
      }
      s += '\n';
    }
    std::ofstream(f, std::ios::binary) << s;
    return f;
  }();
  return p;
}

void BM_CsvReaderFromChars(benchmark::State& state) {
  const fs::path& f = big_csv();
  double sum = 0.0;
  long rows = 0;
  for (auto _ : state) {
    io::CsvReader<11> r(f, io::logfmt::kUavNavColumns);
    while (r.next_row()) {
      for (std::size_t c = 0; c < 11; ++c) sum += r.number(c);
      ++rows;
    }
  }
  benchmark::DoNotOptimize(sum);
  state.counters["rows/s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CsvReaderFromChars)->Unit(benchmark::kMillisecond);

// The naive way: getline, stringstream split, std::stod (no header/column checks at all).
void BM_NaiveIostream(benchmark::State& state) {
  const fs::path& f = big_csv();
  double sum = 0.0;
  long rows = 0;
  for (auto _ : state) {
    std::ifstream in(f);
    std::string line, cell;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      while (std::getline(ss, cell, ',')) sum += std::stod(cell);
      ++rows;
    }
  }
  benchmark::DoNotOptimize(sum);
  state.counters["rows/s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NaiveIostream)->Unit(benchmark::kMillisecond);

struct SimData {
  stack::StackParams sp;
  fs::path dir;
  io::Dataset d;
  long rows = 0;
};

const SimData& sim_data() {
  static const SimData s = [] {
    SimData x;
    sim::WorldParams wp;
    wp.timeout_s = 300.0;
    sim::WorldRecord rec;
    const sim::WorldOutcome out = sim::run_world(x.sp, wp, 3, &rec);
    x.dir = fs::temp_directory_path() / "ffibvs_bench_replay_ds";
    fs::remove_all(x.dir);
    io::write_world_dataset(x.dir, rec, out, io::DatasetMeta{});
    x.d = io::read_dataset(x.dir);
    x.rows = static_cast<long>(x.d.ship_nav.size() + x.d.uav_nav.size());
    for (const auto& f : x.d.camera) x.rows += std::max(1, f.m.count);
    x.rows += static_cast<long>(x.d.truth.size() + x.d.commands.size() + x.d.events.size());
    return x;
  }();
  return s;
}

void BM_ReadDataset(benchmark::State& state) {
  const SimData& s = sim_data();
  long rows = 0;
  for (auto _ : state) {
    const io::Dataset d = io::read_dataset(s.dir);
    benchmark::DoNotOptimize(d.uav_nav.data());
    rows += s.rows;
  }
  state.counters["rows/s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReadDataset)->Unit(benchmark::kMillisecond);

void BM_ReplayInMemory(benchmark::State& state) {
  const SimData& s = sim_data();
  long rows = 0, ticks = 0;
  for (auto _ : state) {
    const replay::ReplayResult r = replay::run_replay(s.sp, s.d);
    benchmark::DoNotOptimize(r.steps.data());
    rows += s.rows;
    ticks += static_cast<long>(r.steps.size());
  }
  state.counters["rows/s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
  state.counters["ticks/s"] = benchmark::Counter(static_cast<double>(ticks), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplayInMemory)->Unit(benchmark::kMillisecond);

void BM_ReplayEndToEnd(benchmark::State& state) {
  const SimData& s = sim_data();
  long rows = 0;
  for (auto _ : state) {
    const replay::ReplayResult r = replay::run_replay(s.sp, io::read_dataset(s.dir));
    benchmark::DoNotOptimize(r.steps.data());
    rows += s.rows;
  }
  state.counters["rows/s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplayEndToEnd)->Unit(benchmark::kMillisecond);

}  // namespace
