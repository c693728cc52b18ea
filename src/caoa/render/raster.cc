#include "caoa/render/raster.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "caoa/geometry/types.h"
#include "caoa/render/segment_pixels.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

constexpr float kDegreesToRadians = static_cast<float>(M_PI / 180.0);
// Triangle vertices are snapped to 1/256 pixel so that coverage tests are exact integer math.
constexpr float kSubpixelScale = 256.0f;
constexpr int64_t kHalfPixel = 128;
constexpr int kNumClipPlanes = 5;  // Near plane and the four guard-band planes.
constexpr unsigned kNearPlaneBit = 1u;
constexpr int kMaxClippedVertices = 3 + kNumClipPlanes;  // Each plane adds at most one vertex.

// The first world axis (X, Y, Z) with the smallest component along `direction`.
Eigen::Vector3f LeastAlignedAxis(const Eigen::Vector3f& direction) {
  int best = 0;
  for (int axis = 1; axis < 3; ++axis) {
    if (std::abs(direction[axis]) < std::abs(direction[best])) best = axis;
  }
  return Eigen::Vector3f::Unit(best);
}

Eigen::Vector3f UnitColor(Rgb color) { return Eigen::Vector3f(color.r, color.g, color.b) / 255.0f; }

uint8_t UnitToByteFast(float value) {
  return static_cast<uint8_t>(std::clamp(value, 0.0f, 1.0f) * 255.0f + 0.5f);
}

Rgb ToRgb(const Eigen::Vector3f& color) {
  return Rgb(UnitToByteFast(color.x()), UnitToByteFast(color.y()), UnitToByteFast(color.z()));
}

// A vertex in screen space: pixel position, a depth key that grows towards the viewer and is affine
// in screen space (1/w for perspective, -w for orthographic, w being the distance along the view
// axis), and q = 1/w (1 for orthographic), the weight that makes interpolation perspective-correct.
struct ScreenVertex {
  float x = 0.0f;
  float y = 0.0f;
  float key = 0.0f;
  float q = 1.0f;
};

// Maps camera-frame points to the screen and classifies them against the clip planes: the near
// plane and a guard band of one image size around the image, which keeps snapped coordinates small
// enough for exact 64-bit edge functions.
class Projector {
 public:
  explicit Projector(const Camera& camera)
      : perspective_(camera.projection() == Projection::kPerspective),
        scale_(camera.PixelsPerUnit()),
        center_x_(0.5f * camera.width()),
        center_y_(0.5f * camera.height()) {
    const float guard = static_cast<float>(std::max(camera.width(), camera.height()));
    const float left = center_x_ + guard, right = camera.width() + guard - center_x_;
    const float top = center_y_ + guard, bottom = camera.height() + guard - center_y_;
    // Each plane is (a, b, c, d) with a x + b y + c z + d >= 0 inside; w = -z.
    planes_[0] = Eigen::Vector4f(0, 0, -1, -camera.near_distance());
    if (perspective_) {
      planes_[1] = Eigen::Vector4f(scale_, 0, -left, 0);
      planes_[2] = Eigen::Vector4f(-scale_, 0, -right, 0);
      planes_[3] = Eigen::Vector4f(0, -scale_, -top, 0);
      planes_[4] = Eigen::Vector4f(0, scale_, -bottom, 0);
    } else {
      planes_[1] = Eigen::Vector4f(scale_, 0, 0, left);
      planes_[2] = Eigen::Vector4f(-scale_, 0, 0, right);
      planes_[3] = Eigen::Vector4f(0, -scale_, 0, top);
      planes_[4] = Eigen::Vector4f(0, scale_, 0, bottom);
    }
  }

  float PlaneDistance(int plane, const Eigen::Vector3f& point) const {
    return planes_[plane].head<3>().dot(point) + planes_[plane][3];
  }

  // Bit i is set when the point is outside plane i (bit 0: the near plane).
  unsigned Outcode(const Eigen::Vector3f& point) const {
    unsigned code = 0;
    for (int plane = 0; plane < kNumClipPlanes; ++plane) {
      if (PlaneDistance(plane, point) < 0.0f) code |= 1u << plane;
    }
    return code;
  }

