// ShapeNet synsets and the Scan2CAD benchmark classes.
#pragma once

#include <string>
#include <vector>

namespace caoa {

// The nine benchmark groups, in the order of the benchmark's per-class table.
enum class BenchmarkClass {
  kBathtub,
  kBookshelf,
  kCabinet,
  kChair,
  kDisplay,
  kOther,
  kSofa,
  kTable,
  kTrashBin,
};
constexpr int kNumBenchmarkClasses = 9;

// Synset -> class ("02808440" -> kBathtub; unknown synsets -> kOther), as the public evaluator.
BenchmarkClass BenchmarkClassOfSynset(const std::string& synset);
// "bathtub", "bookshelf", "cabinet", "chair", "display", "other", "sofa", "table", "trashbin".
const char* BenchmarkClassName(BenchmarkClass benchmark_class);
// The CAOA paper's Table 1 short names ("bath", "bookshelf", ...).
const char* PaperColumnName(BenchmarkClass benchmark_class);
std::vector<BenchmarkClass> AllBenchmarkClasses();
// The paper's Table 1 column set: bath, bookshelf, cabinet, chair, other, sofa, table.
std::vector<BenchmarkClass> PaperTableClasses();

// The synset of each non-"other" benchmark class ("" for kOther).
const char* SynsetOfBenchmarkClass(BenchmarkClass benchmark_class);

// The CAD categories caoa names (those of the procedural library, also given to real ShapeNet
// models by synset): the eight benchmark classes other than "other", and the kinds of the "other"
// group, "bed", "file_cabinet", "lamp", "box", "bag", "printer", "washer", each with its own real
// ShapeNet synset ("box" is the basket synset 02801938, the box-like containers of the real
// annotations). Throws caoa::Error for a name outside this list.
std::string SynsetOfCadCategory(const std::string& category);
// The inverse ("03001627" -> "chair"); a synset of no named category gives the name of its
// benchmark class ("other").
std::string CadCategoryOfSynset(const std::string& synset);

// Whether a ScanNet raw instance label is a plausible annotation of a CAD model of `synset`
// (for example "nightstand" for a table, "stool" for a chair, "trashcan" for a trash bin).
bool LabelAgreesWithSynset(const std::string& scannet_label, const std::string& synset);

// Every synset that a raw ScanNet label agrees with (sorted; empty for labels such as "wall",
// "pillow" or "books" that have no CAD category).
std::vector<std::string> SynsetsForLabel(const std::string& scannet_label);

// The synsets that an instance of a ScanNet benchmark (NYU40) class id may be aligned with, for
// masks from external segmenters: {"*"} (any synset) for otherfurniture / otherprop, empty for
// classes without CAD models (wall, floor, door, window, ...).
std::vector<std::string> SynsetsForNyu40(int label_id);

}  // namespace caoa
