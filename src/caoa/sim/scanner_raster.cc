// Pixel-centre ray hits of a pinhole camera by z-buffer rasterisation.
//
// Rasterising every triangle with an inclusive coverage test at the pixel centres and keeping the
// nearest (largest 1/z, which is affine in the image) gives, per pixel, the first triangle that
// the pixel's ray meets; the depth is then recomputed from that triangle's plane in double
// precision. This replaces Open3D's RaycastingScene::CastRays, which finds no hits with the
// system's Embree build (see scanner_internal.h).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <omp.h>

#include "caoa/sim/scanner_internal.h"
#include "caoa/util/check.h"

namespace caoa {
namespace scanner_internal {
namespace {

// Geometry closer to the camera centre than this is clipped away (the sensor's minimum range is
// far larger).
constexpr double kNearClipM = 0.01;
// Image rows per band of the parallel rasterisation.
constexpr int kBandRows = 16;

// A (clipped) triangle projected into the image.
struct ScreenTriangle {
  std::array<Eigen::Vector2d, 3> pixel;  // (u, v) of the corners.
  std::array<double, 3> inverse_depth;   // 1 / z of the corners.
  int face = -1;
  int row_min = 0, row_max = -1;  // Rows whose pixel centres it may cover.
  int col_min = 0, col_max = -1;
};

// Twice the signed area of (a, b, p); positive when p is left of a -> b (v pointing down).
double EdgeFunction(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

// Sutherland-Hodgman clipping of a camera-frame triangle to z >= kNearClipM: 0, 3 or 4 corners.
int ClipToNearPlane(const std::array<Eigen::Vector3d, 3>& corners,
                    std::array<Eigen::Vector3d, 4>* clipped) {
  int count = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& a = corners[i];
    const Eigen::Vector3d& b = corners[(i + 1) % 3];
    const bool a_inside = a.z() >= kNearClipM;
    const bool b_inside = b.z() >= kNearClipM;
    if (a_inside) (*clipped)[count++] = a;
    if (a_inside != b_inside) {
      const double t = (kNearClipM - a.z()) / (b.z() - a.z());
      (*clipped)[count++] = a + t * (b - a);
    }
  }
  return count;
}

class FrameRasterizer {
 public:
  explicit FrameRasterizer(const DepthIntrinsics& intrinsics)
      : intrinsics_(intrinsics),
        inverse_depth_(static_cast<size_t>(intrinsics.width) * intrinsics.height, 0.0),
        face_(inverse_depth_.size(), -1) {}

  // Projects the camera-frame triangle `corners` of `face` and appends what is in the image.
  void Project(const std::array<Eigen::Vector3d, 3>& corners, int face,
               std::vector<ScreenTriangle>* out) const {
    std::array<Eigen::Vector3d, 4> clipped;
    const int count = ClipToNearPlane(corners, &clipped);
    for (int fan = 1; fan + 1 < count; ++fan) {
      ScreenTriangle triangle;
      triangle.face = face;
      const std::array<int, 3> corner_index = {0, fan, fan + 1};
      Eigen::Vector2d min = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector2d max = -min;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d& p = clipped[corner_index[k]];
        triangle.pixel[k] = Eigen::Vector2d(intrinsics_.fx * p.x() / p.z() + intrinsics_.cx,
                                            intrinsics_.fy * p.y() / p.z() + intrinsics_.cy);
        triangle.inverse_depth[k] = 1.0 / p.z();
        min = min.cwiseMin(triangle.pixel[k]);
        max = max.cwiseMax(triangle.pixel[k]);
      }
      triangle.col_min = static_cast<int>(std::max(0.0, std::ceil(min.x())));
      triangle.col_max =
          static_cast<int>(std::min<double>(intrinsics_.width - 1, std::floor(max.x())));
      triangle.row_min = static_cast<int>(std::max(0.0, std::ceil(min.y())));
      triangle.row_max =
          static_cast<int>(std::min<double>(intrinsics_.height - 1, std::floor(max.y())));
      if (triangle.col_min > triangle.col_max || triangle.row_min > triangle.row_max) continue;
      out->push_back(triangle);
    }
  }

