#include "caoa/io/categories.h"

#include <map>
#include <set>

#include "caoa/util/check.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

struct NamedSynset {
  const char* category;
  const char* synset;
};

const std::vector<NamedSynset>& CadCategorySynsets() {
  static const std::vector<NamedSynset> table = {
      {"bathtub", "02808440"},      {"bookshelf", "02871439"}, {"cabinet", "02933112"},
      {"chair", "03001627"},        {"display", "03211117"},   {"sofa", "04256520"},
      {"table", "04379243"},        {"trashbin", "02747177"},  {"bed", "02818832"},
      {"file_cabinet", "03337140"}, {"lamp", "03636649"},      {"box", "02801938"},
      {"bag", "02773838"},          {"printer", "04004475"},   {"washer", "04554684"}};
  return table;
}

}  // namespace

BenchmarkClass BenchmarkClassOfSynset(const std::string& synset) {
  static const std::map<std::string, BenchmarkClass> kClasses = {
      {"02808440", BenchmarkClass::kBathtub}, {"02871439", BenchmarkClass::kBookshelf},
      {"02933112", BenchmarkClass::kCabinet}, {"03001627", BenchmarkClass::kChair},
      {"03211117", BenchmarkClass::kDisplay}, {"04256520", BenchmarkClass::kSofa},
      {"04379243", BenchmarkClass::kTable},   {"02747177", BenchmarkClass::kTrashBin}};
  const auto it = kClasses.find(synset);
  return it == kClasses.end() ? BenchmarkClass::kOther : it->second;
}

const char* BenchmarkClassName(BenchmarkClass c) {
  switch (c) {
    case BenchmarkClass::kBathtub: return "bathtub";
    case BenchmarkClass::kBookshelf: return "bookshelf";
    case BenchmarkClass::kCabinet: return "cabinet";
    case BenchmarkClass::kChair: return "chair";
    case BenchmarkClass::kDisplay: return "display";
    case BenchmarkClass::kOther: return "other";
    case BenchmarkClass::kSofa: return "sofa";
    case BenchmarkClass::kTable: return "table";
    case BenchmarkClass::kTrashBin: return "trashbin";
  }
  return "other";
}

const char* PaperColumnName(BenchmarkClass c) {
  return c == BenchmarkClass::kBathtub ? "bath" : BenchmarkClassName(c);
}

std::vector<BenchmarkClass> AllBenchmarkClasses() {
  return {BenchmarkClass::kBathtub, BenchmarkClass::kBookshelf, BenchmarkClass::kCabinet,
          BenchmarkClass::kChair,   BenchmarkClass::kDisplay,   BenchmarkClass::kOther,
          BenchmarkClass::kSofa,    BenchmarkClass::kTable,     BenchmarkClass::kTrashBin};
}

std::vector<BenchmarkClass> PaperTableClasses() {
  return {BenchmarkClass::kBathtub, BenchmarkClass::kBookshelf, BenchmarkClass::kCabinet,
          BenchmarkClass::kChair,   BenchmarkClass::kOther,     BenchmarkClass::kSofa,
          BenchmarkClass::kTable};
}

const char* SynsetOfBenchmarkClass(BenchmarkClass c) {
  switch (c) {
    case BenchmarkClass::kBathtub: return "02808440";
    case BenchmarkClass::kBookshelf: return "02871439";
    case BenchmarkClass::kCabinet: return "02933112";
    case BenchmarkClass::kChair: return "03001627";
    case BenchmarkClass::kDisplay: return "03211117";
    case BenchmarkClass::kSofa: return "04256520";
    case BenchmarkClass::kTable: return "04379243";
    case BenchmarkClass::kTrashBin: return "02747177";
    case BenchmarkClass::kOther: return "";
  }
  return "";
}

std::string SynsetOfCadCategory(const std::string& category) {
  for (const NamedSynset& entry : CadCategorySynsets()) {
    if (category == entry.category) return entry.synset;
  }
  CAOA_CHECK(false) << "unknown CAD category '" << category << "'";
  return "";  // Unreachable: the check throws.
}

