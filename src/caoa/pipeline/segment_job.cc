#include "caoa/pipeline/segment_job.h"

#include <algorithm>
#include <map>

#include "caoa/io/instance_masks.h"
#include "caoa/io/json.h"
#include "caoa/segment/segment.h"
#include "caoa/segnet/learned_train.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/manifest.h"
#include "caoa/util/progress.h"
#include "caoa/util/sha256.h"
#include "caoa/util/string.h"

namespace caoa {

void SegmentJobOptions::Check() const {
  CAOA_CHECK_INPUT(!scans.empty(), "--scans", "no scan given");
  CAOA_CHECK_INPUT(FileExists(segmenter), segmenter.empty() ? "--segmenter" : segmenter,
                   "segmenter model not found");
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "no output folder given");
  CAOA_CHECK_INPUT(max_scan_vertices >= 1, "--max-scan-vertices", "must be >= 1");
}

std::string SegmentJobReport::Summary() const {
  std::string text = StrCat(written_scans, " of ", scans, " scans segmented (", resumed_scans,
                            " kept from an earlier run), ", instances, " instances, ",
                            failures.size(), " scans failed\n");
  for (const auto& [scan, reason] : failures) text += "  FAILED " + scan + ": " + reason + "\n";
  return text;
}

namespace {

std::string SegmentSummaryPath(const SegmentJobOptions& options) {
  return JoinPaths(options.out_dir, options.shard.FileName("segment_summary", "json"));
}

// Scan id -> instance count of the scans an earlier run of this shard wrote with the model
// `sha256` (none when there is no summary or it names another model, with a warning).
std::map<std::string, int> WrittenEarlier(const std::string& summary_path,
                                          const std::string& sha256) {
  std::map<std::string, int> written;
  if (!FileExists(summary_path)) return written;
  const Json summary = ReadJsonFile(summary_path);
  CAOA_CHECK_INPUT(summary.is_object() && summary.contains("scans") && summary["scans"].is_array(),
                   summary_path, "not a segment summary (no \"scans\" array)");
  const std::string earlier_model =
      summary.contains("segmenter_sha256") && summary["segmenter_sha256"].is_string()
          ? summary["segmenter_sha256"].get<std::string>()
          : "";
  if (earlier_model != sha256) {
    LOG(WARNING) << summary_path << ": written by another segmenter model (sha256 "
                 << earlier_model << "): segmenting every scan again";
    return written;
  }
  for (const Json& scan : summary["scans"]) {
    if (!scan.is_object() || scan.value("status", "") != "written" ||
        !scan.contains("scan_id") || !scan["scan_id"].is_string()) {
      continue;
    }
    const int instances =
        scan.contains("instances") && scan["instances"].is_number_integer() ? scan["instances"].get<int>() : 0;
    written[scan["scan_id"].get<std::string>()] = instances;
  }
  return written;
}

}  // namespace

SegmentJobReport RunSegmentJob(const SegmentJobOptions& options) {
  options.Check();
  // The learned segmenter or the rule one, by the file's content.
  const SegmentFunction segmenter = LoadSegmentFunction(options.segmenter);
  const std::string sha256 = Sha256OfFile(options.segmenter);
  std::vector<std::string> scans = options.scans;
  std::sort(scans.begin(), scans.end());
  scans.erase(std::unique(scans.begin(), scans.end()), scans.end());
  CreateDirectories(options.out_dir);
  SegmentJobReport report;
  report.summary_path = SegmentSummaryPath(options);
  const std::map<std::string, int> earlier =
      options.resume ? WrittenEarlier(report.summary_path, sha256) : std::map<std::string, int>();

  std::vector<std::string> mine;
  for (size_t i = 0; i < scans.size(); ++i) {
    if (options.shard.Owns(i)) mine.push_back(scans[i]);
  }
  report.scans = static_cast<int>(mine.size());
  Json per_scan = Json::array();
  const auto write_summary = [&] {
    WriteManifest(report.summary_path, Json{{"segmenter", options.segmenter},
                                            {"segmenter_sha256", sha256},
                                            {"shard", options.shard.ToString()},
                                            {"scans", per_scan},
                                            {"instances", report.instances},
                                            {"failed_scans", report.failures.size()}});
  };
  Progress progress("segment", mine.size());
  for (const std::string& path : mine) {
    std::string scan_id = ScanIdOfInput(path);
    const auto kept = earlier.find(scan_id);
    if (kept != earlier.end() && FileExists(JoinPaths(options.out_dir, scan_id + ".txt"))) {
      ++report.resumed_scans;
      ++report.written_scans;
      report.instances += kept->second;
      per_scan.push_back({{"scan_id", scan_id}, {"status", "written"}, {"instances", kept->second}});
      progress.Advance(1, scan_id + " kept");
      continue;
    }
    try {
      const ScanNetScene scene = ReadScanInput(path, options.max_scan_vertices);
      scan_id = scene.scene_id;
      const std::vector<PredictedInstance> instances = ToPredictedInstances(
          segmenter(scene.scene_id, scene.mesh, OverSegmentationOf(scene)), scene.scene_id);
      WriteInstancePredictions(JoinPaths(options.out_dir, scene.scene_id + ".txt"), instances,
                               scene.mesh.NumVertices());
      ++report.written_scans;
      report.instances += static_cast<int>(instances.size());
      per_scan.push_back(
          {{"scan_id", scan_id}, {"status", "written"}, {"instances", instances.size()}});
      progress.Advance(1, StrCat(scan_id, ": ", instances.size(), " instances"));
    } catch (const std::exception& error) {
      // A scan's own problem (unreadable mesh, mismatched segs, ...): report it and go on.
      LOG(ERROR) << scan_id << ": " << error.what();
      report.failures.emplace_back(scan_id, error.what());
      per_scan.push_back({{"scan_id", scan_id}, {"status", "failed"}, {"reason", error.what()}});
      progress.Advance(1, scan_id + " FAILED");
    }
    write_summary();  // After every scan, so that a killed run can be resumed.
  }
  progress.Finish();
  write_summary();
  return report;
}

}  // namespace caoa