  // Requires a point in front of the near plane.
  ScreenVertex Project(const Eigen::Vector3f& point) const {
    ScreenVertex out;
    const float w = -point.z();
    if (perspective_) {
      out.q = 1.0f / w;
      out.key = out.q;
      out.x = center_x_ + scale_ * point.x() * out.q;
      out.y = center_y_ - scale_ * point.y() * out.q;
    } else {
      out.key = -w;
      out.x = center_x_ + scale_ * point.x();
      out.y = center_y_ - scale_ * point.y();
    }
    return out;
  }

 private:
  bool perspective_;
  float scale_;
  float center_x_;
  float center_y_;
  std::array<Eigen::Vector4f, kNumClipPlanes> planes_;
};

// Colour and depth buffers; a write lands only where it is nearer than what is there.
class Framebuffer {
 public:
  Framebuffer(int width, int height, Rgb background)
      : color_(width, height, background),
        depth_(static_cast<size_t>(width) * height, -std::numeric_limits<float>::infinity()) {}

  int width() const { return color_.width(); }
  int height() const { return color_.height(); }
  float* depth_row(int y) { return &depth_[static_cast<size_t>(y) * width()]; }
  Rgb* color_row(int y) { return &color_(0, y); }

  void Write(int x, int y, float key, Rgb color) {
    float& depth = depth_[static_cast<size_t>(y) * width() + x];
    if (key > depth) {
      depth = key;
      color_(x, y) = color;
    }
  }

  Image TakeColor() { return std::move(color_); }

 private:
  Image color_;
  std::vector<float> depth_;
};

struct RasterVertex {
  ScreenVertex screen;
  Eigen::Vector3f color;
};

// One triangle edge a -> b as an integer edge function over pixel centres, stepped incrementally.
struct EdgeFunction {
  int64_t value;   // At the current pixel; >= 0 means inside (tie rule folded in).
  int64_t step_x;  // Change per pixel to the right.
  int64_t step_y;  // Change per pixel down.
};

EdgeFunction MakeEdge(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py) {
  const int64_t dx = bx - ax, dy = by - ay;
  // Of two triangles sharing an edge, exactly one walks it in the "owned" direction, so a pixel
  // centre lying exactly on the edge is drawn once.
  const bool owned = dy > 0 || (dy == 0 && dx < 0);
  EdgeFunction edge;
  edge.value = dx * (py - ay) - dy * (px - ax) - (owned ? 0 : 1);
  edge.step_x = -dy * static_cast<int64_t>(kSubpixelScale);
  edge.step_y = dx * static_cast<int64_t>(kSubpixelScale);
  return edge;
}

int64_t Snap(float coordinate) { return std::llround(coordinate * kSubpixelScale); }

// First / last pixel index whose centre can lie in [low, high] (snapped units), clamped to size.
int FirstPixel(int64_t low, int size) {
  return static_cast<int>(
      std::clamp<double>(std::ceil((low - kHalfPixel) / kSubpixelScale), 0, size));
}
int LastPixel(int64_t high, int size) {
  return static_cast<int>(
      std::clamp<double>(std::floor((high - kHalfPixel) / kSubpixelScale), -1, size - 1));
}

