#include <pybind11/stl.h>

#include "bind_common.h"
#include "infermod/cloud/estimate_normals.h"
#include "infermod/cloud/estimate_oriented_normals.h"
#include "infermod/cloud/orient_normals.h"
#include "infermod/cloud/remove_statistical_outliers.h"
#include "infermod/cloud/voxel_downsample.h"
#include "infermod/base/error.h"

namespace infermod::python {

void bind_cloud(py::module_& m) {
  m.def("estimate_normals", [](const py::array& positions, int k, py::object progress) {
    const Points p = points_from_array(positions, "positions");
    PyProgress prog(std::move(progress));
    Points n;
    {
      py::gil_scoped_release nogil;
      NormalEstimationOptions opt;
      opt.k = k;
      n = estimate_normals(p, opt, prog);
    }
    return array_from_points(std::move(n));
  }, py::arg("positions"), py::arg("k") = NormalEstimationOptions{}.k, py::arg("progress") = py::none());

  m.def("orient_normals_towards", [](const py::array& positions, const py::array& normals, std::array<float, 3> viewpoint) {
    const Points p = points_from_array(positions, "positions");
    const Points n = points_from_array(normals, "normals");
    Points out;
    {
      py::gil_scoped_release nogil;
      out = orient_normals_towards(p, n, Eigen::Vector3f(viewpoint[0], viewpoint[1], viewpoint[2]));
    }
    return array_from_points(std::move(out));
  }, py::arg("positions"), py::arg("normals"), py::arg("viewpoint"));

  m.def("orient_normals_by_propagation", [](const py::array& positions, const py::array& normals, int k, py::object progress) {
    const Points p = points_from_array(positions, "positions");
    const Points n = points_from_array(normals, "normals");
    PyProgress prog(std::move(progress));
    Points out;
    {
      py::gil_scoped_release nogil;
      NormalPropagationOptions opt;
      opt.k = k;
      out = orient_normals_by_propagation(p, n, opt, prog);
    }
    return array_from_points(std::move(out));
  }, py::arg("positions"), py::arg("normals"), py::arg("k") = NormalPropagationOptions{}.k, py::arg("progress") = py::none());

  m.def("voxel_downsample", [](const py::array& positions, const py::object& normals, const py::object& colors, float voxel_size) {
    PointCloud c;
    c.positions = points_from_array(positions, "positions");
    if (!normals.is_none()) c.normals = points_from_array(normals.cast<py::array>(), "normals");
    if (!colors.is_none()) c.colors = points_from_array(colors.cast<py::array>(), "colors");
    PointCloud out;
    {
      py::gil_scoped_release nogil;
      validate_point_cloud(c, "voxel_downsample input");
      out = voxel_downsample(c, voxel_size);
    }
    const bool hn = out.has_normals(), hc = out.has_colors();
    return py::make_tuple(array_from_points(std::move(out.positions)),
                          hn ? py::object(array_from_points(std::move(out.normals))) : py::none(),
                          hc ? py::object(array_from_points(std::move(out.colors))) : py::none());
  }, py::arg("positions"), py::arg("normals") = py::none(), py::arg("colors") = py::none(), py::arg("voxel_size"));

  m.def("statistical_inliers", [](const py::array& positions, int k, double std_ratio) {
    const Points p = points_from_array(positions, "positions");
    Indices kept;
    {
      py::gil_scoped_release nogil;
      StatisticalOutlierOptions opt;
      opt.k = k;
      opt.std_ratio = std_ratio;
      kept = statistical_inliers(p, opt);
    }
    return array_from_indices(std::move(kept));
  }, py::arg("positions"), py::arg("k") = StatisticalOutlierOptions{}.k,
     py::arg("std_ratio") = StatisticalOutlierOptions{}.std_ratio);

  m.def("estimate_oriented_normals", [](const py::array& positions, int k, py::object progress) {
    PointCloud c;
    c.positions = points_from_array(positions, "positions");
    PyProgress prog(std::move(progress));
    NormalOrientation how;
    {
      py::gil_scoped_release nogil;
      validate_point_cloud(c, "positions");
      how = estimate_oriented_normals(c, k, prog);
    }
    return py::make_tuple(array_from_points(std::move(c.normals)), std::string(to_string(how)));
  }, py::arg("positions"), py::arg("k") = 16, py::arg("progress") = py::none());
}

}  // namespace infermod::python
