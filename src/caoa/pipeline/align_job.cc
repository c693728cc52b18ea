#include "caoa/pipeline/align_job.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <set>

#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/io/scan2cad.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/string.h"
#include "caoa/util/timer.h"

namespace caoa {

MaskSource ParseMaskSource(const std::string& name) {
  if (name == "gt") return MaskSource::kGroundTruth;
  if (name == "predicted") return MaskSource::kPredictions;
  if (name == "segmenter") return MaskSource::kSegmenter;
  throw InputError("--masks", "unknown mask source '" + name + "' (gt, predicted or segmenter)");
}

const char* MaskSourceName(MaskSource source) {
  switch (source) {
    case MaskSource::kGroundTruth:
      return "gt";
    case MaskSource::kPredictions:
      return "predicted";
    case MaskSource::kSegmenter:
      return "segmenter";
  }
  return "gt";
}

void AlignJobOptions::Check() const {
  CAOA_CHECK_INPUT(!scans.empty(), "--scans", "no scan given");
  CAOA_CHECK_INPUT(DirectoryExists(library), library, "CAD library folder not found");
  CAOA_CHECK_INPUT(DirectoryExists(models_dir), models_dir, "models folder not found");
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "no output folder given");
  CAOA_CHECK_INPUT(cad_appearances.empty() || FileExists(cad_appearances), cad_appearances,
                   "cad_appearances file not found");
  CAOA_CHECK_INPUT(masks != MaskSource::kPredictions || DirectoryExists(predictions_dir),
                   predictions_dir.empty() ? "--predictions" : predictions_dir,
                   "instance-prediction folder not found");
  CAOA_CHECK_INPUT(masks != MaskSource::kSegmenter || static_cast<bool>(segment), "--masks",
                   "segmenter masks requested but no segmenter loaded");
  CAOA_CHECK_INPUT(max_scan_vertices >= 1, "--max-scan-vertices", "must be >= 1");
  aligner.Check();
}

std::string AlignJobReport::Summary() const {
  std::string text =
      StrCat(aligned_scans, " of ", scans, " scans aligned (", resumed_scans,
             " kept from an earlier run), ", objects_aligned, " objects aligned, ", objects_skipped,
             " masks skipped, ", failures.size(), " scans failed; ", seconds, " s\n");
  for (const auto& [scan, reason] : failures) text += "  FAILED " + scan + ": " + reason + "\n";
  return text;
}

std::vector<std::string> ListScanFolders(const std::string& dir) {
  CAOA_CHECK_INPUT(DirectoryExists(dir), dir, "scan folder not found");
  std::vector<std::string> scans;
  for (const std::string& path : ListDirectories(dir)) {
    if (FileExists(JoinPaths(path, Basename(path) + "_vh_clean_2.ply"))) scans.push_back(path);
  }
  CAOA_CHECK_INPUT(!scans.empty(), dir, "no scan folders (<id>/<id>_vh_clean_2.ply) inside");
  return scans;
}

std::vector<std::string> ExpandScanPaths(const std::vector<std::string>& arguments) {
  std::vector<std::string> scans;
  for (const std::string& path : arguments) {
    if (DirectoryExists(path) && !FileExists(JoinPaths(path, Basename(path) + "_vh_clean_2.ply"))) {
      for (const std::string& scan : ListScanFolders(path)) scans.push_back(scan);
    } else {
      scans.push_back(path);
    }
  }
  return scans;
}

namespace {

std::string ScanIdOfPly(const std::string& path) {
  std::string name = Basename(path);
  for (const std::string suffix : {"_vh_clean_2.ply", ".ply"}) {
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return name.substr(0, name.size() - suffix.size());
    }
  }
  return name;
}

// The vertex count a PLY header declares ("element vertex N"); nullopt when the header cannot be
// read or has no such line (the reader then reports the file's own problem).
std::optional<uint64_t> DeclaredPlyVertices(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int lines = 0; lines < 1000 && std::getline(in, line); ++lines) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "end_header") break;
    const std::vector<std::string> words = SplitWhitespace(line);
    if (words.size() == 3 && words[0] == "element" && words[1] == "vertex") {
      const std::optional<long long> count = ParseInt(words[2]);
      if (count && *count >= 0) return static_cast<uint64_t>(*count);
      return std::nullopt;
    }
  }
  return std::nullopt;
}

void CheckScanVertices(const std::string& mesh_path, uint64_t vertices, uint64_t max_vertices) {
  CAOA_CHECK_INPUT(vertices <= max_vertices, mesh_path,
                   "scan has " << vertices << " vertices, over the limit of " << max_vertices
                               << " (--max-scan-vertices)");
}

}  // namespace

ScanNetScene ReadScanInput(const std::string& path, uint64_t max_vertices) {
  std::string mesh_path = path;
  if (DirectoryExists(path)) {
    std::string dir = path;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    mesh_path = ScanNetPaths::ForScene(dir, Basename(dir)).mesh;
  } else {
    CAOA_CHECK_INPUT(FileExists(path), path, "scan not found (expected a scene folder or a PLY)");
  }
  if (const std::optional<uint64_t> declared = DeclaredPlyVertices(mesh_path)) {
    CheckScanVertices(mesh_path, *declared, max_vertices);
  }
  ScanNetScene scene;
  if (DirectoryExists(path)) {
    scene = ReadScanNetScene(path);
  } else {
    scene.scene_id = ScanIdOfPly(path);
    scene.mesh = ReadPlyMesh(path);
    CAOA_CHECK_INPUT(!scene.mesh.vertices.empty(), path, "scan has no vertices");
  }
  CheckScanVertices(mesh_path, scene.mesh.NumVertices(), max_vertices);
  return scene;
}