// Fills a triangle with depth test. Colours are interpolated when `interpolate`, else
// `flat_color` is used; either is multiplied by `shade`.
void FillTriangle(const RasterVertex* v0, const RasterVertex* v1, const RasterVertex* v2,
                  bool interpolate, const Eigen::Vector3f& flat_color, float shade,
                  Framebuffer* framebuffer) {
  int64_t x0 = Snap(v0->screen.x), y0 = Snap(v0->screen.y);
  int64_t x1 = Snap(v1->screen.x), y1 = Snap(v1->screen.y);
  int64_t x2 = Snap(v2->screen.x), y2 = Snap(v2->screen.y);
  int64_t area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
  if (area == 0) return;
  if (area < 0) {  // Two-sided: reorder so that the inside is where all edge functions are >= 0.
    std::swap(v1, v2);
    std::swap(x1, x2);
    std::swap(y1, y2);
    area = -area;
  }
  const int x_begin = FirstPixel(std::min({x0, x1, x2}), framebuffer->width());
  const int x_end = LastPixel(std::max({x0, x1, x2}), framebuffer->width());
  const int y_begin = FirstPixel(std::min({y0, y1, y2}), framebuffer->height());
  const int y_end = LastPixel(std::max({y0, y1, y2}), framebuffer->height());
  if (x_begin > x_end || y_begin > y_end) return;

  const int64_t start_x = x_begin * static_cast<int64_t>(kSubpixelScale) + kHalfPixel;
  const int64_t start_y = y_begin * static_cast<int64_t>(kSubpixelScale) + kHalfPixel;
  // Edge i is opposite vertex i, so its value over the area is vertex i's barycentric weight.
  EdgeFunction rows[3] = {MakeEdge(x1, y1, x2, y2, start_x, start_y),
                          MakeEdge(x2, y2, x0, y0, start_x, start_y),
                          MakeEdge(x0, y0, x1, y1, start_x, start_y)};
  const float inverse_area = 1.0f / static_cast<float>(area);
  const float k0 = v0->screen.key, k1 = v1->screen.key, k2 = v2->screen.key;
  const Eigen::Vector3f c0 = v0->color * v0->screen.q, c1 = v1->color * v1->screen.q,
                        c2 = v2->color * v2->screen.q;
  const float q0 = v0->screen.q, q1 = v1->screen.q, q2 = v2->screen.q;
  const Rgb flat = ToRgb(flat_color * shade);

  for (int y = y_begin; y <= y_end; ++y) {
    int64_t e0 = rows[0].value, e1 = rows[1].value, e2 = rows[2].value;
    float* depth = framebuffer->depth_row(y);
    Rgb* color = framebuffer->color_row(y);
    for (int x = x_begin; x <= x_end; ++x) {
      if ((e0 | e1 | e2) >= 0) {  // All three non-negative.
        const float b0 = e0 * inverse_area, b1 = e1 * inverse_area, b2 = e2 * inverse_area;
        const float key = b0 * k0 + b1 * k1 + b2 * k2;
        if (key > depth[x]) {
          depth[x] = key;
          if (interpolate) {
            const float normaliser = shade / (b0 * q0 + b1 * q1 + b2 * q2);
            color[x] = ToRgb((b0 * c0 + b1 * c1 + b2 * c2) * normaliser);
          } else {
            color[x] = flat;
          }
        }
      }
      e0 += rows[0].step_x;
      e1 += rows[1].step_x;
      e2 += rows[2].step_x;
    }
    for (EdgeFunction& edge : rows) edge.value += edge.step_y;
  }
}

struct ClipVertex {
  Eigen::Vector3f position;  // Camera frame.
  Eigen::Vector3f color;
};

// Sutherland-Hodgman clipping of a convex polygon against the planes in `plane_mask`; returns the
// vertex count left in `polygon` (0 when nothing is left).
int ClipPolygon(const Projector& projector, unsigned plane_mask,
                std::array<ClipVertex, kMaxClippedVertices>* polygon, int count) {
  std::array<ClipVertex, kMaxClippedVertices> clipped;
  for (int plane = 0; plane < kNumClipPlanes && count >= 3; ++plane) {
    if ((plane_mask & (1u << plane)) == 0) continue;
    int clipped_count = 0;
    for (int i = 0; i < count; ++i) {
      const ClipVertex& current = (*polygon)[i];
      const ClipVertex& next = (*polygon)[(i + 1) % count];
      const float current_distance = projector.PlaneDistance(plane, current.position);
      const float next_distance = projector.PlaneDistance(plane, next.position);
      if (current_distance >= 0.0f) clipped[clipped_count++] = current;
      if ((current_distance >= 0.0f) != (next_distance >= 0.0f)) {
        const float t = current_distance / (current_distance - next_distance);
        clipped[clipped_count++] = {current.position + t * (next.position - current.position),
                                    current.color + t * (next.color - current.color)};
      }
    }
    *polygon = clipped;
    count = clipped_count;
  }
  return count >= 3 ? count : 0;
}

struct ShadingModel {
  bool enabled;
  float ambient;
  Eigen::Vector3f light;  // Unit vector towards the light, camera frame.

  // Brightness of a face with the given (unnormalised) camera-frame normal; 0 when degenerate.
  float FaceShade(const Eigen::Vector3f& normal) const {
    const float length = normal.norm();
    if (!(length > 0.0f)) return 0.0f;
    if (!enabled) return 1.0f;
    return ambient + (1.0f - ambient) * std::abs(normal.dot(light)) / length;
  }
};