  // Rasterises `triangle` into rows [row_begin, row_end).
  void Rasterize(const ScreenTriangle& triangle, int row_begin, int row_end) {
    const auto& p = triangle.pixel;
    const double area = EdgeFunction(p[0], p[1], p[2]);
    if (std::abs(area) < 1e-12) return;  // Seen edge-on: covers no pixel centre.
    const double sign = area > 0.0 ? 1.0 : -1.0;
    // Inclusive coverage with a little slack, so that no pixel centre on a shared edge is lost;
    // a pixel claimed by both neighbours is settled by the depth test.
    const double slack = 1e-9 * std::abs(area);
    const int first_row = std::max(row_begin, triangle.row_min);
    const int last_row = std::min(row_end - 1, triangle.row_max);
    for (int v = first_row; v <= last_row; ++v) {
      int first_col = triangle.col_min;
      int last_col = triangle.col_max;
      if (!CoveredSpan(triangle, sign, slack, v, &first_col, &last_col)) continue;
      for (int u = first_col; u <= last_col; ++u) {
        const Eigen::Vector2d centre(u, v);
        const double w0 = EdgeFunction(p[1], p[2], centre);
        const double w1 = EdgeFunction(p[2], p[0], centre);
        const double w2 = EdgeFunction(p[0], p[1], centre);
        if (sign * w0 < -slack || sign * w1 < -slack || sign * w2 < -slack) continue;
        const double inverse_depth =
            (w0 * triangle.inverse_depth[0] + w1 * triangle.inverse_depth[1] +
             w2 * triangle.inverse_depth[2]) /
            area;
        const size_t i = static_cast<size_t>(v) * intrinsics_.width + u;
        // Ties go to the lower face index, so that the result does not depend on the order.
        if (inverse_depth > inverse_depth_[i] ||
            (inverse_depth == inverse_depth_[i] && face_[i] >= 0 && triangle.face < face_[i])) {
          inverse_depth_[i] = inverse_depth;
          face_[i] = triangle.face;
        }
      }
    }
  }

  const std::vector<int>& face() const { return face_; }
  const std::vector<double>& inverse_depth() const { return inverse_depth_; }

 private:
  // The columns of row v inside all three edges (each edge function is linear in u), widened by
  // a pixel against rounding; the exact test runs per pixel.
  static bool CoveredSpan(const ScreenTriangle& triangle, double sign, double slack, int v,
                          int* first_col, int* last_col) {
    double low = *first_col;
    double high = *last_col;
    const auto& p = triangle.pixel;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d& a = p[(k + 1) % 3];
      const Eigen::Vector2d& b = p[(k + 2) % 3];
      // sign * E(a, b, (u, v)) = slope * u + offset.
      const double slope = -sign * (b.y() - a.y());
      const double offset = sign * ((b.x() - a.x()) * (v - a.y()) + (b.y() - a.y()) * a.x());
      if (slope > 0.0) {
        low = std::max(low, (-slack - offset) / slope);
      } else if (slope < 0.0) {
        high = std::min(high, (-slack - offset) / slope);
      } else if (offset < -slack) {
        return false;
      }
    }
    if (!(low <= high + 2.0)) return false;
    *first_col = std::max(*first_col, static_cast<int>(std::floor(low)) - 1);
    *last_col = std::min(*last_col, static_cast<int>(std::ceil(high)) + 1);
    return *first_col <= *last_col;
  }

  const DepthIntrinsics& intrinsics_;
  std::vector<double> inverse_depth_;
  std::vector<int> face_;
};

}  // namespace

