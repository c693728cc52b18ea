// The simulated RGB-D scan of a room: camera walk, noisy depth frames, TSDF fusion, decimation,
// per-vertex labels and over-segmentation (the building blocks are in the other scanner*.cc).

#include "caoa/sim/scanner.h"

#include <limits>

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "caoa/sim/scanner_internal.h"
#include "caoa/util/check.h"
#include "caoa/util/logging.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

// Throws InputError naming the option when `condition` is false.
void CheckOption(bool condition, const char* name, double value, const char* requirement) {
  CAOA_CHECK_INPUT(condition, "", name << " = " << value << ": must be " << requirement);
}

bool IsFinite(double value) { return std::isfinite(value); }

// The camera that ray casts every `stride`-th pixel: the same field of view at 1/stride the
// resolution (pixel centres of the coarse image at the centres of stride x stride blocks).
DepthIntrinsics StridedIntrinsics(const DepthIntrinsics& intrinsics, int stride) {
  if (stride == 1) return intrinsics;
  DepthIntrinsics strided = intrinsics;
  strided.width = intrinsics.width / stride;
  strided.height = intrinsics.height / stride;
  strided.fx = intrinsics.fx / stride;
  strided.fy = intrinsics.fy / stride;
  strided.cx = (intrinsics.cx + 0.5) / stride - 0.5;
  strided.cy = (intrinsics.cy + 0.5) / stride - 0.5;
  return strided;
}

// Renders the frames from the true poses and fuses them with the estimated ones, into the mesh of
// the fused volume.
TriangleMesh RenderAndFuse(const SceneGeometry& scene, const ScanOptions& options,
                           const SimulatedScan& scan,
                           const std::vector<scanner_internal::DarkPatch>& dark_patches, Rng* rng) {
  using namespace scanner_internal;
  const DepthRasterizer rasterizer(scene.mesh);
  const DepthIntrinsics frame_intrinsics =
      StridedIntrinsics(options.intrinsics, options.frame_stride_px);
  DepthNoiseOptions frame_noise = options.noise;
  frame_noise.edge_dropout_px /= options.frame_stride_px;  // Given in full-resolution pixels.
  TsdfFusion fusion(options.tsdf_voxel_m, options.tsdf_truncation_m, frame_intrinsics);
  const int num_frames = static_cast<int>(scan.true_camera_poses.size());
  std::vector<uint64_t> noise_seeds(num_frames);
  for (uint64_t& seed : noise_seeds) seed = rng->NextU64();
  // Frames are rendered in parallel, one per thread, in batches that are then fused in order:
  // coarse parallel work keeps its speed when other processes share the cores (many short
  // parallel loops do not), and a batch bounds the memory.
  const int batch_size = 4 * std::max(1, omp_get_max_threads());
  std::vector<std::vector<float>> depth(batch_size);
  for (int first = 0; first < num_frames; first += batch_size) {
    const int count = std::min(batch_size, num_frames - first);
#pragma omp parallel for schedule(dynamic)
    for (int i = 0; i < count; ++i) {
      // Rendered from where the camera was, fused where the tracker believes it was.
      depth[i] =
          RenderNoisyDepth(scene, rasterizer, scan.true_camera_poses[first + i], frame_intrinsics,
                           frame_noise, dark_patches, noise_seeds[first + i], nullptr);
    }
    for (int i = 0; i < count; ++i) fusion.Integrate(depth[i], scan.camera_poses[first + i]);
  }
  return fusion.ExtractMesh(options.min_component_faces);
}

}  // namespace

void SceneGeometry::Check() const {
  mesh.Check();
  CAOA_CHECK(!mesh.empty()) << "scene mesh has no faces";
  CAOA_CHECK_EQ(face_instance.size(), mesh.NumFaces());
  CAOA_CHECK_EQ(face_color.size(), mesh.NumFaces());
  CAOA_CHECK_EQ(instance_is_structure.size(), instance_labels.size());
  for (const int instance : face_instance) {
    CAOA_CHECK(instance >= 0 && static_cast<size_t>(instance) < instance_labels.size())
        << "face instance " << instance << " of " << instance_labels.size() << " instances";
  }
  for (const Vector3f& color : face_color) {
    CAOA_CHECK(color.allFinite()) << "non-finite face colour";
  }
  CAOA_CHECK(!room_box.IsEmpty()) << "empty room box";
}