// How a mesh is coloured: per vertex (interpolated), else per face, else uniformly.
struct MeshColoring {
  const std::vector<Eigen::Vector3f>* vertex_colors = nullptr;
  const std::vector<Eigen::Vector3f>* face_colors = nullptr;
  Eigen::Vector3f uniform = Eigen::Vector3f::Ones();

  Eigen::Vector3f Vertex(int index) const {
    return vertex_colors != nullptr ? (*vertex_colors)[index] : Eigen::Vector3f::Zero();
  }
  const Eigen::Vector3f& Face(size_t index) const {
    return face_colors != nullptr ? (*face_colors)[index] : uniform;
  }
};

// Projects the vertices once, then fills every face, clipping only faces that cross a plane.
void DrawTriangles(const std::vector<Eigen::Vector3f>& vertices,
                   const std::vector<Eigen::Vector3i>& faces, const MeshColoring& coloring,
                   const Camera& camera, const Projector& projector, const ShadingModel& shading,
                   Framebuffer* framebuffer) {
  const bool interpolate = coloring.vertex_colors != nullptr;
  std::vector<Eigen::Vector3f> positions(vertices.size());
  std::vector<ScreenVertex> screen(vertices.size());
  std::vector<uint8_t> outcodes(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    positions[i] = camera.ToCamera(vertices[i]);
    outcodes[i] = static_cast<uint8_t>(projector.Outcode(positions[i]));
    if (outcodes[i] == 0) screen[i] = projector.Project(positions[i]);
  }
  for (size_t f = 0; f < faces.size(); ++f) {
    const Eigen::Vector3i& face = faces[f];
    const unsigned code0 = outcodes[face[0]], code1 = outcodes[face[1]], code2 = outcodes[face[2]];
    if ((code0 & code1 & code2) != 0) continue;  // Entirely outside one plane.
    const Eigen::Vector3f& p0 = positions[face[0]];
    const float shade = shading.FaceShade((positions[face[1]] - p0).cross(positions[face[2]] - p0));
    if (shade <= 0.0f) continue;
    const Eigen::Vector3f& flat = coloring.Face(f);
    if ((code0 | code1 | code2) == 0) {
      const RasterVertex r0{screen[face[0]], coloring.Vertex(face[0])};
      const RasterVertex r1{screen[face[1]], coloring.Vertex(face[1])};
      const RasterVertex r2{screen[face[2]], coloring.Vertex(face[2])};
      FillTriangle(&r0, &r1, &r2, interpolate, flat, shade, framebuffer);
      continue;
    }
    std::array<ClipVertex, kMaxClippedVertices> polygon;
    for (int corner = 0; corner < 3; ++corner) {
      polygon[corner] = {positions[face[corner]], coloring.Vertex(face[corner])};
    }
    const int count = ClipPolygon(projector, code0 | code1 | code2, &polygon, 3);
    std::array<RasterVertex, kMaxClippedVertices> fan;
    for (int i = 0; i < count; ++i)
      fan[i] = {projector.Project(polygon[i].position), polygon[i].color};
    for (int i = 1; i + 1 < count; ++i) {
      FillTriangle(&fan[0], &fan[i], &fan[i + 1], interpolate, flat, shade, framebuffer);
    }
  }
}

// Disc of `radius` pixels at constant depth; the pixel holding the centre is always drawn.
void FillDepthDisc(const ScreenVertex& center, float radius, Rgb color, Framebuffer* framebuffer) {
  using render_internal::FloorClamped;
  const int center_x = FloorClamped(center.x, -1, framebuffer->width());
  const int center_y = FloorClamped(center.y, -1, framebuffer->height());
  const int x_begin = FloorClamped(center.x - radius, 0, framebuffer->width());
  const int x_end = FloorClamped(center.x + radius, -1, framebuffer->width() - 1);
  const int y_begin = FloorClamped(center.y - radius, 0, framebuffer->height());
  const int y_end = FloorClamped(center.y + radius, -1, framebuffer->height() - 1);
  const float radius_squared = radius * radius;
  for (int y = y_begin; y <= y_end; ++y) {
    const float dy = y + 0.5f - center.y;
    for (int x = x_begin; x <= x_end; ++x) {
      const float dx = x + 0.5f - center.x;
      if (dx * dx + dy * dy <= radius_squared || (x == center_x && y == center_y)) {
        framebuffer->Write(x, y, center.key, color);
      }
    }
  }
}

