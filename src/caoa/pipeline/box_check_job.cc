#include "caoa/pipeline/box_check_job.h"

#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/outputs.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

BoxCheckReport RunBoxCheckJob(const BoxCheckOptions& options) {
  const ScanNetScene scene = ReadScanInput(options.scan);
  const ScanAnnotation truth = ReadS2cScene(options.annotation);
  const ScanObjects objects = ObjectsFromAggregation(scene.instances);
  struct Variant {
    const char* name;
    bool completion, sem, refine;
  };
  BoxCheckReport result;
  std::string report = "# Box-level check of " + scene.scene_id + "\n\n";
  for (const Variant& variant :
       {Variant{"CAOA (w/ CAPCM+SEM)", true, true, true},
        Variant{"CAOA (No Completion)", false, false, true},
        Variant{"CAOA (w/ CAPCM+SEM), no refinement", true, true, false}}) {
    AlignerOptions aligner_options;
    aligner_options.use_completion = variant.completion;
    aligner_options.use_sem = variant.sem;
    aligner_options.refine_pose = variant.refine;
    aligner_options.num_threads = options.num_threads;
    aligner_options.cache_dir = JoinPaths(options.out_dir, "cache");
    SceneAligner aligner(options.library, options.models_dir, aligner_options);
    const SceneAlignment alignment = aligner.Align(scene.scene_id, scene.mesh.vertices, objects);
    const std::string dir = JoinPaths(
        options.out_dir, StrCat("variant_", variant.completion, variant.sem, variant.refine));
    WriteSceneAlignment(dir, alignment, scene.mesh, aligner.library(), "caoa");
    const BoxEvaluation boxes = EvaluateBoxes(alignment, truth, scene.instances, aligner.library());
    report += std::string("## ") + variant.name + "\n\n" + boxes.ToMarkdown() + "\nRender: `" +
              JoinPaths(dir, "scans/" + scene.scene_id + "/render.png") + "`\n\n";
    result.variants.push_back({variant.name, boxes});
  }
  result.report_path = JoinPaths(options.out_dir, "boxes.md");
  WriteFileAtomic(result.report_path, report);
  return result;
}

}  // namespace caoa
