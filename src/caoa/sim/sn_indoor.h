// SN-Indoor: the CAOA paper's synthetic completion dataset, partial clouds generated from CAD
// models with techniques that mimic indoor RGB-D scans (paper Sec. "SN-Indoor" and the
// supplementary's "Perspective Point cloud Generation" and "Non-Linear Cropping"):
//
//  1. A virtual camera at a random viewpoint around and somewhat above the object, at indoor
//     distances (1 to 2.5 model diagonals: a 1 m object seen from 1 to 2.5 m), aimed near its
//     centre. Depth by ray casting through a pinhole camera, so the point density on the surface
//     falls with the distance and the coverage is non-uniform.
//  2. The camera translated a little along its horizontal and vertical axes, with the
//     orientation kept (the perspective nearly unchanged), N - 1 more times; the frames are merged
//     (Eq. 1: PCD_o = sum_n R_n^-1 (d K^-1 (x, y) - t_n)), as a hand-held camera moves while
//     scanning, giving a fuller cloud than one planar-looking view.
//  3. Occlusion: points on one side of a random non-linear surface are removed,
//        f(x, y, z) = r1 sin(r2 x + r3) + r4 cos(r5 y + r6) + r7 x + r8 y + r9,
//     once (easy), twice (medium) or three times (hard), so that 25%, 50% or 75% of PCD_o is gone.
//     f is evaluated in the first frame's camera coordinates (x right, y down, z along the
//     optical axis). Since f does not depend on z, the cut is extruded along the view direction:
//     it removes a region of the image bounded by a wavy curve, as an occluder in front of the
//     object does. (r7, r8) = (cos a, sin a) for a uniform angle a orients the cut; r1, r4 are
//     amplitudes, r2, r5 frequencies and r3, r6 phases, all uniform in the ranges of
//     SnIndoorOptions. r9 sets the share: every crop removes the same fraction q of the points
//     still there, (1 - q)^crops = 1 - RemovedShare(difficulty); the points are ranked by
//     f - r9 and r9 is put midway between the values of the last removed and the first kept
//     point, so each crop removes a prescribed number of points and the total removed share is
//     exact up to rounding to whole points.
//  4. The kept points are resampled to num_input_points (random subset, or random repeats when
//     fewer) and Gaussian noise with sigma = 0.005 (normalised model units) is added to every
//     coordinate.
// The target is num_target_points uniform samples of the complete surface (one set per model,
// shared by its views).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/dataset/sample.h"
#include "caoa/geometry/types.h"
#include "caoa/io/cad_library.h"
#include "caoa/sim/synthetic_dataset.h"
#include "caoa/util/random.h"
#include "caoa/util/shard.h"

namespace caoa {

struct SnIndoorOptions {
  int views_per_model = 8;  // Samples (viewpoints) per model.
  // Camera: the field of view of ScanNet's depth camera (fx 571.6 px at 640 x 480: 58 x 45
  // degrees) at 0.4 of its resolution, for speed (under 20 ms a sample). A chair gives several
  // thousand points a frame, and the hard crop of five frames at the far end of the distance
  // range still leaves more than num_input_points.
  int image_width = 256;
  int image_height = 192;
  double focal_px = 228.65;
  // Camera distance from the box centre, model units (= box diagonals).
  double camera_distance_min = 1.0;
  double camera_distance_max = 2.5;
  // Elevation of the camera above the centre's horizontal plane: a hand-held camera at 1.1 to
  // 1.6 m looks down on furniture.
  double camera_elevation_min_deg = 10.0;
  double camera_elevation_max_deg = 45.0;
  // The camera aims at the box centre plus a uniform offset in [-aim_jitter, aim_jitter]^3.
  double aim_jitter = 0.1;
  // Frames merged per sample (N of Eq. 1; 1 = a single view). Frame 0 is the viewpoint itself;
  // each further frame moves the camera by uniform offsets in [-frame_shift_max,
  // frame_shift_max] along its own x (horizontal) and y (vertical) axes, same orientation.
  int frames_per_view = 5;
  double frame_shift_max = 0.08;
  // Non-linear crops per difficulty.
  int crops_easy = 1;
  int crops_medium = 2;
  int crops_hard = 3;
  // Ranges of the crop surface's random values: amplitudes r1, r4 in [0, crop_amplitude_max]
  // (model units), frequencies r2, r5 in [crop_frequency_min, crop_frequency_max] (radians per
  // model unit: half a wave to a few waves across the object), phases r3, r6 in [0, 2 pi).
  double crop_amplitude_max = 0.1;
  double crop_frequency_min = 3.0;
  double crop_frequency_max = 15.0;
  double noise_sigma = 0.005;     // Per-coordinate Gaussian noise (0 = none).
  int num_input_points = 2048;    // Partial cloud size after resampling.
  int num_target_points = 16384;  // Complete surface samples.

