// Symmetry labels and splits of the models of any CAD library from Scan2CAD annotations and
// ScanNet's official scene lists (`caoa library label`, and `--annotations` / `--scannet-meta` of
// every command that lists a library for training or data).
//
// Labels. Every appearance of a CAD model (one aligned model of one scan, key `<synset>_<id>`)
// carries a Scan2CAD `sym` label. A model's label is the majority of the labels of its
// appearances; a tie goes to the least symmetric of the tied labels (order none < 2-fold < 4-fold
// < inf), because a symmetric label lets the benchmark accept rotated poses that a wrong
// symmetric label would accept wrongly. `conflicts` counts the appearances whose label is not the
// majority label.
//
// Splits (with ScanNet's lists `scannetv2_train.txt`, `scannetv2_val.txt`, `scannetv2_test.txt`):
//   train  when the model appears in at least one train scene;
//   val    otherwise, when it appears in at least one val scene (on the real files: every scene
//          it appears in is a val scene, since no S2C scene is a test scene);
//   test   otherwise (only test scenes, or scenes on no list).
// So a model seen in training scenes is never a held-out model, whichever other scenes show it.
// Without scene lists the library's splits are kept.
//
// Models no annotation mentions are unlabelled: split "test", symmetry none (unknown), and never
// used as a training or evaluation example of SEM (CadLibraryEntry::labelled = false).
#pragma once

#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "caoa/io/cad_library.h"
#include "caoa/io/scan2cad.h"

namespace caoa {

struct CadLabelOptions {
  // A folder of S2C-Completion per-scene files, one per-scene file, or a Scan2CAD
  // full_annotations.json ("" = no labels: the library is used as listed).
  std::string annotations;
  // A folder with ScanNet's scannetv2_train.txt and scannetv2_val.txt (scannetv2_test.txt
  // optional, absent = no test scene); "" = splits are not changed.
  std::string scannet_meta;
  bool enabled() const { return !annotations.empty(); }
  void Check() const;  // Throws InputError (a missing folder or file, meta without annotations).
};

// ScanNet's official scene split: scene id -> "train" | "val" | "test". Reads the three lists of
// `meta_dir`; a line that is not a plain scene id, or a scene on two lists, is an InputError.
std::map<std::string, std::string> ReadScanNetSceneSplits(const std::string& meta_dir);

struct CadLabel {
  Symmetry symmetry = Symmetry::kNone;             // Majority label (tie: least symmetric).
  std::array<int, 4> label_counts = {0, 0, 0, 0};  // Appearances per Symmetry (enum order).
  int appearances = 0;
  int conflicts = 0;             // Appearances whose label is not `symmetry`.
  std::set<std::string> scenes;  // Scan ids it appears in.
  std::string split;             // "train" | "val" | "test"; "" without scene lists.
};

struct CadLabelTable {
  std::string annotations, scannet_meta;   // Where it was read from.
  int scans = 0;                           // Annotated scans read.
  int scans_unlisted = 0;                  // Of those, on no ScanNet list (with scene lists).
  std::map<std::string, CadLabel> models;  // Key <synset>_<id>.
};

// Reads the annotations (io/scan2cad.h readers) and the scene lists. Throws InputError naming the
// file (missing, malformed JSON, unknown `sym` label, bad scene list).
CadLabelTable ReadCadLabels(const CadLabelOptions& options);
// The table of already read annotations; `splits` may be empty (no split).
CadLabelTable MakeCadLabelTable(const std::vector<ScanAnnotation>& scans,
                                const std::map<std::string, std::string>& splits);

struct CadLabelReport {
  int models = 0;       // Library entries.
  int labelled = 0;     // Entries the table labels.
  int unlabelled = 0;   // Entries no annotation mentions (split test, never a SEM example).
  int appearances = 0;  // Appearances of the labelled entries.
  int models_with_conflicts = 0;               // Labelled entries with conflicts > 0.
  int conflicting_appearances = 0;             // Sum of their conflicts.
  int table_models_not_in_library = 0;         // Annotated models the library does not hold.
  bool splits_set = false;                     // False without scene lists.
  std::map<std::string, int> split_counts;     // Over all entries.
  std::map<std::string, int> labelled_splits;  // Over the labelled entries.
  std::map<std::string, int> symmetry_counts;  // Majority label -> labelled entries.
  std::map<std::string, std::map<std::string, int>> symmetric_by_split;  // split -> sym -> n.
  std::string Summary() const;  // A few lines for the console.
};

// Sets symmetry, labelled, appearances, conflicts and (with scene lists) split of every entry:
// labelled entries from the table, the others unlabelled (symmetry none, split test,
// appearances 0).
CadLabelReport ApplyCadLabels(const CadLabelTable& table, std::vector<CadLibraryEntry>* entries);

// ListCadLibrary(root), with the labels applied when options.enabled() (report then filled, may
// be null).
std::vector<CadLibraryEntry> ListLabelledCadLibrary(const std::string& root,
                                                    const CadLabelOptions& options,
                                                    CadLabelReport* report);

// `caoa library label`: writes the labels into the library's caoa index once (atomic rewrite of
// caoa_library.json; a ShapeNet tree without index gets one, each model's box read from its
// mesh; a model whose mesh cannot be read stays out of the new index and is reported).
struct LabelLibraryOptions {
  std::string library;
  CadLabelOptions labels;
  void Check() const;  // Throws InputError.
};
struct LabelLibraryResult {
  CadLabelReport report;
  std::string index_path;
  bool index_created = false;        // The library had no index.
  std::vector<std::string> skipped;  // "<key>: <reason>" of models left out of a new index.
};
LabelLibraryResult LabelCadLibrary(const LabelLibraryOptions& options);

}  // namespace caoa
