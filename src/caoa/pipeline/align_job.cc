#include "caoa/pipeline/align_job.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <set>

#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/io/scan2cad.h"
#include "caoa/util/check.h"
#include "caoa/util/enum_names.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/manifest.h"
#include "caoa/util/progress.h"
#include "caoa/util/sha256.h"
#include "caoa/util/string.h"
#include "caoa/util/timer.h"

namespace caoa {

namespace {

constexpr EnumName<MaskSource> kMaskSourceNames[] = {
    {MaskSource::kGroundTruth, "gt"},
    {MaskSource::kPredictions, "predicted"},
    {MaskSource::kSegmenter, "segmenter"},
};

}  // namespace

MaskSource ParseMaskSource(const std::string& name) {
  return ParseEnum(kMaskSourceNames, name, "--masks", "mask source");
}

const char* MaskSourceName(MaskSource source) {
  return EnumNameOr(kMaskSourceNames, source, "gt");
}

void AlignJobOptions::Check() const {
  CAOA_CHECK_INPUT(!scans.empty(), "--scans", "no scan given");
  CAOA_CHECK_INPUT(DirectoryExists(library), library, "CAD library folder not found");
  CAOA_CHECK_INPUT(DirectoryExists(models_dir), models_dir, "models folder not found");
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "no output folder given");
  CAOA_CHECK_INPUT(cad_appearances.empty() || FileExists(cad_appearances) ||
                       DirectoryExists(cad_appearances),
                   cad_appearances, "cad_appearances file or annotation folder not found");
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

// Whether `ply` is <dir>/<id>_vh_clean_2.ply with the segs or the aggregation of <id> in <dir>.
bool HasScanNetSiblings(const std::string& ply, const std::string& id) {
  if (Basename(ply) != id + "_vh_clean_2.ply") return false;
  const ScanNetPaths paths = ScanNetPaths::ForScene(Dirname(ply), id);
  return FileExists(paths.segs) || FileExists(paths.aggregation);
}

void CheckScanVertices(const std::string& mesh_path, uint64_t vertices, uint64_t max_vertices) {
  CAOA_CHECK_INPUT(vertices <= max_vertices, mesh_path,
                   "scan has " << vertices << " vertices, over the limit of " << max_vertices
                               << " (--max-scan-vertices)");
}

}  // namespace

std::string ScanIdOfInput(const std::string& path) {
  if (!DirectoryExists(path)) return ScanIdOfPly(path);
  std::string dir = path;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  return Basename(dir);
}