void DepthIntrinsics::Check() const {
  CheckOption(width > 0, "intrinsics.width", width, "positive");
  CheckOption(height > 0, "intrinsics.height", height, "positive");
  CheckOption(IsFinite(fx) && fx > 0.0, "intrinsics.fx", fx, "positive");
  CheckOption(IsFinite(fy) && fy > 0.0, "intrinsics.fy", fy, "positive");
  CheckOption(IsFinite(cx), "intrinsics.cx", cx, "finite");
  CheckOption(IsFinite(cy), "intrinsics.cy", cy, "finite");
}

DepthNoiseOptions DepthNoiseOptions::NoiseFree() {
  DepthNoiseOptions noise;
  noise.min_range_m = 0.0;
  noise.max_range_m = std::numeric_limits<double>::max();
  noise.axial_sigma_at_1m = 0.0;
  noise.axial_sigma_base = 0.0;
  noise.quantisation_m_at_1m = 0.0;
  noise.grazing_dropout_deg = 90.0;
  noise.edge_dropout_px = 0.0;
  noise.random_dropout = 0.0;
  noise.dark_patch_probability = 0.0;
  noise.dark_patch_dropout = 0.0;
  return noise;
}

void DepthNoiseOptions::Check() const {
  CheckOption(IsFinite(min_range_m) && min_range_m >= 0.0, "noise.min_range_m", min_range_m,
              "finite and >= 0");
  CheckOption(IsFinite(max_range_m) && max_range_m > min_range_m, "noise.max_range_m", max_range_m,
              "finite and > min_range_m");
  CheckOption(IsFinite(axial_sigma_at_1m) && axial_sigma_at_1m >= 0.0, "noise.axial_sigma_at_1m",
              axial_sigma_at_1m, "finite and >= 0");
  CheckOption(IsFinite(axial_sigma_base) && axial_sigma_base >= 0.0, "noise.axial_sigma_base",
              axial_sigma_base, "finite and >= 0");
  CheckOption(IsFinite(quantisation_m_at_1m) && quantisation_m_at_1m >= 0.0,
              "noise.quantisation_m_at_1m", quantisation_m_at_1m, "finite and >= 0");
  CheckOption(grazing_dropout_deg > 0.0 && grazing_dropout_deg <= 90.0, "noise.grazing_dropout_deg",
              grazing_dropout_deg, "in (0, 90]");
  CheckOption(IsFinite(edge_dropout_px) && edge_dropout_px >= 0.0, "noise.edge_dropout_px",
              edge_dropout_px, "finite and >= 0");
  CheckOption(random_dropout >= 0.0 && random_dropout <= 1.0, "noise.random_dropout",
              random_dropout, "in [0, 1]");
  CheckOption(dark_patch_probability >= 0.0 && dark_patch_probability <= 1.0,
              "noise.dark_patch_probability", dark_patch_probability, "in [0, 1]");
  CheckOption(dark_patch_dropout >= 0.0 && dark_patch_dropout <= 1.0, "noise.dark_patch_dropout",
              dark_patch_dropout, "in [0, 1]");
}

