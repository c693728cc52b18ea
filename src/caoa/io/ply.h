// PLY reader and writer: ASCII, binary little endian and binary big endian, any elements and
// properties (scalar and list), as written by ScanNet (`_vh_clean_2.ply`: float xyz + uchar rgba +
// faces as uchar count + int indices; `_vh_clean_2.labels.ply`: + ushort label), Open3D, MeshLab.
//
// Hand-written rather than Open3D's rply-based reader because caoa needs (a) arbitrary extra
// vertex properties (label, objectId, instance), (b) errors that name the file, element, row and
// reason instead of a warning and an empty mesh, and (c) bounded allocation on hostile headers
// (counts are checked against the bytes left before anything is allocated).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "caoa/geometry/types.h"

namespace caoa {

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // Value type (of the list items for a list).
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // Lists only.
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
  // Scalar property p: scalars[p] has `count` values (empty for list properties).
  std::vector<std::vector<double>> scalars;
  // List property p: row r holds list_values[p][list_offsets[p][r] .. list_offsets[p][r + 1]).
  std::vector<std::vector<uint64_t>> list_offsets;
  std::vector<std::vector<double>> list_values;

  int FindProperty(const std::string& property_name) const;  // -1 when absent.
};

struct PlyData {
  PlyFormat format = PlyFormat::kBinaryLittleEndian;
  std::vector<std::string> comments;
  std::vector<PlyElement> elements;

  const PlyElement* FindElement(const std::string& element_name) const;  // nullptr when absent.
};

struct PlyReadOptions {
  // Files larger than this are refused (a ScanNet _vh_clean_2.ply is 3-30 MB).
  uint64_t max_file_bytes = 2ull << 30;
  // Any single element with more rows is refused (ScanNet's densest meshes have ~1.5M vertices).
  uint64_t max_element_count = 50'000'000;
  // Values held in memory (8 bytes each, as double): scalars, one list offset per row and the
  // list items, over all elements; 256M values = 2 GiB. A ScanNet mesh has ~25M.
  uint64_t max_total_values = 256'000'000;
};

// Throws InputError naming the file for every malformed input: bad magic, unknown format or type,
// truncated data, counts that disagree with the data, unparsable numbers, absurd counts.
PlyData ReadPly(const std::string& path, const PlyReadOptions& options = PlyReadOptions());
PlyData ParsePly(const std::string& contents, const std::string& path_for_errors,
                 const PlyReadOptions& options = PlyReadOptions());

// Extra per-vertex scalar properties, by name (for example ScanNet's "label").
using VertexAttributes = std::map<std::string, std::vector<double>>;

// A mesh from the "vertex" (x, y, z, optional red/green/blue) and "face" (vertex_indices or
// vertex_index list; polygons are fan-triangulated) elements. Every other vertex scalar property
// goes into `extra`. Non-finite coordinates and face indices out of range throw InputError.
TriangleMesh ReadPlyMesh(const std::string& path, VertexAttributes* extra = nullptr,
                         const PlyReadOptions& options = PlyReadOptions());
// Vertices only (faces, if any, ignored), with colours and normals (nx, ny, nz) when present.
PointCloud ReadPlyPointCloud(const std::string& path, VertexAttributes* extra = nullptr,
                             const PlyReadOptions& options = PlyReadOptions());
TriangleMesh PlyToMesh(const PlyData& ply, const std::string& path_for_errors,
                       VertexAttributes* extra);

// Typed extra vertex property for the writers.
struct PlyExtraProperty {
  std::string name;
  PlyType type = PlyType::kUint16;
  std::vector<double> values;  // One per vertex.
};

struct PlyWriteOptions {
  PlyFormat format = PlyFormat::kBinaryLittleEndian;
  bool write_alpha = true;  // ScanNet writes uchar alpha = 255 after rgb.
  std::string comment = "caoa";
};

// Atomic writes (temporary name + rename). Colours, when present, are written as uchar rgb(a).
void WritePlyMesh(const std::string& path, const TriangleMesh& mesh,
                  const std::vector<PlyExtraProperty>& extra = {},
                  const PlyWriteOptions& options = PlyWriteOptions());
void WritePlyPointCloud(const std::string& path, const PointCloud& cloud,
                        const std::vector<PlyExtraProperty>& extra = {},
                        const PlyWriteOptions& options = PlyWriteOptions());

}  // namespace caoa