std::string CadCategoryOfSynset(const std::string& synset) {
  for (const NamedSynset& entry : CadCategorySynsets()) {
    if (synset == entry.synset) return entry.category;
  }
  return BenchmarkClassName(BenchmarkClassOfSynset(synset));
}

namespace {

// Raw ScanNet labels that annotators used for objects Scan2CAD aligned with each synset ("box":
// the simulated library's box kind, filed under ShapeNet's basket synset).
const std::map<std::string, std::set<std::string>>& LabelsOfSynsets() {
  static const std::map<std::string, std::set<std::string>> kLabels = {
      {"02808440", {"bathtub", "tub", "bath"}},
      {"02871439", {"bookshelf", "bookshelves", "shelf", "shelves", "bookcase"}},
      {"02933112", {"cabinet", "cabinets", "kitchen cabinet", "kitchen cabinets", "dresser",
                    "nightstand", "file cabinet", "refrigerator", "wardrobe", "drawer",
                    "bathroom vanity", "dresser drawer", "tv stand", "shelf", "cabinet door"}},
      {"03001627", {"chair", "office chair", "armchair", "stool", "chairs", "sofa chair",
                    "bench", "seat", "toilet", "folding chair"}},
      {"03211117", {"tv", "monitor", "computer monitor", "television", "screen", "display"}},
      {"04256520", {"couch", "sofa", "sofa chair", "loveseat", "couch cushions"}},
      {"04379243", {"table", "desk", "coffee table", "end table", "nightstand", "dining table",
                    "kitchen counter", "counter", "side table", "round table", "tables"}},
      {"02747177", {"trash can", "trashcan", "trash bin", "recycling bin", "garbage bin",
                    "wastebasket", "bin"}},
      {"02818832", {"bed", "beds"}},
      {"03337140", {"file cabinet", "cabinet", "filing cabinet"}},
      {"03636649", {"lamp", "desk lamp", "floor lamp"}},
      {"04004475", {"printer"}},
      {"04554684", {"washing machine", "washer", "dryer", "laundry machine"}},
      {"03761084", {"microwave", "oven", "toaster oven"}},
      {"03325088", {"sink", "faucet"}},
      {"03467517", {"guitar"}},
      {"02773838", {"bag", "backpack"}},
      {"02801938", {"basket", "laundry basket", "box"}},
      {"02876657", {"bottle"}},
      {"03991062", {"plant", "potted plant"}},
      {"04330267", {"stove"}},
  };
  return kLabels;
}

}  // namespace

bool LabelAgreesWithSynset(const std::string& scannet_label, const std::string& synset) {
  const auto it = LabelsOfSynsets().find(synset);
  if (it == LabelsOfSynsets().end()) return false;
  return it->second.count(ToLower(Trim(scannet_label))) > 0;
}

std::vector<std::string> SynsetsForLabel(const std::string& scannet_label) {
  const std::string label = ToLower(Trim(scannet_label));
  std::vector<std::string> synsets;
  for (const auto& [synset, labels] : LabelsOfSynsets()) {
    if (labels.count(label)) synsets.push_back(synset);
  }
  return synsets;
}

std::vector<std::string> SynsetsForNyu40(int label_id) {
  switch (label_id) {
    case 3: return {"02933112", "03337140"};  // cabinet (and file cabinets)
    case 4: return {"02818832"};              // bed
    case 5: return {"03001627"};              // chair
    case 6: return {"04256520"};              // sofa
    case 7: return {"04379243"};              // table
    case 10: return {"02871439"};             // bookshelf
    case 14: return {"04379243"};             // desk
    case 24: return {"02933112"};             // refrigerator
    case 33: return {"03001627"};             // toilet (Scan2CAD aligns toilets as chairs)
    case 36: return {"02808440"};             // bathtub
    case 39:                                  // otherfurniture
    case 40: return {"*"};                    // otherprop
    default: return {};                       // structure, doors, windows, pictures, ...
  }
}

}  // namespace caoa
