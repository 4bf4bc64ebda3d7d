// Google Benchmark entry point; the benchmarks live in bench_*.cpp beside this file.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
