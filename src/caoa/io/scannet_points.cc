#include "caoa/io/scannet_points.h"

#include <cmath>
#include <map>

#include "caoa/io/npy.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

const std::vector<int>& ScanNetDetectionNyu40Classes() {
  static const std::vector<int> classes = {3,  4,  5,  6,  7,  8,  9,  10, 11,
                                           12, 14, 16, 24, 28, 33, 34, 36, 39};
  return classes;
}

std::vector<std::pair<int, int>> ScanNetPointCloud::InstanceClasses() const {
  std::map<int, std::map<int, int>> votes;
  for (size_t i = 0; i < instance.size(); ++i) ++votes[instance[i]][nyu40[i]];
  std::vector<std::pair<int, int>> classes;
  for (const auto& [id, counts] : votes) {
    int best = 0, best_count = -1;
    for (const auto& [label, count] : counts) {
      if (count > best_count) best = label, best_count = count;
    }
    classes.emplace_back(id, best);
  }
  return classes;
}

namespace {

std::vector<int> Labels(const std::string& path, int64_t count) {
  const std::vector<uint32_t> raw = ReadNpy(path).As<uint32_t>({count});
  std::vector<int> labels(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    CAOA_CHECK_INPUT(raw[i] < (1u << 30), path, "label " << raw[i] << " at point " << i);
    labels[i] = static_cast<int>(raw[i]);
  }
  return labels;
}

}  // namespace

ScanNetPointCloud ReadScanNetPoints(const std::string& dir, const std::string& scene_id) {
  CAOA_CHECK_INPUT(DirectoryExists(dir), dir, "not a folder of ScanNet point arrays");
  ScanNetPointCloud cloud;
  cloud.scene_id = scene_id.empty() ? Basename(dir) : scene_id;
  const std::string stem = JoinPaths(dir, cloud.scene_id);
  const std::string vert_path = stem + "_vert_all.npy";
  const NpyArray vert = ReadNpy(vert_path);
  const std::vector<float> values = vert.As<float>({-1, 6});
  const int64_t count = vert.shape[0];
  cloud.positions.resize(static_cast<size_t>(count));
  cloud.colors.resize(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i) {
    const float* row = values.data() + 6 * i;
    const Vector3f position(row[0], row[1], row[2]);
    CAOA_CHECK_INPUT(position.allFinite(), vert_path, "non-finite coordinates at point " << i);
    for (int c = 3; c < 6; ++c) {
      CAOA_CHECK_INPUT(row[c] >= 0.0f && row[c] <= 255.0f, vert_path,
                       "colour " << row[c] << " outside 0..255 at point " << i);
    }
    cloud.positions[i] = position;
    cloud.colors[i] = Vector3f(row[3], row[4], row[5]) / 255.0f;
  }
  cloud.instance = Labels(stem + "_ins_label_all.npy", count);
  cloud.nyu40 = Labels(stem + "_sem_label_all.npy", count);
  for (size_t i = 0; i < cloud.nyu40.size(); ++i) {
    CAOA_CHECK_INPUT(cloud.nyu40[i] <= 40, stem + "_sem_label_all.npy",
                     "NYU40 class " << cloud.nyu40[i] << " at point " << i);
  }

  const std::string box_path = stem + "_bbox.npy";
  if (FileExists(box_path)) {
    const std::vector<double> rows = ReadNpy(box_path).As<double>({-1, 7});
    for (size_t r = 0; r * 7 < rows.size(); ++r) {
      const double* row = rows.data() + 7 * r;
      ScanNetPointBox box;
      box.center = Eigen::Vector3d(row[0], row[1], row[2]);
      box.size = Eigen::Vector3d(row[3], row[4], row[5]);
      CAOA_CHECK_INPUT(box.center.allFinite() && box.size.allFinite() && box.size.minCoeff() >= 0.0,
                       box_path, "box row " << r << ": non-finite value or negative size");
      CAOA_CHECK_INPUT(row[6] >= 1.0 && row[6] <= 40.0 && row[6] == std::floor(row[6]), box_path,
                       "box row " << r << ": class " << row[6] << " is not a NYU40 id");
      box.nyu40 = static_cast<int>(row[6]);
      cloud.boxes.push_back(box);
    }
  }
  return cloud;
}

}  // namespace caoa
