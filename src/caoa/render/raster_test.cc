#include "caoa/render/raster.h"

#include <gtest/gtest.h>

#include <cmath>

#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

RenderOptions ExactOptions() {
  RenderOptions options;
  options.supersample = 1;
  options.shading = false;
  return options;
}

// An orthographic 100 x 100 camera on +Z looking at the origin, 25 pixels per unit.
Camera FrontOrthographic() {
  Camera camera = Camera::Orthographic(100, 100, 4.0f);
  camera.LookAt(Eigen::Vector3f(0, 0, 5), Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY());
  return camera;
}

TriangleMesh Quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                  const Eigen::Vector3f& d) {
  TriangleMesh mesh;
  mesh.vertices = {a, b, c, d};
  mesh.faces = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  return mesh;
}

TriangleMesh UnitSquare(float z = 0.0f) {
  return Quad(Eigen::Vector3f(0, 0, z), Eigen::Vector3f(1, 0, z), Eigen::Vector3f(1, 1, z),
              Eigen::Vector3f(0, 1, z));
}

// Pixels of `color` lie exactly in [x_begin, x_end) x [y_begin, y_end).
void ExpectColorExactlyIn(const Image& image, Rgb color, int x_begin, int x_end, int y_begin,
                          int y_end) {
  int mismatches = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const bool inside = x >= x_begin && x < x_end && y >= y_begin && y < y_end;
      if ((image(x, y) == color) != inside) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(Camera, LookAtBuildsAnOrthonormalFrame) {
  Camera camera = Camera::Perspective(64, 48, 60.0f);
  camera.LookAt(Eigen::Vector3f(3, -2, 1), Eigen::Vector3f(0, 1, 0.5f), Eigen::Vector3f::UnitZ());
  const Eigen::Vector3f right = camera.right(), up = camera.up(), forward = camera.forward();
  EXPECT_NEAR(right.norm(), 1.0f, 1e-5f);
  EXPECT_NEAR(up.norm(), 1.0f, 1e-5f);
  EXPECT_NEAR(right.dot(up), 0.0f, 1e-5f);
  EXPECT_NEAR(right.dot(forward), 0.0f, 1e-5f);
  EXPECT_GT(up.z(), 0.0f);  // The image's up follows the requested up.
  Eigen::Vector2f pixel;
  float depth = 0.0f;
  ASSERT_TRUE(camera.Project(Eigen::Vector3f(0, 1, 0.5f), &pixel, &depth));
  EXPECT_NEAR(pixel.x(), 32.0f, 1e-3f);
  EXPECT_NEAR(pixel.y(), 24.0f, 1e-3f);
  EXPECT_NEAR(depth, std::sqrt(9.0f + 9.0f + 0.25f), 1e-4f);
  EXPECT_FALSE(camera.Project(Eigen::Vector3f(6, -5, 1.5f), &pixel));  // Behind the eye.
  // Looking straight along `up` still gives a valid frame.
  camera.LookAt(Eigen::Vector3f(0, 0, 5), Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ());
  EXPECT_TRUE(camera.right().allFinite());
  EXPECT_NEAR(camera.right().norm(), 1.0f, 1e-5f);
  EXPECT_THROW(
      camera.LookAt(Eigen::Vector3f::Ones(), Eigen::Vector3f::Ones(), Eigen::Vector3f::UnitZ()),
      Error);
}

TEST(Raster, OrthographicUnitSquareCoversItsPixels) {
  RenderScene scene(colors::kWhite);
  scene.AddMesh(UnitSquare(), colors::kRed);
  const Image image = scene.Render(FrontOrthographic(), ExactOptions());
  ASSERT_EQ(image.width(), 100);
  ASSERT_EQ(image.height(), 100);
  // x in [0, 1] maps to columns [50, 75); y in [0, 1] to rows [25, 50) (y grows downwards).
  ExpectColorExactlyIn(image, colors::kRed, 50, 75, 25, 50);
}

TEST(Raster, PerspectiveSquareProjectsByFocalLength) {
  Camera camera = Camera::Perspective(100, 100, 90.0f);  // Focal length 50 pixels.
  camera.LookAt(Eigen::Vector3f::Zero(), Eigen::Vector3f(0, 0, -1), Eigen::Vector3f::UnitY());
  RenderScene scene;
  scene.AddMesh(Quad(Eigen::Vector3f(-1, -1, -5), Eigen::Vector3f(1, -1, -5),
                     Eigen::Vector3f(1, 1, -5), Eigen::Vector3f(-1, 1, -5)),
                colors::kBlue);
  // At depth 5 the square's half size 1 is 10 pixels: columns and rows [40, 60).
  ExpectColorExactlyIn(scene.Render(camera, ExactOptions()), colors::kBlue, 40, 60, 40, 60);
}

TEST(Raster, FanTriangulationIsWatertight) {
  // 24 thin triangles around an off-centre point: shared edges must neither leave gaps nor
  // spill over, so exactly the square's 25 x 25 pixels are drawn.
  TriangleMesh fan;
  fan.vertices.push_back(Eigen::Vector3f(0.37f, 0.61f, 0.0f));
  const int kSteps = 6;
  for (int side = 0; side < 4; ++side) {
    for (int i = 0; i < kSteps; ++i) {
      const float t = static_cast<float>(i) / kSteps;
      const Eigen::Vector3f corners[4] = {{t, 0, 0}, {1, t, 0}, {1 - t, 1, 0}, {0, 1 - t, 0}};
      fan.vertices.push_back(corners[side]);
    }
  }
  const int ring = 4 * kSteps;
  for (int i = 0; i < ring; ++i) fan.faces.push_back(Eigen::Vector3i(0, 1 + i, 1 + (i + 1) % ring));
  RenderScene scene;
  scene.AddMesh(fan, colors::kRed);
  ExpectColorExactlyIn(scene.Render(FrontOrthographic(), ExactOptions()), colors::kRed, 50, 75, 25,
                       50);
}

TEST(Raster, EdgesThroughPixelCentresAreDrawnExactlyOnce) {
  // Shifted by half a pixel, the square's edges and its diagonal pass through pixel centres. The
  // tie rule must give each such pixel to exactly one triangle: none may be missed (a gap) and
  // none drawn by both, which shows as a dependence on the drawing order at equal depth.
  const float shift = 0.02f;  // Half a pixel at 25 pixels per unit.
  const TriangleMesh square =
      Quad(Eigen::Vector3f(shift, shift, 0), Eigen::Vector3f(1 + shift, shift, 0),
           Eigen::Vector3f(1 + shift, 1 + shift, 0), Eigen::Vector3f(shift, 1 + shift, 0));
  TriangleMesh reversed = square;
  std::swap(reversed.faces[0], reversed.faces[1]);
  RenderScene forward_order, reverse_order;
  forward_order.AddMeshWithFaceColors(square, {colors::kRed, colors::kBlue});
  reverse_order.AddMeshWithFaceColors(reversed, {colors::kBlue, colors::kRed});
  const Image a = forward_order.Render(FrontOrthographic(), ExactOptions());
  const Image b = reverse_order.Render(FrontOrthographic(), ExactOptions());
  EXPECT_EQ(a, b);
  EXPECT_EQ(CountPixelsNotEqual(a, colors::kWhite), 625);
  // The diagonal between the corners (which belong to neighbouring squares of a tiling).
  for (int k = 1; k < 25; ++k) EXPECT_NE(a.At(50 + k, 49 - k), colors::kWhite) << k;
}

TEST(Raster, NearerTriangleWinsRegardlessOfOrder) {
  const TriangleMesh near_square = UnitSquare(1.0f);
  const TriangleMesh far_square =
      Quad(Eigen::Vector3f(-0.5f, -0.5f, -1), Eigen::Vector3f(2, -0.5f, -1),
           Eigen::Vector3f(2, 2, -1), Eigen::Vector3f(-0.5f, 2, -1));
  for (const Camera& camera : {FrontOrthographic(), [] {
                                 Camera perspective = Camera::Perspective(100, 100, 60.0f);
                                 perspective.LookAt(Eigen::Vector3f(0.3f, 0.4f, 5),
                                                    Eigen::Vector3f(0.5f, 0.5f, 0),
                                                    Eigen::Vector3f::UnitY());
                                 return perspective;
                               }()}) {
    RenderScene near_first, far_first;
    near_first.AddMesh(near_square, colors::kRed);
    near_first.AddMesh(far_square, colors::kBlue);
    far_first.AddMesh(far_square, colors::kBlue);
    far_first.AddMesh(near_square, colors::kRed);
    const Image a = near_first.Render(camera, ExactOptions());
    const Image b = far_first.Render(camera, ExactOptions());
    EXPECT_EQ(a, b);
    Eigen::Vector2f center;
    ASSERT_TRUE(camera.Project(Eigen::Vector3f(0.5f, 0.5f, 1.0f), &center));
    EXPECT_EQ(a.At(static_cast<int>(center.x()), static_cast<int>(center.y())), colors::kRed);
    Eigen::Vector2f far_only;
    ASSERT_TRUE(camera.Project(Eigen::Vector3f(1.8f, -0.3f, -1.0f), &far_only));
    EXPECT_EQ(a.At(static_cast<int>(far_only.x()), static_cast<int>(far_only.y())), colors::kBlue);
  }
}

TEST(Raster, VertexColorsInterpolate) {
  TriangleMesh triangle;
  triangle.vertices = {Eigen::Vector3f(-1.8f, -1.8f, 0), Eigen::Vector3f(1.8f, -1.8f, 0),
                       Eigen::Vector3f(0, 1.8f, 0)};
  triangle.faces = {Eigen::Vector3i(0, 1, 2)};
  triangle.vertex_colors = {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 1, 0),
                            Eigen::Vector3f(0, 0, 1)};
  RenderScene scene;
  scene.AddMeshWithVertexColors(triangle);
  const Camera camera = FrontOrthographic();
  const Image image = scene.Render(camera, ExactOptions());
  const auto pixel_at = [&](const Eigen::Vector3f& point) {
    Eigen::Vector2f pixel;
    EXPECT_TRUE(camera.Project(point, &pixel));
    return image.At(static_cast<int>(pixel.x()), static_cast<int>(pixel.y()));
  };
  const Rgb near_red = pixel_at(Eigen::Vector3f(-1.6f, -1.7f, 0));
  EXPECT_GT(near_red.r, 200);
  EXPECT_LT(near_red.g + near_red.b, 55);
  const Rgb near_green = pixel_at(Eigen::Vector3f(1.6f, -1.7f, 0));
  EXPECT_GT(near_green.g, 200);
  const Rgb near_blue = pixel_at(Eigen::Vector3f(0, 1.6f, 0));
  EXPECT_GT(near_blue.b, 200);
  const Rgb centre = pixel_at(Eigen::Vector3f(0, -0.6f, 0));  // The centroid.
  EXPECT_NEAR(centre.r, 85, 8);
  EXPECT_NEAR(centre.g, 85, 8);
  EXPECT_NEAR(centre.b, 85, 8);
}

