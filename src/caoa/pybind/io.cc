// caoa.io: the readers (and a few writers) of the formats caoa works with: PLY, OBJ, ScanNet
// scenes, Scan2CAD full_annotations / cad_appearances, S2C-Completion per-scene files, benchmark
// prediction CSVs. Every reader raises caoa.InputError naming the file for malformed input. Mesh
// and index buffers are returned as views of the objects read (no copy); annotations are plain
// objects whose list attributes are copied when read.
#include "caoa/io/obj.h"
#include "caoa/io/ply.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/pybind/common.h"

namespace caoa {
namespace python {

namespace {

py::dict AttributesDict(VertexAttributes&& attributes) {
  py::dict result;
  for (auto& [name, values] : attributes) {
    const py::ssize_t n = static_cast<py::ssize_t>(values.size());
    result[py::str(name)] = MoveIntoArray(std::move(values), {n});
  }
  return result;
}

void BindFiles(py::module_& m) {
  m.def(
      "read_ply_mesh",
      [](const Path& path, bool attributes) -> py::object {
        VertexAttributes extra;
        TriangleMesh mesh;
        {
          py::gil_scoped_release release;
          mesh = ReadPlyMesh(path, &extra);
        }
        if (!attributes) return py::cast(std::move(mesh));
        return py::make_tuple(std::move(mesh), AttributesDict(std::move(extra)));
      },
      py::arg("path"), py::arg("attributes") = false,
      "A PLY mesh (ASCII or binary; polygons fan-triangulated). With attributes=True, (mesh, "
      "{name: float64 array}) with every other vertex property (e.g. ScanNet's 'label'); the "
      "arrays own the values read (no copy).");
  m.def(
      "read_ply_point_cloud",
      [](const Path& path) {
        py::gil_scoped_release release;
        return ReadPlyPointCloud(path);
      },
      py::arg("path"), "The vertices of a PLY file with their colours and normals when present.");
  m.def(
      "write_ply_mesh",
      [](const Path& path, const TriangleMesh& mesh) { WritePlyMesh(path, mesh); }, py::arg("path"),
      py::arg("mesh"), "Binary little-endian PLY, written atomically.");
  m.def(
      "write_ply_point_cloud",
      [](const Path& path, const PointCloud& cloud) { WritePlyPointCloud(path, cloud); },
      py::arg("path"), py::arg("cloud"), "Binary little-endian PLY, written atomically.");
  m.def(
      "read_obj",
      [](const Path& path) {
        py::gil_scoped_release release;
        return ReadObj(path);
      },
      py::arg("path"), "A Wavefront OBJ mesh (ShapeNet's model_normalized.obj).");
  m.def(
      "write_obj", [](const Path& path, const TriangleMesh& mesh) { WriteObj(path, mesh); },
      py::arg("path"), py::arg("mesh"), "Vertices and triangles, written atomically.");
}

void BindScanNet(py::module_& m) {
  py::class_<SegGroup>(m, "SegGroup", "One instance of a ScanNet aggregation.")
      .def_readonly("id", &SegGroup::id)
      .def_readonly("object_id", &SegGroup::object_id)
      .def_readonly("segments", &SegGroup::segments, "Segment ids (a list, copied).")
      .def_readonly("label", &SegGroup::label);
  py::class_<ScanInstance>(m, "ScanInstance", "An instance of a scene (aggregation over segs).")
      .def_readonly("object_id", &ScanInstance::object_id)
      .def_readonly("label", &ScanInstance::label)
      .def_readonly("nostuff_index", &ScanInstance::nostuff_index,
                    "The S2C-Completion scannet_instance_id; -1 for walls and floors.")
      .def_property_readonly(
          "vertices",
          [](py::object self) { return IntsView(self.cast<ScanInstance&>().vertices, self); },
          "Indices of its mesh vertices (int32 view, no copy).");
  py::class_<SceneMeta>(m, "SceneMeta", "The scene's <scene>.txt.")
      .def_readonly("values", &SceneMeta::values, "Every key = value, as written.")
      .def_readonly("axis_alignment", &SceneMeta::axis_alignment, "4x4 or None.")
      .def_readonly("depth_width", &SceneMeta::depth_width)
      .def_readonly("depth_height", &SceneMeta::depth_height)
      .def_readonly("fx_depth", &SceneMeta::fx_depth)
      .def_readonly("fy_depth", &SceneMeta::fy_depth)
      .def_readonly("mx_depth", &SceneMeta::mx_depth)
      .def_readonly("my_depth", &SceneMeta::my_depth)
      .def_readonly("scene_type", &SceneMeta::scene_type);
  py::class_<ScanNetScene>(
      m, "ScanNetScene",
      "A ScanNet scene folder: mesh, meta, aggregation, segmentation and the instances they "
      "define. mesh, meta and the instances are views of the scene (no copy).")
      .def_readonly("scene_id", &ScanNetScene::scene_id)
      .def_readonly("mesh", &ScanNetScene::mesh)  // By reference, kept alive by the scene.
      .def_readonly("meta", &ScanNetScene::meta)
      .def_property_readonly(
          "seg_groups", [](const ScanNetScene& s) { return s.aggregation.seg_groups; },
          "The aggregation's groups (a list, copied).")
      .def_property_readonly(
          "seg_indices",
          [](py::object self) {
            return IntsView(self.cast<ScanNetScene&>().segmentation.seg_indices, self);
          },
          "Segment of every mesh vertex (int32 view; empty without segs).")
      .def_property_readonly(
          "vertex_instance",
          [](py::object self) {
            return IntsView(self.cast<ScanNetScene&>().instances.vertex_instance, self);
          },
          "Per vertex: index into instances, or -1 (int32 view).")
      .def_property_readonly(
          "instances",
          [](py::object self) {
            py::list list;
            for (ScanInstance& instance : self.cast<ScanNetScene&>().instances.instances) {
              list.append(py::cast(&instance, py::return_value_policy::reference_internal, self));
            }
            return list;
          },
          "The instances (views into the scene).")
      .def("__repr__", [](const ScanNetScene& s) {
        return StrCat("ScanNetScene(", s.scene_id, ", ", s.mesh.NumVertices(), " vertices, ",
                      s.instances.instances.size(), " instances)");
      });
  m.def(
      "read_scannet_scene",
      [](const Path& scene_dir, const std::string& scene_id) {
        py::gil_scoped_release release;
        return ReadScanNetScene(scene_dir, scene_id);
      },
      py::arg("scene_dir"), py::arg("scene_id") = "",
      "A scene folder in the ScanNet layout (<id>_vh_clean_2.ply, segs, aggregation, .txt when "
      "present); scene_id defaults to the folder name.");
}

void BindScan2Cad(py::module_& m) {
  py::enum_<Symmetry>(m, "Symmetry", "Scan2CAD symmetry labels.")
      .value("NONE", Symmetry::kNone)
      .value("ROTATE_2", Symmetry::kRotate2)
      .value("ROTATE_4", Symmetry::kRotate4)
      .value("ROTATE_INF", Symmetry::kRotateInf)
      .def_property_readonly(
          "label", [](Symmetry s) { return SymmetryLabel(s); },
          "The Scan2CAD label, e.g. '__SYM_ROTATE_UP_2'.")
      .def_static("parse", &ParseSymmetry, py::arg("label"));
  py::class_<AlignedModel>(m, "AlignedModel",
                           "A CAD model of a Scan2CAD annotation: world_from_cad, its box (bbox "
                           "= half extent, center; CAD frame), symmetry.")
      .def(py::init<>())
      .def_readwrite("catid_cad", &AlignedModel::catid_cad)
      .def_readwrite("id_cad", &AlignedModel::id_cad)
      .def_readwrite("world_from_cad", &AlignedModel::world_from_cad)
      .def_readwrite("bbox", &AlignedModel::bbox)
      .def_readwrite("center", &AlignedModel::center)
      .def_readwrite("sym", &AlignedModel::sym)
      .def_readwrite("scannet_instance_id", &AlignedModel::scannet_instance_id)
      .def_property_readonly("key", &AlignedModel::Key, "catid_cad + '_' + id_cad.")
      .def("__repr__", [](const AlignedModel& a) { return "AlignedModel(" + a.Key() + ")"; });
  py::class_<ScanAnnotation>(m, "ScanAnnotation", "One scan of a Scan2CAD annotation.")
      .def(py::init<>())
      .def_readwrite("id_scan", &ScanAnnotation::id_scan)
      .def_readwrite("id_alignment", &ScanAnnotation::id_alignment)
      .def_readwrite("world_from_scan", &ScanAnnotation::world_from_scan)
      .def_readwrite("aligned_models", &ScanAnnotation::aligned_models,
                     "A list of AlignedModel (copied when read; assign a list to change it).")
      .def("__repr__", [](const ScanAnnotation& a) {
        return StrCat("ScanAnnotation(", a.id_scan, ", ", a.aligned_models.size(), " models)");
      });
  m.def(
      "read_full_annotations", [](const Path& p) { return ReadFullAnnotations(p); },
      py::arg("path"), py::call_guard<py::gil_scoped_release>(), "Scan2CAD full_annotations.json.");
  m.def(
      "read_s2c_scene", [](const Path& p) { return ReadS2cScene(p); }, py::arg("path"),
      py::call_guard<py::gil_scoped_release>(), "One S2C-Completion per-scene JSON.");
  m.def(
      "read_scan_annotations", [](const Path& p) { return ReadScanAnnotations(p); },
      py::arg("path"), py::call_guard<py::gil_scoped_release>(),
      "A full_annotations.json, one S2C-Completion per-scene file, or a folder of them.");
  m.def(
      "write_full_annotations",
      [](const Path& p, const std::vector<ScanAnnotation>& scans) {
        WriteFullAnnotations(p, scans);
      },
      py::arg("path"), py::arg("scans"));
  m.def(
      "read_cad_appearances", [](const Path& p) { return ReadCadAppearances(p); }, py::arg("path"),
      py::call_guard<py::gil_scoped_release>(),
      "cad_appearances.json: {scan: {'catid_id': count}}.");
  m.def("appearances_from_annotations", &AppearancesFromAnnotations, py::arg("scans"));
  m.def("benchmark_pose_in_scan", &BenchmarkPoseInScan, py::arg("world_from_scan"),
        py::arg("model"),
        "The benchmark's ground-truth pose of a model in the raw scan frame: "
        "decompose(inverse(world_from_scan) * world_from_cad * T(-center)).");
  m.def("benchmark_pose_from_scan_from_cad", &BenchmarkPoseFromScanFromCad,
        py::arg("scan_from_cad"), py::arg("center"),
        "scan_from_cad * T(-center) as a Pose9: what a prediction CSV row holds.");
}

void BindPredictions(py::module_& m) {
  py::class_<PredictionRow>(m, "PredictionRow",
                            "One row of a Scan2CAD prediction CSV: model and benchmark pose "
                            "(raw scan frame, -center convention).")
      .def(py::init([](const std::string& catid, const std::string& id, const Pose9& pose) {
             PredictionRow row;
             row.catid_cad = catid;
             row.id_cad = id;
             row.pose = pose;
             return row;
           }),
           py::arg("catid_cad"), py::arg("id_cad"), py::arg("pose"))
      .def_readwrite("catid_cad", &PredictionRow::catid_cad)
      .def_readwrite("id_cad", &PredictionRow::id_cad)
      .def_readwrite("pose", &PredictionRow::pose)
      .def_readonly("path", &PredictionRow::path)
      .def_readonly("line", &PredictionRow::line)
      .def_readonly("header", &PredictionRow::header)
      .def_readonly("error", &PredictionRow::error, "Why the row cannot be scored; '' if it can.")
      .def("__repr__", [](const PredictionRow& r) {
        return "PredictionRow(" + r.catid_cad + "_" + r.id_cad + ", " + r.pose.ToString() + ")";
      });
  m.def(
      "read_prediction_csv", [](const Path& p) { return ReadPredictionCsv(p); }, py::arg("path"),
      py::call_guard<py::gil_scoped_release>(),
      "A prediction CSV read strictly (as caoa eval --strict reads a row): header left out.");
  m.def(
      "read_prediction_rows", [](const Path& p) { return ReadPredictionRows(p); }, py::arg("path"),
      py::call_guard<py::gil_scoped_release>(),
      "Every row as the public evaluator reads it (header rows and unscorable rows included, "
      "flagged by .header and .error).");
  m.def(
      "read_prediction_folder", [](const Path& p) { return ReadPredictionFolder(p); },
      py::arg("dir"), py::call_guard<py::gil_scoped_release>(),
      "{scan id: rows} of every <scan>.csv of a folder (read_prediction_rows).");
  m.def(
      "write_prediction_csv",
      [](const Path& p, const std::vector<PredictionRow>& rows) { WritePredictionCsv(p, rows); },
      py::arg("path"), py::arg("rows"), "Header row, then the rows; written atomically.");
  m.def(
      "prediction_array",
      [](const std::vector<PredictionRow>& rows) {
        std::vector<double> values;
        values.reserve(rows.size() * 10);
        for (const PredictionRow& row : rows) {
          if (row.header) continue;
          const std::array<double, 4> q = row.pose.RotationWxyz();
          values.insert(values.end(), {row.pose.translation.x(), row.pose.translation.y(),
                                       row.pose.translation.z(), q[0], q[1], q[2], q[3],
                                       row.pose.scale.x(), row.pose.scale.y(), row.pose.scale.z()});
        }
        const py::ssize_t n = static_cast<py::ssize_t>(values.size() / 10);
        return MoveIntoArray(std::move(values), {n, 10});
      },
      py::arg("rows"),
      "The poses of rows (header rows left out) as an N x 10 float64 array: tx ty tz qw qx qy qz "
      "sx sy sz, the CSV's columns.");
}

}  // namespace

void BindIo(py::module_& m) {
  BindFiles(m);
  BindScanNet(m);
  BindScan2Cad(m);
  BindPredictions(m);
}

}  // namespace python
}  // namespace caoa
