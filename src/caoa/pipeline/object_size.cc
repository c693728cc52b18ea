#include "caoa/pipeline/object_size.h"

#include <cmath>
#include <cstdio>

#include "caoa/io/categories.h"

namespace caoa {

namespace {

// 1st and 99th percentile of the posed box diagonal (metres; |2 * bbox * scale|, per axis) of
// every aligned model of the real S2C-Completion annotation in ../shared/data/real/s2c_completion/
// per_scene (14,218 models; the medians agree with that folder's README, e.g. chair 1.15 m from
// its 0.53/0.84/0.56 m median extents), by benchmark class (io/categories.cc). Computed with:
//   python3 -c "import json,glob,math
//   cls={'03211117':'display','04379243':'table','02808440':'bathtub','02747177':'trashbin',
//        '04256520':'sofa','03001627':'chair','02933112':'cabinet','02871439':'bookshelf'}
//   d={}
//   for f in glob.glob('../shared/data/real/s2c_completion/per_scene/*.json'):
//    for m in json.load(open(f))['aligned_models']:
//     d.setdefault(cls.get(m['catid_cad'],'other'),[]).append(math.sqrt(sum((2*b*s)**2
//       for b,s in zip(m['bbox'],m['trs']['scale']))))
//   for c,v in sorted(d.items()): v.sort(); print(c,v[int(.01*len(v))],v[int(.99*len(v))])"
struct Percentiles {
  double p1_m, p99_m;
};

Percentiles RealDiagonalPercentiles(BenchmarkClass benchmark_class) {
  switch (benchmark_class) {
    case BenchmarkClass::kBathtub: return {0.54, 2.15};
    case BenchmarkClass::kBookshelf: return {0.89, 4.37};
    case BenchmarkClass::kCabinet: return {0.85, 3.27};
    case BenchmarkClass::kChair: return {0.77, 1.55};
    case BenchmarkClass::kDisplay: return {0.51, 1.65};
    case BenchmarkClass::kOther: return {0.36, 3.11};
    case BenchmarkClass::kSofa: return {0.89, 4.43};
    case BenchmarkClass::kTable: return {0.63, 3.82};
    case BenchmarkClass::kTrashBin: return {0.35, 1.31};
  }
  return {0.36, 3.11};
}

// Generous on purpose: 6 of the 14,218 real models fall outside (the largest real chair has a
// 2.08 m diagonal, the limit is 2.33 m), while the failures it catches are off by factors of 3
// to 9 (on the real scene0000_00 the segmenter's merged clusters became a table, a sofa and an
// "other" object 6 to 8.4 times their models' size, 6 to 8.4 m across).
constexpr double kLowerTolerance = 2.0;  // Below half the 1st percentile.
constexpr double kUpperTolerance = 1.5;  // Above 1.5 times the 99th percentile.

}  // namespace

DiagonalRange PlausibleDiagonal(const std::string& synset) {
  const Percentiles real = RealDiagonalPercentiles(BenchmarkClassOfSynset(synset));
  return {real.p1_m / kLowerTolerance, real.p99_m * kUpperTolerance};
}

double PosedDiagonal(const Vector3f& bbox_half_extent, const Eigen::Vector3d& scale) {
  return (2.0 * bbox_half_extent.cast<double>().cwiseProduct(scale.cwiseAbs())).norm();
}

std::string ImplausibleSizeReason(const std::string& synset, const Vector3f& bbox_half_extent,
                                  const Eigen::Vector3d& scale) {
  const double diagonal = PosedDiagonal(bbox_half_extent, scale);
  if (!std::isfinite(diagonal)) return "";
  const DiagonalRange range = PlausibleDiagonal(synset);
  if (diagonal >= range.min_m && diagonal <= range.max_m) return "";
  char text[160];
  std::snprintf(text, sizeof(text),
                "implausible size for a %s: posed box diagonal %.2f m, outside [%.2f, %.2f] m",
                BenchmarkClassName(BenchmarkClassOfSynset(synset)), diagonal, range.min_m,
                range.max_m);
  return text;
}

}  // namespace caoa
