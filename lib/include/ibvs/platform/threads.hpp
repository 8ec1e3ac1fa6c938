#pragma once
// How many threads a run starts: -j when given, else OpenMP's default
// (OMP_NUM_THREADS or the cores), never more than kMaxThreads whichever way
// it came (OMP_NUM_THREADS=5000 would otherwise start 5000 threads).
#include <algorithm>

#include <omp.h>

namespace ibvs::platform {

/// The most threads any run starts (also the limit of -j).
inline constexpr int kMaxThreads = 4096;

inline int thread_count(int requested) {
  const int t = requested > 0 ? requested : omp_get_max_threads();
  return std::clamp(t, 1, kMaxThreads);
}

}  // namespace ibvs::platform
