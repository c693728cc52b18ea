#include "caoa/geometry/isosurface.h"

#include <algorithm>
#include <cmath>

#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "caoa/util/check.h"

namespace caoa {
namespace {

vtkSmartPointer<vtkImageData> ImageOfGrid(const DenseGrid& grid) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(grid.dims.x(), grid.dims.y(), grid.dims.z());
  image->SetOrigin(0.0, 0.0, 0.0);
  image->SetSpacing(1.0, 1.0, 1.0);
  auto scalars = vtkSmartPointer<vtkFloatArray>::New();
  scalars->SetNumberOfComponents(1);
  scalars->SetNumberOfTuples(static_cast<vtkIdType>(grid.values.size()));
  // vtkImageData stores points x fastest, as the grid does.
  std::copy(grid.values.begin(), grid.values.end(), scalars->GetPointer(0));
  image->GetPointData()->SetScalars(scalars);
  return image;
}

bool HasArea(const Points& vertices, const Vector3i& face) {
  const Vector3f& a = vertices[face[0]];
  const Vector3f& b = vertices[face[1]];
  const Vector3f& c = vertices[face[2]];
  return (b - a).cross(c - a).squaredNorm() > 0.0f;
}

// Drops zero-area triangles and the vertices no triangle uses.
TriangleMesh WithoutDegenerateFaces(const TriangleMesh& mesh) {
  TriangleMesh out;
  std::vector<int> new_index(mesh.vertices.size(), -1);
  for (const Vector3i& face : mesh.faces) {
    if (!HasArea(mesh.vertices, face)) continue;
    Vector3i mapped;
    for (int k = 0; k < 3; ++k) {
      int& index = new_index[face[k]];
      if (index < 0) {
        index = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[face[k]]);
      }
      mapped[k] = index;
    }
    out.faces.push_back(mapped);
  }
  return out;
}

}  // namespace

float DenseGrid::Sample(const Eigen::Vector3d& p) const {
  Eigen::Vector3i base;
  Eigen::Vector3d weight;
  for (int axis = 0; axis < 3; ++axis) {
    const double clamped = std::clamp(p[axis], 0.0, static_cast<double>(dims[axis] - 1));
    base[axis] = std::min(static_cast<int>(std::floor(clamped)), std::max(dims[axis] - 2, 0));
    weight[axis] = clamped - base[axis];
  }
  double value = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    double w = 1.0;
    Eigen::Vector3i index;
    for (int axis = 0; axis < 3; ++axis) {
      const int bit = (corner >> axis) & 1;
      index[axis] = std::min(base[axis] + bit, dims[axis] - 1);
      w *= bit ? weight[axis] : 1.0 - weight[axis];
    }
    value += w * At(index.x(), index.y(), index.z());
  }
  return static_cast<float>(value);
}

Eigen::Vector3d DenseGrid::Gradient(const Eigen::Vector3d& p) const {
  // Central differences of the trilinear interpolant over one voxel.
  Eigen::Vector3d gradient;
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step[axis] = 0.5;
    gradient[axis] = Sample(p + step) - Sample(p - step);
  }
  return gradient;
}

TriangleMesh ExtractIsosurface(const DenseGrid& grid, double level) {
  const size_t count = static_cast<size_t>(grid.dims.x()) * grid.dims.y() * grid.dims.z();
  CAOA_CHECK(grid.dims.minCoeff() >= 2 && grid.values.size() == count)
      << "isosurface of a grid of " << grid.dims.transpose() << " with " << grid.values.size()
      << " values";
  CAOA_CHECK(std::isfinite(level)) << "isosurface level " << level;
  auto contour = vtkSmartPointer<vtkFlyingEdges3D>::New();
  contour->SetInputData(ImageOfGrid(grid));
  contour->SetValue(0, level);
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->ComputeScalarsOff();
  contour->Update();
  vtkPolyData* surface = contour->GetOutput();

  TriangleMesh mesh;
  vtkPoints* points = surface->GetPoints();
  const vtkIdType num_points = points != nullptr ? points->GetNumberOfPoints() : 0;
  mesh.vertices.reserve(num_points);
  for (vtkIdType i = 0; i < num_points; ++i) {
    double p[3];
    points->GetPoint(i, p);
    mesh.vertices.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                               static_cast<float>(p[2]));
  }
  vtkCellArray* polys = surface->GetPolys();
  if (polys != nullptr) {
    auto iterator = vtk::TakeSmartPointer(polys->NewIterator());
    for (iterator->GoToFirstCell(); !iterator->IsDoneWithTraversal(); iterator->GoToNextCell()) {
      vtkIdType size = 0;
      const vtkIdType* ids = nullptr;
      iterator->GetCurrentCell(size, ids);
      CAOA_CHECK(size == 3) << "vtkFlyingEdges3D gave a polygon of " << size << " points";
      mesh.faces.emplace_back(static_cast<int>(ids[0]), static_cast<int>(ids[1]),
                              static_cast<int>(ids[2]));
    }
  }
  return WithoutDegenerateFaces(mesh);
}

void ProjectOntoZeroSet(const DenseGrid& grid, double level, TriangleMesh* mesh) {
  constexpr double kMinGradient = 1e-3;  // Per voxel; the field changes by ~1 per voxel.
  for (Vector3f& vertex : mesh->vertices) {
    const Eigen::Vector3d p = vertex.cast<double>();
    const Eigen::Vector3d gradient = grid.Gradient(p);
    const double norm = gradient.norm();
    if (!(norm > kMinGradient)) continue;
    vertex = (p - level * gradient / norm).cast<float>();
  }
}

}  // namespace caoa
