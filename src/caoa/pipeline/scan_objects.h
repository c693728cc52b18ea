// The objects of a scan that `caoa align` aligns: instance masks from ground truth (a ScanNet
// aggregation), from an external segmenter (the ScanNet benchmark's instance-prediction format),
// or from the built-in segmenter, each with the CAD synsets it may be aligned with.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/io/scannet.h"

namespace caoa {

// A classifier's probabilities of an object's categories (the built-in segmenter's), from which
// its candidate synsets are drawn: the most probable synset and up to two runners-up whose
// probability is at least `runner_up_ratio` times its own (the fit of the posed models then
// decides among them; a ratio above 1 keeps one category). The object is dropped when that
// synset is less probable than no CAD object at all.
constexpr double kDefaultRunnerUpRatio = 0.3;
struct CategoryRanking {
  // (synset, probability), most probable first.
  std::vector<std::pair<std::string, double>> synsets;
  double none_probability = 0.0;  // That the object has no CAD category.
  double runner_up_ratio = kDefaultRunnerUpRatio;
  // The candidates among the synsets in `allowed` (null: all of them), most probable first. With
  // the scan's candidate models known, a category the scan has no model of cannot be right, so
  // the most probable category that it has is taken instead (the scene's prior). Empty when no
  // ranked synset is allowed or the object is dropped.
  std::vector<std::string> Candidates(const std::set<std::string>* allowed = nullptr) const;
  // The same whatever the probability of no CAD object (the categories of a fallback).
  std::vector<std::string> CandidatesAsObject(const std::set<std::string>* allowed = nullptr) const;
  double Probability(const std::string& synset) const;  // 0 when not ranked.
  void Check() const;  // Throws InputError for a ratio <= 0 or a probability outside [0, 1].
};

struct ScanObject {
  int instance_id = -1;  // Aggregation objectId, or the position in a prediction list.
  std::string label;     // Raw ScanNet label, NYU40 class name, or the segmenter's synset.
  // Synsets whose models may be retrieved for it; {"*"} = any model of the library.
  std::vector<std::string> candidate_synsets;
  // Set by a classifying mask source (candidate_synsets are then ranking.Candidates()): the
  // aligner redraws them among the categories of the scan's candidate models. Empty:
  // candidate_synsets are final.
  CategoryRanking ranking;
  // A cluster the classifier takes for no CAD object: it is aligned only for a model slot of the
  // scan that the other objects leave unclaimed (AlignerOptions::fill_unclaimed_models), with the
  // categories of its ranking whatever ranking.none_probability says.
  bool fallback = false;
  double confidence = 1.0;
  std::vector<int> vertices;  // Indices into the scan's vertices.
};

// Objects whose mask is skipped before alignment, with the reason (reported in the outputs).
struct SkippedObject {
  int instance_id = -1;
  std::string label;
  std::string reason;
};

struct ScanObjects {
  std::vector<ScanObject> objects;
  std::vector<SkippedObject> skipped;
};

// Ground-truth masks: every non-stuff instance of the aggregation whose raw label has a CAD
// category (SynsetsForLabel); the others (pillows, books, ...) are listed as skipped.
ScanObjects ObjectsFromAggregation(const ScanInstances& instances);

// Masks in the ScanNet instance-prediction format (`list_path` as io/instance_masks.h), with NYU40
// class ids mapped by SynsetsForNyu40; predictions below `min_confidence` are skipped. Throws
// InputError naming the list or mask file when it is malformed.
ScanObjects ObjectsFromPredictionList(const std::string& list_path, size_t num_vertices,
                                      double min_confidence = 0.0);

// The object's points and its context: scan points inside the object's box grown by
// `context_radius_m` on every side length (Dim_ctxt = Dim_obj + R_ctxt) that are not object
// points. Vertex indices out of range throw caoa::Error.
void ExtractObjectAndContext(const Points& scan_points, const std::vector<int>& vertices,
                             float context_radius_m, Points* object, Points* context);

}  // namespace caoa
