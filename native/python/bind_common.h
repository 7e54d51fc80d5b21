#pragma once
// Shared pieces of the binding: exception translation, numpy <-> Eigen conversion, and the
// Python progress callback.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/geometry/point_cloud.h"
#include "infermod/priors/symmetry_detection.h"

namespace infermod::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_io(py::module_& m);
void bind_cloud(py::module_& m);
void bind_surface(py::module_& m);
void bind_priors(py::module_& m);
void bind_reconstruct(py::module_& m);
void bind_generate(py::module_& m);
void bind_scan(py::module_& m);
void bind_eval(py::module_& m);

/// rotations (K, 3, 3), continuous, spherical, axis, center, extent (bind_priors.cpp).
py::dict symmetries_to_dict(const Symmetries& s);

/// Copies an (N, 3) float32 C-contiguous array into Points; name is used in the error message.
Points points_from_array(const py::array& a, const char* name);
/// #F by 3 int32, C-contiguous triangle indices; Error naming the argument otherwise.
Faces faces_from_array(const py::array& a, const std::string& name);
/// A Python int (or numpy integer) as int32; Error naming what for anything else or a value out
/// of range (pybind11's own conversion raises a TypeError listing signatures instead).
std::int32_t int32_from(const py::handle& h, const std::string& what);
/// A sequence of ints as int32 values, each checked as int32_from does.
std::vector<std::int32_t> int32_list_from(const py::handle& h, const std::string& what);

/// Moves m into a new numpy array without copying its data.
py::array array_from_points(Points&& m);
py::array array_from_faces(Faces&& m);
py::array array_from_indices(Indices&& v);

/// Forwards Progress to a Python callable(fraction, message) -> bool|None; False (or an
/// exception in the callable) cancels. The GIL must be released by the caller around the work;
/// this re-acquires it for each call.
class PyProgress : public Progress {
 public:
  explicit PyProgress(py::object callback) : callback_(std::move(callback)) {}
  void report(double fraction, const std::string& message) override;
  bool cancelled() override { return cancelled_; }

 private:
  py::object callback_;
  bool cancelled_ = false;
};

}  // namespace infermod::python
