// A CAD library on disk in ShapeNetCore v2's layout
//   <root>/<synset>/<model_id>/models/model_normalized.obj (+ model_normalized.json)
// with an optional caoa index <root>/caoa_library.json: written by the simulator
// (sim/cad_generator.h) and read back through the same code that reads real ShapeNet models.
//
// Frame (the ShapeNet normalised frame, as measured on the real models in shared/data/real):
// +Y up, the object's back towards +Z and its front towards -Z (a chair's backrest is at +Z),
// the axis-aligned box centred at the origin with a diagonal of length 1.
#pragma once

#include <string>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/io/scan2cad.h"

namespace caoa {

struct CadModel {
  std::string synset;
  std::string model_id;  // 32 lowercase hex digits (procedural: from category and seed).
  std::string category;  // "chair", "bed", ... (see SynsetOfCadCategory in io/categories.h).
  std::string variant;   // Human-readable construction, e.g. "chair/arms/swivel/slatted".
  Symmetry symmetry = Symmetry::kNone;  // True label of a procedural model (its construction).
  std::string split = "train";          // "train", "val" or "test" (fixed split by model).
  // Whether `symmetry` is a label (procedural: always; real: from annotations, io/cad_labels.h).
  // Unlabelled models are never SEM examples.
  bool labelled = true;
  int appearances = 0;  // Annotated appearances behind the label (0: procedural / unknown).
  int conflicts = 0;    // Of those, appearances whose label is not `symmetry`.
  TriangleMesh mesh;    // In the ShapeNet normalised frame.
  // Box of the normalised mesh, CAD frame (as Scan2CAD's `bbox` = half extent, `center`).
  Vector3f bbox_half_extent = Vector3f::Zero();
  Vector3f bbox_center = Vector3f::Zero();

  std::string Key() const { return synset + "_" + model_id; }
};

// Centres the mesh's box at the origin and scales it uniformly to a unit diagonal (in place).
void NormalizeToShapeNetFrame(TriangleMesh* mesh);
// Fills bbox_half_extent / bbox_center from the mesh.
void ComputeModelBox(CadModel* model);

// Writes every model (OBJ + ShapeNet-style JSON with min / max / centroid) and an index
// `<root>/caoa_library.json` with id, synset, category, variant, symmetry, split and box of each
// model, and `labelled` / `appearances` / `conflicts` where they differ from the defaults
// (true / 0 / 0), so that procedural indexes keep their old bytes. All writes atomic.
void WriteCadLibrary(const std::string& root, const std::vector<CadModel>& models);
// One model's OBJ + JSON (atomic each), for writers that add models one at a time (`caoa library
// import-vox`; the index then by WriteCadLibraryIndex below).
void WriteCadModelFiles(const std::string& root, const CadModel& model,
                        const std::string& obj_comment);
// <root>/<synset>/<id>/models, the folder of a model's files.
std::string CadModelFolder(const std::string& root, const std::string& synset,
                           const std::string& model_id);

// A CAD library on disk: the caoa index when present, otherwise every
// <synset>/<id>/models/model_normalized.obj below `root` (real ShapeNet; symmetry then unknown =
// kNone, labelled false and split "test" unless Scan2CAD annotations provide them:
// io/cad_labels.h). Index entries without `labelled` / `appearances` / `conflicts` (older and
// procedural indexes) read as true / 0 / 0.
struct CadLibraryEntry {
  std::string synset, model_id, category, variant, split;
  Symmetry symmetry = Symmetry::kNone;
  bool labelled = true;
  int appearances = 0, conflicts = 0;
  std::string obj_path;
  // The index's box (has_box false for a ShapeNet tree without index).
  bool has_box = false;
  Vector3f bbox_half_extent = Vector3f::Zero();
  Vector3f bbox_center = Vector3f::Zero();
  std::string Key() const { return synset + "_" + model_id; }
};
std::vector<CadLibraryEntry> ListCadLibrary(const std::string& root);
// Path of the caoa index of a library root (`<root>/caoa_library.json`).
std::string CadLibraryIndexPath(const std::string& root);
// Atomically (re)writes the caoa index from entries that all have a box (has_box), in the format
// WriteCadLibrary writes; the model files are not touched.
void WriteCadLibraryIndex(const std::string& root, const std::vector<CadLibraryEntry>& entries);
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
