#include "caoa/nn/runtime.h"

#include <link.h>
#include <malloc.h>
#include <torch/torch.h>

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
void KeepTensorBlocksInTheHeap() {
  static const bool configured = [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    return true;
  }();
  (void)configured;
}
}  // namespace

void ConfigureTorchThreads(int num_threads) {
  KeepTensorBlocksInTheHeap();
  torch::set_num_threads(ResolveThreadCount(num_threads));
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
