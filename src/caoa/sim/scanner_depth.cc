// Depth frames: the depth-sensor noise model on the pixel hits, dark patches, depth edges, and the
// closest-surface queries (Open3D's RaycastingScene).

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "caoa/sim/scanner.h"
#include "caoa/sim/scanner_internal.h"
#include "caoa/util/check.h"
#include "open3d/core/Tensor.h"
#include "open3d/t/geometry/RaycastingScene.h"

namespace caoa {
namespace scanner_internal {
namespace {

namespace o3c = open3d::core;

constexpr double kPi = 3.14159265358979323846;

// Dark patches lose their returns in surface cells of this size, so that the holes they leave
// are blotches a few centimetres wide rather than single pixels.
constexpr double kDarkPatchCellM = 0.05;
// Patch radius relative to the half diagonal of the instance's box, and its absolute limits.
constexpr double kDarkPatchMinRelativeRadius = 0.25;
constexpr double kDarkPatchMaxRelativeRadius = 0.6;
constexpr double kDarkPatchMinRadiusM = 0.08;
constexpr double kDarkPatchMaxRadiusM = 0.9;

// Depth jumps between neighbouring pixels above kEdgeJumpBaseM + kEdgeJumpRelative * z count as
// discontinuities (a plane seen at the 78 degree dropout angle changes by under 1% of z per pixel).
constexpr double kEdgeJumpBaseM = 0.02;
constexpr double kEdgeJumpRelative = 0.04;

// The axial noise grows at oblique incidence: sigma *= 1 + gain * tan^2(angle) (a factor of about
// 2 at 75 degrees, as measured on structured-light sensors).
constexpr double kObliqueNoiseGain = 0.07;

// Closest-point batches smaller than this are answered on the calling thread.
constexpr size_t kParallelQueryMinimum = 256;

o3c::Tensor FloatTensor(const Points& points) {
  o3c::Tensor tensor = o3c::Tensor::Empty({static_cast<int64_t>(points.size()), 3}, o3c::Float32);
  float* data = tensor.GetDataPtr<float>();
  for (size_t i = 0; i < points.size(); ++i) std::memcpy(data + 3 * i, points[i].data(), 12);
  return tensor;
}

double Uniform01FromHash(uint64_t hash) {
  return static_cast<double>(hash >> 11) * (1.0 / 9007199254740992.0);
}

// Standard deviation of the axial noise at depth z and incidence angle with cosine `cos_angle`.
double AxialSigma(const DepthNoiseOptions& noise, double z, double cos_angle) {
  const double cos2 = std::max(cos_angle * cos_angle, 1e-6);
  const double tan2 = (1.0 - cos2) / cos2;
  return (noise.axial_sigma_base + noise.axial_sigma_at_1m * z * z) *
         (1.0 + kObliqueNoiseGain * tan2);
}

// Disparity quantisation: the sensor measures 1/z in steps of q, so the depth step grows with
// z^2 (q metres at 1 m).
double QuantiseDepth(double z, double step_at_1m) {
  if (step_at_1m <= 0.0) return z;
  const double disparity_steps = std::round(1.0 / (z * step_at_1m));
  return disparity_steps > 0.0 ? 1.0 / (disparity_steps * step_at_1m) : 0.0;
}

}  // namespace

struct SurfaceQuery::Impl {
  open3d::t::geometry::RaycastingScene scene;
  std::vector<int> mesh_face;  // Scene primitive -> face of the mesh.
};

SurfaceQuery::SurfaceQuery(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  CAOA_CHECK(!mesh.empty()) << "cannot query an empty mesh";
  // Faces of (almost) no area are left out: Embree's closest-point query through Open3D 0.16
  // aborts on an assertion for some slivers (a bent real model of the ScanNet twin hit it), and
  // such a face is never the only closest surface.
  for (size_t f = 0; f < mesh.NumFaces(); ++f) {
    const Vector3f& a = mesh.vertices[mesh.faces[f][0]];
    const Vector3f& b = mesh.vertices[mesh.faces[f][1]];
    const Vector3f& c = mesh.vertices[mesh.faces[f][2]];
    const double twice_area = (b - a).cast<double>().cross((c - a).cast<double>()).norm();
    if (std::isfinite(twice_area) && twice_area > 1e-12)
      impl_->mesh_face.push_back(static_cast<int>(f));
  }
  CAOA_CHECK(!impl_->mesh_face.empty()) << "cannot query a mesh without area";
  o3c::Tensor faces =
      o3c::Tensor::Empty({static_cast<int64_t>(impl_->mesh_face.size()), 3}, o3c::UInt32);
  uint32_t* face_data = faces.GetDataPtr<uint32_t>();
  for (size_t i = 0; i < impl_->mesh_face.size(); ++i) {
    const Vector3i& face = mesh.faces[impl_->mesh_face[i]];
    for (int k = 0; k < 3; ++k) face_data[3 * i + k] = static_cast<uint32_t>(face[k]);
  }
  impl_->scene.AddTriangles(FloatTensor(mesh.vertices), faces);
}

SurfaceQuery::~SurfaceQuery() = default;

}  // namespace scanner_internal

std::vector<float> DistancesToSurface(const TriangleMesh& mesh, const Points& points) {
  scanner_internal::SurfaceQuery query(mesh);
  return query.Closest(points).distance;
}

namespace scanner_internal {

ClosestSurface SurfaceQuery::Closest(const Points& queries) {
  ClosestSurface closest;
  if (queries.empty()) return closest;
  // Small batches (the camera planner's) run on the calling thread: waking a thread pool costs
  // far more than the query.
  const int threads = queries.size() < kParallelQueryMinimum ? 1 : 0;
  const auto result = impl_->scene.ComputeClosestPoints(FloatTensor(queries), threads);
  const o3c::Tensor points = result.at("points").Contiguous();
  const o3c::Tensor ids = result.at("primitive_ids").Contiguous();
  const o3c::Tensor normals = result.at("primitive_normals").Contiguous();
  const float* p_data = points.GetDataPtr<float>();
  const uint32_t* id_data = ids.GetDataPtr<uint32_t>();
  const float* n_data = normals.GetDataPtr<float>();
  const size_t count = queries.size();
  closest.point.resize(count);
  closest.face.resize(count);
  closest.distance.resize(count);
  closest.normal.resize(count);
#pragma omp parallel for schedule(static) if (count >= kParallelQueryMinimum)
  for (int64_t i = 0; i < static_cast<int64_t>(count); ++i) {
    const Vector3f point(p_data[3 * i], p_data[3 * i + 1], p_data[3 * i + 2]);
    const Vector3f normal(n_data[3 * i], n_data[3 * i + 1], n_data[3 * i + 2]);
    closest.point[i] = point;
    closest.face[i] = id_data[i] < impl_->mesh_face.size() ? impl_->mesh_face[id_data[i]] : -1;
    closest.distance[i] = (point - queries[i]).norm();
    closest.normal[i] = normal.norm() > 0.0f ? Vector3f(normal.normalized()) : Vector3f::Zero();
  }
  return closest;
}

namespace {

// The faces and box of one instance, with cumulative face areas for area-uniform picks.
struct InstanceSurface {
  Aabb box;
  std::vector<int> faces;
  std::vector<double> cumulative_area;
};

std::vector<InstanceSurface> InstanceSurfaces(const SceneGeometry& scene) {
  std::vector<InstanceSurface> surfaces(scene.instance_labels.size());
  for (size_t f = 0; f < scene.mesh.NumFaces(); ++f) {
    InstanceSurface& surface = surfaces[scene.face_instance[f]];
    const Vector3i& face = scene.mesh.faces[f];
    const Vector3f& a = scene.mesh.vertices[face[0]];
    const Vector3f& b = scene.mesh.vertices[face[1]];
    const Vector3f& c = scene.mesh.vertices[face[2]];
    for (const Vector3f* p : {&a, &b, &c}) surface.box.Extend(*p);
    const double previous = surface.cumulative_area.empty() ? 0.0 : surface.cumulative_area.back();
    surface.faces.push_back(static_cast<int>(f));
    surface.cumulative_area.push_back(previous + 0.5 * (b - a).cross(c - a).norm());
  }
  return surfaces;
}

// The surface point picked by three uniform numbers: `area_pick` chooses the face (by area),
// (s, t) the point in it.
Vector3f PointOnSurface(const TriangleMesh& mesh, const InstanceSurface& surface, double area_pick,
                        double s, double t) {
  const std::vector<double>& cumulative = surface.cumulative_area;
  const size_t pick = std::min<size_t>(
      std::lower_bound(cumulative.begin(), cumulative.end(), area_pick * cumulative.back()) -
          cumulative.begin(),
      cumulative.size() - 1);
  const Vector3i& face = mesh.faces[surface.faces[pick]];
  // The unit square folded onto the triangle.
  const float u = static_cast<float>(s + t > 1.0 ? 1.0 - s : s);
  const float v = static_cast<float>(s + t > 1.0 ? 1.0 - t : t);
  const Vector3f& origin = mesh.vertices[face[0]];
  return origin + u * (mesh.vertices[face[1]] - origin) + v * (mesh.vertices[face[2]] - origin);
}

}  // namespace

std::vector<DarkPatch> DrawDarkPatches(const SceneGeometry& scene, const DepthNoiseOptions& noise,
                                       Rng* rng) {
  const std::vector<InstanceSurface> surfaces = InstanceSurfaces(scene);
  std::vector<DarkPatch> patches;
  for (size_t instance = 0; instance < surfaces.size(); ++instance) {
    // Draw for every instance (even one without a patch) so that instance k's patch does not
    // depend on the draws of the others.
    const bool has_patch = rng->Bernoulli(noise.dark_patch_probability);
    const double area_pick = rng->Uniform();
    const double s = rng->Uniform();
    const double t = rng->Uniform();
    const double relative_radius =
        rng->Uniform(kDarkPatchMinRelativeRadius, kDarkPatchMaxRelativeRadius);
    const uint64_t seed = rng->NextU64();
    const InstanceSurface& surface = surfaces[instance];
    if (!has_patch || surface.faces.empty() || surface.cumulative_area.back() <= 0.0) continue;
    DarkPatch patch;
    patch.instance = static_cast<int>(instance);
    patch.center = PointOnSurface(scene.mesh, surface, area_pick, s, t);
    const double half_diagonal = 0.5 * surface.box.Extent().norm();
    patch.radius_m = static_cast<float>(
        std::clamp(relative_radius * half_diagonal, kDarkPatchMinRadiusM, kDarkPatchMaxRadiusM));
    patch.seed = seed;
    patches.push_back(patch);
  }
  return patches;
}

bool LostToDarkPatch(const std::vector<DarkPatch>& patches, int instance, const Vector3f& point,
                     double dropout) {
  for (const DarkPatch& patch : patches) {
    if (patch.instance != instance) continue;
    if ((point - patch.center).squaredNorm() > patch.radius_m * patch.radius_m) continue;
    uint64_t hash = patch.seed;
    for (int axis = 0; axis < 3; ++axis) {
      const auto cell = static_cast<int64_t>(std::floor(point[axis] / kDarkPatchCellM));
      hash = MixBits(hash ^ static_cast<uint64_t>(cell));
    }
    if (Uniform01FromHash(hash) < dropout) return true;
  }
  return false;
}

std::vector<uint8_t> DepthEdgeMask(const std::vector<float>& depth, int width, int height,
                                   double radius_px) {
  const size_t num_pixels = static_cast<size_t>(width) * height;
  CAOA_CHECK_EQ(depth.size(), num_pixels);
  std::vector<uint8_t> mask(num_pixels, 0);
  // A discontinuity lies half a pixel from the pixels beside it, so a pixel is within
  // `radius_px` of it when it is within radius_px - 0.5 of such a boundary pixel.
  const double reach = radius_px - 0.5;
  if (reach < 0.0) return mask;
  auto is_jump = [&](size_t a, size_t b) {
    const float za = depth[a];
    const float zb = depth[b];
    if ((za > 0.0f) != (zb > 0.0f)) return true;
    if (za <= 0.0f) return false;
    return std::abs(za - zb) > kEdgeJumpBaseM + kEdgeJumpRelative * std::min(za, zb);
  };
  std::vector<uint8_t> boundary(num_pixels, 0);
#pragma omp parallel for schedule(static)
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      const bool jump = (u > 0 && is_jump(i, i - 1)) || (u + 1 < width && is_jump(i, i + 1)) ||
                        (v > 0 && is_jump(i, i - width)) ||
                        (v + 1 < height && is_jump(i, i + width));
      boundary[i] = jump ? 1 : 0;
    }
  }
  const int r = static_cast<int>(std::floor(reach));
  std::vector<Eigen::Vector2i> offsets;
  for (int dv = -r; dv <= r; ++dv) {
    for (int du = -r; du <= r; ++du) {
      if (du * du + dv * dv <= reach * reach + 1e-9) offsets.emplace_back(du, dv);
    }
  }
#pragma omp parallel for schedule(static)
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      for (const Eigen::Vector2i& offset : offsets) {
        const int nu = u + offset.x();
        const int nv = v + offset.y();
        if (nu < 0 || nv < 0 || nu >= width || nv >= height) continue;
        if (boundary[static_cast<size_t>(nv) * width + nu]) {
          mask[static_cast<size_t>(v) * width + u] = 1;
          break;
        }
      }
    }
  }
  return mask;
}