DepthRasterizer::DepthRasterizer(const TriangleMesh& mesh) {
  vertices_.reserve(mesh.NumVertices());
  for (const Vector3f& v : mesh.vertices) vertices_.push_back(v.cast<double>());
  faces_ = mesh.faces;
  face_normals_.reserve(faces_.size());
  for (const Vector3i& f : faces_) {
    const Eigen::Vector3d n =
        (vertices_[f[1]] - vertices_[f[0]]).cross(vertices_[f[2]] - vertices_[f[0]]);
    face_normals_.push_back(n.norm() > 0.0 ? Eigen::Vector3d(n.normalized())
                                           : Eigen::Vector3d::Zero());
  }
}

PixelHits DepthRasterizer::Render(const Eigen::Matrix4d& world_from_camera,
                                  const DepthIntrinsics& intrinsics) const {
  const Eigen::Matrix3d camera_from_world_rotation =
      world_from_camera.topLeftCorner<3, 3>().transpose();
  const Eigen::Vector3d camera_from_world_translation =
      -camera_from_world_rotation * world_from_camera.topRightCorner<3, 1>();
  std::vector<Eigen::Vector3d> camera_vertices(vertices_.size());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < static_cast<int64_t>(vertices_.size()); ++i) {
    camera_vertices[i] = camera_from_world_rotation * vertices_[i] + camera_from_world_translation;
  }

  FrameRasterizer frame(intrinsics);
  // Project in parallel, then bin by bands of rows (the order within a bin does not matter).
  std::vector<std::vector<ScreenTriangle>> projected(omp_get_max_threads());
#pragma omp parallel
  {
    std::vector<ScreenTriangle>& mine = projected[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (int64_t f = 0; f < static_cast<int64_t>(faces_.size()); ++f) {
      if (face_normals_[f].isZero()) continue;
      const Vector3i& face = faces_[f];
      frame.Project({camera_vertices[face[0]], camera_vertices[face[1]], camera_vertices[face[2]]},
                    static_cast<int>(f), &mine);
    }
  }
  const int num_bands = (intrinsics.height + kBandRows - 1) / kBandRows;
  std::vector<std::vector<const ScreenTriangle*>> bands(num_bands);
  for (const std::vector<ScreenTriangle>& triangles : projected) {
    for (const ScreenTriangle& triangle : triangles) {
      for (int band = triangle.row_min / kBandRows; band <= triangle.row_max / kBandRows; ++band) {
        bands[band].push_back(&triangle);
      }
    }
  }
#pragma omp parallel for schedule(dynamic)
  for (int band = 0; band < num_bands; ++band) {
    const int row_begin = band * kBandRows;
    const int row_end = std::min(intrinsics.height, row_begin + kBandRows);
    for (const ScreenTriangle* triangle : bands[band])
      frame.Rasterize(*triangle, row_begin, row_end);
  }

  // The depth of each hit from its face's plane n . p = n . corner (camera frame).
  PixelHits hits;
  hits.face = frame.face();
  hits.depth.assign(hits.face.size(), 0.0f);
#pragma omp parallel for schedule(static)
  for (int v = 0; v < intrinsics.height; ++v) {
    for (int u = 0; u < intrinsics.width; ++u) {
      const size_t i = static_cast<size_t>(v) * intrinsics.width + u;
      const int face = hits.face[i];
      if (face < 0) continue;
      const Eigen::Vector3d normal = camera_from_world_rotation * face_normals_[face];
      const Eigen::Vector3d ray((u - intrinsics.cx) / intrinsics.fx,
                                (v - intrinsics.cy) / intrinsics.fy, 1.0);
      const double along_ray = normal.dot(ray);
      const double plane_offset = normal.dot(camera_vertices[faces_[face][0]]);
      // Nearly edge-on the plane is ill-conditioned: keep the interpolated depth there.
      const double depth =
          std::abs(along_ray) > 1e-9 ? plane_offset / along_ray : 1.0 / frame.inverse_depth()[i];
      hits.depth[i] = static_cast<float>(std::max(depth, kNearClipM));
    }
  }
  return hits;
}

}  // namespace scanner_internal
}  // namespace caoa
