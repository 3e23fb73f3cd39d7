#pragma once
// Shared pieces of the Python module: one bind_* function per layer (a file
// each), and the helpers they have in common.
//
// Conventions (docs/python.md):
//  - numpy in: Eigen::Ref<const ...> parameters take float64 arrays without a
//    copy and convert other numeric dtypes; sizes are checked where the C++
//    call would only return false or assume them, and raise ValueError.
//  - numpy out: quantities the C++ objects keep (M, J, x, ...) are read-only
//    views into their buffers, valid while the object lives and overwritten by
//    its next update (copy() to keep them); computed results are new arrays.
//  - Python objects handed to C++ objects that share them (references in a
//    stack, gates' signal references) are kept alive by the C++ side
//    (keep_alive_shared), so a Python subclass of Reference survives the
//    deletion of its Python name for as long as a controller uses it.
#include <memory>
#include <string>

#include <pybind11/pybind11.h>

namespace hitrack::python {

namespace py = pybind11;

void bind_math(py::module_& m);
void bind_models(py::module_& m);
void bind_tasks(py::module_& m);
void bind_references(py::module_& m);
void bind_control(py::module_& m);
void bind_scenario(py::module_& m);

/// A shared_ptr to the C++ object of `object` that also owns a reference to
/// the Python object itself. pybind11 2.10 (no smart holder) would otherwise
/// let the Python part of a Python subclass die with its last Python name
/// while C++ still holds the object, and the next call of an overridden
/// method would find no Python override. The Python reference is released
/// under the GIL (and leaked if the interpreter is already gone).
template <class T>
std::shared_ptr<T> keep_alive_shared(const py::object& object) {
  if (object.is_none()) return nullptr;
  T* pointer = object.cast<T*>();
  std::shared_ptr<py::object> owner(new py::object(object), [](py::object* o) {
    if (!Py_IsInitialized()) return;  // interpreter gone: nothing to release
    py::gil_scoped_acquire gil;
    delete o;
  });
  return std::shared_ptr<T>(owner, pointer);
}

/// "q has 3 entries, expected 7 (one per joint)" as a ValueError unless size == expected.
void require_size(const char* what, long size, long expected, const char* per = "one per joint");

}  // namespace hitrack::python
