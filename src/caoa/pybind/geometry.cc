// caoa.geometry: Pose9 (the Scan2CAD 9-DoF pose, M = T * R * S, quaternions [qw, qx, qy, qz]),
// TriangleMesh and PointCloud with NumPy views of their buffers (no copies).
#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"
#include "caoa/pybind/common.h"

namespace caoa {
namespace python {

namespace {

std::array<double, 4> Wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

Eigen::Quaterniond QuaternionOf(const std::array<double, 4>& wxyz) {
  return Pose9::FromWxyz(Eigen::Vector3d::Zero(), wxyz, Eigen::Vector3d::Ones()).rotation;
}

void BindPose9(py::module_& m) {
  py::class_<Pose9>(m, "Pose9",
                    "A 9-DoF pose (translation, rotation, per-axis scale) mapping a source frame "
                    "into a target frame as M = T * R * S, in the Scan2CAD conventions: rotation "
                    "as a unit quaternion [qw, qx, qy, qz]. Attributes are copied on access.")
      .def(py::init<>(), "The identity.")
      .def(py::init([](const Eigen::Vector3d& t, const std::array<double, 4>& q,
                       const Eigen::Vector3d& s) { return Pose9::FromWxyz(t, q, s); }),
           py::arg("translation"), py::arg("rotation") = std::array<double, 4>{1, 0, 0, 0},
           py::arg("scale") = Eigen::Vector3d::Ones().eval(),
           "From translation (3), rotation [qw, qx, qy, qz] (normalised; a zero quaternion "
           "raises caoa.Error) and scale (3).")
      .def_static("from_matrix", &Pose9::FromMatrix, py::arg("matrix"),
                  "Decomposes a 4x4 affine matrix as Scan2CAD's SE3.decompose_mat4: scale = "
                  "column norms, rotation = the normalised columns (a reflection goes into the "
                  "sign of scale[0]).")
      .def_readwrite("translation", &Pose9::translation)
      .def_property(
          "rotation", [](const Pose9& pose) { return Wxyz(pose.rotation); },
          [](Pose9& pose, const std::array<double, 4>& q) { pose.rotation = QuaternionOf(q); },
          "[qw, qx, qy, qz]; set values are normalised.")
      .def_readwrite("scale", &Pose9::scale)
      .def("matrix", &Pose9::Matrix, "T * R * S as a 4x4 matrix.")
      .def("matrix_centered", &Pose9::MatrixCentered, py::arg("center"),
           "T * R * S * T(-center): the Scan2CAD benchmark's model matrix.")
      .def("rotation_matrix", &Pose9::RotationMatrix)
      .def("inverse_matrix", &Pose9::InverseMatrix)
      .def(
          "apply",
          [](const Pose9& pose, const py::handle& points) {
            Points transformed = TransformedPoints(pose.Matrix(), ToPoints(points, "points"));
            return MovePointsIntoArray(std::move(transformed));
          },
          py::arg("points"), "The N x 3 points mapped by the pose (float32; a new array).")
      .def("is_finite", &Pose9::IsFinite)
      .def("__repr__", [](const Pose9& pose) { return "Pose9(" + pose.ToString() + ")"; })
      .def(py::pickle(
          [](const Pose9& pose) {
            return py::make_tuple(pose.translation, Wxyz(pose.rotation), pose.scale);
          },
          [](const py::tuple& state) {
            return Pose9::FromWxyz(state[0].cast<Eigen::Vector3d>(),
                                   state[1].cast<std::array<double, 4>>(),
                                   state[2].cast<Eigen::Vector3d>());
          }));
  m.def("compose", &Compose, py::arg("a_from_b"), py::arg("b_from_c"),
        "The pose a_from_c of two 4x4 matrices, decomposed from their product.");
  m.def(
      "rotation_error_degrees",
      [](const std::array<double, 4>& a, const std::array<double, 4>& b) {
        return RotationErrorDegrees(QuaternionOf(a), QuaternionOf(b));
      },
      py::arg("a"), py::arg("b"),
      "2 acos(|<a, b>|) in degrees between two [qw, qx, qy, qz] rotations (Scan2CAD's "
      "calc_rotation_diff).");
}

void BindMeshes(py::module_& m) {
  py::class_<TriangleMesh>(m, "TriangleMesh",
                           "An indexed triangle mesh. vertices (N x 3 float32), faces (M x 3 "
                           "int32) and vertex_colors (N x 3 float32 in [0, 1], or 0 x 3) are "
                           "views of the mesh's own buffers: no copy, writes change the mesh.")
      .def(py::init<>())
      .def(py::init(
               [](const py::handle& vertices, const py::handle& faces, const py::handle& colors) {
                 TriangleMesh mesh;
                 mesh.vertices = ToPoints(vertices, "vertices");
                 const auto f =
                     py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(faces);
                 if (!f || f.ndim() != 2 || f.shape(1) != 3) {
                   throw py::value_error("faces must be an M x 3 array of vertex indices");
                 }
                 for (py::ssize_t i = 0; i < f.shape(0); ++i) {
                   mesh.faces.emplace_back(f.at(i, 0), f.at(i, 1), f.at(i, 2));
                 }
                 if (!colors.is_none()) mesh.vertex_colors = ToPoints(colors, "vertex_colors");
                 mesh.Check();
                 return mesh;
               }),
           py::arg("vertices"), py::arg("faces"), py::arg("vertex_colors") = py::none(),
           "From arrays (copied into the mesh); checked (caoa.Error on bad indices).")
      .def_property_readonly(
          "vertices",
          [](py::object self) { return PointsView(self.cast<TriangleMesh&>().vertices, self); })
      .def_property_readonly(
          "faces",
          [](py::object self) { return FacesView(self.cast<TriangleMesh&>().faces, self); })
      .def_property_readonly("vertex_colors",
                             [](py::object self) {
                               return PointsView(self.cast<TriangleMesh&>().vertex_colors, self);
                             })
      .def_property_readonly("num_vertices", &TriangleMesh::NumVertices)
      .def_property_readonly("num_faces", &TriangleMesh::NumFaces)
      .def("surface_area", &TriangleMesh::SurfaceArea)
      .def("check", &TriangleMesh::Check)
      .def("__repr__", [](const TriangleMesh& mesh) {
        return StrCat("TriangleMesh(", mesh.NumVertices(), " vertices, ", mesh.NumFaces(),
                      " faces)");
      });
  py::class_<PointCloud>(m, "PointCloud",
                         "Points with optional normals and colours; points, normals and colors "
                         "(N x 3 float32, or 0 x 3) are views of the cloud's buffers (no copy).")
      .def(py::init<>())
      .def(py::init([](const py::handle& points) {
             PointCloud cloud;
             cloud.points = ToPoints(points, "points");
             return cloud;
           }),
           py::arg("points"), "From an N x 3 array (copied).")
      .def_property_readonly(
          "points",
          [](py::object self) { return PointsView(self.cast<PointCloud&>().points, self); })
      .def_property_readonly(
          "normals",
          [](py::object self) { return PointsView(self.cast<PointCloud&>().normals, self); })
      .def_property_readonly(
          "colors",
          [](py::object self) { return PointsView(self.cast<PointCloud&>().colors, self); })
      .def("__len__", &PointCloud::size)
      .def("__repr__",
           [](const PointCloud& cloud) { return StrCat("PointCloud(", cloud.size(), " points)"); });
}

}  // namespace

void BindGeometry(py::module_& m) {
  BindPose9(m);
  BindMeshes(m);
}

}  // namespace python
}  // namespace caoa
