// Renders demo figures into a folder and times a large mesh:
//   caoa_render_demo OUTPUT_DIR
// Writes scene.png (meshes, points, boxes), views.png (a montage of three views), bars.png,
// curves.png, font.png and large_mesh.png, and prints render times.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"
#include "caoa/render/color.h"
#include "caoa/render/font.h"
#include "caoa/render/image.h"
#include "caoa/render/montage.h"
#include "caoa/render/plot.h"
#include "caoa/render/raster.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

// An axis-aligned box as 12 triangles.
TriangleMesh BoxMesh(const Aabb& box) {
  TriangleMesh mesh;
  const std::array<Eigen::Vector3f, 8> corners = BoxCorners(box);
  mesh.vertices.assign(corners.begin(), corners.end());
  // Two triangles per face; corner index bits are (x, y, z).
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& quad : quads) {
    mesh.faces.push_back(Eigen::Vector3i(quad[0], quad[1], quad[2]));
    mesh.faces.push_back(Eigen::Vector3i(quad[0], quad[2], quad[3]));
  }
  return mesh;
}

// A chair-like CAD stand-in (seat, back, four legs), +Z up, standing on z = 0.
TriangleMesh ChairMesh(const Eigen::Vector3f& origin) {
  TriangleMesh chair;
  const auto add = [&](Eigen::Vector3f min, Eigen::Vector3f max) {
    Aabb part;
    part.min = origin + min;
    part.max = origin + max;
    chair.Append(BoxMesh(part));
  };
  add({0, 0, 0.45f}, {0.5f, 0.5f, 0.52f});
  add({0, 0.44f, 0.52f}, {0.5f, 0.5f, 1.0f});
  for (float x : {0.0f, 0.44f}) {
    for (float y : {0.0f, 0.44f}) add({x, y, 0}, {x + 0.06f, y + 0.06f, 0.45f});
  }
  return chair;
}

// A wavy height field with (resolution - 1)^2 * 2 triangles, coloured by height.
TriangleMesh Terrain(int resolution) {
  TriangleMesh mesh;
  for (int j = 0; j < resolution; ++j) {
    for (int i = 0; i < resolution; ++i) {
      const float x = 4.0f * i / (resolution - 1) - 2.0f, y = 4.0f * j / (resolution - 1) - 2.0f;
      const float z = 0.25f * std::sin(3 * x) * std::cos(2 * y) + 0.1f * std::sin(9 * x * y);
      mesh.vertices.push_back(Eigen::Vector3f(x, y, z));
      const Rgb color = ViridisColor((z + 0.35f) / 0.7f);
      mesh.vertex_colors.push_back(Eigen::Vector3f(color.r, color.g, color.b) / 255.0f);
    }
  }
  for (int j = 0; j + 1 < resolution; ++j) {
    for (int i = 0; i + 1 < resolution; ++i) {
      const int a = j * resolution + i, b = a + 1, c = a + resolution, d = c + 1;
      mesh.faces.push_back(Eigen::Vector3i(a, b, d));
      mesh.faces.push_back(Eigen::Vector3i(a, d, c));
    }
  }
  return mesh;
}

RenderScene DemoScene() {
  RenderScene scene(Rgb(250, 250, 250));
  // Floor.
  Aabb floor;
  floor.min = Eigen::Vector3f(-1.5f, -1.5f, -0.02f);
  floor.max = Eigen::Vector3f(2.5f, 2.0f, 0.0f);
  scene.AddMesh(BoxMesh(floor), Rgb(200, 200, 190));
  // A cube with a colour per vertex.
  TriangleMesh cube = BoxMesh(Aabb::FromCenterHalfExtent(Eigen::Vector3f(-0.6f, -0.5f, 0.4f),
                                                         Eigen::Vector3f::Constant(0.4f)));
  for (const Eigen::Vector3f& v : cube.vertices) {
    cube.vertex_colors.push_back((v - Eigen::Vector3f(-1.0f, -0.9f, 0.0f)) / 0.8f);
  }
  scene.AddMeshWithVertexColors(cube);
  // A chair in one colour and its bounding box.
  const TriangleMesh chair = ChairMesh(Eigen::Vector3f(0.6f, -0.4f, 0.0f));
  scene.AddMesh(chair, PaletteColor(0));
  scene.AddBox(Aabb::FromPoints(chair.vertices), PaletteColor(3), 2.0f);
  // A sphere of points coloured by height, and an oriented box around it.
  Rng rng(3);
  PointCloud sphere;
  for (int i = 0; i < 4000; ++i) {
    Eigen::Vector3f direction(rng.Normal(), rng.Normal(), rng.Normal());
    direction.normalize();
    sphere.points.push_back(Eigen::Vector3f(0.3f, 1.1f, 0.5f) + 0.45f * direction);
    const Rgb color = ViridisColor(0.5f * (direction.z() + 1.0f));
    sphere.colors.push_back(Eigen::Vector3f(color.r, color.g, color.b) / 255.0f);
  }
  scene.AddPointCloud(sphere, colors::kBlack, 1.5f);
  const Pose9 box_pose(Eigen::Vector3d(0.3, 1.1, 0.5),
                       Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(0.5, 0.5, 0.5));
  scene.AddBox(box_pose.Matrix(), PaletteColor(2), 2.0f);
  // World axes.
  scene.AddLine(Eigen::Vector3f::Zero(), Eigen::Vector3f(0.5f, 0, 0), colors::kRed, 3.0f);
  scene.AddLine(Eigen::Vector3f::Zero(), Eigen::Vector3f(0, 0.5f, 0), colors::kGreen, 3.0f);
  scene.AddLine(Eigen::Vector3f::Zero(), Eigen::Vector3f(0, 0, 0.5f), colors::kBlue, 3.0f);
  return scene;
}

