// The simulated RGB-D scanner (a ScanNet stand-in): a hand-held depth camera walks through a
// room, depth frames are ray cast and corrupted by a depth-sensor noise model, and the frames are
// fused by TSDF integration into a mesh like ScanNet's `_vh_clean_2.ply`, with per-vertex colour,
// ground-truth instance and an over-segmentation like ScanNet's segs files.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/over_segmentation.h"
#include "caoa/geometry/types.h"
#include "caoa/util/random.h"

namespace caoa {

// The room as ground truth, in the raw scan frame (metres, +Z up, floor at z = 0).
struct SceneGeometry {
  TriangleMesh mesh;               // All structure and objects, one mesh.
  std::vector<int> face_instance;  // Per face: index into `instance_labels`.
  std::vector<Vector3f> face_color;  // Per face: RGB in [0, 1].
  // Per instance: its raw ScanNet label ("wall", "floor", "chair", ...). Structure (walls, floor,
  // ceiling) are instances too, so that the aggregation can list them as ScanNet does.
  std::vector<std::string> instance_labels;
  // Per instance: whether a camera may ignore it for visibility planning (e.g. the ceiling).
  std::vector<bool> instance_is_structure;
  Aabb room_box;  // The room's interior (floor to ceiling height).
  void Check() const;
};

// ScanNet's depth camera (shared/data/real/scannet/scene0000_00/scene0000_00.txt).
struct DepthIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 571.623718;
  double fy = 571.623718;
  double cx = 319.5;
  double cy = 239.5;
  void Check() const;
};

struct DepthNoiseOptions {
  double min_range_m = 0.4;           // Structure-sensor-like working range.
  double max_range_m = 4.0;
  double axial_sigma_at_1m = 0.0012;  // Axial noise grows with z^2: sigma(z) = a z^2 (+ base).
  double axial_sigma_base = 0.0008;
  double quantisation_m_at_1m = 0.001;  // Disparity quantisation: step grows with z^2.
  double grazing_dropout_deg = 78.0;    // Incidence angles beyond this drop out.
  double edge_dropout_px = 1.5;         // Pixels near depth discontinuities drop out.
  double random_dropout = 0.01;         // Independent pixel dropout.
  double dark_patch_probability = 0.2;  // Per instance: chance of a dark/reflective surface that
  double dark_patch_dropout = 0.6;      // loses this share of its returns.
  // Every imperfection switched off: exact first hits at any range and any incidence short of
  // exactly grazing (used by the synthetic datasets and by tests).
  static DepthNoiseOptions NoiseFree();
  void Check() const;
};

struct ScanOptions {
  DepthIntrinsics intrinsics;
  DepthNoiseOptions noise;
  int num_frames = 120;                // Depth frames along the trajectory.
  double camera_height_min_m = 1.1;    // Hand-held heights.
  double camera_height_max_m = 1.6;
  double pose_drift_m = 0.005;         // Per-frame random-walk camera drift (translation).
  double pose_drift_deg = 0.1;         // ... and rotation.
  double tsdf_voxel_m = 0.02;          // TSDF voxel size.
  double tsdf_truncation_m = 0.06;
  // Target vertex spacing of the output mesh: the mean distance from a vertex to its nearest
  // neighbour. (ScanNet's scene0000_00_vh_clean_2.ply, an 8.4 m x 8.7 m room: 3.0 cm, with 81k
  // vertices on 152 m^2, 534 per m^2. The simulated mesh is decimated by vertex clustering, which
  // spaces vertices evenly: 2.5 cm gives a 2.7 cm mean and about 950 vertices per m^2; 3.5 cm
  // gives about ScanNet's 534 per m^2.)
  double output_vertex_spacing_m = 0.025;
  // Ray cast every n-th pixel (2 = four times faster, sparser). The default of 120 frames at
  // stride 2 (320 x 240 rays, 7 mm apart at 2 m, finer than the TSDF voxels) covers a room better
  // than 60 full frames in half the time: about 2 s for a 5 m x 6 m room with ten objects.
  int frame_stride_px = 2;
  // Vertices farther than this from every ground-truth face get instance -1.
  double instance_distance_cutoff_m = 0.06;
  // The over-segmentation, as ScanNet's segmentator (kThresh 0.01 and segMinVerts 20: the
  // `_vh_clean_2.0.010000.segs.json` files).
  double segment_threshold = 0.01;
  int segment_min_vertices = 20;
  double color_noise = 0.02;     // Standard deviation of the per-vertex colour noise.
  int min_component_faces = 50;  // Fused floating pieces with fewer faces are removed.
  void Check() const;
};

struct SimulatedScan {
  TriangleMesh mesh;                 // Fused mesh with vertex colours, raw scan frame.
  std::vector<int> vertex_instance;  // Per vertex: SceneGeometry instance or -1 (none nearby).
  std::vector<int> seg_indices;      // Per vertex: over-segmentation segment id.
  std::vector<Eigen::Matrix4d> camera_poses;  // world(scan)_from_camera of every frame.
  // camera_poses are the estimated poses the frames were fused with (as ScanNet's pose files);
  // true_camera_poses the drift-free poses they were rendered from.
  std::vector<Eigen::Matrix4d> true_camera_poses;
};

// Unsigned distance from every point to the closest point of `mesh`'s surface (exact
// closest-point queries). Used to measure how far scans and samples lie from the truth.
std::vector<float> DistancesToSurface(const TriangleMesh& mesh, const Points& points);

// Deterministic for a given rng state.
SimulatedScan ScanScene(const SceneGeometry& scene, const ScanOptions& options, Rng* rng);

// One noisy depth frame (metres, 0 = no return) seen from `scan_from_camera` (camera looks along
// +Z, +X right, +Y down: the OpenCV / ScanNet convention). With `instance_of_pixel`, the ground
// truth instance hit by each pixel (-1 none: also where the return was dropped, so that the
// instance is known exactly where the depth is). Depth is z along the optical axis, row-major.
std::vector<float> RenderDepthFrame(const SceneGeometry& scene, const Eigen::Matrix4d& scan_from_camera,
                                    const DepthIntrinsics& intrinsics, const DepthNoiseOptions& noise,
                                    Rng* rng, std::vector<int>* instance_of_pixel = nullptr);

// SegmentMesh (the over-segmentation) lives in geometry/over_segmentation.h.

}  // namespace caoa