TEST(Raster, InterpolationIsPerspectiveCorrect) {
  // A floor strip from depth 1 (black) to depth 3 (white) seen by a camera looking down -Z: the
  // screen midpoint of its projection is at 1/w = (1 + 1/3) / 2, i.e. depth 1.5, a quarter of the
  // way along, so it must be a quarter grey (screen-linear interpolation would give half).
  TriangleMesh strip = Quad(Eigen::Vector3f(-0.2f, -1, -1), Eigen::Vector3f(0.2f, -1, -1),
                            Eigen::Vector3f(0.2f, -1, -3), Eigen::Vector3f(-0.2f, -1, -3));
  strip.vertex_colors = {Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones(),
                         Eigen::Vector3f::Ones()};
  RenderScene scene;
  scene.AddMeshWithVertexColors(strip);
  Camera camera = Camera::Perspective(200, 200, 90.0f);
  camera.LookAt(Eigen::Vector3f::Zero(), Eigen::Vector3f(0, 0, -1), Eigen::Vector3f::UnitY());
  const Image image = scene.Render(camera, ExactOptions());
  Eigen::Vector2f near_pixel, far_pixel;
  ASSERT_TRUE(camera.Project(Eigen::Vector3f(0, -1, -1), &near_pixel));
  ASSERT_TRUE(camera.Project(Eigen::Vector3f(0, -1, -3), &far_pixel));
  const int middle_row = static_cast<int>(0.5f * (near_pixel.y() + far_pixel.y()));
  EXPECT_NEAR(image.At(100, middle_row).r, 64, 8);
}

