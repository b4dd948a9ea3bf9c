// Google Benchmark: CSV -> vibiso log throughput (TableReader parse, SHA-256, full Ingest).
//
// The CSV has the layout of bench/make_csv.py (6 inputs, 6 outputs, 1 reference, header,
// '%.6f' / '%.9g' / '%.5f' fields, ~151 bytes a row). It is written once per run to a scratch
// directory, VIBISO_BENCH_ROWS rows (default 200000, ~30 MB), or taken from VIBISO_BENCH_CSV
// (e.g. the 200 MB file bench/run.sh makes). Counters: MB/s of CSV text (1 MB = 1e6 bytes) and
// rows/s.
//
//   build-bench/bench/ingest_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "vibiso/files/checksum.h"
#include "vibiso/files/ingest/ingest.h"
#include "vibiso/files/ingest/table_reader.h"

namespace {

class Scratch {
 public:
  Scratch() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "vibiso-bench-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) std::abort();
    dir_ = tmpl;
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string File(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

Scratch& Dir() {
  static Scratch s;
  return s;
}

void WriteCsv(const std::string& path, long rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) std::abort();
  std::fputs("u1,u2,u3,u4,u5,u6,y1,y2,y3,y4,y5,y6,x1\n", f);
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double fs = 5000.0, two_pi = 2.0 * M_PI;
  for (long k = 0; k < rows; ++k) {
    const double t = k / fs;
    for (int i = 0; i < 6; ++i) {
      const double u = 0.8 * std::sin(two_pi * (7.0 + 3.1 * i) * t) +
                       0.3 * std::sin(two_pi * (61.0 + 17.0 * i) * t + i) + 0.05 * noise(rng);
      std::fprintf(f, "%.6f,", u);
    }
    for (int j = 0; j < 6; ++j) {
      const double scale = std::pow(10.0, -1 - j % 4);
      const double y = scale * (std::sin(two_pi * 50.0 * t + 0.4 * j) +
                                0.3 * std::sin(two_pi * 150.0 * t) + 0.02 * noise(rng));
      std::fprintf(f, "%.9g,", y);
    }
    std::fprintf(f, "%.5f\n", std::sin(two_pi * 50.0 * t));
  }
  std::fclose(f);
}

const std::string& Csv() {
  static const std::string path = [] {
    if (const char* p = std::getenv("VIBISO_BENCH_CSV")) return std::string(p);
    const char* r = std::getenv("VIBISO_BENCH_ROWS");
    const long rows = r ? std::atol(r) : 200000;
    const std::string p = Dir().File("bench.csv");
    WriteCsv(p, rows);
    return p;
  }();
  return path;
}

double FileBytes() { return static_cast<double>(std::filesystem::file_size(Csv())); }

void SetCounters(benchmark::State& state, double bytes, double rows) {
  const double n = static_cast<double>(state.iterations());
  state.SetBytesProcessed(static_cast<int64_t>(bytes * n));
  state.counters["MB_per_s"] = benchmark::Counter(bytes * n / 1e6, benchmark::Counter::kIsRate);
  state.counters["rows_per_s"] = benchmark::Counter(rows * n, benchmark::Counter::kIsRate);
  state.counters["MB"] = bytes / 1e6;
}

// Parse only: every field of every row into a reused 8192-row block.
void BM_ParseCsv(benchmark::State& state) {
  const double bytes = FileBytes();
  double rows = 0;
  for (auto _ : state) {
    vibiso::TableReader reader(Csv());
    std::vector<int> dest(static_cast<size_t>(reader.columns()));
    for (int c = 0; c < reader.columns(); ++c) dest[c] = c;
    Eigen::MatrixXd block(8192, reader.columns());
    while (reader.ReadBlock(block, dest) > 0) benchmark::DoNotOptimize(block.data());
    rows = static_cast<double>(reader.rows_read());
  }
  SetCounters(state, bytes, rows);
}
BENCHMARK(BM_ParseCsv)->Unit(benchmark::kMillisecond)->UseRealTime();

// The provenance checksum, a separate pass over the file.
void BM_Sha256(benchmark::State& state) {
  const double bytes = FileBytes();
  for (auto _ : state) benchmark::DoNotOptimize(vibiso::Sha256File(Csv()));
  SetCounters(state, bytes, 0);
}
BENCHMARK(BM_Sha256)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole `vibiso ingest` path: parse, checksum, HDF5 write through LogWriter, rename.
void BM_IngestCsv(benchmark::State& state) {
  const double bytes = FileBytes();
  vibiso::IngestOptions o;
  o.input = Csv();
  o.output = Dir().File("bench.h5");
  o.fs = "5000";
  o.inputs = "u1,u2,u3,u4,u5,u6";
  o.outputs = "y1,y2,y3,y4,y5,y6";
  o.reference = "x1";
  o.progress = false;
  double rows = 0;
  for (auto _ : state) {
    const vibiso::IngestResult r = vibiso::Ingest(o);
    rows = static_cast<double>(r.rows);
  }
  SetCounters(state, bytes, rows);
}
BENCHMARK(BM_IngestCsv)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