const Segmentation* OverSegmentationOf(const ScanNetScene& scene) {
  const bool covers = !scene.segmentation.seg_indices.empty() &&
                      scene.segmentation.seg_indices.size() == scene.mesh.NumVertices();
  return covers ? &scene.segmentation : nullptr;
}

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
  } else if (const std::string id = ScanIdOfPly(path); HasScanNetSiblings(path, id)) {
    LOG(INFO) << path << ": reading the ScanNet segmentation / aggregation of " << id
              << " beside it";
    scene = ReadScanNetScene(Dirname(path), id);
  } else {
    scene.scene_id = id;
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
  return JoinPaths(options.out_dir, options.shard.FileName("summary", "json"));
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

CadAppearances ReadCandidateAppearances(const std::string& path) {
  if (DirectoryExists(path)) return AppearancesFromAnnotations(ReadS2cFolder(path));
  // A full_annotations.json is an array of scan records, a cad_appearances.json an object.
  std::ifstream in(path, std::ios::binary);
  char first = 0;
  in >> first;  // Skips white space.
  if (first == '[') {
    return AppearancesFromAnnotations(ReadFullAnnotations(path));
  }
  // One S2C-Completion per-scene file: a scan record (id_scan, aligned_models).
  const Json json = ReadJsonFile(path);
  if (json.is_object() && json.contains("id_scan") && json.contains("aligned_models")) {
    return AppearancesFromAnnotations({ReadS2cScene(path)});
  }
  return ReadCadAppearances(path);
}

Json ResultSettings(const AlignJobOptions& options) {
  const AlignerOptions& aligner = options.aligner;
  Json weights = Json::object();
  const ModelFiles files = aligner.FilesIn(options.models_dir);
  for (const std::string* file : {&files.capcm, &files.retrieval, &files.sem, &files.ocam}) {
    if (!file->empty() && FileExists(*file)) weights[Basename(*file)] = Sha256OfFile(*file);
  }
  Json settings = {{"method", AlignMethodName(aligner.method)},
                   {"masks", MaskSourceName(options.masks)},
                   {"completion", aligner.use_completion},
                   {"context", aligner.use_context},
                   {"sem", aligner.use_sem},
                   {"refine", aligner.refine_pose},
                   {"fit_candidates", aligner.fit_candidates},
                   {"count_assignment", aligner.respect_candidate_counts},
                   {"fallbacks", aligner.fill_unclaimed_models},
                   {"size_check", aligner.reject_implausible_sizes},
                   {"context_radius_m", aligner.context_radius_m},
                   {"min_object_points", aligner.min_object_points},
                   {"cad_points", aligner.cad_points},
                   {"seed", aligner.seed},
                   {"library", options.library},
                   {"weights", weights}};
  if (options.masks == MaskSource::kPredictions) {
    settings["predictions"] = options.predictions_dir;
    settings["min_confidence"] = options.min_confidence;
  }
  if (options.masks == MaskSource::kSegmenter) settings["segmenter"] = options.mask_settings;
  return settings;
}

namespace {

// Why a finished scan's alignment.json (`stored`) does not match `settings` ("" when it does):
// the names of the settings that differ, or that it has none.
std::string SettingsMismatch(const Json& stored, const Json& settings) {
  if (!stored.is_object() || !stored.contains("settings") || !stored["settings"].is_object()) {
    return "it records no settings";
  }
  std::string differ;
  std::set<std::string> names;
  for (const auto& [name, value] : settings.items()) names.insert(name);
  for (const auto& [name, value] : stored["settings"].items()) names.insert(name);
  for (const std::string& name : names) {
    const Json& old_value = stored["settings"].contains(name) ? stored["settings"][name] : Json();
    const Json& new_value = settings.contains(name) ? settings[name] : Json();
    if (old_value != new_value) {
      differ += (differ.empty() ? "" : ", ") + name + " " + old_value.dump() + " -> " +
                new_value.dump();
    }
  }
  return differ.empty() ? "" : "other settings: " + differ;
}

// The number of entries of an array field of a finished alignment.json (0 when absent).
size_t CountOf(const Json& alignment, const char* field) {
  return alignment.contains(field) && alignment[field].is_array() ? alignment[field].size() : 0;
}

std::string CandidatesFingerprint(const std::vector<std::string>& candidates) {
  if (candidates.empty()) return "whole library";
  std::string joined;
  for (const std::string& key : candidates) joined += key + "\n";
  return StrCat(candidates.size(), " models, sha256 ", Sha256Hex(joined));
}

}  // namespace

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
    appearances =
        std::make_unique<CadAppearances>(ReadCandidateAppearances(options.cad_appearances));
    if (appearances->empty()) {
      LOG(WARNING) << options.cad_appearances
                   << " lists no scan: every scan is aligned against the whole library";
    }
  }
  const Json settings = ResultSettings(options);

  AlignJobReport report;
  std::vector<std::string> mine;
  for (size_t i = 0; i < scans.size(); ++i) {
    if (options.shard.Owns(i)) mine.push_back(scans[i]);
  }
  report.scans = static_cast<int>(mine.size());
  Json per_scan = Json::array();
  Progress progress("align", mine.size());
  for (const std::string& path : mine) {
    std::string scan_id = ScanIdOfInput(path);
    const std::string json_path =
        JoinPaths(options.out_dir, "scans/" + scan_id + "/alignment.json");
    const std::vector<std::string> candidates = CandidateModels(appearances.get(), scan_id);
    std::string warning;
    if (appearances != nullptr && candidates.empty()) {
      warning = options.cad_appearances + " has no models of this scan: aligned against the "
                "whole library";
      LOG(WARNING) << scan_id << ": " << warning;
    }
    Json scan_settings = settings;
    scan_settings["candidate_models"] = CandidatesFingerprint(candidates);
    if (options.resume && FileExists(json_path)) {
      Json kept;
      std::string mismatch;
      try {
        kept = ReadJsonFile(json_path);
        mismatch = SettingsMismatch(kept, scan_settings);
      } catch (const Error& error) {
        mismatch = std::string("unreadable: ") + error.what();
      }
      if (mismatch.empty()) {
        const size_t objects = CountOf(kept, "objects"), skipped = CountOf(kept, "skipped");
        ++report.resumed_scans;
        ++report.aligned_scans;
        report.objects_aligned += static_cast<int>(objects);
        report.objects_skipped += static_cast<int>(skipped);
        per_scan.push_back({{"scan_id", scan_id},
                            {"status", "kept"},
                            {"objects", objects},
                            {"skipped", skipped}});
        progress.Advance(1, scan_id + " kept");
        continue;
      }
      LOG(WARNING) << json_path << ": " << mismatch << "; aligning " << scan_id << " again";
    }
    try {
      const ScanNetScene scene = ReadScanInput(path, options.max_scan_vertices);
      scan_id = scene.scene_id;
      const Timer segmentation;
      const ScanObjects objects = MasksOf(scene, path, options);
      report.segmentation_seconds += segmentation.ElapsedSeconds();
      SceneAlignment alignment = aligner.Align(scan_id, scene.mesh.vertices, objects, candidates);
      report.alignment_seconds += alignment.seconds.total;
      SceneOutputOptions outputs = options.outputs;
      outputs.settings = scan_settings;
      WriteSceneAlignment(options.out_dir, alignment, scene.mesh, aligner.library(),
                          AlignMethodName(options.aligner.method), outputs);
      ++report.aligned_scans;
      report.objects_aligned += static_cast<int>(alignment.objects.size());
      report.objects_skipped += static_cast<int>(alignment.skipped.size());
      per_scan.push_back({{"scan_id", scan_id},
                          {"status", "aligned"},
                          {"objects", alignment.objects.size()},
                          {"skipped", alignment.skipped.size()},
                          {"seconds", alignment.seconds.total}});
      progress.Advance(1, StrCat(scan_id, ": ", alignment.objects.size(), " objects"));
      if (options.on_scan_aligned) options.on_scan_aligned(std::move(alignment));
    } catch (const std::exception& error) {
      // A scan's own problem (unreadable mesh, corrupt masks, ...): report it and go on.
      LOG(ERROR) << scan_id << ": " << error.what();
      report.failures.emplace_back(scan_id, error.what());
      per_scan.push_back({{"scan_id", scan_id}, {"status", "failed"}, {"reason", error.what()}});
      progress.Advance(1, scan_id + " FAILED");
    }
    if (!warning.empty()) per_scan.back()["warning"] = warning;
  }
  progress.Finish();
  aligner.SaveCaches();
  report.seconds = timer.ElapsedSeconds();
  report.summary_path = SummaryPath(options);
  WriteManifest(report.summary_path, Json{{"method", AlignMethodName(options.aligner.method)},
                                          {"masks", MaskSourceName(options.masks)},
                                          {"completion", options.aligner.use_completion},
                                          {"context", options.aligner.use_context},
                                          {"sem", options.aligner.use_sem},
                                          {"settings", settings},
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