  void Check() const;          // Throws InputError naming the bad option.
  std::string ToJson() const;  // Compact JSON of every option (for dataset manifests).
  int CropsFor(CompletionDifficulty difficulty) const;
};

// One crop surface f(x, y, z) = r1 sin(r2 x + r3) + r4 cos(r5 y + r6) + r7 x + r8 y + r9; points
// with f > 0 are removed.
struct NonLinearCropSurface {
  std::array<double, 9> r{};  // r[0] = r1, ..., r[8] = r9.
  double Evaluate(const Vector3f& point) const;
};

// The crops of step 3 on points given in the crop frame: with `num_crops` surfaces, crop c
// leaving round(n (1 - removed_share)^(c / num_crops)) of the n = points.size() points, so that
// exactly n - round(n (1 - removed_share)) are removed in all. Returns the kept indices, ascending,
// and with `surfaces` the surfaces drawn: every kept point has f <= 0 for all of them, every
// removed point f > 0 for one (barring exact ties of f). removed_share in [0, 1], num_crops >= 1.
std::vector<int> CropWithNonLinearSurfaces(const Points& points, double removed_share,
                                           int num_crops, const SnIndoorOptions& options, Rng* rng,
                                           std::vector<NonLinearCropSurface>* surfaces = nullptr);

// The intermediate results of one SN-Indoor sample, for tests and inspection.
struct SnIndoorTrace {
  std::vector<PinholeCamera> frames;       // Frame 0 is the viewpoint (and the crop frame).
  std::vector<size_t> frame_point_counts;  // Points each frame contributed to `captured`.
  Points captured;                         // PCD_o: the merged frames, model frame, no noise.
  std::vector<int> kept;                   // Indices into `captured` that survived the crops.
  std::vector<NonLinearCropSurface> crops;
  // Indices into `captured` of the object points before the noise (object[i] is
  // captured[resampled[i]] plus noise).
  std::vector<int> resampled;
};

// Sample `view` of `model` (model_index: its position in the dataset's model list, which seeds
// it). Throws caoa::Error when the view sees nothing of the model.
CompletionSample GenerateSnIndoorSample(const CadModel& model, size_t model_index, int view,
                                        CompletionDifficulty difficulty, uint64_t seed,
                                        const SnIndoorOptions& options,
                                        SnIndoorTrace* trace = nullptr);
// All views of one model (renderer and target built once): what a command streams model by model.
std::vector<CompletionSample> GenerateSnIndoorModelSamples(const CadModel& model,
                                                           size_t model_index,
                                                           CompletionDifficulty difficulty,
                                                           uint64_t seed,
                                                           const SnIndoorOptions& options);
// Every view of every model the shard owns.
std::vector<CompletionSample> GenerateSnIndoorSamples(const std::vector<CadModel>& models,
                                                      CompletionDifficulty difficulty,
                                                      uint64_t seed, const Shard& shard,
                                                      const SnIndoorOptions& options);
std::vector<CompletionSample> GenerateSnIndoorSamples(const std::vector<CadLibraryEntry>& entries,
                                                      CompletionDifficulty difficulty,
                                                      uint64_t seed, const Shard& shard,
                                                      const SnIndoorOptions& options);

}  // namespace caoa
