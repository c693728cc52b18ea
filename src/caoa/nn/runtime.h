// The LibTorch runtime: thread set-up and a check of which BLAS its matrix products use.
// (Debian's LibTorch calls libblas.so.3; unless libopenblas0-pthread provides it, that is the
// reference BLAS, about ten times slower.)
#pragma once

#include <string>

namespace caoa {

struct TorchRuntimeInfo {
  std::string torch_version;
  int num_threads = 1;
  std::string blas_library;  // Resolved path of the loaded BLAS shared object ("" if none found).
  bool uses_openblas = false;
  int blas_threads = 0;        // OpenBLAS's own threads (0: not OpenBLAS, or unknown).
  double matmul_gflops = 0.0;  // Measured on a 1024^3 float product (only with measure = true).
};

// Sets LibTorch's intra-op threads (0 = all cores; LibTorch starts with one thread here),
// OpenBLAS's threads to BlasThreadsFor(those, cores) unless OPENBLAS_NUM_THREADS is set, and, once
// per process, glibc's mmap / trim thresholds and a single arena so that tensor-sized blocks are
// reused, not mapped anew for every operation (runtime.cc says why).
void ConfigureTorchThreads(int num_threads = 0);
// The BLAS threads beside `torch_threads` LibTorch threads on `cores` cores: the cores they leave,
// at least one (2 cores: 1 -> 2, 2 -> 1).
int BlasThreadsFor(int torch_threads, int cores);
TorchRuntimeInfo ProbeTorchRuntime(bool measure);

}  // namespace caoa