void ScanOptions::Check() const {
  intrinsics.Check();
  noise.Check();
  CheckOption(num_frames >= 1, "num_frames", num_frames, ">= 1");
  CheckOption(IsFinite(camera_height_min_m) && camera_height_min_m > 0.0, "camera_height_min_m",
              camera_height_min_m, "finite and > 0");
  CheckOption(IsFinite(camera_height_max_m) && camera_height_max_m >= camera_height_min_m,
              "camera_height_max_m", camera_height_max_m, "finite and >= camera_height_min_m");
  CheckOption(IsFinite(pose_drift_m) && pose_drift_m >= 0.0, "pose_drift_m", pose_drift_m,
              "finite and >= 0");
  CheckOption(IsFinite(pose_drift_deg) && pose_drift_deg >= 0.0, "pose_drift_deg", pose_drift_deg,
              "finite and >= 0");
  CheckOption(IsFinite(tsdf_voxel_m) && tsdf_voxel_m >= 0.002, "tsdf_voxel_m", tsdf_voxel_m,
              ">= 0.002 (2 mm)");
  CheckOption(IsFinite(tsdf_truncation_m) && tsdf_truncation_m >= tsdf_voxel_m, "tsdf_truncation_m",
              tsdf_truncation_m, "finite and >= tsdf_voxel_m");
  CheckOption(IsFinite(output_vertex_spacing_m) && output_vertex_spacing_m > 0.0,
              "output_vertex_spacing_m", output_vertex_spacing_m, "finite and > 0");
  CheckOption(frame_stride_px >= 1 && frame_stride_px <= intrinsics.width &&
                  frame_stride_px <= intrinsics.height,
              "frame_stride_px", frame_stride_px, ">= 1 and at most the image size");
  CheckOption(IsFinite(instance_distance_cutoff_m) && instance_distance_cutoff_m > 0.0,
              "instance_distance_cutoff_m", instance_distance_cutoff_m, "finite and > 0");
  CheckOption(IsFinite(segment_threshold) && segment_threshold >= 0.0, "segment_threshold",
              segment_threshold, "finite and >= 0");
  CheckOption(segment_min_vertices >= 1, "segment_min_vertices", segment_min_vertices, ">= 1");
  CheckOption(IsFinite(color_noise) && color_noise >= 0.0, "color_noise", color_noise,
              "finite and >= 0");
  CheckOption(min_component_faces >= 0, "min_component_faces", min_component_faces, ">= 0");
}

SimulatedScan ScanScene(const SceneGeometry& scene, const ScanOptions& options, Rng* rng) {
  using namespace scanner_internal;
  scene.Check();
  options.Check();
  Timer timer;
  SurfaceQuery surfaces(scene.mesh);
  SimulatedScan scan;
  scan.true_camera_poses = PlanCameraTrajectory(scene, options, &surfaces, rng);
  CAOA_CHECK(!scan.true_camera_poses.empty()) << "no free camera viewpoint in the room";
  scan.camera_poses = ApplyPoseDrift(scan.true_camera_poses, options, rng);
  const std::vector<DarkPatch> dark_patches = DrawDarkPatches(scene, options.noise, rng);
  VLOG(1) << "scanner: planned " << scan.true_camera_poses.size() << " views in "
          << timer.ElapsedSeconds() << " s";
  timer.Restart();

  const TriangleMesh fused = RenderAndFuse(scene, options, scan, dark_patches, rng);
  VLOG(1) << "scanner: rendered and fused " << scan.true_camera_poses.size() << " frames into "
          << fused.NumVertices() << " vertices in " << timer.ElapsedSeconds() << " s";
  timer.Restart();
  scan.mesh = SimplifyToVertexSpacing(fused, options.output_vertex_spacing_m);
  CAOA_CHECK(!scan.mesh.empty()) << "the scan reconstructed no surface";
  VLOG(1) << "scanner: simplified to " << scan.mesh.NumVertices() << " vertices in "
          << timer.ElapsedSeconds() << " s";
  timer.Restart();
  LabelVertices(scene, &surfaces, options.instance_distance_cutoff_m, options.color_noise, rng,
                &scan.mesh, &scan.vertex_instance);
  scan.seg_indices = SegmentMesh(scan.mesh, scan.vertex_instance, options.segment_threshold,
                                 options.segment_min_vertices);
  VLOG(1) << "scanner: labelled and segmented in " << timer.ElapsedSeconds() << " s";
  return scan;
}

}  // namespace caoa
