// TSDF fusion of the depth frames, mesh clean-up and decimation, and per-vertex labels.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "caoa/sim/scanner.h"
#include "caoa/sim/scanner_internal.h"
#include "caoa/util/check.h"
#include "open3d/camera/PinholeCameraIntrinsic.h"
#include "open3d/geometry/Image.h"
#include "open3d/geometry/RGBDImage.h"
#include "open3d/geometry/TriangleMesh.h"
#include "open3d/pipelines/integration/ScalableTSDFVolume.h"
#include "open3d/pipelines/integration/UniformTSDFVolume.h"

namespace caoa {
namespace scanner_internal {
namespace {

namespace integration = open3d::pipelines::integration;

// Volume units of 16^3 voxels (Open3D's default); the units to update are found from every 4th
// depth pixel (the default too: a unit is 32 cm wide).
constexpr int kVolumeUnitResolution = 16;
constexpr int kBlockSearchStridePx = 4;

// Vertex clustering with cells of this many times the target vertex spacing gives that mean
// nearest-neighbour vertex distance on fused scan meshes to within about 10% (measured on the
// simulated rooms for spacings of 2 to 3 cm). Clustering rather than quadric decimation: Open3D's
// quadric decimation takes over 5 s on a room.
constexpr double kClusterCellPerVertexSpacing = 1.4;

// Vertex shading: an ambient share plus a diffuse share lit from above, so that the colours vary
// with orientation as in real scans without hiding the surface colour.
constexpr float kAmbientShade = 0.7f;

open3d::geometry::TriangleMesh ToOpen3d(const TriangleMesh& mesh) {
  open3d::geometry::TriangleMesh out;
  out.vertices_.reserve(mesh.NumVertices());
  for (const Vector3f& v : mesh.vertices) out.vertices_.push_back(v.cast<double>());
  out.triangles_.reserve(mesh.NumFaces());
  for (const Vector3i& f : mesh.faces) out.triangles_.push_back(f);
  return out;
}

TriangleMesh FromOpen3d(const open3d::geometry::TriangleMesh& mesh) {
  TriangleMesh out;
  out.vertices.reserve(mesh.vertices_.size());
  for (const Eigen::Vector3d& v : mesh.vertices_) out.vertices.push_back(v.cast<float>());
  out.faces.reserve(mesh.triangles_.size());
  for (const Eigen::Vector3i& f : mesh.triangles_) out.faces.push_back(f);
  return out;
}

// Union-find over vertices with path halving.
int FindRoot(std::vector<int>* parent, int v) {
  while ((*parent)[v] != v) {
    (*parent)[v] = (*parent)[(*parent)[v]];
    v = (*parent)[v];
  }
  return v;
}

// Drops connected pieces with fewer than `min_faces` faces (the floating specks that depth noise
// and drift leave in a fused volume; ScanNet's "clean" meshes drop them too) and the vertices
// left unused. (Open3D's ClusterConnectedTriangles does the same but takes seconds.)
TriangleMesh RemoveSmallComponents(const TriangleMesh& mesh, int min_faces) {
  std::vector<int> parent(mesh.NumVertices());
  std::iota(parent.begin(), parent.end(), 0);
  for (const Vector3i& f : mesh.faces) {
    for (int k = 1; k < 3; ++k) {
      const int a = FindRoot(&parent, f[0]);
      const int b = FindRoot(&parent, f[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> faces_per_root(mesh.NumVertices(), 0);
  for (const Vector3i& f : mesh.faces) ++faces_per_root[FindRoot(&parent, f[0])];
  TriangleMesh kept;
  std::vector<int> new_index(mesh.NumVertices(), -1);
  for (const Vector3i& f : mesh.faces) {
    if (faces_per_root[FindRoot(&parent, f[0])] < min_faces) continue;
    Vector3i face;
    for (int k = 0; k < 3; ++k) {
      int& index = new_index[f[k]];
      if (index < 0) {
        index = static_cast<int>(kept.vertices.size());
        kept.vertices.push_back(mesh.vertices[f[k]]);
      }
      face[k] = index;
    }
    kept.faces.push_back(face);
  }
  return kept;
}

}  // namespace

struct TsdfFusion::Impl {
  Impl(double voxel_m, double truncation_m, const DepthIntrinsics& intrinsics)
      : volume(voxel_m, truncation_m, integration::TSDFVolumeColorType::NoColor,
               kVolumeUnitResolution, kBlockSearchStridePx),
        camera(intrinsics.width, intrinsics.height, intrinsics.fx, intrinsics.fy, intrinsics.cx,
               intrinsics.cy),
        depth_to_ray_length(
            *open3d::geometry::Image::CreateDepthToCameraDistanceMultiplierFloatImage(camera)) {}

  // The volume units within the truncation distance of the frame's surface points (every
  // kBlockSearchStridePx-th pixel), opened when new, in index order.
  std::vector<integration::UniformTSDFVolume*> TouchedUnits(
      const std::vector<float>& depth, const Eigen::Matrix4d& world_from_camera);

  integration::ScalableTSDFVolume volume;
  open3d::camera::PinholeCameraIntrinsic camera;
  open3d::geometry::Image depth_to_ray_length;
};

std::vector<integration::UniformTSDFVolume*> TsdfFusion::Impl::TouchedUnits(
    const std::vector<float>& depth, const Eigen::Matrix4d& world_from_camera) {
  const int width = camera.width_;
  const int height = camera.height_;
  const auto [fx, fy] = camera.GetFocalLength();
  const auto [cx, cy] = camera.GetPrincipalPoint();
  const double unit_length = volume.volume_unit_length_;
  const double truncation = volume.sdf_trunc_;
  std::vector<Eigen::Vector3i> touched;
  for (int v = 0; v < height; v += kBlockSearchStridePx) {
    for (int u = 0; u < width; u += kBlockSearchStridePx) {
      const double z = depth[static_cast<size_t>(v) * width + u];
      if (z <= 0.0) continue;
      const Eigen::Vector3d point = world_from_camera.topLeftCorner<3, 3>() *
                                        Eigen::Vector3d((u - cx) / fx * z, (v - cy) / fy * z, z) +
                                    world_from_camera.topRightCorner<3, 1>();
      const Eigen::Vector3i low = ((point.array() - truncation) / unit_length).floor().cast<int>();
      const Eigen::Vector3i high = ((point.array() + truncation) / unit_length).floor().cast<int>();
      for (int x = low.x(); x <= high.x(); ++x) {
        for (int y = low.y(); y <= high.y(); ++y) {
          for (int w = low.z(); w <= high.z(); ++w) touched.emplace_back(x, y, w);
        }
      }
    }
  }
  auto less = [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(touched.begin(), touched.end(), less);
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  std::vector<integration::UniformTSDFVolume*> units;
  units.reserve(touched.size());
  for (const Eigen::Vector3i& index : touched) {
    integration::ScalableTSDFVolume::VolumeUnit& unit = volume.volume_units_[index];
    if (!unit.volume_) {
      unit.volume_ = std::make_shared<integration::UniformTSDFVolume>(
          unit_length, volume.volume_unit_resolution_, truncation,
          integration::TSDFVolumeColorType::NoColor, index.cast<double>() * unit_length);
      unit.index_ = index;
    }
    units.push_back(unit.volume_.get());
  }
  return units;
}

TsdfFusion::TsdfFusion(double voxel_m, double truncation_m, const DepthIntrinsics& intrinsics)
    : impl_(std::make_unique<Impl>(voxel_m, truncation_m, intrinsics)) {}

TsdfFusion::~TsdfFusion() = default;

// As ScalableTSDFVolume::Integrate, but one parallel loop over the touched volume units instead of
// a parallel loop inside each of them: thousands of small parallel regions per frame slow down
// by an order of magnitude when other processes share the cores.
void TsdfFusion::Integrate(const std::vector<float>& depth,
                           const Eigen::Matrix4d& world_from_camera) {
  const int width = impl_->camera.width_;
  const int height = impl_->camera.height_;
  CAOA_CHECK_EQ(depth.size(), static_cast<size_t>(width) * height);
  open3d::geometry::RGBDImage frame;
  frame.depth_.Prepare(width, height, 1, 4);
  std::copy(depth.begin(), depth.end(), frame.depth_.PointerAs<float>());
  const std::vector<integration::UniformTSDFVolume*> units =
      impl_->TouchedUnits(depth, world_from_camera);
  // Open3D's extrinsic maps world to camera.
  const Eigen::Matrix4d camera_from_world = world_from_camera.inverse();
#pragma omp parallel for schedule(dynamic, 4)
  for (int64_t i = 0; i < static_cast<int64_t>(units.size()); ++i) {
    units[i]->IntegrateWithDepthToCameraDistanceMultiplier(frame, impl_->camera, camera_from_world,
                                                           impl_->depth_to_ray_length);
  }
}

TriangleMesh TsdfFusion::ExtractMesh(int min_component_faces) const {
  std::shared_ptr<open3d::geometry::TriangleMesh> mesh = impl_->volume.ExtractTriangleMesh();
  mesh->RemoveDegenerateTriangles();
  return RemoveSmallComponents(FromOpen3d(*mesh), min_component_faces);
}

TriangleMesh SimplifyToVertexSpacing(const TriangleMesh& mesh, double vertex_spacing_m) {
  CAOA_CHECK_GT(vertex_spacing_m, 0.0);
  if (mesh.empty()) return mesh;
  const open3d::geometry::TriangleMesh input = ToOpen3d(mesh);
  std::shared_ptr<open3d::geometry::TriangleMesh> simplified =
      input.SimplifyVertexClustering(kClusterCellPerVertexSpacing * vertex_spacing_m);
  simplified->RemoveDegenerateTriangles();
  simplified->RemoveDuplicatedTriangles();
  simplified->RemoveUnreferencedVertices();
  return FromOpen3d(*simplified);
}

Points VertexNormals(const TriangleMesh& mesh) { return MeshVertexNormals(mesh); }

void LabelVertices(const SceneGeometry& scene, SurfaceQuery* surfaces, double instance_cutoff_m,
                   double color_noise, Rng* rng, TriangleMesh* mesh,
                   std::vector<int>* vertex_instance) {
  const ClosestSurface closest = surfaces->Closest(mesh->vertices);
  const Vector3f light = Vector3f(0.3f, 0.2f, 1.0f).normalized();
  mesh->vertex_colors.resize(mesh->NumVertices());
  vertex_instance->assign(mesh->NumVertices(), -1);
  for (size_t v = 0; v < mesh->NumVertices(); ++v) {
    const int face = closest.face[v];
    // |n.l|: the ground truth's winding does not matter for the shading.
    const float shade =
        kAmbientShade + (1.0f - kAmbientShade) * std::abs(closest.normal[v].dot(light));
    Vector3f color = shade * scene.face_color[face];
    for (int c = 0; c < 3; ++c) color[c] += static_cast<float>(rng->Normal(0.0, color_noise));
    mesh->vertex_colors[v] = color.cwiseMax(0.0f).cwiseMin(1.0f);
    if (closest.distance[v] <= instance_cutoff_m) (*vertex_instance)[v] = scene.face_instance[face];
  }
}

}  // namespace scanner_internal
}  // namespace caoa