// Clips the camera-frame segment to the inside of all planes; false when nothing is left.
bool ClipSegment(const Projector& projector, Eigen::Vector3f* from, Eigen::Vector3f* to) {
  float t_begin = 0.0f, t_end = 1.0f;
  for (int plane = 0; plane < kNumClipPlanes; ++plane) {
    const float d_from = projector.PlaneDistance(plane, *from);
    const float d_to = projector.PlaneDistance(plane, *to);
    if (d_from < 0.0f && d_to < 0.0f) return false;
    if (d_from < 0.0f) t_begin = std::max(t_begin, d_from / (d_from - d_to));
    if (d_to < 0.0f) t_end = std::min(t_end, d_from / (d_from - d_to));
  }
  if (t_begin > t_end) return false;
  const Eigen::Vector3f delta = *to - *from;
  *to = *from + t_end * delta;
  *from = *from + t_begin * delta;
  return true;
}

// Points as discs at the depth of their centres; `colors` has one entry per point or one for all.
void DrawPoints(const std::vector<Eigen::Vector3f>& points, const std::vector<Rgb>& colors,
                float radius, const Camera& camera, const Projector& projector,
                Framebuffer* framebuffer) {
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f point = camera.ToCamera(points[i]);
    if (projector.Outcode(point) != 0) continue;  // Behind the camera or far off screen.
    FillDepthDisc(projector.Project(point), radius, colors.size() == 1 ? colors[0] : colors[i],
                  framebuffer);
  }
}

// A depth-tested stroke; `depth_bias` moves it that fraction closer to the camera.
void DrawSegment(const Eigen::Vector3f& world_from, const Eigen::Vector3f& world_to, Rgb color,
                 float thickness, float depth_bias, const Camera& camera,
                 const Projector& projector, Framebuffer* framebuffer) {
  Eigen::Vector3f from = camera.ToCamera(world_from), to = camera.ToCamera(world_to);
  if (!ClipSegment(projector, &from, &to)) return;
  const ScreenVertex a = projector.Project(from), b = projector.Project(to);
  render_internal::ForEachPixelNearSegment(
      a.x, a.y, b.x, b.y, 0.5f * std::max(thickness, 1.0f), framebuffer->width(),
      framebuffer->height(), [&](int x, int y, float /*distance*/, float t) {
        // The key is affine along the projected segment for both projections.
        const float key = a.key + t * (b.key - a.key);
        framebuffer->Write(x, y, key + depth_bias * std::abs(key), color);
      });
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Camera

Camera::Camera(Projection projection, int width, int height)
    : projection_(projection), width_(width), height_(height) {
  CAOA_CHECK(width >= 1 && height >= 1) << "camera size " << width << "x" << height;
  CAOA_CHECK(static_cast<long long>(width) * height <= Image::kMaxPixels) << "camera too large";
}

Camera Camera::Perspective(int width, int height, float vertical_fov_deg) {
  CAOA_CHECK(vertical_fov_deg > 0.0f && vertical_fov_deg < 180.0f) << vertical_fov_deg;
  Camera camera(Projection::kPerspective, width, height);
  camera.vertical_fov_deg_ = vertical_fov_deg;
  return camera;
}

Camera Camera::Orthographic(int width, int height, float view_height) {
  CAOA_CHECK(view_height > 0.0f && std::isfinite(view_height)) << view_height;
  Camera camera(Projection::kOrthographic, width, height);
  camera.view_height_ = view_height;
  return camera;
}

void Camera::LookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                    const Eigen::Vector3f& up) {
  Eigen::Vector3f forward = target - eye;
  CAOA_CHECK(forward.allFinite() && forward.norm() > 0.0f) << "LookAt needs eye != target";
  forward.normalize();
  Eigen::Vector3f right = forward.cross(up);
  if (!(right.norm() > 1e-6f * up.norm())) right = forward.cross(LeastAlignedAxis(forward));
  right.normalize();
  rotation_.row(0) = right.transpose();
  rotation_.row(1) = right.cross(forward).transpose();
  rotation_.row(2) = -forward.transpose();
  eye_ = eye;
}

void Camera::set_near_distance(float distance) {
  CAOA_CHECK(distance > 0.0f && std::isfinite(distance)) << distance;
  near_distance_ = distance;
}

