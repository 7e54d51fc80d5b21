// The private extension module _infermod. The typed public face is addon/core/__init__.py;
// each docstring of a public function lives there, not here.
#include <pybind11/pybind11.h>

#include "bind_common.h"
#include "infermod/base/thread_limit.h"

namespace py = pybind11;

namespace infermod::python {
void bind_tiling(py::module_& m);  // bind_tiling.cpp
}

PYBIND11_MODULE(_infermod, m) {
  m.doc() = "infermod native core (private; use infermod.core)";
  m.attr("__version__") = INFERMOD_VERSION;
  infermod::python::bind_errors(m);
  // INFERMOD_THREADS caps the core's threads for the process, as it does for the CLI. Never
  // freed: TBB's own state may be gone when static destructors run at exit (0 = no cap).
  static const infermod::ThreadLimit* const threads = new infermod::ThreadLimit(infermod::threads_from_environment());
  (void)threads;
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