namespace {

// The noise model of one frame, applied pixel by pixel to the clean hits.
class FrameNoise {
 public:
  FrameNoise(const SceneGeometry& scene, const DepthRasterizer& rasterizer,
             const Eigen::Matrix4d& world_from_camera, const DepthIntrinsics& intrinsics,
             const DepthNoiseOptions& noise, const std::vector<DarkPatch>& dark_patches,
             const PixelHits& hits)
      : scene_(scene),
        rasterizer_(rasterizer),
        intrinsics_(intrinsics),
        noise_(noise),
        dark_patches_(dark_patches),
        hits_(hits),
        edge_mask_(
            DepthEdgeMask(hits.depth, intrinsics.width, intrinsics.height, noise.edge_dropout_px)),
        cos_grazing_(std::cos(noise.grazing_dropout_deg * kPi / 180.0)),
        rotation_(world_from_camera.topLeftCorner<3, 3>().cast<float>()),
        origin_(world_from_camera.topRightCorner<3, 1>().cast<float>()) {}

  // The measured depth of pixel (u, v) (0 = no return), given its two random numbers.
  double Measure(int u, int v, bool random_drop, double gaussian) const {
    const size_t i = static_cast<size_t>(v) * intrinsics_.width + u;
    const int face = hits_.face[i];
    if (face < 0) return 0.0;
    const double z = hits_.depth[i];
    if (z < noise_.min_range_m || z > noise_.max_range_m) return 0.0;
    const Vector3f direction =
        rotation_ * Vector3f(static_cast<float>((u - intrinsics_.cx) / intrinsics_.fx),
                             static_cast<float>((v - intrinsics_.cy) / intrinsics_.fy), 1.0f);
    const Vector3f normal = rasterizer_.face_normals()[face].cast<float>();
    const double cos_angle = std::abs(normal.dot(direction)) / direction.norm();
    if (cos_angle < cos_grazing_ || edge_mask_[i] || random_drop) return 0.0;
    if (!dark_patches_.empty()) {
      const Vector3f point = origin_ + static_cast<float>(z) * direction;
      if (LostToDarkPatch(dark_patches_, scene_.face_instance[face], point,
                          noise_.dark_patch_dropout)) {
        return 0.0;
      }
    }
    const double noisy_z =
        QuantiseDepth(z + gaussian * AxialSigma(noise_, z, cos_angle), noise_.quantisation_m_at_1m);
    return std::max(noisy_z, 0.0);
  }

