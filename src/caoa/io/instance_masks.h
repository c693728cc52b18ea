// The ScanNet benchmark's instance-prediction format, so that masks from any external 3D instance
// segmenter (SoftGroup, SphericalMask, Mask3D, ...) can be fed to `caoa align`:
//   <scene>.txt           one line per instance: "relative/mask.txt label_id confidence"
//   relative/mask.txt     one 0 or 1 per line, one line per mesh vertex
#pragma once

#include <string>
#include <vector>

namespace caoa {

struct PredictedInstance {
  std::string mask_file;      // As written in the list (relative to the list's folder).
  int label_id = 0;           // ScanNet benchmark (NYU40) class id.
  double confidence = 1.0;
  std::vector<int> vertices;  // Indices of the vertices whose mask value is 1.
};

// Limits (InputError beyond them): a list file is at most 64 MiB and names at most
// kMaxPredictedInstances masks; a mask file is at most 16 bytes per vertex + 1 KiB; the masks of
// one list together set at most kMaxPredictedMaskVertices vertices (the vertex indices kept in
// memory, 4 bytes each: 1 GiB). A ScanNet scene has < 2M vertices and a segmenter < 1000 masks.
constexpr size_t kMaxPredictedInstances = 100'000;
constexpr size_t kMaxPredictedMaskVertices = 256'000'000;

// Reads the list and every mask. Throws InputError naming the list or mask file when a line is
// malformed, a mask file is missing, a mask value is not 0/1, or a mask's line count differs from
// `num_vertices`.
std::vector<PredictedInstance> ReadInstancePredictions(const std::string& list_path,
                                                       size_t num_vertices);
// Reads one mask file (exactly num_vertices lines of 0/1); returns the vertex indices set to 1.
std::vector<int> ReadInstanceMask(const std::string& mask_path, size_t num_vertices);

// Writes the list and the masks (into `<dir of list>/<mask_file>`), all atomically: an earlier
// list is removed first and the new one written last.
void WriteInstancePredictions(const std::string& list_path,
                              const std::vector<PredictedInstance>& instances,
                              size_t num_vertices);

}  // namespace caoa