float Camera::PixelsPerUnit() const {
  if (projection_ == Projection::kOrthographic) return height_ / view_height_;
  return 0.5f * height_ / std::tan(0.5f * vertical_fov_deg_ * kDegreesToRadians);
}

bool Camera::Project(const Eigen::Vector3f& world, Eigen::Vector2f* pixel, float* depth) const {
  const Eigen::Vector3f point = ToCamera(world);
  const float w = -point.z();
  if (!(w >= near_distance_)) return false;
  const float scale =
      projection_ == Projection::kPerspective ? PixelsPerUnit() / w : PixelsPerUnit();
  if (pixel != nullptr) {
    *pixel = Eigen::Vector2f(0.5f * width_ + scale * point.x(), 0.5f * height_ - scale * point.y());
  }
  if (depth != nullptr) *depth = w;
  return true;
}

Camera Camera::Scaled(int factor) const {
  CAOA_CHECK_GE(factor, 1);
  Camera scaled = *this;
  scaled.width_ = width_ * factor;
  scaled.height_ = height_ * factor;
  CAOA_CHECK(static_cast<long long>(scaled.width_) * scaled.height_ <= Image::kMaxPixels)
      << "camera too large";
  return scaled;
}

// Distance (backwards from the box centre) at which a perspective camera, shifted sideways
// optimally, just fits corners at sideways coordinates `sideways` and coordinates `towards_eye`
// along the view axis: the least D with |sideways - offset| <= tan_half_fov * (D - towards_eye)
// for all corners and some offset.
float FitPerspectiveDistance(const std::array<float, 8>& sideways,
                             const std::array<float, 8>& towards_eye, float tan_half_fov) {
  float positive = -std::numeric_limits<float>::infinity(), negative = positive;
  for (int i = 0; i < 8; ++i) {
    positive = std::max(positive, sideways[i] + tan_half_fov * towards_eye[i]);
    negative = std::max(negative, -sideways[i] + tan_half_fov * towards_eye[i]);
  }
  return 0.5f * (positive + negative) / tan_half_fov;
}

// Sideways shift of a perspective camera at `distance` that centres the corners' projection
// (their extreme slopes (sideways - offset) / (distance - towards_eye) cancel), by bisection:
// the sum of the extreme slopes decreases as the offset grows.
float CenteringOffset(const std::array<float, 8>& sideways, const std::array<float, 8>& towards_eye,
                      float distance) {
  const auto slope_sum = [&](float offset) {
    float low = std::numeric_limits<float>::infinity(), high = -low;
    for (int i = 0; i < 8; ++i) {
      const float slope = (sideways[i] - offset) / (distance - towards_eye[i]);
      low = std::min(low, slope);
      high = std::max(high, slope);
    }
    return low + high;
  };
  float low = *std::min_element(sideways.begin(), sideways.end());
  float high = *std::max_element(sideways.begin(), sideways.end());
  for (int iteration = 0; iteration < 40; ++iteration) {
    const float middle = 0.5f * (low + high);
    (slope_sum(middle) > 0.0f ? low : high) = middle;
  }
  return 0.5f * (low + high);
}

