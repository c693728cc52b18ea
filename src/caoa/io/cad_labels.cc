#include "caoa/io/cad_labels.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <utility>

#include "caoa/io/json.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

constexpr Symmetry kSymmetries[] = {Symmetry::kNone, Symmetry::kRotate2, Symmetry::kRotate4,
                                    Symmetry::kRotateInf};

bool IsPlainSceneId(const std::string& id) {
  return !id.empty() && std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  });
}

// One scene per line (a trailing '\r' and blank lines are allowed).
std::vector<std::string> ReadSceneList(const std::string& path) {
  std::istringstream in(ReadFileToString(path, 64ull << 20));
  std::vector<std::string> ids;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    CAOA_CHECK_INPUT(IsPlainSceneId(line), path,
                     "line " << number << ": not a scene id: '" << line.substr(0, 60) << "'");
    ids.push_back(line);
  }
  return ids;
}

std::string SymmetryShortName(Symmetry symmetry) {
  switch (symmetry) {
    case Symmetry::kNone:
      return "none";
    case Symmetry::kRotate2:
      return "2-fold";
    case Symmetry::kRotate4:
      return "4-fold";
    case Symmetry::kRotateInf:
      return "inf";
  }
  return "none";
}

std::string CountsText(const std::map<std::string, int>& counts) {
  std::string out;
  for (const auto& [name, count] : counts) {
    out += StrCat(out.empty() ? "" : ", ", name, " ", count);
  }
  return out.empty() ? "-" : out;
}

}  // namespace

void CadLabelOptions::Check() const {
  CAOA_CHECK_INPUT(annotations.empty() || DirectoryExists(annotations) || FileExists(annotations),
                   annotations, "annotations not found");
  CAOA_CHECK_INPUT(scannet_meta.empty() || !annotations.empty(), "--scannet-meta",
                   "needs --annotations (the scenes each model appears in)");
  CAOA_CHECK_INPUT(scannet_meta.empty() || DirectoryExists(scannet_meta), scannet_meta,
                   "ScanNet meta folder not found");
}

std::map<std::string, std::string> ReadScanNetSceneSplits(const std::string& meta_dir) {
  CAOA_CHECK_INPUT(DirectoryExists(meta_dir), meta_dir, "ScanNet meta folder not found");
  std::map<std::string, std::string> splits;
  for (const char* split : {"train", "val", "test"}) {
    const std::string path = JoinPaths(meta_dir, StrCat("scannetv2_", split, ".txt"));
    if (std::string(split) == "test" && !FileExists(path)) continue;  // Optional.
    CAOA_CHECK_INPUT(FileExists(path), path, "ScanNet scene list not found");
    for (const std::string& id : ReadSceneList(path)) {
      const auto [it, inserted] = splits.emplace(id, split);
      CAOA_CHECK_INPUT(inserted || it->second == split, path,
                       "scene " << id << " is also on the " << it->second << " list");
    }
  }
  return splits;
}

CadLabelTable MakeCadLabelTable(const std::vector<ScanAnnotation>& scans,
                                const std::map<std::string, std::string>& splits) {
  CadLabelTable table;
  table.scans = static_cast<int>(scans.size());
  for (const ScanAnnotation& scan : scans) {
    if (!splits.empty() && !splits.count(scan.id_scan)) ++table.scans_unlisted;
    for (const AlignedModel& model : scan.aligned_models) {
      CadLabel& label = table.models[model.Key()];
      ++label.label_counts[static_cast<int>(model.sym)];
      ++label.appearances;
      label.scenes.insert(scan.id_scan);
    }
  }
  for (auto& [key, label] : table.models) {
    // Majority; ties go to the least symmetric label (the first in enum order).
    int best = 0;
    for (int k = 1; k < 4; ++k) {
      if (label.label_counts[k] > label.label_counts[best]) best = k;
    }
    label.symmetry = kSymmetries[best];
    label.conflicts = label.appearances - label.label_counts[best];
    if (splits.empty()) continue;
    bool any_train = false, any_val = false;
    for (const std::string& scene : label.scenes) {
      const auto it = splits.find(scene);
      if (it == splits.end()) continue;
      any_train |= it->second == "train";
      any_val |= it->second == "val";
    }
    label.split = any_train ? "train" : any_val ? "val" : "test";
  }
  return table;
}

CadLabelTable ReadCadLabels(const CadLabelOptions& options) {
  options.Check();
  CAOA_CHECK_INPUT(options.enabled(), "--annotations", "no annotations given");
  std::map<std::string, std::string> splits;
  if (!options.scannet_meta.empty()) splits = ReadScanNetSceneSplits(options.scannet_meta);
  CadLabelTable table = MakeCadLabelTable(ReadScanAnnotations(options.annotations), splits);
  table.annotations = options.annotations;
  table.scannet_meta = options.scannet_meta;
  if (table.scans_unlisted > 0) {
    LOG(WARNING) << table.scans_unlisted << " of " << table.scans << " annotated scans of "
                 << options.annotations << " are on no ScanNet list of " << options.scannet_meta
                 << " (their models count as test-only there)";
  }
  return table;
}

