// The simulated CAD library (a ShapeNet stand-in): procedural, parametric furniture meshes for
// the nine Scan2CAD benchmark groups, written in ShapeNetCore v2's layout
//   <root>/<synset>/<model_id>/models/model_normalized.obj (+ model_normalized.json)
// and read back through the same code that reads real ShapeNet models.
//
// Frame (the ShapeNet normalised frame, as measured on the real models in shared/data/real):
// +Y up, the object's back towards +Z and its front towards -Z (a chair's backrest is at +Z),
// the axis-aligned box centred at the origin with a diagonal of length 1.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/io/scan2cad.h"

namespace caoa {

// A procedural category: its ShapeNet synset and the fine-grained kind ("chair", "bed", "lamp").
struct CadCategory {
  std::string name;    // "chair", "table", "sofa", "cabinet", "bookshelf", "bathtub", "display",
                       // "trashbin", and for "other": "bed", "file_cabinet", "lamp", "box",
                       // "bag", "printer", "washer".
  std::string synset;  // "03001627" for chair, ...; "other" kinds have their own real synsets
                       // (bed 02818832, file cabinet 03337140, lamp 03636649, printer 04004475,
                       // washer 04554684, box 02801938 basket: see cad_library.cc).
  // Typical real extents in metres (x width, y height, z depth) and their spread, calibrated on
  // the real S2C-Completion statistics; used by the room generator to scale models.
  Vector3f median_extent_m = Vector3f::Ones();
  Vector3f extent_spread = Vector3f::Constant(0.15f);  // Relative standard deviation per axis.
};

const std::vector<CadCategory>& AllCadCategories();
const CadCategory& FindCadCategory(const std::string& name);  // Throws caoa::Error if unknown.

struct CadModel {
  std::string synset;
  std::string model_id;    // 32 lowercase hex digits, derived from (category, seed).
  std::string category;    // CadCategory::name.
  std::string variant;     // Human-readable construction, e.g. "chair/arms/swivel/slatted".
  Symmetry symmetry = Symmetry::kNone;  // True label, known from the construction.
  std::string split = "train";          // "train" or "test" (fixed split by model).
  TriangleMesh mesh;                    // In the ShapeNet normalised frame.
  // Box of the normalised mesh, CAD frame (as Scan2CAD's `bbox` = half extent, `center`).
  Vector3f bbox_half_extent = Vector3f::Zero();
  Vector3f bbox_center = Vector3f::Zero();

  std::string Key() const { return synset + "_" + model_id; }
};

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

// Centres the mesh's box at the origin and scales it uniformly to a unit diagonal (in place).
void NormalizeToShapeNetFrame(TriangleMesh* mesh);
// Fills bbox_half_extent / bbox_center from the mesh.
void ComputeModelBox(CadModel* model);

// Writes every model (OBJ + ShapeNet-style JSON with min / max / centroid) and an index
// `<root>/caoa_library.json` with id, synset, category, variant, symmetry, split and box of each
// model. All writes atomic.
void WriteCadLibrary(const std::string& root, const std::vector<CadModel>& models);

// A CAD library on disk: the caoa index when present, otherwise every
// <synset>/<id>/models/model_normalized.obj below `root` (real ShapeNet; symmetry then unknown =
// kNone unless a Scan2CAD annotation provides it, and split "test").
struct CadLibraryEntry {
  std::string synset, model_id, category, variant, split;
  Symmetry symmetry = Symmetry::kNone;
  std::string obj_path;
  std::string Key() const { return synset + "_" + model_id; }
};
std::vector<CadLibraryEntry> ListCadLibrary(const std::string& root);
// Loads a model's mesh (ReadObj) and box.
CadModel LoadCadModel(const CadLibraryEntry& entry);
// As LoadCadModel, for loaders that skip a broken library file instead of stopping (`caoa align`,
// the dataset builders, the trainings): false, with the reason in `reason`, when the file cannot
// be read (InputError) or the mesh has no area.
bool TryLoadCadModel(const CadLibraryEntry& entry, CadModel* model, std::string* reason);
// Every entry that loads, in order. Each model that does not is skipped with one warning, "CAD
// model <key> skipped: <reason>", and listed as "<key>: <reason>" in `skipped` (may be null).
std::vector<CadModel> LoadCadModelsSkippingBroken(const std::vector<CadLibraryEntry>& entries,
                                                  std::vector<std::string>* skipped = nullptr);

}  // namespace caoa
