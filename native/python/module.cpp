// The private extension module _infermod. The typed public face is addon/core/__init__.py;
// each docstring of a public function lives there, not here.
#include <pybind11/pybind11.h>

#include "bind_common.h"

namespace py = pybind11;

namespace infermod::python {
void bind_tiling(py::module_& m);  // bind_tiling.cpp
}

PYBIND11_MODULE(_infermod, m) {
  m.doc() = "infermod native core (private; use infermod.core)";
  m.attr("__version__") = INFERMOD_VERSION;
  infermod::python::bind_errors(m);
  infermod::python::bind_io(m);
  infermod::python::bind_cloud(m);
  infermod::python::bind_surface(m);
  infermod::python::bind_priors(m);
  infermod::python::bind_reconstruct(m);
  infermod::python::bind_generate(m);
  infermod::python::bind_scan(m);
  infermod::python::bind_eval(m);
  infermod::python::bind_tiling(m);
}
