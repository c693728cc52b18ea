#include "caoa/dataset/sample.h"

#include "caoa/util/check.h"

namespace caoa {

namespace {

struct KindName {
  DatasetKind kind;
  const char* name;
};

constexpr KindName kKindNames[] = {
    {DatasetKind::kS2cCompletion, "s2c"},
    {DatasetKind::kSnIndoor, "sn-indoor"},
    {DatasetKind::kPcn, "pcn"},
    {DatasetKind::kShapeNet55, "shapenet55"},
    {DatasetKind::kShapeNet34, "shapenet34"},
};

void AppendFeatures(const Points& points, float flag, std::vector<float>* features) {
  for (const Vector3f& point : points) {
    features->push_back(point.x());
    features->push_back(point.y());
    features->push_back(point.z());
    features->push_back(flag);
  }
}

}  // namespace

const char* DatasetKindName(DatasetKind kind) {
  for (const KindName& entry : kKindNames) {
    if (entry.kind == kind) return entry.name;
  }
  CAOA_CHECK(false) << "unknown DatasetKind " << static_cast<int>(kind);
  return "";
}

DatasetKind ParseDatasetKind(const std::string& name) {
  for (const KindName& entry : kKindNames) {
    if (name == entry.name) return entry.kind;
  }
  throw InputError("", "unknown dataset kind '" + name +
                           "' (expected s2c, sn-indoor, pcn, shapenet55 or shapenet34)");
}

std::vector<float> MakeInputFeatures(const CompletionSample& sample) {
  std::vector<float> features;
  features.reserve(4 * (sample.object.size() + sample.context.size()));
  AppendFeatures(sample.object, +1.0f, &features);
  AppendFeatures(sample.context, -1.0f, &features);
  return features;
}

}  // namespace caoa
