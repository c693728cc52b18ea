// Building blocks of the simulated scanner (scanner.h), shared by the scanner*.cc files only:
// ray casting, the depth noise model, the camera walk, TSDF fusion and vertex labelling. Open3D
// types stay behind the pimpls.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/types.h"
#include "caoa/sim/scanner.h"
#include "caoa/util/random.h"

namespace caoa {
namespace scanner_internal {

// Closest surface points of a set of queries.
struct ClosestSurface {
  Points point;
  std::vector<int> face;
  std::vector<float> distance;
  Points normal;  // Unit normal of the closest face, as the mesh winding orients it.
};

// Closest-point queries on a triangle mesh (Open3D's RaycastingScene).
//
// Its ray casting is not used: with Debian's Embree 3.13 (built with ray masks) Open3D 0.16's
// CastRays reports no hit at all, as Open3D leaves the Embree ray mask unset; its point queries
// work.
class SurfaceQuery {
 public:
  explicit SurfaceQuery(const TriangleMesh& mesh);
  ~SurfaceQuery();
  SurfaceQuery(const SurfaceQuery&) = delete;
  SurfaceQuery& operator=(const SurfaceQuery&) = delete;

  ClosestSurface Closest(const Points& queries);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The first surface on the ray through every pixel centre of a pinhole camera, row-major: the
// ray of pixel (u, v) has direction R * ((u - cx) / fx, (v - cy) / fy, 1), and `depth` is the hit's
// z in the camera frame (0 and face -1 where the ray meets nothing).
struct PixelHits {
  std::vector<float> depth;
  std::vector<int> face;
};

// Computes PixelHits by z-buffer rasterisation (exactly the first hits of the pixel-centre rays,
// both faces of every triangle, with the depth recomputed from the hit face's plane), parallel
// over bands of image rows.
class DepthRasterizer {
 public:
  explicit DepthRasterizer(const TriangleMesh& mesh);
  PixelHits Render(const Eigen::Matrix4d& world_from_camera,
                   const DepthIntrinsics& intrinsics) const;
  // Unit normal of every face (zero for degenerate faces), world frame.
  const std::vector<Eigen::Vector3d>& face_normals() const { return face_normals_; }

 private:
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Vector3i> faces_;
  std::vector<Eigen::Vector3d> face_normals_;
};

// A dark or reflective region of one instance's surface (a ball around a surface point) that
// loses a share of its returns. The lost returns form a fixed pattern of surface cells, the same
// in every frame, so that fusion leaves holes there as it does in real scans.
struct DarkPatch {
  int instance = -1;
  Vector3f center = Vector3f::Zero();
  float radius_m = 0.0f;
  uint64_t seed = 0;
};

// Per instance, with probability noise.dark_patch_probability, one patch.
std::vector<DarkPatch> DrawDarkPatches(const SceneGeometry& scene, const DepthNoiseOptions& noise,
                                       Rng* rng);

// Whether the return from `point` (on `instance`) is lost to a dark patch.
bool LostToDarkPatch(const std::vector<DarkPatch>& patches, int instance, const Vector3f& point,
                     double dropout);

// Ray casts one frame and applies the depth noise model. `noise_seed` fixes the per-pixel noise
// (independent of thread count). `instance_of_pixel` (optional) gets the ground-truth instance of
// every pixel with a return, -1 elsewhere.
std::vector<float> RenderNoisyDepth(const SceneGeometry& scene, const DepthRasterizer& rasterizer,
                                    const Eigen::Matrix4d& world_from_camera,
                                    const DepthIntrinsics& intrinsics,
                                    const DepthNoiseOptions& noise,
                                    const std::vector<DarkPatch>& dark_patches, uint64_t noise_seed,
                                    std::vector<int>* instance_of_pixel);

// Pixels within `radius_px` of a depth discontinuity (a jump between 4-neighbours larger than a
// depth-dependent threshold, or a hit next to a miss). `depth` 0 = no hit.
std::vector<uint8_t> DepthEdgeMask(const std::vector<float>& depth, int width, int height,
                                   double radius_px);

// The camera's world_from_camera (OpenCV axes: +Z forward, +X right, +Y down) looking from `eye`
// at `target` with +Z world up, rolled by `roll_rad` about the optical axis.
Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       double roll_rad = 0.0);

// The hand-held camera walk: a loop around the room interior looking out at walls and
// furniture, views across the room, and views aimed at every object, ordered along the loop.
// True poses (world_from_camera).
std::vector<Eigen::Matrix4d> PlanCameraTrajectory(const SceneGeometry& scene,
                                                  const ScanOptions& options,
                                                  SurfaceQuery* surfaces, Rng* rng);

// The poses a SLAM system would estimate: the true ones perturbed by a drift that accumulates
// from frame to frame (a random walk) and is pulled back towards zero by loop closures.
std::vector<Eigen::Matrix4d> ApplyPoseDrift(const std::vector<Eigen::Matrix4d>& true_poses,
                                            const ScanOptions& options, Rng* rng);

// TSDF fusion of depth frames (Open3D's ScalableTSDFVolume) and mesh extraction.
class TsdfFusion {
 public:
  TsdfFusion(double voxel_m, double truncation_m, const DepthIntrinsics& intrinsics);
  ~TsdfFusion();
  TsdfFusion(const TsdfFusion&) = delete;
  TsdfFusion& operator=(const TsdfFusion&) = delete;

  // `depth` row-major metres, 0 = no return; `world_from_camera` the (estimated) pose.
  void Integrate(const std::vector<float>& depth, const Eigen::Matrix4d& world_from_camera);
  // Marching cubes over the fused volume, without the small floating pieces.
  TriangleMesh ExtractMesh(int min_component_faces) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Quadric decimation to the vertex density of a mesh whose mean nearest-neighbour vertex distance
// is `vertex_spacing_m` (unchanged when already coarser).
TriangleMesh SimplifyToVertexSpacing(const TriangleMesh& mesh, double vertex_spacing_m);

// Per-vertex colour (the closest ground-truth face's colour, shaded, plus noise) and ground-truth
// instance (-1 beyond `instance_cutoff_m`). Fills mesh->vertex_colors.
void LabelVertices(const SceneGeometry& scene, SurfaceQuery* surfaces, double instance_cutoff_m,
                   double color_noise, Rng* rng, TriangleMesh* mesh,
                   std::vector<int>* vertex_instance);

// Area-weighted unit vertex normals (zero for unreferenced vertices).
Points VertexNormals(const TriangleMesh& mesh);

}  // namespace scanner_internal
}  // namespace caoa