TEST(Raster, NearPlaneClipsGeometryBehindTheCamera) {
  // A large floor that extends behind the camera: only the part in front is drawn, below the
  // horizon; nothing above it.
  RenderScene scene;
  scene.AddMesh(Quad(Eigen::Vector3f(-50, -1, 50), Eigen::Vector3f(50, -1, 50),
                     Eigen::Vector3f(50, -1, -50), Eigen::Vector3f(-50, -1, -50)),
                colors::kGreen);
  Camera camera = Camera::Perspective(120, 80, 60.0f);
  camera.LookAt(Eigen::Vector3f::Zero(), Eigen::Vector3f(0, 0, -1), Eigen::Vector3f::UnitY());
  const Image image = scene.Render(camera, ExactOptions());
  for (int x = 0; x < 120; ++x) {
    EXPECT_EQ(image.At(x, 79), colors::kGreen) << x;
    EXPECT_EQ(image.At(x, 30), colors::kWhite) << x;
  }
  // The far edge at depth 50 is 1/50 of the focal length below the centre.
  EXPECT_GT(CountPixelsNotEqual(image, colors::kWhite), 120 * 38);
}

TEST(Raster, ShadingIsLambertianAndTwoSided) {
  TriangleMesh front = UnitSquare();
  TriangleMesh back = front;
  std::swap(back.faces[0][1], back.faces[0][2]);
  std::swap(back.faces[1][1], back.faces[1][2]);
  RenderOptions options = ExactOptions();
  options.shading = true;
  options.light_direction = Eigen::Vector3f(0, 0, 1);  // Head-on.
  options.ambient = 0.2f;
  const auto render = [&](const TriangleMesh& mesh) {
    RenderScene scene;
    scene.AddMesh(mesh, Rgb(200, 200, 200));
    return scene.Render(FrontOrthographic(), options).At(60, 40);
  };
  EXPECT_EQ(render(front), Rgb(200, 200, 200));
  EXPECT_EQ(render(back), Rgb(200, 200, 200));
  options.light_direction = Eigen::Vector3f(1, 0, 1);  // 45 degrees: 0.2 + 0.8 * cos 45.
  const int expected = static_cast<int>(std::lround(200 * (0.2 + 0.8 * M_SQRT1_2)));
  EXPECT_NEAR(render(front).r, expected, 1);
}

