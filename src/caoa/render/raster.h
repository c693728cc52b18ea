// A headless z-buffered software renderer for meshes, point clouds and line drawings.
//
// Conventions: the camera frame has x to the right, y up and z towards the viewer (OpenGL), so the
// camera looks along -z. Images have (0, 0) at the top-left; pixel (x, y) is covered by a triangle
// when its centre (x + 0.5, y + 0.5) is inside (with a top-left style tie rule, so a shared edge
// is drawn exactly once). Triangles are near-plane clipped in 3D, interpolate per-vertex colours
// perspective-correctly, and are flat shaded (Lambert with ambient, two-sided) from a light
// fixed to the camera. Points are screen-space discs and lines are screen-space strokes, both
// depth tested against everything else.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "caoa/render/color.h"
#include "caoa/render/image.h"

namespace caoa {

struct Aabb;
struct PointCloud;
struct TriangleMesh;

enum class Projection { kPerspective, kOrthographic };

class Camera {
 public:
  // A camera at the origin looking along -Z with +Y up; use LookAt to place it.
  static Camera Perspective(int width, int height, float vertical_fov_deg = 45.0f);
  // Shows `view_height` world units from the bottom to the top of the image.
  static Camera Orthographic(int width, int height, float view_height);

  // Eye at `eye`, looking at `target`; `up` fixes the roll (it need not be orthogonal to the view
  // direction; when parallel to it the world axis least aligned with the view is used instead).
  // Throws caoa::Error when eye == target.
  void LookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up);

  Projection projection() const { return projection_; }
  int width() const { return width_; }
  int height() const { return height_; }
  float vertical_fov_deg() const { return vertical_fov_deg_; }
  float view_height() const { return view_height_; }
  // Geometry closer than this (along the view axis) is clipped away.
  float near_distance() const { return near_distance_; }
  void set_near_distance(float distance);

  const Eigen::Vector3f& eye() const { return eye_; }
  Eigen::Vector3f right() const { return rotation_.row(0).transpose(); }
  Eigen::Vector3f up() const { return rotation_.row(1).transpose(); }
  Eigen::Vector3f forward() const { return -rotation_.row(2).transpose(); }

  // World point in the camera frame.
  Eigen::Vector3f ToCamera(const Eigen::Vector3f& world) const {
    return rotation_ * (world - eye_);
  }
  // Focal length in pixels (perspective) or pixels per world unit (orthographic).
  float PixelsPerUnit() const;
  // Pixel coordinates (continuous, x right, y down) of a world point and its depth along the view
  // axis. Returns false (leaving outputs unset) for points closer than near_distance().
  bool Project(const Eigen::Vector3f& world, Eigen::Vector2f* pixel, float* depth = nullptr) const;
  // The same view at `factor` times the resolution (used for supersampling).
  Camera Scaled(int factor) const;

 private:
  Camera(Projection projection, int width, int height);

  Projection projection_;
  int width_;
  int height_;
  float vertical_fov_deg_ = 45.0f;
  float view_height_ = 2.0f;
  float near_distance_ = 1e-3f;
  Eigen::Vector3f eye_ = Eigen::Vector3f::Zero();
  Eigen::Matrix3f rotation_ = Eigen::Matrix3f::Identity();  // Rows: right, up, backward.
};

struct FramingOptions {
  Projection projection = Projection::kPerspective;
  float vertical_fov_deg = 40.0f;
  // World up: ScanNet scans are +Z up; ShapeNet / Scan2CAD CAD frames are +Y up.
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  float margin = 1.08f;  // > 1 leaves a border around the box.
};

// A camera that views `box` from azimuth / elevation (degrees) and fits all of it, tightly and
// centred in the image. The camera looks along -d, d = cos(el) (cos(az) h1 + sin(az) h2) +
// sin(el) up, where h1 is the first world axis (X, Y, Z) least aligned with `up`, made
// orthogonal to it, and h2 = up x h1 (for +Z up: h1 = +X, h2 = +Y, so azimuth 0 looks from +X).
// The image's up is world up tilted with the view, so a top view (el = 90) has the far side
// (-horizontal view direction) at the top. Throws caoa::Error on an empty box.
Camera AutoFrame(const Aabb& box, float azimuth_deg, float elevation_deg, int width, int height,
                 const FramingOptions& options = {});

