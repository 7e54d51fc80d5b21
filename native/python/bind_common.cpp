#include "bind_common.h"

#include <cstdint>
#include <cstring>

#include "infermod/base/error.h"
#include "infermod/base/printable_text.h"

namespace infermod::python {

void bind_errors(py::module_& m) {
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<Cancelled> cancelled(m, "Cancelled", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Cancelled& e) {
      PyErr_SetString(cancelled.ptr(), utf8_safe(e.what()).c_str());
    } catch (const Error& e) {
      // PyErr_SetString decodes the message as UTF-8 and, failing, leaves it empty: a message
      // quoting a file's raw bytes must still arrive (the readers escape them; this is the backstop).
      PyErr_SetString(error.ptr(), utf8_safe(e.what()).c_str());
    }
  });
}

Points points_from_array(const py::array& a, const char* name) {
  INFERMOD_CHECK(a.dtype().is(py::dtype::of<float>()), name << " must be float32, got " << std::string(py::str(a.dtype())));
  INFERMOD_CHECK(a.ndim() == 2 && a.shape(1) == 3, name << " must have shape (N, 3)");
  INFERMOD_CHECK(a.flags() & py::array::c_style, name << " must be C-contiguous");
  Points out(a.shape(0), 3);
  if (a.shape(0) > 0) std::memcpy(out.data(), a.data(), static_cast<std::size_t>(a.shape(0)) * 3 * sizeof(float));
  return out;
}

Faces faces_from_array(const py::array& a, const std::string& name) {
  INFERMOD_CHECK(a.dtype().is(py::dtype::of<std::int32_t>()), name << " must be int32, got " << std::string(py::str(a.dtype())));
  INFERMOD_CHECK(a.ndim() == 2 && a.shape(1) == 3, name << " must have shape (F, 3)");
  INFERMOD_CHECK(a.flags() & py::array::c_style, name << " must be C-contiguous");
  Faces out(a.shape(0), 3);
  if (a.shape(0) > 0) std::memcpy(out.data(), a.data(), static_cast<std::size_t>(a.shape(0)) * 3 * sizeof(std::int32_t));
  return out;
}

std::int32_t int32_from(const py::handle& h, const std::string& what) {
  PyObject* index = PyNumber_Index(h.ptr());  // ints and numpy integers; floats and strings fail
  if (index == nullptr) {
    PyErr_Clear();
    INFERMOD_CHECK(false, what << " must be an integer, got " << utf8_safe(std::string(py::str(py::type::of(h).attr("__name__")))));
  }
  const py::object owned = py::reinterpret_steal<py::object>(index);
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(owned.ptr(), &overflow);
  INFERMOD_CHECK(overflow == 0 && v >= INT32_MIN && v <= INT32_MAX,
                 what << " is " << utf8_safe(std::string(py::str(h))).substr(0, 40) << ", outside the 32-bit range of an index");
  return static_cast<std::int32_t>(v);
}

std::vector<std::int32_t> int32_list_from(const py::handle& h, const std::string& what) {
  INFERMOD_CHECK(py::isinstance<py::sequence>(h) && !py::isinstance<py::str>(h), what << " must be a list of integers");
  std::vector<std::int32_t> out;
  const py::sequence s = py::reinterpret_borrow<py::sequence>(h);
  for (std::size_t i = 0; i < s.size(); ++i) out.push_back(int32_from(s[i], what + "[" + std::to_string(i) + "]"));
  return out;
}

namespace {
template <typename Matrix>
py::array array_from_matrix(Matrix&& m) {
  using Scalar = typename std::decay_t<Matrix>::Scalar;
  auto* owned = new std::decay_t<Matrix>(std::move(m));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::decay_t<Matrix>*>(p); });
  // Strides are given explicitly: pybind11 2.10's shape-only constructor computes them from a
  // moved-from shape (argument evaluation order), which yields zero strides on this compiler.
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(owned->rows()), static_cast<py::ssize_t>(owned->cols())};
  const std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(owned->cols() * sizeof(Scalar)),
                                         static_cast<py::ssize_t>(sizeof(Scalar))};
  return py::array_t<Scalar>(shape, strides, owned->data(), free_when_done);
}
}  // namespace

py::array array_from_points(Points&& m) { return array_from_matrix(std::move(m)); }
py::array array_from_faces(Faces&& m) { return array_from_matrix(std::move(m)); }
py::array array_from_indices(Indices&& v) {
  auto* owned = new Indices(std::move(v));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Indices*>(p); });
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(owned->size())};
  const std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(sizeof(std::int32_t))};
  return py::array_t<std::int32_t>(shape, strides, owned->data(), free_when_done);
}

void PyProgress::report(double fraction, const std::string& message) {
  if (callback_.is_none() || cancelled_) return;
  py::gil_scoped_acquire gil;
  try {
    py::object r = callback_(fraction, message);
    if (!r.is_none() && !r.cast<bool>()) cancelled_ = true;
  } catch (py::error_already_set& e) {
    // A failing callback must not unwind through the core with the GIL in an odd state;
    // treat it as a cancellation and let the caller see Cancelled.
    e.discard_as_unraisable("infermod progress callback");
    cancelled_ = true;
  }
}

}  // namespace infermod::python