TEST(Raster, PointsDrawWhereProjectedAndAreOccluded) {
  const Camera camera = FrontOrthographic();
  RenderScene scene;
  scene.AddPoints({Eigen::Vector3f(-1, -1, 0)}, colors::kBlack, 0.0f);
  scene.AddPoints({Eigen::Vector3f(-1, 1, 0)}, std::vector<Rgb>{colors::kBlue}, 3.0f);
  const Image image = scene.Render(camera, ExactOptions());
  // (-1, -1) is at pixel (25, 75); radius 0 draws exactly one pixel.
  EXPECT_EQ(image.At(25, 75), colors::kBlack);
  EXPECT_EQ(image.At(24, 75), colors::kWhite);
  // (-1, 1) is at the pixel corner (25, 25): radius 3 covers the 32 pixels whose centres are
  // within 3 of it.
  int blue = 0;
  for (Rgb pixel : image.pixels()) blue += pixel == colors::kBlue;
  EXPECT_EQ(blue, 32);
  EXPECT_EQ(image.At(24, 24), colors::kBlue);
  EXPECT_EQ(image.At(25, 25), colors::kBlue);

  RenderScene occluded;
  occluded.AddMesh(UnitSquare(1.0f), colors::kRed);
  occluded.AddPoints({Eigen::Vector3f(0.5f, 0.5f, 0)}, colors::kBlack, 2.0f);
  occluded.AddPoints({Eigen::Vector3f(0.5f, 0.5f, 9)}, colors::kBlack, 2.0f);  // Behind the eye.
  EXPECT_EQ(CountPixelsNotEqual(occluded.Render(camera, ExactOptions()), colors::kWhite), 625);

  PointCloud cloud;
  cloud.points = {Eigen::Vector3f(1, 1, 0)};
  cloud.colors = {Eigen::Vector3f(0, 1, 0)};
  RenderScene coloured;
  coloured.AddPointCloud(cloud, colors::kBlack, 1.0f);
  EXPECT_EQ(coloured.Render(camera, ExactOptions()).At(75, 25), Rgb(0, 255, 0));
}

