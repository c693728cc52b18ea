// CAOA on one scan: for every object mask, cut the object and its context, complete it (CAPCM),
// retrieve a CAD model (descriptor network), encode the model's symmetry (SEM, cached per model)
// and regress the 9-DoF pose (OCAM); or, for the classical baselines, register the retrieved model
// to the partial object with FPFH or SHOT features + RANSAC (+ ICP).
//
// The stages run batched over all objects of the scan (one network call per stage), which is
// what makes a 20-object scene fast on a CPU. An object that cannot be aligned (too few points,
// no CAD model of its category in the library, a network error) is reported and skipped; the
// other objects are still aligned.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"
#include "caoa/io/scan2cad.h"
#include "caoa/pipeline/cad_pool.h"
#include "caoa/pipeline/pose_refinement.h"
#include "caoa/pipeline/scan_objects.h"

namespace caoa {

struct CadPoolIndexInfo;  // pipeline/cad_pool_index.h

enum class AlignMethod { kCaoa, kFpfh, kShot };
AlignMethod ParseAlignMethod(const std::string& name);  // "caoa" | "fpfh" | "shot"; InputError.
const char* AlignMethodName(AlignMethod method);

// The weight files of a models folder (see models/README.md). The ablation switches select the
// files by name: CAPCM "capcm.pt" / "capcm_no_context.pt"; OCAM "ocam" + "_no_completion" (trained
// on partial points) + "_no_sem" (trained without symmetry vectors) + ".pt".
struct ModelFiles {
  std::string capcm;  // Empty when completion is off.
  std::string retrieval;
  std::string sem;   // Empty when SEM is off or the method is classical.
  std::string ocam;  // Empty for the classical methods.
  // Every path that must exist; throws InputError naming the first missing file.
  void Check() const;
};

struct AlignerOptions {
  AlignMethod method = AlignMethod::kCaoa;
  bool use_completion = true;  // Off: OCAM sees the partial object points (--no-completion).
  bool use_context = true;     // Off: CAPCM without the -1 context points (--no-context).
  bool use_sem = true;         // Off: OCAM without the symmetry vector (--no-sem).
  // Gravity-aware heading search + ICP after OCAM (pose_refinement.h; not in the paper). Off:
  // OCAM's pose as it is (--no-refine).
  bool refine_pose = true;
  PoseRefinementOptions refinement;
  // Ours, not in the paper. CAOA with refinement poses each object with its `fit_candidates` most
  // similar models (descriptor similarity) and keeps the one the refined pose fits best (the
  // refinement's trimmed Chamfer score): retrieval by descriptor alone is weak at telling models
  // of one category apart. 1 = the most similar model only (--fit-candidates).
  int fit_candidates = 3;
  // When the candidate models carry counts (the scan's cad_appearances), models are assigned to
  // the scan's objects jointly (minimum-cost assignment, model_assignment.h) so that no model goes
  // to more objects than its count: the Scan2CAD benchmark skips predictions beyond it. Off:
  // every object takes its own best model (--no-count-assignment).
  bool respect_candidate_counts = true;
  // Ours. With counted candidate models, fallback objects (ScanObject::fallback: clusters the
  // built-in segmenter takes for no CAD object) are aligned for the model slots of the scan that
  // the other objects leave unclaimed, after them and with only the models they leave, so they
  // never take a model from another object (--no-fallbacks).
  bool fill_unclaimed_models = true;
  // Ours. A pose that scales its model to a size implausible for the model's category (posed box
  // diagonal outside the range of the real Scan2CAD annotation, object_size.h) is dropped; an
  // object left without a pose is skipped with the reason. The segmenter's merged clusters
  // otherwise become tables 8.7 times their model's size (--no-size-check).
  bool reject_implausible_sizes = true;
  float context_radius_m = 1.0f;  // R_ctxt; the paper's best value (100 cm).
  // Masks with fewer points are skipped: below ~30 points neither a box nor a completion is
  // meaningful (a CAPCM input of 2,048 points would repeat each point ~70 times).
  int min_object_points = 30;
  int cad_points = 2048;  // CAD surface samples given to retrieval, SEM and OCAM (as in training).
  int num_threads = 0;    // LibTorch threads; 0 = all cores.
  // Folder for library embeddings (retrieval descriptors, SEM vectors) reused across runs and
  // tagged with the weights' fingerprints; "" = keep them in memory only.
  std::string cache_dir;
  uint64_t seed = 1;   // Classical baselines' RANSAC.
  void Check() const;  // Throws InputError.

  // The files of `models_dir` this configuration needs.
  ModelFiles FilesIn(const std::string& models_dir) const;
};

struct ObjectAlignment {
  int instance_id = -1;
  std::string label;
  std::string catid_cad, id_cad;        // The retrieved model.
  Symmetry symmetry = Symmetry::kNone;  // Of the retrieved model (library label).
  double retrieval_similarity = 0.0;    // Cosine similarity of the descriptors.
  double confidence = 1.0;              // Of the mask.
  Pose9 scan_from_cad;                  // CAD frame -> raw scan frame.
  Pose9 benchmark_pose;                 // Scan2CAD convention: scan_from_cad * T(-cad box centre).
  Eigen::Vector3d cad_center = Eigen::Vector3d::Zero();
  int num_object_points = 0, num_context_points = 0;
  Points completed;                   // CAPCM output (scan frame); empty without completion.
  double registration_fitness = 0.0;  // Classical methods only.
  Pose9 network_pose;                 // OCAM's own pose (before refinement).
  double refinement_score = 0.0;      // Trimmed Chamfer of the returned pose (metres); 0 unrefined.
  int models_tried = 1;               // Candidate models posed for this object (fit_candidates).
  bool fallback = false;              // A fallback object aligned for an unclaimed model slot.
};

struct StageSeconds {
  double extraction = 0, completion = 0, retrieval = 0, symmetry = 0, alignment = 0;
  double refinement = 0, total = 0;
};

struct SceneAlignment {
  std::string scan_id;
  std::vector<ObjectAlignment> objects;
  std::vector<SkippedObject> skipped;  // Masks skipped before or during alignment, with reasons.
  StageSeconds seconds;
};

class SceneAligner {
 public:
  // Loads the networks of `models_dir` that `options` needs (InputError naming a missing or
  // malformed file) and opens the library lazily.
  SceneAligner(const std::string& library_root, const std::string& models_dir,
               const AlignerOptions& options);
  ~SceneAligner();
  SceneAligner(const SceneAligner&) = delete;
  SceneAligner& operator=(const SceneAligner&) = delete;

  // `candidate_models` (model keys, e.g. the scan's cad_appearances), when not empty, restricts
  // retrieval to them; otherwise every library model of the object's candidate synsets is a
  // candidate. A key listed n times goes to at most n objects (respect_candidate_counts; objects
  // beyond the counts of their category keep their own best model). Throws caoa::Error only for a
  // malformed scan (non-finite points); per-object problems end up in SceneAlignment::skipped.
  SceneAlignment Align(const std::string& scan_id, const Points& scan_points,
                       const ScanObjects& objects,
                       const std::vector<std::string>& candidate_models = {});

  const AlignerOptions& options() const;
  CadPool& library();
  // Writes the embedding caches to options().cache_dir when they grew.
  void SaveCaches();
  // Hashes, samples and embeds every model of the library into `index_dir`
  // (pipeline/cad_pool_index.h, which writes index.json from the returned info); `unreadable`
  // counts the models left out.
  CadPoolIndexInfo WriteLibraryIndex(const std::string& index_dir, int* unreadable);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace caoa
