// Readers on a ScanNet-sized scan: the real scene0000_00 when ../shared is present, otherwise a
// synthetic mesh of the same size written to /tmp.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "caoa/io/ply.h"
#include "caoa/io/scannet.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

std::string ScanPath() {
  const std::string real = std::string(CAOA_SOURCE_DIR) +
                           "/../shared/data/real/scannet/scene0000_00/scene0000_00_vh_clean_2.ply";
  if (FileExists(real)) return real;
  const std::string synthetic = "/tmp/caoa_bench_scan.ply";
  if (!FileExists(synthetic)) {
    TriangleMesh mesh;
    Rng rng(1);
    for (int i = 0; i < 81369; ++i) {
      mesh.vertices.emplace_back(rng.Uniform(0, 6), rng.Uniform(0, 7), rng.Uniform(0, 3));
      mesh.vertex_colors.emplace_back(rng.Uniform(), rng.Uniform(), rng.Uniform());
    }
    for (int i = 0; i < 153587; ++i) {
      mesh.faces.emplace_back(rng.UniformInt(0, 81368), rng.UniformInt(0, 81368),
                              rng.UniformInt(0, 81368));
    }
    WritePlyMesh(synthetic, mesh);
  }
  return synthetic;
}

void BM_ReadScanNetPly(benchmark::State& state) {
  const std::string path = ScanPath();
  for (auto _ : state) benchmark::DoNotOptimize(ReadPlyMesh(path));
  state.SetBytesProcessed(state.iterations() * FileSize(path));
}
BENCHMARK(BM_ReadScanNetPly)->Unit(benchmark::kMillisecond);

void BM_ReadScanNetScene(benchmark::State& state) {
  const std::string dir = std::string(CAOA_SOURCE_DIR) + "/../shared/data/real/scannet/scene0000_00";
  if (!DirectoryExists(dir)) {
    state.SkipWithError("real data absent");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(ReadScanNetScene(dir));
}
BENCHMARK(BM_ReadScanNetScene)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace caoa
