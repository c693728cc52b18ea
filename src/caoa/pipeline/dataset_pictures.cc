#include "caoa/pipeline/dataset_pictures.h"

#include <algorithm>

#include "caoa/dataset/storage.h"
#include "caoa/geometry/sampling.h"
#include "caoa/io/categories.h"
#include "caoa/render/montage.h"
#include "caoa/render/raster.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"

namespace caoa {

namespace {

// At most `limit` of the points (a seeded random subset).
Points Thinned(const Points& points, int limit, uint64_t seed) {
  if (static_cast<int>(points.size()) <= limit) return points;
  Rng rng(seed);
  Points kept;
  for (int index : ResampleIndices(points.size(), limit, &rng)) kept.push_back(points[index]);
  return kept;
}

// The box the camera fits: object and target, grown to show some context around them.
Aabb FramedBox(const CompletionSample& sample, const ViewerOptions& options) {
  Aabb box = Aabb::FromPoints(sample.object);
  if (options.show_target) box.Extend(Aabb::FromPoints(sample.target));
  if (box.IsEmpty()) box = Aabb::FromPoints(sample.context);
  CAOA_CHECK(!box.IsEmpty()) << "sample '" << sample.sample_id << "' has no points";
  return box.GrownBy(2.0f * options.context_margin * box.Extent().norm() *
                     (options.show_context && !sample.context.empty() ? 1.0f : 0.15f));
}

}  // namespace

void ViewerOptions::Check() const {
  CAOA_CHECK_INPUT(width >= 32 && height >= 32 && width <= 4096 && height <= 4096, "viewer size",
                   width << " x " << height << ": each side must be in [32, 4096]");
  CAOA_CHECK_INPUT(columns >= 1, "viewer columns", "must be >= 1");
  CAOA_CHECK_INPUT(max_context_points >= 1 && max_target_points >= 1, "viewer point limits",
                   "must be >= 1");
  CAOA_CHECK_INPUT(context_margin >= 0, "viewer context_margin", "must be >= 0");
}

std::string SampleCaption(const CompletionSample& sample) {
  std::string label = sample.catid_cad.empty()
                          ? std::string("?")
                          : BenchmarkClassName(BenchmarkClassOfSynset(sample.catid_cad));
  return sample.sample_id + " " + label + " (" + sample.split + ")";
}

Image RenderSample(const CompletionSample& sample, const ViewerOptions& options) {
  options.Check();
  FramingOptions framing;
  framing.up = sample.kind == DatasetKind::kS2cCompletion ? Vector3f::UnitZ() : Vector3f::UnitY();
  const Camera camera = AutoFrame(FramedBox(sample, options), options.azimuth_deg,
                                  options.elevation_deg, options.width, options.height, framing);
  RenderScene scene(colors::kWhite);
  if (options.show_context) {
    scene.AddPoints(Thinned(sample.context, options.max_context_points, options.seed),
                    options.context_color, options.context_radius_px);
  }
  if (options.show_target) {
    scene.AddPoints(Thinned(sample.target, options.max_target_points, options.seed + 1),
                    options.target_color, options.target_radius_px);
  }
  // The object last and largest: where the scan saw the object it covers the target.
  scene.AddPoints(sample.object, options.object_color, options.object_radius_px);
  return scene.Render(camera);
}

Image RenderSampleMontage(const std::vector<CompletionSample>& samples,
                          const ViewerOptions& options) {
  CAOA_CHECK(!samples.empty()) << "no samples to render";
  std::vector<Image> images;
  std::vector<std::string> captions;
  for (const CompletionSample& sample : samples) {
    images.push_back(RenderSample(sample, options));
    captions.push_back(SampleCaption(sample));
  }
  MontageOptions montage;
  montage.columns = std::min<int>(options.columns, samples.size());
  montage.title = options.title.empty()
                      ? std::string("object: black   context: grey   target (CAD surface): green")
                      : options.title;
  montage.title_scale = 2;
  return Compose(images, captions, montage);
}

void ViewDatasetOptions::Check() const {
  CAOA_CHECK_INPUT(!dataset_dir.empty(), "--dataset", "required");
  CAOA_CHECK_INPUT(!out_png.empty(), "--out", "required");
  CAOA_CHECK_INPUT(count >= 1 || !sample_ids.empty(), "--count", "must be >= 1");
  viewer.Check();
}

int ViewDataset(const ViewDatasetOptions& options) {
  options.Check();
  const DatasetReader reader = DatasetReader::Open(options.dataset_dir, options.name);
  std::vector<size_t> chosen;
  if (!options.sample_ids.empty()) {
    for (const std::string& id : options.sample_ids) {
      const auto& entries = reader.entries();
      const auto found = std::find_if(entries.begin(), entries.end(),
                                      [&](const SampleEntry& e) { return e.sample_id == id; });
      CAOA_CHECK_INPUT(found != entries.end(), options.dataset_dir,
                       "dataset '" << options.name << "' has no sample '" << id << "'");
      chosen.push_back(found - entries.begin());
    }
  } else {
    const std::vector<size_t> pool = reader.IndicesOfSplit(options.split);
    CAOA_CHECK_INPUT(!pool.empty(), options.dataset_dir,
                     "no samples in split '" << options.split << "'");
    const size_t count = std::min<size_t>(options.count, pool.size());
    // Evenly spread over the dataset (different scenes and categories, not the first few).
    for (size_t i = 0; i < count; ++i) chosen.push_back(pool[i * pool.size() / count]);
  }
  std::vector<CompletionSample> samples;
  for (size_t index : chosen) samples.push_back(reader.Read(index));
  WritePng(options.out_png, RenderSampleMontage(samples, options.viewer));
  return static_cast<int>(samples.size());
}

}  // namespace caoa
