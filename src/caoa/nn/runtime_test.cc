#include "caoa/nn/runtime.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "caoa/util/parallel.h"

namespace caoa {
namespace {

// LibTorch's matrix products must go through OpenBLAS (the reference BLAS is ~10x slower).
TEST(TorchRuntime, MatrixProductsUseOpenBlas) {
  ConfigureTorchThreads(2);
  const TorchRuntimeInfo info = ProbeTorchRuntime(/*measure=*/false);
  EXPECT_EQ(info.num_threads, 2);
  EXPECT_TRUE(info.uses_openblas) << "BLAS in use: '" << info.blas_library
                                  << "'; install libopenblas0-pthread";
  EXPECT_FALSE(info.torch_version.empty());
}

TEST(TorchRuntime, BlasGetsTheCoresLibTorchLeaves) {
  EXPECT_EQ(BlasThreadsFor(1, 2), 2);
  EXPECT_EQ(BlasThreadsFor(2, 2), 1);
  EXPECT_EQ(BlasThreadsFor(4, 2), 1);
  EXPECT_EQ(BlasThreadsFor(2, 16), 8);
  EXPECT_EQ(BlasThreadsFor(0, 0), 1);
}

// With OpenBLAS loaded and no OPENBLAS_NUM_THREADS, LibTorch's and OpenBLAS's threads together
// do not exceed the cores.
TEST(TorchRuntime, ThreadsDoNotMultiply) {
  const int cores = ResolveThreadCount(0);
  for (const int threads : {1, cores}) {
    ConfigureTorchThreads(threads);
    const TorchRuntimeInfo info = ProbeTorchRuntime(/*measure=*/false);
    if (!info.uses_openblas || std::getenv("OPENBLAS_NUM_THREADS") != nullptr) {
      GTEST_SKIP() << "not OpenBLAS, or its threads set by the environment";
    }
    EXPECT_EQ(info.num_threads, threads);
    EXPECT_EQ(info.blas_threads, BlasThreadsFor(threads, cores));
    EXPECT_LE(info.num_threads * info.blas_threads, std::max(cores, info.num_threads));
  }
}

}  // namespace
}  // namespace caoa
