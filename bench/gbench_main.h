// The main() of the Google Benchmark programs: vibiso's allocator tuning (as the vibiso binary
// does), then every registered benchmark.
#pragma once

#include <benchmark/benchmark.h>

#include "vibiso/core/allocator.h"

namespace vibiso::bench {

inline int RunBenchmarks(int argc, char** argv) {
  vibiso::TuneAllocatorForLargeBlocks();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace vibiso::bench
