// The real CAD pool of Scan2CAD (3,184 ShapeNet models as 32^3 `.vox` distance fields, unpacked
// by scripts/unpack_cad_pool.sh) turned into a CAD library that every command taking
// `--library` reads: `caoa library import-vox`, and the check of its meshes against the real
// ShapeNet meshes of the same models, `caoa library mesh-error`.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/io/cad_labels.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/vox_mesh.h"
#include "caoa/util/shard.h"

namespace caoa {

// The Scan2CAD box (`center`, half extent `bbox`, CAD frame) of every model an annotation
// aligns, by key "<synset>_<id>", from a folder of S2C per-scene files, one per-scene file, or a
// Scan2CAD full_annotations.json. A model's box is the same in every scene; the first one read is
// kept, and the models whose boxes elsewhere differ by more than 1e-5 are logged.
struct CadBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extent = Eigen::Vector3d::Zero();
};
std::map<std::string, CadBox> ReadCadBoxes(const std::string& annotations);
// The same from annotations already read (`source` names them in the log).
std::map<std::string, CadBox> CadBoxesOf(const std::vector<ScanAnnotation>& scans,
                                         const std::string& source);

// The .vox files of a pool: `index_csv` (Scan2CAD's scannet_cads.csv, "catid,id" rows after a
// header) when given, else every <synset>/<id>.vox below `vox_root` (with or without its dim32/).
struct VoxPoolEntry {
  std::string synset, model_id, vox_path;
  std::string Key() const { return synset + "_" + model_id; }
};
std::vector<VoxPoolEntry> ListVoxPool(const std::string& vox_root, const std::string& index_csv);

struct VoxImportOptions {
  std::string vox_root;     // Folder of dim32/<synset>/<id>.vox (required).
  std::string index_csv;    // scannet_cads.csv; "" = every .vox below vox_root.
  std::string out;          // The library root written (required).
  std::string annotations;  // S2C per-scene folder / file or full_annotations.json: each
                            // model's box, hence its frame (required: without a box a model's
                            // position in its frame is only estimated, ModelFrameFromUnitDiagonal);
                            // also the models' symmetry labels (io/cad_labels.h).
  std::string scannet_meta;  // ScanNet's scene lists: the models' splits ("" = all "test").
  VoxMeshOptions mesh;       // Isosurface level 0.5 voxel, projected onto the zero set.
  Shard shard;               // Model k of the pool list belongs to shard k mod N.
  bool resume = true;        // Keep models whose files exist with the same settings.
  bool quiet = false;        // No progress output.
  void Check() const;        // Throws InputError / Error naming the bad option.
};

struct VoxImportReport {
  size_t pool_models = 0;           // Models of the pool list.
  size_t shard_models = 0;          // Of them, this shard's.
  size_t meshed = 0;                // Meshed by this run.
  size_t kept = 0;                  // Already there (resume).
  size_t estimated_frames = 0;      // This shard's models without an annotated box.
  std::vector<std::string> failed;  // "<key>: <reason>" (a broken .vox: skipped, not indexed).
  bool index_written = false;       // Every pool model has its files: caoa_library.json written.
  size_t indexed = 0;
  CadLabelReport labels;  // Of the index, when written.
  double seconds = 0.0;
  std::string Summary() const;
};

// Meshes this shard's models into `out` in the ShapeNet layout (model_normalized.obj + .json)
// with a record `caoa_vox_import.json` beside each (source sha256, frame, mesh settings, written
// last, atomically: a model is done when its record is). When every model of the pool has a
// record (all shards done), writes the caoa index `caoa_library.json`: category from the synset,
// symmetry label, appearances and conflicts from the annotations and split from the scene lists
// (the rules of io/cad_labels.h).
VoxImportReport ImportVoxPool(const VoxImportOptions& options);

// The mesh error of the pool's meshes: for every real mesh under `mesh_roots`
// (<synset>/<id>/models/model_normalized.obj) whose model is in the pool, the vox mesh (the
// import's, from the model's box in `annotations`, or from the real mesh's own box when no
// annotation names it) against the real mesh, both sampled uniformly (seeded), in the model frame.
struct VoxMeshErrorOptions {
  std::string vox_root, index_csv, annotations;
  std::vector<std::string> mesh_roots;
  std::string out;  // Folder for mesh_error.md / mesh_error.json (required).
  VoxMeshOptions mesh;
  int samples = 20000;  // Surface samples per mesh.
  uint64_t seed = 1;
  void Check() const;
};
struct VoxMeshError {
  std::string key, real_mesh;
  std::string box_source;   // "annotation" or "real mesh".
  double diagonal = 0.0;    // Of the real mesh's box.
  double chamfer_l1 = 0.0;  // (mean vox->real + mean real->vox) / 2, model units.
  double vox_to_real = 0.0, real_to_vox = 0.0;
  double box_error = 0.0;  // Largest |difference| of the two boxes' min / max corners.
  size_t faces = 0;
};
std::vector<VoxMeshError> MeasureVoxMeshErrors(const VoxMeshErrorOptions& options);
// <out>/mesh_error.md (a table, one row per model) and mesh_error.json.
void WriteVoxMeshErrors(const VoxMeshErrorOptions& options,
                        const std::vector<VoxMeshError>& errors);
// A PNG montage: each real mesh beside its pool mesh, captioned with the error.
void WriteVoxMeshPicture(const VoxMeshErrorOptions& options,
                         const std::vector<VoxMeshError>& errors, const std::string& png_path,
                         int cell_pixels = 200);

}  // namespace caoa
