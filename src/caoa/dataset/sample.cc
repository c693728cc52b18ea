#include "caoa/dataset/sample.h"

#include "caoa/util/check.h"
#include "caoa/util/enum_names.h"

namespace caoa {

namespace {

constexpr EnumName<DatasetKind> kKindNames[] = {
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
  return EnumNameOrDie(kKindNames, kind, "DatasetKind");
}

DatasetKind ParseDatasetKind(const std::string& name) {
  return ParseEnum(kKindNames, name, "", "dataset kind", "expected ");
}

std::vector<float> MakeInputFeatures(const CompletionSample& sample) {
  std::vector<float> features;
  features.reserve(4 * (sample.object.size() + sample.context.size()));
  AppendFeatures(sample.object, +1.0f, &features);
  AppendFeatures(sample.context, -1.0f, &features);
  return features;
}

}  // namespace caoa