TEST(Raster, LinesDrawWhereProjected) {
  const Camera camera = FrontOrthographic();
  RenderScene scene;
  scene.AddLine(Eigen::Vector3f(-1, 0.02f, 0), Eigen::Vector3f(1, 0.02f, 0), colors::kBlack, 1.0f);
  const Image image = scene.Render(camera, ExactOptions());
  // y = 0.02 is row 49.5: one row, columns 25..75.
  for (int x = 26; x < 75; ++x) EXPECT_EQ(image.At(x, 49), colors::kBlack) << x;
  EXPECT_EQ(image.At(50, 48), colors::kWhite);
  EXPECT_EQ(image.At(50, 50), colors::kWhite);
  EXPECT_EQ(image.At(10, 49), colors::kWhite);

  // A line behind a nearer surface is hidden; one in front shows; a line lying on the surface
  // wins thanks to the depth bias.
  RenderScene layered;
  layered.AddMesh(UnitSquare(0.0f), colors::kRed);
  layered.AddLine(Eigen::Vector3f(0.1f, 0.3f, -1), Eigen::Vector3f(0.9f, 0.3f, -1), colors::kBlue,
                  1.0f);
  layered.AddLine(Eigen::Vector3f(0.1f, 0.6f, 1), Eigen::Vector3f(0.9f, 0.6f, 1), colors::kBlack,
                  1.0f);
  layered.AddLine(Eigen::Vector3f(0.1f, 0.8f, 0), Eigen::Vector3f(0.9f, 0.8f, 0), colors::kGreen,
                  1.0f);
  const Image layers = layered.Render(camera, ExactOptions());
  int blue = 0;
  for (Rgb pixel : layers.pixels()) blue += pixel == colors::kBlue;
  EXPECT_EQ(blue, 0);
  EXPECT_EQ(layers.At(62, 35), colors::kBlack);  // y = 0.6 -> row 35.
  EXPECT_EQ(layers.At(62, 30), colors::kGreen);  // y = 0.8 -> row 30.
}

TEST(Raster, BoxVariantsAgree) {
  const Aabb box = Aabb::FromCenterHalfExtent(Eigen::Vector3f(0.2f, -0.1f, 0.3f),
                                              Eigen::Vector3f(0.5f, 0.7f, 0.4f));
  const Pose9 pose(Eigen::Vector3d(0.2, -0.1, 0.3), Eigen::Quaterniond::Identity(),
                   Eigen::Vector3d(0.5, 0.7, 0.4));
  Camera camera = Camera::Perspective(120, 90, 50.0f);
  camera.LookAt(Eigen::Vector3f(2, 1.5f, 3), Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY());
  RenderScene from_aabb, from_matrix;
  from_aabb.AddBox(box, colors::kBlack, 2.0f);
  from_matrix.AddBox(pose.Matrix(), colors::kBlack, 2.0f);
  EXPECT_EQ(from_aabb.NumLines(), 12u);
  const Image a = from_aabb.Render(camera, ExactOptions());
  const Image b = from_matrix.Render(camera, ExactOptions());
  // The corners agree up to float rounding, which may move a pixel or two.
  int differing = 0;
  for (size_t i = 0; i < a.pixels().size(); ++i) differing += a.pixels()[i] != b.pixels()[i];
  EXPECT_LE(differing, 4);
  EXPECT_GT(CountPixelsNotEqual(a, colors::kWhite), 300);
  // Every projected corner is on the drawing.
  for (const Eigen::Vector3f& corner : BoxCorners(box)) {
    Eigen::Vector2f pixel;
    ASSERT_TRUE(camera.Project(corner, &pixel));
    EXPECT_EQ(a.At(static_cast<int>(pixel.x()), static_cast<int>(pixel.y())), colors::kBlack);
  }
  EXPECT_EQ(a.At(60, 45), colors::kWhite);  // The middle of the box is empty (wireframe).
}

