// The simulated CAD library (a ShapeNet stand-in): procedural, parametric furniture meshes for
// the nine Scan2CAD benchmark groups, in the ShapeNet normalised frame, written to disk and read
// back with io/cad_library.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/io/cad_library.h"

namespace caoa {

// A procedural category: its ShapeNet synset and the fine-grained kind ("chair", "bed", "lamp"),
// with the real sizes the room generator scales its models to.
struct CadCategory {
  std::string name;    // "chair", "table", "sofa", "cabinet", "bookshelf", "bathtub", "display",
                       // "trashbin", and for "other": "bed", "file_cabinet", "lamp", "box",
                       // "bag", "printer", "washer".
  std::string synset;  // "03001627" for chair, ...; "other" kinds have their own real synsets
                       // (bed 02818832, file cabinet 03337140, lamp 03636649, printer 04004475,
                       // washer 04554684, box 02801938 basket: SynsetOfCadCategory in
                       // io/categories.h).
  // Typical real extents in metres (x width, y height, z depth) and their spread, calibrated on
  // the real S2C-Completion statistics; used by the room generator to scale models.
  Vector3f median_extent_m = Vector3f::Ones();
  Vector3f extent_spread = Vector3f::Constant(0.15f);  // Relative standard deviation per axis.
};

const std::vector<CadCategory>& AllCadCategories();
const CadCategory& FindCadCategory(const std::string& name);  // Throws caoa::Error if unknown.

struct CadLibraryOptions {
  uint64_t seed = 2026;
  // Models per category; the large categories (chair, table, cabinet, sofa, bookshelf) get
  // `models_per_large_category`, the others `models_per_small_category`.
  int models_per_large_category = 300;
  int models_per_small_category = 60;
  double test_fraction = 0.2;  // Share of each category's models in the test split.
  void Check() const;
};

// Deterministic: the same (category, seed) gives the same mesh bytes, id and label.
CadModel GenerateCadModel(const std::string& category, uint64_t seed);
std::vector<CadModel> GenerateCadLibrary(const CadLibraryOptions& options);

}  // namespace caoa