struct RenderOptions {
  // Renders at supersample x the resolution and box-filters down (anti-aliasing), 1 to 4. Point
  // radii and line thicknesses are scaled along, so they keep their size in the final image.
  int supersample = 2;
  bool shading = true;   // Lambert + ambient on triangles; false draws the raw colours.
  float ambient = 0.3f;  // Brightness of a face seen edge-on to the light.
  // Direction towards the light in the camera frame (from the upper left, behind the viewer).
  Eigen::Vector3f light_direction = Eigen::Vector3f(-0.35f, 0.5f, 1.0f);
  // Lines count as this fraction closer than they are, so edges lying on a surface (a bounding
  // box drawn on the faces of a box-like model) stay visible.
  float line_depth_bias = 2e-3f;
};

// The things to draw. Everything added is copied, so the sources need not outlive the scene.
class RenderScene {
 public:
  explicit RenderScene(Rgb background = colors::kWhite) : background_(background) {}

  void set_background(Rgb background) { background_ = background; }
  Rgb background() const { return background_; }

  // Meshes; mesh.Check() must pass (else caoa::Error).
  void AddMesh(const TriangleMesh& mesh, Rgb color);
  // Uses mesh.vertex_colors (RGB in [0, 1]); throws caoa::Error when the mesh has none.
  void AddMeshWithVertexColors(const TriangleMesh& mesh);
  // face_colors[i] colours mesh.faces[i].
  void AddMeshWithFaceColors(const TriangleMesh& mesh, const std::vector<Rgb>& face_colors);

  // Points drawn as discs of the given radius in output pixels (radius 0 still draws one pixel).
  void AddPoints(const std::vector<Eigen::Vector3f>& points, Rgb color, float radius_px = 1.5f);
  void AddPoints(const std::vector<Eigen::Vector3f>& points, const std::vector<Rgb>& colors,
                 float radius_px = 1.5f);
  // Uses cloud.colors (RGB in [0, 1]) when present, else `color`.
  void AddPointCloud(const PointCloud& cloud, Rgb color, float radius_px = 1.5f);

  // 3D segments drawn `thickness_px` output pixels wide (at least one).
  void AddLine(const Eigen::Vector3f& from, const Eigen::Vector3f& to, Rgb color,
               float thickness_px = 1.5f);
  // The 12 edges of a box.
  void AddBox(const Aabb& box, Rgb color, float thickness_px = 1.5f);
  // The cube [-1, 1]^3 mapped by `world_from_unit_cube`: for a Scan2CAD box that is
  // T * R * S with S the half extents, i.e. Pose9(t, q, half_extent).Matrix().
  void AddBox(const Eigen::Matrix4d& world_from_unit_cube, Rgb color, float thickness_px = 1.5f);
  // Corners in the order of BoxCorners: corner i takes max x when (i & 1), max y when (i & 2),
  // max z when (i & 4) (any 8 points in that order, e.g. a transformed box).
  void AddBox(const std::array<Eigen::Vector3f, 8>& corners, Rgb color, float thickness_px = 1.5f);

  // Bounds of everything added (empty when nothing was), e.g. for AutoFrame.
  Aabb Bounds() const;
  size_t NumTriangles() const;
  size_t NumPoints() const;
  size_t NumLines() const { return lines_.size(); }

  Image Render(const Camera& camera, const RenderOptions& options = {}) const;

 private:
  struct MeshItem {
    std::vector<Eigen::Vector3f> vertices;
    std::vector<Eigen::Vector3i> faces;
    std::vector<Eigen::Vector3f> vertex_colors;       // RGB in [0, 1] when coloured per vertex.
    std::vector<Eigen::Vector3f> face_colors;         // RGB in [0, 1] when coloured per face.
    Eigen::Vector3f color = Eigen::Vector3f::Ones();  // Otherwise.
  };
  struct PointItem {
    std::vector<Eigen::Vector3f> points;
    std::vector<Rgb> colors;  // One per point, or a single colour for all.
    float radius_px = 1.5f;
  };
  struct LineItem {
    Eigen::Vector3f from;
    Eigen::Vector3f to;
    Rgb color;
    float thickness_px = 1.5f;
  };

  MeshItem& AddMeshGeometry(const TriangleMesh& mesh);

  Rgb background_;
  std::vector<MeshItem> meshes_;
  std::vector<PointItem> point_sets_;
  std::vector<LineItem> lines_;
};

// The 8 corners of a box in the order AddBox expects (bit 0: x, bit 1: y, bit 2: z; set = max).
std::array<Eigen::Vector3f, 8> BoxCorners(const Aabb& box);

}  // namespace caoa
