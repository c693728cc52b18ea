#include "caoa/nn/runtime.h"

#include <dlfcn.h>
#include <link.h>
#include <malloc.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>

#include "caoa/util/parallel.h"

namespace caoa {

namespace {
// glibc serves allocations above M_MMAP_THRESHOLD (128 KiB at first, raised dynamically only
// after a large block is freed) with a fresh mmap and returns them with munmap, so every
// intermediate tensor of a few MB costs page faults on each forward pass. Keeping such blocks in
// the heap made one CAPCM inference 5x faster (40 -> 7.3 ms, caoa_bench_capcm, one thread); the
// trim threshold keeps up to 256 MiB of freed memory for reuse instead of returning it at once.
//
// One arena for all threads: glibc gives each new thread its own arena, whose heaps are at most
// 64 MiB and do not keep large blocks the way the main arena does, so network calls from worker
// threads (CAPCM's parallel chunks) paid the page faults again: 24 completions took 0.20 s on two
// threads instead of 0.12 s (caoa_bench_pipeline BM_AlignScene).
void KeepTensorBlocksInTheHeap() {
  static const bool configured = [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    mallopt(M_ARENA_MAX, 1);
    return true;
  }();
  (void)configured;
}

using BlasThreadsSetter = void (*)(int);
using BlasThreadsGetter = int (*)();

BlasThreadsSetter OpenBlasSetter() {
  return reinterpret_cast<BlasThreadsSetter>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
}
}  // namespace

int BlasThreadsFor(int torch_threads, int cores) {
  return std::max(1, std::max(1, cores) / std::max(1, torch_threads));
}

void ConfigureTorchThreads(int num_threads) {
  KeepTensorBlocksInTheHeap();
  const int threads = ResolveThreadCount(num_threads);
  torch::set_num_threads(threads);
  // OpenBLAS keeps a thread pool of its own (all cores by default) under LibTorch's OpenMP
  // threads; the two multiply. On the 2-core reference machine, 2 x 2 threads made a CAPCM
  // training step 2.4x slower (312 ms, against 127 ms for 2 x 1 and 132 ms for 1 x 2;
  // caoa_bench_capcm BM_TrainingStep/8). So the BLAS gets the cores LibTorch leaves, at least
  // one, unless the user chose with OPENBLAS_NUM_THREADS.
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) {
    if (const BlasThreadsSetter set = OpenBlasSetter()) {
      set(BlasThreadsFor(threads, ResolveThreadCount(0)));
    }
  }
}

namespace {
int FindBlas(struct dl_phdr_info* info, size_t, void* data) {
  const std::string name = info->dlpi_name ? info->dlpi_name : "";
  if (name.find("libblas") != std::string::npos || name.find("openblas") != std::string::npos ||
      name.find("libmkl") != std::string::npos) {
    char resolved[PATH_MAX];
    *static_cast<std::string*>(data) = realpath(name.c_str(), resolved) ? resolved : name;
    return 1;
  }
  return 0;
}
}  // namespace

TorchRuntimeInfo ProbeTorchRuntime(bool measure) {
  TorchRuntimeInfo info;
  info.torch_version = TORCH_VERSION;
  info.num_threads = torch::get_num_threads();
  if (const auto get =
          reinterpret_cast<BlasThreadsGetter>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"))) {
    info.blas_threads = get();
  }
  // Run a product first so that a lazily loaded BLAS is mapped.
  const torch::Tensor a = torch::rand({64, 64});
  (void)torch::mm(a, a).sum().item<float>();
  dl_iterate_phdr(FindBlas, &info.blas_library);
  info.uses_openblas = info.blas_library.find("openblas") != std::string::npos;
  if (measure) {
    const int n = 1024;
    const torch::Tensor x = torch::rand({n, n});
    const torch::Tensor y = torch::rand({n, n});
    (void)torch::mm(x, y);  // Warm-up.
    const int repeats = 5;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < repeats; ++i) (void)torch::mm(x, y);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    info.matmul_gflops = 2.0 * n * n * n * repeats / seconds / 1e9;
  }
  return info;
}

}  // namespace caoa