 private:
  const SceneGeometry& scene_;
  const DepthRasterizer& rasterizer_;
  const DepthIntrinsics& intrinsics_;
  const DepthNoiseOptions& noise_;
  const std::vector<DarkPatch>& dark_patches_;
  const PixelHits& hits_;
  const std::vector<uint8_t> edge_mask_;
  const double cos_grazing_;
  const Eigen::Matrix3f rotation_;
  const Vector3f origin_;
};

}  // namespace

std::vector<float> RenderNoisyDepth(const SceneGeometry& scene, const DepthRasterizer& rasterizer,
                                    const Eigen::Matrix4d& world_from_camera,
                                    const DepthIntrinsics& intrinsics,
                                    const DepthNoiseOptions& noise,
                                    const std::vector<DarkPatch>& dark_patches, uint64_t noise_seed,
                                    std::vector<int>* instance_of_pixel) {
  const PixelHits hits = rasterizer.Render(world_from_camera, intrinsics);
  const FrameNoise frame_noise(scene, rasterizer, world_from_camera, intrinsics, noise,
                               dark_patches, hits);
  std::vector<float> depth(hits.depth.size(), 0.0f);
  std::vector<int> instances(hits.depth.size(), -1);
#pragma omp parallel for schedule(static)
  for (int v = 0; v < intrinsics.height; ++v) {
    // One generator per row keeps the noise independent of the thread count.
    Rng row_rng(MixBits(noise_seed ^ MixBits(static_cast<uint64_t>(v))));
    for (int u = 0; u < intrinsics.width; ++u) {
      // The same draws for every pixel, whatever drops it, so that one pixel's fate does not
      // shift the noise of the next.
      const bool random_drop = row_rng.Bernoulli(noise.random_dropout);
      const double gaussian = row_rng.Normal();
      const double measured = frame_noise.Measure(u, v, random_drop, gaussian);
      if (measured <= 0.0) continue;
      const size_t i = static_cast<size_t>(v) * intrinsics.width + u;
      depth[i] = static_cast<float>(measured);
      instances[i] = scene.face_instance[hits.face[i]];
    }
  }
  if (instance_of_pixel != nullptr) *instance_of_pixel = std::move(instances);
  return depth;
}

}  // namespace scanner_internal

std::vector<float> RenderDepthFrame(const SceneGeometry& scene,
                                    const Eigen::Matrix4d& scan_from_camera,
                                    const DepthIntrinsics& intrinsics,
                                    const DepthNoiseOptions& noise, Rng* rng,
                                    std::vector<int>* instance_of_pixel) {
  scene.Check();
  noise.Check();
  intrinsics.Check();
  const scanner_internal::DepthRasterizer rasterizer(scene.mesh);
  const std::vector<scanner_internal::DarkPatch> patches =
      scanner_internal::DrawDarkPatches(scene, noise, rng);
  return scanner_internal::RenderNoisyDepth(scene, rasterizer, scan_from_camera, intrinsics, noise,
                                            patches, rng->NextU64(), instance_of_pixel);
}

}  // namespace caoa
