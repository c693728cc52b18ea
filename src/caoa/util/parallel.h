// ParallelFor: an OpenMP loop that carries the first exception of its body out of the loop
// (an exception escaping an OpenMP region terminates the program).
//
//   ParallelFor(num_objects, num_threads, [&](int k) { results[k] = Work(inputs[k]); });
//
// The calling library must link OpenMP::OpenMP_CXX (caoa_geometry does, publicly); without it the
// loop runs on the calling thread, with the same results.
#pragma once

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>

namespace caoa {

// A thread-count option resolved: 0 (or less) means all cores; the result is at least 1
// (hardware_concurrency may report 0).
inline int ResolveThreadCount(int requested) {
  if (requested <= 0) requested = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, requested);
}

// Runs body(k) for k in [0, n) on `threads` threads (dynamic schedule); the first exception is
// rethrown after the loop. Bodies must not depend on the order in which k are visited.
template <typename Body>
void ParallelFor(int n, int threads, Body body) {
  std::exception_ptr error;
  std::mutex mutex;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic) num_threads(threads > 0 ? threads : 1)
#else
  (void)threads;
#endif
  for (int k = 0; k < n; ++k) {
    try {
      body(k);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace caoa