TEST(Raster, AutoFrameKeepsTheBoxInView) {
  const Aabb box =
      Aabb::FromCenterHalfExtent(Eigen::Vector3f(3, -1, 0.5f), Eigen::Vector3f(4, 1.5f, 0.5f));
  for (Projection projection : {Projection::kPerspective, Projection::kOrthographic}) {
    for (float azimuth : {0.0f, 35.0f, 130.0f, 270.0f}) {
      for (float elevation : {-20.0f, 0.0f, 30.0f, 90.0f}) {
        FramingOptions options;
        options.projection = projection;
        const Camera camera = AutoFrame(box, azimuth, elevation, 160, 120, options);
        float min_x = 1e9f, max_x = -1e9f, min_y = 1e9f, max_y = -1e9f;
        for (const Eigen::Vector3f& corner : BoxCorners(box)) {
          Eigen::Vector2f pixel;
          ASSERT_TRUE(camera.Project(corner, &pixel)) << azimuth << " " << elevation;
          min_x = std::min(min_x, pixel.x());
          max_x = std::max(max_x, pixel.x());
          min_y = std::min(min_y, pixel.y());
          max_y = std::max(max_y, pixel.y());
        }
        EXPECT_GE(min_x, 0.0f);
        EXPECT_LE(max_x, 160.0f);
        EXPECT_GE(min_y, 0.0f);
        EXPECT_LE(max_y, 120.0f);
        // Tight and centred: the box fills 1 / margin of the width or of the height.
        EXPECT_NEAR(std::max((max_x - min_x) / 160.0f, (max_y - min_y) / 120.0f),
                    1.0f / options.margin, 1e-3f)
            << azimuth << " " << elevation;
        EXPECT_NEAR(min_x + max_x, 160.0f, 0.1f);
        EXPECT_NEAR(min_y + max_y, 120.0f, 0.1f);
      }
    }
  }
  // Azimuth 0, elevation 0 with +Z up looks from +X towards -X.
  const Camera side = AutoFrame(box, 0.0f, 0.0f, 160, 120);
  EXPECT_TRUE(side.forward().isApprox(Eigen::Vector3f(-1, 0, 0), 1e-5f));
  EXPECT_GT(side.eye().x(), box.max.x());
  // A top view keeps the far side at the top of the image.
  const Camera top = AutoFrame(box, 0.0f, 90.0f, 160, 120);
  EXPECT_TRUE(top.forward().isApprox(Eigen::Vector3f(0, 0, -1), 1e-5f));
  EXPECT_TRUE(top.up().isApprox(Eigen::Vector3f(-1, 0, 0), 1e-5f));
  EXPECT_THROW(AutoFrame(Aabb(), 0.0f, 0.0f, 10, 10), Error);
}

TEST(Raster, SupersamplingSmoothsEdgesAndKeepsTheSize) {
  TriangleMesh triangle;
  triangle.vertices = {Eigen::Vector3f(-1.5f, -1.3f, 0), Eigen::Vector3f(1.7f, -0.9f, 0),
                       Eigen::Vector3f(0.1f, 1.6f, 0)};
  triangle.faces = {Eigen::Vector3i(0, 1, 2)};
  RenderScene scene(colors::kWhite);
  scene.AddMesh(triangle, colors::kBlack);
  RenderOptions options = ExactOptions();
  options.supersample = 3;
  const Image image = scene.Render(FrontOrthographic(), options);
  EXPECT_EQ(image.width(), 100);
  EXPECT_EQ(image.height(), 100);
  int partial = 0;
  for (Rgb pixel : image.pixels()) partial += pixel != colors::kWhite && pixel != colors::kBlack;
  EXPECT_GT(partial, 100);  // Edge pixels are mixed.
  options.supersample = 5;
  EXPECT_THROW(scene.Render(FrontOrthographic(), options), Error);
}

TEST(Raster, SceneBookkeepingAndErrors) {
  RenderScene scene;
  EXPECT_TRUE(scene.Bounds().IsEmpty());
  scene.AddMesh(UnitSquare(), colors::kRed);
  scene.AddPoints({Eigen::Vector3f(-2, 0, 0)}, colors::kBlack);
  scene.AddLine(Eigen::Vector3f(0, 0, 3), Eigen::Vector3f(0, 0, 4), colors::kBlack);
  EXPECT_EQ(scene.NumTriangles(), 2u);
  EXPECT_EQ(scene.NumPoints(), 1u);
  const Aabb bounds = scene.Bounds();
  EXPECT_TRUE(bounds.min.isApprox(Eigen::Vector3f(-2, 0, 0)));
  EXPECT_TRUE(bounds.max.isApprox(Eigen::Vector3f(1, 1, 4)));

  EXPECT_THROW(scene.AddMeshWithVertexColors(UnitSquare()), Error);
  EXPECT_THROW(scene.AddMeshWithFaceColors(UnitSquare(), {colors::kRed}), Error);
  TriangleMesh broken = UnitSquare();
  broken.faces.push_back(Eigen::Vector3i(0, 1, 7));
  EXPECT_THROW(scene.AddMesh(broken, colors::kRed), Error);
  EXPECT_THROW(scene.AddPoints({Eigen::Vector3f(0, 0, 0)}, std::vector<Rgb>{}), Error);
  EXPECT_EQ(scene.NumTriangles(), 2u);  // Failed additions add nothing.

  RenderScene faces;
  faces.AddMeshWithFaceColors(UnitSquare(), {colors::kRed, colors::kBlue});
  const Image image = faces.Render(FrontOrthographic(), ExactOptions());
  EXPECT_EQ(image.At(73, 47), colors::kRed);   // Below the diagonal (face 0).
  EXPECT_EQ(image.At(52, 27), colors::kBlue);  // Above it (face 1).
}

}  // namespace
}  // namespace caoa
