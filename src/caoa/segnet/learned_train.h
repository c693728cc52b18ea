// Training and evaluation of the learned segmenter (learned_segmenter.h) on ScanNet-layout worlds
// (<world>/scans/<scene>/, <world>/s2c_completion/per_scene/), and its evaluation on one real
// scan: a ScanNet scene folder or a labelled point-cloud export (io/scannet_points.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/io/scannet_points.h"
#include "caoa/nn/training_log.h"
#include "caoa/segment/segment.h"
#include "caoa/segnet/learned_segmenter.h"

namespace caoa {

struct LearnedSegmenterTrainOptions {
  std::string world_dir;  // The training world (the twin-train: out/twin_train).
  // Its annotated scenes in file-name order: the first max_scenes (0: all) of which the last
  // holdout_scenes are held out: validation loss and AP per epoch, and the merge threshold.
  int max_scenes = 0;
  int holdout_scenes = 60;
  // Share of the training scenes over-segmented by the k-NN rule on their bare vertices (the
  // others use their segs files, which the twin makes with the mesh rule), so that point clouds
  // without faces are in the training distribution too.
  double knn_share = 0.3;
  int max_pairs_per_scene = 192;  // Adjacent cluster pairs per sampled training state.
  double class_loss_weight = 0.5;
  // Weigh each class by 1 / sqrt(its instances in the training scenes) (chairs and "none"
  // dominate the twin); false: all classes weigh 1.
  bool balance_classes = true;
  std::vector<double> thresholds = {0.3, 0.4, 0.5, 0.6,
                                    0.7, 0.8, 0.9};  // Tried on the held-out part.
  LearnedSegmenterOptions segmenter;                 // classes are set from the world's synsets.
  TrainLoopOptions loop;  // output_dir: segmenter.ckpt, segmenter_log.csv, learned.pt.
  int num_threads = 1;    // Scene reading in parallel.
  std::string command;    // Recorded in <output_dir>/manifest.json.
  void Check() const;     // Throws InputError.
};

struct LearnedSegmenterTrainResult {
  std::vector<EpochRecord> history;
  int train_scenes = 0, holdout_scenes = 0;
  double chosen_threshold = 0.0;
  std::vector<std::pair<double, SegmentationMetrics>> threshold_metrics;  // On the held-out part.
  std::string model_path;  // <output_dir>/learned.pt (empty without an output folder).
  double read_seconds = 0.0, train_seconds = 0.0;
};

// With an output folder: <out>/learned.pt (the model, with the chosen threshold) and
// <out>/manifest.json (command, seed, data, per-epoch records, held-out metrics per threshold,
// the model's SHA-256), besides the loop's checkpoint and CSV log (--resume continues).
LearnedSegmenterTrainResult TrainLearnedSegmenter(const LearnedSegmenterTrainOptions& options,
                                                  LearnedSegmenter* segmenter_out = nullptr);

// One scan's segmentation: scene id, vertices (+ faces, colours) and the segs file (may be null).
using SegmentFunction = std::function<std::vector<SegmentedInstance>(
    const std::string& scene_id, const TriangleMesh& scan, const Segmentation* segments)>;

// The learned segmenter or the rule one (by the file's content) as a SegmentFunction. The rule
// segmenter ignores the faces and colours.
// `merge_threshold` > 0 replaces the learned segmenter's stored threshold (InputError for a rule
// segmenter file).
SegmentFunction LoadSegmentFunction(const std::string& path, double merge_threshold = 0.0);

// Scores `segment` on the annotated scenes of a world (first_scene, max_scenes, iou_threshold
// and use_over_segmentation of `options` apply; threads: scenes in parallel).
SegmentationMetrics EvaluateSegmentFunction(const SegmentFunction& segment,
                                            const SegmenterEvalOptions& options);

// The ground truth of a labelled point-cloud export: every instance whose class is not wall (1)
// or floor (2), in ascending id (its position is the S2C `scannet_instance_id`: the data
// README's link rule), with the synset of the model annotated on it; instance 0 unannotated.
SceneTruth MakePointCloudTruth(const ScanNetPointCloud& cloud, const ScanAnnotation& annotation);

// One real scan: `scan_dir` is a ScanNet scene folder (mesh, segs, aggregation) or a folder of a
// labelled point-cloud export (`<scene>_vert_all.npy`, ...), `annotation_path` its S2C-Completion
// per-scene file. Throws InputError naming the file.
SegmentationMetrics EvaluateSegmentFunctionOnScan(const SegmentFunction& segment,
                                                  const std::string& scan_dir,
                                                  const std::string& annotation_path,
                                                  double iou_threshold = 0.5,
                                                  bool use_over_segmentation = true);

}  // namespace caoa