namespace {

ScanObjects MasksOf(const ScanNetScene& scene, const std::string& path,
                    const AlignJobOptions& options) {
  switch (options.masks) {
    case MaskSource::kGroundTruth:
      CAOA_CHECK_INPUT(!scene.aggregation.seg_groups.empty() || !scene.instances.instances.empty(),
                       path, "ground-truth masks requested but the scan has no aggregation");
      return ObjectsFromAggregation(scene.instances);
    case MaskSource::kPredictions:
      return ObjectsFromPredictionList(JoinPaths(options.predictions_dir, scene.scene_id + ".txt"),
                                       scene.mesh.NumVertices(), options.min_confidence);
    case MaskSource::kSegmenter:
      return options.segment(scene);
  }
  return {};
}

std::string SummaryPath(const AlignJobOptions& options) {
  const std::string name = options.shard.IsWhole() ? "summary.json"
                                                   : StrCat("summary.", options.shard.index, "-of-",
                                                            options.shard.count, ".json");
  return JoinPaths(options.out_dir, name);
}

}  // namespace

std::vector<std::string> CandidateModels(const CadAppearances* appearances,
                                         const std::string& scan_id) {
  std::vector<std::string> keys;
  if (appearances == nullptr) return keys;
  const auto it = appearances->find(scan_id);
  if (it == appearances->end()) return keys;
  // Each key once per occurrence: the aligner keeps every model within its count.
  for (const auto& [key, count] : it->second) keys.insert(keys.end(), std::max(count, 1), key);
  return keys;
}

AlignJobReport RunAlignJob(const AlignJobOptions& options) {
  options.Check();
  const Timer timer;
  std::vector<std::string> scans = options.scans;
  std::sort(scans.begin(), scans.end());
  scans.erase(std::unique(scans.begin(), scans.end()), scans.end());
  CreateDirectories(options.out_dir);
  SceneAligner aligner(options.library, options.models_dir, options.aligner);
  std::unique_ptr<CadAppearances> appearances;
  if (!options.cad_appearances.empty()) {
    appearances = std::make_unique<CadAppearances>(ReadCadAppearances(options.cad_appearances));
  }

  AlignJobReport report;
  std::vector<std::string> mine;
  for (size_t i = 0; i < scans.size(); ++i) {
    if (options.shard.Owns(i)) mine.push_back(scans[i]);
  }
  report.scans = static_cast<int>(mine.size());
  Json per_scan = Json::array();
  Progress progress("align", mine.size());
  for (const std::string& path : mine) {
    std::string scan_id = DirectoryExists(path) ? Basename(path) : ScanIdOfPly(path);
    const std::string json_path =
        JoinPaths(options.out_dir, "scans/" + scan_id + "/alignment.json");
    if (options.resume && FileExists(json_path)) {
      ++report.resumed_scans;
      ++report.aligned_scans;
      per_scan.push_back({{"scan_id", scan_id}, {"status", "kept"}});
      progress.Advance(1, scan_id + " kept");
      continue;
    }
    try {
      const ScanNetScene scene = ReadScanInput(path, options.max_scan_vertices);
      scan_id = scene.scene_id;
      const Timer segmentation;
      const ScanObjects objects = MasksOf(scene, path, options);
      report.segmentation_seconds += segmentation.ElapsedSeconds();
      const SceneAlignment alignment = aligner.Align(scan_id, scene.mesh.vertices, objects,
                                                     CandidateModels(appearances.get(), scan_id));
      report.alignment_seconds += alignment.seconds.total;
      WriteSceneAlignment(options.out_dir, alignment, scene.mesh, aligner.library(),
                          AlignMethodName(options.aligner.method), options.outputs);
      ++report.aligned_scans;
      report.objects_aligned += static_cast<int>(alignment.objects.size());
      report.objects_skipped += static_cast<int>(alignment.skipped.size());
      per_scan.push_back({{"scan_id", scan_id},
                          {"status", "aligned"},
                          {"objects", alignment.objects.size()},
                          {"skipped", alignment.skipped.size()},
                          {"seconds", alignment.seconds.total}});
      progress.Advance(1, StrCat(scan_id, ": ", alignment.objects.size(), " objects"));
    } catch (const std::exception& error) {
      // A scan's own problem (unreadable mesh, corrupt masks, ...): report it and go on.
      LOG(ERROR) << scan_id << ": " << error.what();
      report.failures.emplace_back(scan_id, error.what());
      per_scan.push_back({{"scan_id", scan_id}, {"status", "failed"}, {"reason", error.what()}});
      progress.Advance(1, scan_id + " FAILED");
    }
  }
  progress.Finish();
  aligner.SaveCaches();
  report.seconds = timer.ElapsedSeconds();
  report.summary_path = SummaryPath(options);
  WriteJsonFile(report.summary_path, Json{{"method", AlignMethodName(options.aligner.method)},
                                          {"masks", MaskSourceName(options.masks)},
                                          {"completion", options.aligner.use_completion},
                                          {"context", options.aligner.use_context},
                                          {"sem", options.aligner.use_sem},
                                          {"shard", options.shard.ToString()},
                                          {"scans", per_scan},
                                          {"objects_aligned", report.objects_aligned},
                                          {"objects_skipped", report.objects_skipped},
                                          {"failed_scans", report.failures.size()},
                                          {"alignment_seconds", report.alignment_seconds},
                                          {"segmentation_seconds", report.segmentation_seconds},
                                          {"seconds", report.seconds}});
  return report;
}

}  // namespace caoa