CadLabelReport ApplyCadLabels(const CadLabelTable& table, std::vector<CadLibraryEntry>* entries) {
  CadLabelReport report;
  report.splits_set = !table.scannet_meta.empty() ||
                      std::any_of(table.models.begin(), table.models.end(),
                                  [](const auto& item) { return !item.second.split.empty(); });
  std::set<std::string> in_library;
  for (CadLibraryEntry& entry : *entries) {
    ++report.models;
    const auto it = table.models.find(entry.Key());
    in_library.insert(entry.Key());
    if (it == table.models.end()) {
      ++report.unlabelled;
      entry.labelled = false;
      entry.symmetry = Symmetry::kNone;
      entry.split = "test";
      entry.appearances = 0;
      entry.conflicts = 0;
    } else {
      const CadLabel& label = it->second;
      ++report.labelled;
      entry.labelled = true;
      entry.symmetry = label.symmetry;
      entry.appearances = label.appearances;
      entry.conflicts = label.conflicts;
      if (!label.split.empty()) entry.split = label.split;
      report.appearances += label.appearances;
      report.conflicting_appearances += label.conflicts;
      report.models_with_conflicts += label.conflicts > 0;
      ++report.labelled_splits[entry.split];
      ++report.symmetry_counts[SymmetryShortName(label.symmetry)];
      ++report.symmetric_by_split[entry.split][SymmetryShortName(label.symmetry)];
    }
    ++report.split_counts[entry.split];
  }
  for (const auto& [key, label] : table.models) {
    report.table_models_not_in_library += !in_library.count(key);
  }
  return report;
}

std::string CadLabelReport::Summary() const {
  std::string out =
      StrCat("CAD labels: ", labelled, " of ", models, " library models labelled (", appearances,
             " appearances), ", unlabelled, " unlabelled (split test, never a SEM example)\n");
  out += StrCat("  majority labels: ", CountsText(symmetry_counts), "\n");
  out += StrCat("  conflicts: ", models_with_conflicts, " models with ", conflicting_appearances,
                " appearances whose label is not the majority\n");
  out += StrCat("  splits", splits_set ? " (ScanNet scene lists)" : " (kept: no --scannet-meta)",
                ": ", CountsText(split_counts), "; labelled: ", CountsText(labelled_splits), "\n");
  for (const auto& [split, counts] : symmetric_by_split) {
    out += StrCat("  labelled ", split, ": ", CountsText(counts), "\n");
  }
  if (table_models_not_in_library > 0) {
    out += StrCat("  ", table_models_not_in_library, " annotated models are not in the library\n");
  }
  return out;
}

std::vector<CadLibraryEntry> ListLabelledCadLibrary(const std::string& root,
                                                    const CadLabelOptions& options,
                                                    CadLabelReport* report) {
  std::vector<CadLibraryEntry> entries = ListCadLibrary(root);
  if (!options.enabled()) return entries;
  const CadLabelReport applied = ApplyCadLabels(ReadCadLabels(options), &entries);
  if (report != nullptr) *report = applied;
  return entries;
}

void LabelLibraryOptions::Check() const {
  CAOA_CHECK_INPUT(DirectoryExists(library), library, "CAD library folder not found");
  CAOA_CHECK_INPUT(labels.enabled(), "--annotations", "required");
  labels.Check();
}

LabelLibraryResult LabelCadLibrary(const LabelLibraryOptions& options) {
  options.Check();
  LabelLibraryResult result;
  result.index_path = CadLibraryIndexPath(options.library);
  result.index_created = !FileExists(result.index_path);
  // Labels first: a malformed annotation stops before anything is read or written.
  const CadLabelTable table = ReadCadLabels(options.labels);
  std::vector<CadLibraryEntry> listed = ListCadLibrary(options.library);
  CAOA_CHECK_INPUT(!listed.empty(), options.library, "no CAD models in the library");
  std::vector<CadLibraryEntry> entries;
  if (result.index_created) {
    // A ShapeNet tree: each model's box from its mesh (as WriteCadLibrary computes it).
    Progress progress("reading CAD meshes for the index", listed.size());
    for (CadLibraryEntry& entry : listed) {
      CadModel model;
      std::string reason;
      if (TryLoadCadModel(entry, &model, &reason)) {
        entry.bbox_half_extent = model.bbox_half_extent;
        entry.bbox_center = model.bbox_center;
        entry.has_box = true;
        entries.push_back(std::move(entry));
      } else {
        LOG(WARNING) << "CAD model " << entry.Key() << " left out of the index: " << reason;
        result.skipped.push_back(entry.Key() + ": " + reason);
      }
      progress.Advance(1);
    }
    progress.Finish();
  } else {
    entries = std::move(listed);
  }
  result.report = ApplyCadLabels(table, &entries);
  WriteCadLibraryIndex(options.library, entries);
  return result;
}

}  // namespace caoa
