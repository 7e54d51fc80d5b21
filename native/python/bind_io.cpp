#include <pybind11/stl.h>

#include "bind_common.h"
#include "infermod/base/error.h"
#include "infermod/io/read_file.h"

namespace infermod::python {

namespace {

py::dict cloud_file_to_dict(CloudFile&& f) {
  py::dict d;
  const bool has_normals = f.cloud.has_normals(), has_colors = f.cloud.has_colors();
  d["positions"] = array_from_points(std::move(f.cloud.positions));
  d["normals"] = has_normals ? py::object(array_from_points(std::move(f.cloud.normals))) : py::none();
  d["colors"] = has_colors ? py::object(array_from_points(std::move(f.cloud.colors))) : py::none();
  d["faces"] = f.faces.rows() > 0 ? py::object(array_from_faces(std::move(f.faces))) : py::none();
  if (f.cloud.viewpoint)
    d["viewpoint"] = py::make_tuple((*f.cloud.viewpoint)[0], (*f.cloud.viewpoint)[1], (*f.cloud.viewpoint)[2]);
  else
    d["viewpoint"] = py::none();
  d["format"] = f.info.format;
  d["fields"] = f.info.fields;
  d["width"] = f.info.width;
  d["height"] = f.info.height;
  d["dropped_invalid"] = f.info.dropped_invalid;
  return d;
}

PointCloud cloud_from_arrays(const py::array& positions, const py::object& normals, const py::object& colors) {
  PointCloud c;
  c.positions = points_from_array(positions, "positions");
  if (!normals.is_none()) c.normals = points_from_array(normals.cast<py::array>(), "normals");
  if (!colors.is_none()) c.colors = points_from_array(colors.cast<py::array>(), "colors");
  return c;
}

}  // namespace

void bind_io(py::module_& m) {
  // Results cross as a dict of numpy arrays; addon/core wraps it in a typed dataclass.
  m.def("read_point_cloud", [](const std::string& path) {
    CloudFile f;
    {
      py::gil_scoped_release nogil;
      f = read_point_cloud(path);
    }
    return cloud_file_to_dict(std::move(f));
  }, py::arg("path"));

  m.def("read_mesh", [](const std::string& path) {
    Mesh mesh;
    {
      py::gil_scoped_release nogil;
      mesh = read_mesh(path);
    }
    const bool has_normals = mesh.vertex_normals.rows() > 0;
    py::object normals = has_normals ? py::object(array_from_points(std::move(mesh.vertex_normals))) : py::none();
    return py::make_tuple(array_from_points(std::move(mesh.vertices)), array_from_faces(std::move(mesh.faces)), normals);
  }, py::arg("path"));

  m.def("write_point_cloud", [](const std::string& path, const py::array& positions, const py::object& normals,
                                const py::object& colors, bool ascii) {
    PointCloud c = cloud_from_arrays(positions, normals, colors);
    py::gil_scoped_release nogil;
    validate_point_cloud(c, "write_point_cloud");
    write_point_cloud(path, c, ascii);
  }, py::arg("path"), py::arg("positions"), py::arg("normals") = py::none(), py::arg("colors") = py::none(),
     py::arg("ascii") = false);
}

}  // namespace infermod::python