Camera AutoFrame(const Aabb& box, float azimuth_deg, float elevation_deg, int width, int height,
                 const FramingOptions& options) {
  CAOA_CHECK(!box.IsEmpty()) << "cannot frame an empty box";
  CAOA_CHECK(options.up.norm() > 0.0f && options.margin > 0.0f);
  const Eigen::Vector3f up = options.up.normalized();
  const Eigen::Vector3f axis = LeastAlignedAxis(up);
  const Eigen::Vector3f h1 = (axis - axis.dot(up) * up).normalized();
  const Eigen::Vector3f h2 = up.cross(h1);
  const float azimuth = azimuth_deg * kDegreesToRadians;
  const float elevation = elevation_deg * kDegreesToRadians;
  const Eigen::Vector3f horizontal = std::cos(azimuth) * h1 + std::sin(azimuth) * h2;
  // `backward` points from the box to the eye; `image_up` is world up tilted with the view, so it
  // stays well defined (and follows the azimuth) when looking straight down or up.
  const Eigen::Vector3f backward = std::cos(elevation) * horizontal + std::sin(elevation) * up;
  const Eigen::Vector3f image_up = -std::sin(elevation) * horizontal + std::cos(elevation) * up;
  const Eigen::Vector3f right = (-backward).cross(image_up).normalized();

  const Eigen::Vector3f center = box.Center();
  const float diagonal = std::max(box.Extent().norm(), 1e-6f);
  std::array<float, 8> x, y, z;
  const std::array<Eigen::Vector3f, 8> corners = BoxCorners(box);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f offset = corners[i] - center;
    x[i] = offset.dot(right);
    y[i] = offset.dot(image_up);
    z[i] = offset.dot(backward);
  }
  const float nearest = *std::max_element(z.begin(), z.end());
  const bool perspective = options.projection == Projection::kPerspective;
  Camera camera = Camera::Perspective(width, height, options.vertical_fov_deg);
  float offset_x = 0.0f, offset_y = 0.0f, distance = 0.0f;
  if (perspective) {
    const float tan_vertical =
        std::tan(0.5f * options.vertical_fov_deg * kDegreesToRadians) / options.margin;
    distance = std::max({FitPerspectiveDistance(x, z, tan_vertical * width / height),
                         FitPerspectiveDistance(y, z, tan_vertical), nearest + 0.05f * diagonal});
    offset_x = CenteringOffset(x, z, distance);
    offset_y = CenteringOffset(y, z, distance);
  } else {
    const auto [min_x, max_x] = std::minmax_element(x.begin(), x.end());
    const auto [min_y, max_y] = std::minmax_element(y.begin(), y.end());
    offset_x = 0.5f * (*min_x + *max_x);
    offset_y = 0.5f * (*min_y + *max_y);
    const float view_height =
        options.margin * std::max(*max_y - *min_y, (*max_x - *min_x) * height / width);
    camera = Camera::Orthographic(width, height, std::max(view_height, 1e-6f));
    distance = nearest + diagonal;
  }
  const Eigen::Vector3f eye = center + offset_x * right + offset_y * image_up + distance * backward;
  camera.LookAt(eye, eye - backward, image_up);
  camera.set_near_distance(std::min(1e-3f * distance, 0.5f * (distance - nearest)));
  return camera;
}

// ---------------------------------------------------------------------------------------------
// RenderScene

std::array<Eigen::Vector3f, 8> BoxCorners(const Aabb& box) {
  std::array<Eigen::Vector3f, 8> corners;
  for (int i = 0; i < 8; ++i) {
    corners[i] =
        Eigen::Vector3f((i & 1) ? box.max.x() : box.min.x(), (i & 2) ? box.max.y() : box.min.y(),
                        (i & 4) ? box.max.z() : box.min.z());
  }
  return corners;
}

RenderScene::MeshItem& RenderScene::AddMeshGeometry(const TriangleMesh& mesh) {
  MeshItem& item = meshes_.emplace_back();
  item.vertices = mesh.vertices;
  item.faces = mesh.faces;
  return item;
}

void RenderScene::AddMesh(const TriangleMesh& mesh, Rgb color) {
  mesh.Check();
  AddMeshGeometry(mesh).color = UnitColor(color);
}

void RenderScene::AddMeshWithVertexColors(const TriangleMesh& mesh) {
  mesh.Check();
  CAOA_CHECK(!mesh.vertex_colors.empty() || mesh.vertices.empty()) << "mesh has no vertex colours";
  AddMeshGeometry(mesh).vertex_colors = mesh.vertex_colors;
}

void RenderScene::AddMeshWithFaceColors(const TriangleMesh& mesh,
                                        const std::vector<Rgb>& face_colors) {
  mesh.Check();
  CAOA_CHECK_EQ(face_colors.size(), mesh.faces.size());
  MeshItem& item = AddMeshGeometry(mesh);
  item.face_colors.reserve(face_colors.size());
  for (Rgb color : face_colors) item.face_colors.push_back(UnitColor(color));
}

void RenderScene::AddPoints(const std::vector<Eigen::Vector3f>& points, Rgb color,
                            float radius_px) {
  AddPoints(points, std::vector<Rgb>(points.empty() ? 0 : 1, color), radius_px);
}

void RenderScene::AddPoints(const std::vector<Eigen::Vector3f>& points,
                            const std::vector<Rgb>& colors, float radius_px) {
  CAOA_CHECK(colors.size() == points.size() || (colors.size() == 1 && !points.empty()))
      << colors.size() << " colours for " << points.size() << " points";
  CAOA_CHECK(radius_px >= 0.0f) << radius_px;
  for (const Eigen::Vector3f& point : points) CAOA_CHECK(point.allFinite()) << "non-finite point";
  if (points.empty()) return;
  point_sets_.push_back(PointItem{points, colors, radius_px});
}

