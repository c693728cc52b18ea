// Wavefront OBJ reader and writer for ShapeNet's `model_normalized.obj`: v / vt / vn / f lines
// with slash forms (v, v/vt, v//vn, v/vt/vn), negative (relative) indices, polygons (fan-
// triangulated), groups, objects, smoothing groups and material lines (accepted and ignored).
#pragma once

#include <cstdint>
#include <string>

#include "caoa/geometry/types.h"

namespace caoa {

// Limits (InputError beyond them). Memory: the mesh takes 12 bytes per vertex and per triangle,
// so at most ~1.8 GiB at the count limits, whatever the file size.
struct ObjReadOptions {
  uint64_t max_file_bytes = 1ull << 30;  // ShapeNet models are at most a few hundred MB.
  uint64_t max_line_bytes = 1ull << 20;  // One line (a polygon of ~100k vertices).
  uint64_t max_vertices = 50'000'000;    // ShapeNetCore v2's largest models have ~1M.
  uint64_t max_triangles = 100'000'000;  // After fan triangulation of the polygons.
};

// Throws InputError naming the file and line for malformed numbers, faces with fewer than three
// vertices, indices out of range, non-finite coordinates, and empty files.
TriangleMesh ReadObj(const std::string& path, const ObjReadOptions& options = ObjReadOptions());
TriangleMesh ParseObj(const std::string& contents, const std::string& path_for_errors,
                      const ObjReadOptions& options = ObjReadOptions());

// Atomic write of vertices and triangular faces (1-based indices).
void WriteObj(const std::string& path, const TriangleMesh& mesh,
              const std::string& header_comment = "caoa");

}  // namespace caoa
