// The extension module hitrack._hitrack; the package hitrack (python/hitrack/)
// re-exports it with the pure-Python parts (sweeps, data frames).
#include <stdexcept>
#include <string>

#include <pybind11/pybind11.h>

#include "bindings.hpp"

namespace hitrack::python {

void require_size(const char* what, long size, long expected, const char* per) {
  if (size != expected)
    throw py::value_error(std::string(what) + " has " + std::to_string(size) +
                          " entries, expected " + std::to_string(expected) + " (" + per + ")");
}

}  // namespace hitrack::python

PYBIND11_MODULE(_hitrack, m) {
  using namespace hitrack::python;
  m.doc() =
      "hitrack: hierarchical tracking control with arbitrary task dimensions (the C++ core).\n\n"
      "Models, tasks, references, the truncated dynamically consistent hierarchy (eqs. 5-15),\n"
      "the control laws (20) and (22), the baseline of [13], simulation and scenario files.";
  bind_math(m);
  bind_models(m);
  bind_tasks(m);
  bind_references(m);
  bind_control(m);
  bind_scenario(m);
}
