// The `caoa` Python module: the submodules of the C++ tree, the exceptions, and the functions a
// researcher scripts most (align, evaluate, simulate_world, the readers, Pose9) at the top level.
#include <pybind11/pybind11.h>

#include "caoa/pybind/common.h"
#include "caoa/util/check.h"
#include "caoa/util/logging.h"
#include "caoa/util/version.h"

namespace caoa {
namespace python {

static_assert(sizeof(Vector3f) == 3 * sizeof(float), "Points must be packed float triples");
static_assert(sizeof(Vector3i) == 3 * sizeof(int), "faces must be packed int triples");

py::array PointsView(const Points& points, py::handle owner) {
  return RowsView(points.empty() ? nullptr : points.front().data(), points.size(), 3, owner);
}

py::array FacesView(const std::vector<Vector3i>& faces, py::handle owner) {
  return RowsView(faces.empty() ? nullptr : faces.front().data(), faces.size(), 3, owner);
}

py::array IntsView(const std::vector<int>& values, py::handle owner) {
  if (values.empty()) return py::array_t<int>(0);
  return py::array_t<int>({static_cast<py::ssize_t>(values.size())}, values.data(), owner);
}

py::array MovePointsIntoArray(Points&& points) {
  auto* owned = new Points(std::move(points));
  py::capsule capsule(owned, [](void* pointer) { delete static_cast<Points*>(pointer); });
  const std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(owned->size()), 3};
  if (owned->empty()) return py::array_t<float>(shape);
  return py::array_t<float>(shape, owned->front().data(), capsule);
}

Points ToPoints(const py::handle& object, const char* name) {
  const auto array = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!array) throw py::type_error(std::string(name) + " must be an N x 3 array of numbers");
  if (array.ndim() != 2 || array.shape(1) != 3) {
    throw py::value_error(
        StrCat(name, " must be an N x 3 array (got ", array.ndim(), " dimensions)"));
  }
  Points points(array.shape(0));
  const float* data = array.data();
  for (size_t i = 0; i < points.size(); ++i) {
    points[i] = Vector3f(data[3 * i], data[3 * i + 1], data[3 * i + 2]);
  }
  return points;
}

Kwargs::Kwargs(std::string function, const py::kwargs& kwargs) : function_(std::move(function)) {
  for (const auto& [key, value] : kwargs) {
    left_[py::cast<std::string>(key)] = py::reinterpret_borrow<py::object>(value);
  }
}

void Kwargs::ReadNegated(const char* name, bool* enabled) {
  bool flag = false;
  if (Read(name, &flag)) *enabled = !flag;
}

void Kwargs::Done() const {
  if (left_.empty()) return;
  throw py::type_error(function_ + "() got an unexpected keyword argument '" +
                       left_.begin()->first + "'");
}

py::module_ Submodule(py::module_& parent, const char* name, const char* doc) {
  py::module_ module = parent.def_submodule(name, doc);
  py::module_::import("sys").attr("modules")[py::str(std::string("caoa.") + name)] = module;
  return module;
}

namespace {

PyObject* error_type = nullptr;
PyObject* input_error_type = nullptr;

void TranslateErrors(std::exception_ptr pointer) {
  try {
    if (pointer) std::rethrow_exception(pointer);
  } catch (const InputError& error) {
    py::object exception =
        py::reinterpret_borrow<py::object>(input_error_type)(py::str(error.what()));
    exception.attr("path") = error.path();
    exception.attr("reason") = error.reason();
    PyErr_SetObject(input_error_type, exception.ptr());
  } catch (const Error& error) {
    PyErr_SetString(error_type, error.what());
  }
}

}  // namespace

void RegisterExceptions(py::module_& module) {
  error_type = PyErr_NewExceptionWithDoc(
      "caoa.Error", "An error raised by caoa (caoa::Error): an internal check that failed.",
      PyExc_RuntimeError, nullptr);
  py::tuple bases = py::make_tuple(py::handle(error_type), py::handle(PyExc_ValueError));
  input_error_type = PyErr_NewExceptionWithDoc(
      "caoa.InputError",
      "A file or option given to caoa is missing, malformed or out of range (caoa::InputError). "
      "The message names the file (or option) and the reason; .path and .reason hold them apart.",
      bases.ptr(), nullptr);
  module.add_object("Error", py::handle(error_type));
  module.add_object("InputError", py::handle(input_error_type));
  py::register_exception_translator(&TranslateErrors);
}

}  // namespace python
}  // namespace caoa

PYBIND11_MODULE(caoa, module) {
  namespace py = pybind11;
  using namespace caoa::python;
  caoa::InitLogging("caoa");
  module.doc() =
      "caoa: Completion-Assisted Object-CAD Alignment (C++), from Python. Submodules mirror the "
      "C++ tree: caoa.geometry, caoa.io, caoa.eval, caoa.dataset, caoa.pipeline, caoa.sim; the "
      "functions used most are also here. docs/python.md has the overview.";
  module.attr("__version__") = CAOA_VERSION;
  RegisterExceptions(module);
  py::module_ geometry = Submodule(module, "geometry", "Points, meshes, 9-DoF poses (Pose9).");
  BindGeometry(geometry);
  py::module_ io = Submodule(module, "io", "Readers and writers of every file format.");
  BindIo(io);
  py::module_ eval = Submodule(module, "eval", "The Scan2CAD benchmark.");
  BindEval(eval);
  py::module_ dataset = Submodule(module, "dataset", "Completion datasets (.caoads) as NumPy.");
  BindDataset(dataset);
  py::module_ pipeline = Submodule(module, "pipeline", "caoa align on scans.");
  BindPipeline(pipeline);
  py::module_ sim = Submodule(module, "sim", "The simulated world.");
  BindSim(sim);
  for (const char* name : {"Pose9", "TriangleMesh", "PointCloud"}) {
    module.attr(name) = geometry.attr(name);
  }
  for (const char* name :
       {"read_ply_mesh", "read_ply_point_cloud", "read_obj", "read_scannet_scene",
        "read_scan_annotations", "read_cad_appearances", "read_prediction_csv", "Symmetry"}) {
    module.attr(name) = io.attr(name);
  }
  module.attr("evaluate") = eval.attr("evaluate");
  module.attr("DatasetReader") = dataset.attr("DatasetReader");
  module.attr("BatchLoader") = dataset.attr("BatchLoader");
  module.attr("align") = pipeline.attr("align");
  module.attr("simulate_world") = sim.attr("simulate_world");
}