void RenderScene::AddPointCloud(const PointCloud& cloud, Rgb color, float radius_px) {
  cloud.Check();
  if (!cloud.HasColors()) {
    AddPoints(cloud.points, color, radius_px);
    return;
  }
  std::vector<Rgb> colors;
  colors.reserve(cloud.size());
  for (const Eigen::Vector3f& c : cloud.colors) colors.push_back(RgbFromUnit(c.x(), c.y(), c.z()));
  AddPoints(cloud.points, colors, radius_px);
}

void RenderScene::AddLine(const Eigen::Vector3f& from, const Eigen::Vector3f& to, Rgb color,
                          float thickness_px) {
  CAOA_CHECK(from.allFinite() && to.allFinite()) << "non-finite line end";
  lines_.push_back(LineItem{from, to, color, thickness_px});
}

void RenderScene::AddBox(const Aabb& box, Rgb color, float thickness_px) {
  CAOA_CHECK(!box.IsEmpty()) << "empty box";
  AddBox(BoxCorners(box), color, thickness_px);
}

void RenderScene::AddBox(const Eigen::Matrix4d& world_from_unit_cube, Rgb color,
                         float thickness_px) {
  std::array<Eigen::Vector3f, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector4d unit((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1, 1);
    corners[i] = (world_from_unit_cube * unit).head<3>().cast<float>();
  }
  AddBox(corners, color, thickness_px);
}

void RenderScene::AddBox(const std::array<Eigen::Vector3f, 8>& corners, Rgb color,
                         float thickness_px) {
  // Corners i and i | bit share an edge along the axis of `bit`.
  for (int i = 0; i < 8; ++i) {
    for (int bit : {1, 2, 4}) {
      if ((i & bit) == 0) AddLine(corners[i], corners[i | bit], color, thickness_px);
    }
  }
}

Aabb RenderScene::Bounds() const {
  Aabb bounds;
  for (const MeshItem& mesh : meshes_) {
    for (const Eigen::Vector3f& vertex : mesh.vertices) bounds.Extend(vertex);
  }
  for (const PointItem& set : point_sets_) {
    for (const Eigen::Vector3f& point : set.points) bounds.Extend(point);
  }
  for (const LineItem& line : lines_) {
    bounds.Extend(line.from);
    bounds.Extend(line.to);
  }
  return bounds;
}

size_t RenderScene::NumTriangles() const {
  size_t count = 0;
  for (const MeshItem& mesh : meshes_) count += mesh.faces.size();
  return count;
}

size_t RenderScene::NumPoints() const {
  size_t count = 0;
  for (const PointItem& set : point_sets_) count += set.points.size();
  return count;
}

Image RenderScene::Render(const Camera& camera, const RenderOptions& options) const {
  CAOA_CHECK(options.supersample >= 1 && options.supersample <= 4) << options.supersample;
  CAOA_CHECK(options.light_direction.norm() > 0.0f) << "zero light direction";
  const int factor = options.supersample;
  const Camera target = camera.Scaled(factor);
  const Projector projector(target);
  Framebuffer framebuffer(target.width(), target.height(), background_);
  const ShadingModel shading{options.shading, std::clamp(options.ambient, 0.0f, 1.0f),
                             options.light_direction.normalized()};

  for (const MeshItem& mesh : meshes_) {
    MeshColoring coloring;
    if (!mesh.vertex_colors.empty()) coloring.vertex_colors = &mesh.vertex_colors;
    if (!mesh.face_colors.empty()) coloring.face_colors = &mesh.face_colors;
    coloring.uniform = mesh.color;
    DrawTriangles(mesh.vertices, mesh.faces, coloring, target, projector, shading, &framebuffer);
  }
  for (const PointItem& set : point_sets_) {
    DrawPoints(set.points, set.colors, set.radius_px * factor, target, projector, &framebuffer);
  }
  for (const LineItem& line : lines_) {
    DrawSegment(line.from, line.to, line.color, line.thickness_px * factor, options.line_depth_bias,
                target, projector, &framebuffer);
  }
  return framebuffer.TakeColor().Downsampled(factor);
}

}  // namespace caoa
