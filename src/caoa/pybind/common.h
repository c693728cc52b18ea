// Shared pieces of the Python bindings (the `caoa` module, src/caoa/pybind/): NumPy views of
// caoa's buffers, keyword options mapped onto the XxxOptions structs, the module's exceptions.
//
// The bindings mirror the C++ tree (Open3D's cpp/pybind/ layout): one file and one submodule per
// library folder (caoa.geometry, caoa.io, caoa.eval, caoa.dataset, caoa.pipeline, caoa.sim), each
// calling the library functions the `caoa` binary calls, nothing re-implemented.
//
// Where copies are made: arrays handed *out* are views wherever the buffer has an owner that lives
// as long as the array: a C++ object held by Python (the array's `base` is that object, e.g.
// TriangleMesh.vertices) or a std::vector moved into a capsule (the array's `base` is the capsule,
// e.g. a BatchLoader batch). Arrays handed *in* are copied once into caoa's own types (Points is a
// std::vector<Eigen::Vector3f>). Small values (poses, 4x4 matrices, lists of annotations) are
// converted, i.e. copied, when they are read.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/util/check.h"

namespace caoa {
namespace python {

namespace py = pybind11;

// A path argument: a str or any os.PathLike (pathlib.Path), as Python's open() takes them; it
// converts to the std::string caoa's functions take.
struct Path {
  std::string value;
  operator const std::string&() const { return value; }
};

// A rows x cols array over `data` whose lifetime is that of `owner` (no copy; writeable).
template <typename Scalar>
py::array RowsView(const Scalar* data, size_t rows, size_t cols, py::handle owner) {
  const std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(rows),
                                          static_cast<py::ssize_t>(cols)};
  if (rows == 0) return py::array_t<Scalar>(shape);
  return py::array_t<Scalar>(shape, data, owner);
}

// N x 3 float32 view of points owned by `owner` (Eigen::Vector3f is three packed floats).
py::array PointsView(const Points& points, py::handle owner);
// N x 3 int32 view of triangle indices owned by `owner`.
py::array FacesView(const std::vector<Vector3i>& faces, py::handle owner);
// A 1-D view of ints owned by `owner`.
py::array IntsView(const std::vector<int>& values, py::handle owner);

// Moves `values` into a capsule and returns an array of `shape` over them (no copy).
template <typename T>
py::array MoveIntoArray(std::vector<T>&& values, const std::vector<py::ssize_t>& shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule capsule(owned, [](void* pointer) { delete static_cast<std::vector<T>*>(pointer); });
  return py::array_t<T>(shape, owned->data(), capsule);
}
// Points moved into a capsule-owned N x 3 float32 array (no copy).
py::array MovePointsIntoArray(Points&& points);

// An N x 3 array (any real dtype, converted) copied into Points; `name` names it in the
// ValueError of a wrong shape.
Points ToPoints(const py::handle& array, const char* name);

// Keyword options of one function, read onto an options struct field by field with the names of
// the command-line flags (dashes as underscores). Anything left unread when Done() is called is an
// unexpected keyword: TypeError, as for a Python function.
class Kwargs {
 public:
  Kwargs(std::string function, const py::kwargs& kwargs);
  // Sets *value when `name` was given; TypeError naming the option when it does not convert.
  template <typename T>
  bool Read(const char* name, T* value) {
    auto found = left_.find(name);
    if (found == left_.end()) return false;
    try {
      if constexpr (std::is_same_v<T, std::string>) {
        *value = found->second.cast<Path>().value;  // A str or an os.PathLike.
      } else {
        *value = found->second.cast<T>();
      }
    } catch (const py::cast_error&) {
      throw py::type_error(function_ + "(): " + name + " has the wrong type (" +
                           std::string(py::str(py::type::of(found->second).attr("__name__"))) +
                           ")");
    }
    left_.erase(found);
    return true;
  }
  // A --no-x flag of the CLI: no_x=True sets *enabled = false.
  void ReadNegated(const char* name, bool* enabled);
  // Throws TypeError naming the first keyword that was not read.
  void Done() const;

 private:
  std::string function_;
  std::map<std::string, py::object> left_;
};

// The module's exception classes: caoa.Error (RuntimeError) and caoa.InputError (caoa.Error and
// ValueError, with .path and .reason), and the translator of caoa::Error / caoa::InputError.
void RegisterExceptions(py::module_& module);

// caoa.<name>, registered in sys.modules so that `import caoa.<name>` works.
py::module_ Submodule(py::module_& parent, const char* name, const char* doc);

void BindGeometry(py::module_& module);
void BindIo(py::module_& module);
void BindEval(py::module_& module);
void BindDataset(py::module_& module);
void BindPipeline(py::module_& module);
void BindSim(py::module_& module);

}  // namespace python
}  // namespace caoa

namespace pybind11 {
namespace detail {

// caoa::python::Path from a str or an os.PathLike (os.fspath), not from bytes.
template <>
struct type_caster<caoa::python::Path> {
  PYBIND11_TYPE_CASTER(caoa::python::Path, const_name("str | os.PathLike"));
  bool load(handle source, bool) {
    PyObject* text = PyOS_FSPath(source.ptr());
    if (text == nullptr) {
      PyErr_Clear();
      return false;
    }
    object path = reinterpret_steal<object>(text);
    if (!PyUnicode_Check(path.ptr())) return false;
    value.value = path.cast<std::string>();
    return true;
  }
  static handle cast(const caoa::python::Path& path, return_value_policy, handle) {
    return str(path.value).release();
  }
};

}  // namespace detail
}  // namespace pybind11