BarChart DemoBars() {
  BarChart chart;
  chart.title = "Alignment accuracy per class (Scan2CAD benchmark)";
  chart.y_label = "accuracy";
  chart.categories = {"bathtub", "bookshelf", "cabinet",   "chair", "display",
                      "sofa",    "table",     "trash bin", "other"};
  chart.series_names = {"FPFH", "SHOT", "Li et al.", "3DMatch", "Scan2CAD"};
  Rng rng(5);
  for (size_t s = 0; s < chart.series_names.size(); ++s) {
    chart.values.emplace_back();
    for (size_t c = 0; c < chart.categories.size(); ++c) {
      chart.values.back().push_back(std::min(0.95, 0.1 * s + rng.Uniform(0.0, 0.45)));
    }
  }
  chart.show_values = true;
  chart.y_min = 0.0;
  chart.width = 1100;
  chart.height = 560;
  return chart;
}

LineChart DemoCurves() {
  LineChart chart;
  chart.title = "Learning curves";
  chart.x_label = "epoch";
  chart.y_label = "loss";
  chart.log_y = true;
  std::vector<double> epochs, train, validation;
  for (int epoch = 1; epoch <= 80; ++epoch) {
    epochs.push_back(epoch);
    train.push_back(2.0 * std::exp(-0.06 * epoch) + 0.02);
    validation.push_back(2.2 * std::exp(-0.05 * epoch) + 0.08 + 0.002 * epoch);
  }
  chart.AddSeries("train loss", epochs, train);
  chart.AddSeries("validation loss", epochs, validation);
  return chart;
}

Image FontSheet() {
  std::string ascii;
  for (int code = 32; code <= 126; ++code) {
    ascii.push_back(static_cast<char>(code));
    if ((code - 31) % 32 == 0) ascii.push_back('\n');
  }
  Image sheet(620, 330);
  int y = 8;
  for (int scale : {1, 2, 3}) {
    y = DrawText(&sheet, ascii, 8, y, colors::kBlack, scale).height + y + 12;
  }
  DrawText(&sheet, "The quick brown fox jumps over the lazy dog: 0.87, -1e-3 [ok]", 8, y,
           PaletteColor(0), 1);
  return sheet;
}

void TimeLargeMesh(const std::string& out_dir) {
  const TriangleMesh terrain = Terrain(275);
  RenderScene scene(colors::kWhite);
  scene.AddMeshWithVertexColors(terrain);
  const Camera camera = AutoFrame(scene.Bounds(), 30.0f, 35.0f, 1024, 768);
  for (int supersample : {1, 2}) {
    RenderOptions options;
    options.supersample = supersample;
    scene.Render(camera, options);  // Warm-up.
    Timer timer;
    const int kRepeats = 5;
    Image image;
    for (int i = 0; i < kRepeats; ++i) image = scene.Render(camera, options);
    std::printf("%zu triangles at 1024x768, supersample %d: %.1f ms per frame\n",
                scene.NumTriangles(), supersample, timer.ElapsedMs() / kRepeats);
    if (supersample == 2) WritePng(JoinPaths(out_dir, "large_mesh.png"), image);
  }
}

int Run(const std::string& out_dir) {
  CreateDirectories(out_dir);
  const RenderScene scene = DemoScene();
  const Aabb bounds = scene.Bounds();
  WritePng(JoinPaths(out_dir, "scene.png"),
           scene.Render(AutoFrame(bounds, -60.0f, 30.0f, 800, 600)));

  std::vector<Image> views;
  FramingOptions orthographic;
  orthographic.projection = Projection::kOrthographic;
  views.push_back(scene.Render(AutoFrame(bounds, -90.0f, 20.0f, 360, 270)));
  views.push_back(scene.Render(AutoFrame(bounds, 0.0f, 20.0f, 360, 270)));
  views.push_back(scene.Render(AutoFrame(bounds, 0.0f, 90.0f, 360, 270, orthographic)));
  MontageOptions montage;
  montage.title = "Three views";
  WritePng(JoinPaths(out_dir, "views.png"),
           Compose(views, {"front (az -90)", "side (az 0)", "top, orthographic"}, montage));

  WritePng(JoinPaths(out_dir, "bars.png"), DemoBars().Render());
  WritePng(JoinPaths(out_dir, "curves.png"), DemoCurves().Render());
  WritePng(JoinPaths(out_dir, "font.png"), FontSheet());
  TimeLargeMesh(out_dir);
  std::printf("wrote figures to %s\n", out_dir.c_str());
  return 0;
}

}  // namespace
}  // namespace caoa

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    return caoa::Run(argv[1]);
  } catch (const caoa::Error& error) {
    std::fprintf(stderr, "error: %s\n", error.what());
    return 1;
  }
}
