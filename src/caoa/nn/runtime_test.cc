#include "caoa/nn/runtime.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace caoa
