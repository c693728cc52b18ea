#include "caoa/pipeline/demo.h"

#include <utility>
#include <vector>

#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/segmenter_masks.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/pipeline/viewer_page.h"
#include "caoa/pipeline/viewer_script.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

DemoResult RunDemoJob(const DemoOptions& options, const std::string& world_dir) {
  CAOA_CHECK_INPUT(!options.work_dir.empty(), "--work", "required");
  DemoResult result;
  const std::vector<ScanAnnotation> gt =
      ReadFullAnnotations(JoinPaths(world_dir, "scan2cad/full_annotations.json"));
  const CadAppearances appearances =
      ReadCadAppearances(JoinPaths(world_dir, "scan2cad/cad_appearances.json"));
  std::vector<std::pair<std::string, BenchmarkResult>> rows;
  for (const bool segmented : {false, true}) {
    if (segmented && options.segmenter.empty()) continue;
    AlignJobOptions job;
    job.scans = ListScanFolders(JoinPaths(world_dir, "scans"));
    job.library = JoinPaths(world_dir, "shapenet");
    job.models_dir = options.models_dir.empty() ? DefaultModelsDir() : options.models_dir;
    job.out_dir = JoinPaths(options.work_dir, segmented ? "align_segmenter" : "align");
    job.aligner.num_threads = options.num_threads;
    job.aligner.cache_dir = JoinPaths(options.work_dir, "cache");
    // The Scan2CAD benchmark scores only models of the scan's cad_appearances: retrieve among them.
    job.cad_appearances = JoinPaths(world_dir, "scan2cad/cad_appearances.json");
    if (segmented) {
      job.masks = MaskSource::kSegmenter;
      job.segment = LoadSegmenterMasks(options.segmenter);
    }
    const AlignJobReport report = RunAlignJob(job);
    CAOA_CHECK(report.failures.empty()) << "demo scan failed: " << report.failures[0].second;
    result.align_seconds += report.seconds;
    const BenchmarkResult scored = EvaluateBenchmark(
        gt, appearances, ReadPredictionFolder(JoinPaths(job.out_dir, "predictions")));
    if (!segmented) {
      result.benchmark = scored;
      result.render_path =
          JoinPaths(job.out_dir, "scans/" + Basename(job.scans[0]) + "/render.png");
      WriteFileAtomic(JoinPaths(options.work_dir, "benchmark.json"),
                      BenchmarkResultToJson(scored, BenchmarkOptions()));
      if (*ViewerScriptText() != '\0') {
        ViewJobOptions viewer;
        viewer.result_dir = job.out_dir;
        viewer.scans = {job.scans[0]};
        viewer.library = job.library;
        viewer.annotation = JoinPaths(world_dir, "scan2cad/full_annotations.json");
        result.viewer_path = RunViewJob(viewer).pages.at(0).path;
      } else {
        result.viewer_note = "not written: this caoa was built without web/node_modules";
      }
    }
    rows.emplace_back(segmented ? "CAOA, built-in segmenter masks" : "CAOA, ground-truth masks",
                      scored);
  }
  result.table = FormatBenchmarkTable(rows, TableLayout::kNineClasses);
  return result;
}

}  // namespace caoa
