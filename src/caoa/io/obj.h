// Wavefront OBJ reader and writer for ShapeNet's `model_normalized.obj`: v / vt / vn / f lines
// with slash forms (v, v/vt, v//vn, v/vt/vn), negative (relative) indices, polygons (fan-
// triangulated), groups, objects, smoothing groups and material lines (accepted and ignored).
#pragma once

#include <cstdint>
#include <string>

#include "caoa/geometry/types.h"

namespace caoa {

struct ObjReadOptions {
  uint64_t max_file_bytes = 1ull << 30;  // ShapeNet models are at most a few hundred MB.
};

// Throws InputError naming the file and line for malformed numbers, faces with fewer than three
// vertices, indices out of range, non-finite coordinates, and empty files.
TriangleMesh ReadObj(const std::string& path, const ObjReadOptions& options = ObjReadOptions());
TriangleMesh ParseObj(const std::string& contents, const std::string& path_for_errors);

// Atomic write of vertices and triangular faces (1-based indices).
void WriteObj(const std::string& path, const TriangleMesh& mesh,
              const std::string& header_comment = "caoa");

}  // namespace caoa
