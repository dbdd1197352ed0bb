// A small timing harness for the C++ benchmarks: runs a call in batches and prints the median
// and the best batch time per call (figures, never assertions: machines are shared and noisy),
// and counts the heap allocations of every call (alloc_counter.cpp interposes malloc): a call
// that allocates is reported, and the program then exits with status 1 (finish()).
#pragma once
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "../tests/alloc_counter.hpp"

namespace cdpr_bench {

inline bool& quick() {
  static bool q = false;
  return q;
}

// The calls measured so far that allocated.
inline int& allocating_calls() {
  static int n = 0;
  return n;
}

template <typename F>
void measure(const char* name, F&& call) {
  using clock = std::chrono::steady_clock;
  std::vector<double> per_call;
  per_call.reserve(32);
  const std::size_t allocations_before = cdpr_test::allocation_count();
  long calls = 0;
  const int batches = quick() ? 3 : 25;
  // Calibrate the batch size to ~10 ms (1 ms when quick).
  int reps = 1;
  const double target = quick() ? 1e-3 : 1e-2;
  for (;;) {
    const auto t0 = clock::now();
    for (int i = 0; i < reps; ++i) call();
    calls += reps;
    const double s = std::chrono::duration<double>(clock::now() - t0).count();
    if (s > target || reps > (1 << 26)) break;
    reps *= 2;
  }
  for (int b = 0; b < batches; ++b) {
    const auto t0 = clock::now();
    for (int i = 0; i < reps; ++i) call();
    per_call.push_back(std::chrono::duration<double>(clock::now() - t0).count() / reps * 1e6);
  }
  calls += static_cast<long>(batches) * reps;
  const std::size_t allocations = cdpr_test::allocation_count() - allocations_before;
  std::sort(per_call.begin(), per_call.end());
  std::printf("%-58s %9.3f us/call (median)  %9.3f (best)  %zu allocations\n", name, per_call[per_call.size() / 2],
              per_call.front(), allocations);
  if (allocations > 0) {
    std::printf("  ALLOCATES: %zu heap allocations in %ld calls\n", allocations, calls);
    ++allocating_calls();
  }
}

// The program's exit status: 1, with a message, when a measured call allocated (or when the
// counter itself sees no allocation: zeros would then mean nothing).
inline int finish() {
  const std::size_t before = cdpr_test::allocation_count();
  std::vector<double>* probe = new std::vector<double>(16);
  const bool counting = cdpr_test::allocation_count() > before;
  delete probe;
  if (!counting) {
    std::printf("FAILED: the allocation counter saw no allocation (malloc not interposed)\n");
    return 1;
  }
  if (allocating_calls() == 0) return 0;
  std::printf("FAILED: %d measured calls allocated on the heap (the real-time path must not)\n", allocating_calls());
  return 1;
}

// Keeps the optimiser from discarding a result.
template <typename T>
void keep(const T& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

}  // namespace cdpr_bench
