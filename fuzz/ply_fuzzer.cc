// libFuzzer target: the PLY reader (ASCII, binary little and big endian) through both of its
// entry points, ReadPlyMesh (vertex + face) and ReadPlyPointCloud (vertex, colours, normals).
#include "caoa/io/ply.h"

#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = caoa_fuzz::WriteInput("input.ply", data, size);
  try {
    caoa::VertexAttributes extra;
    const caoa::TriangleMesh mesh = caoa::ReadPlyMesh(path, &extra);
    mesh.Check();  // Throws caoa::Error (a crash here) on bad indices or non-finite vertices.
    for (const auto& [name, values] : extra) CAOA_FUZZ_ASSERT(values.size() == mesh.NumVertices());
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  try {
    caoa::VertexAttributes extra;
    const caoa::PointCloud cloud = caoa::ReadPlyPointCloud(path, &extra);
    CAOA_FUZZ_ASSERT(cloud.colors.empty() || cloud.colors.size() == cloud.size());
    CAOA_FUZZ_ASSERT(cloud.normals.empty() || cloud.normals.size() == cloud.size());
    for (const caoa::Vector3f& p : cloud.points) CAOA_FUZZ_ASSERT(p.allFinite());
    for (const auto& [name, values] : extra) CAOA_FUZZ_ASSERT(values.size() == cloud.size());
  } catch (const caoa::InputError& error) {
    caoa_fuzz::CheckNamesFile(error, path);
  }
  return 0;
}
