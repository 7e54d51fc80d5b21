// Binding of the surface module: MLS projection and meshing. Docstrings live in
// addon/core/__init__.py.
#include "bind_common.h"
#include "infermod/base/error.h"
#include "infermod/surface/mesh_from_samples.h"
#include "infermod/surface/mls_project.h"

namespace infermod::python {

namespace {

MlsOptions mls_options(float h, float h_factor, float c, float support, int max_neighbors, int max_iterations,
                       float tolerance, float bracket) {
  MlsOptions o;
  o.h = h;
  o.h_factor = h_factor;
  o.c = c;
  o.support = support;
  o.max_neighbors = max_neighbors;
  o.max_iterations = max_iterations;
  o.tolerance = tolerance;
  o.bracket = bracket;
  return o;
}

}  // namespace

void bind_surface(py::module_& m) {
  const MlsOptions dm;
  m.def("mls_project", [](const py::array& points, const py::array& normals, const py::object& queries, float h,
                          float h_factor, float c, float support, int max_neighbors, int max_iterations, float tolerance,
                          float bracket, py::object progress) {
    const Points p = points_from_array(points, "points");
    const Points n = points_from_array(normals, "normals");
    const Points q = queries.is_none() ? p : points_from_array(queries.cast<py::array>(), "queries");
    const MlsOptions o = mls_options(h, h_factor, c, support, max_neighbors, max_iterations, tolerance, bracket);
    PyProgress prog(std::move(progress));
    MlsResult r;
    {
      py::gil_scoped_release nogil;
      r = mls_project(p, n, q, o, prog);
    }
    py::dict out;
    out["points"] = array_from_points(std::move(r.points));
    out["normals"] = array_from_points(std::move(r.normals));
    out["h"] = r.h;
    out["spacing"] = r.spacing;
    out["mean_iterations"] = r.mean_iterations;
    out["not_converged"] = r.not_converged;
    out["seconds"] = r.seconds;
    return out;
  }, py::arg("points"), py::arg("normals"), py::arg("queries") = py::none(), py::arg("h") = dm.h,
     py::arg("h_factor") = dm.h_factor, py::arg("c") = dm.c, py::arg("support") = dm.support,
     py::arg("max_neighbors") = dm.max_neighbors, py::arg("max_iterations") = dm.max_iterations,
     py::arg("tolerance") = dm.tolerance, py::arg("bracket") = dm.bracket, py::arg("progress") = py::none());

  const MeshFromSamplesOptions dmesh;
  m.def("mesh_from_samples", [](const py::array& points, const py::array& normals, float voxel_size, float voxel_factor,
                                int band_width, float h, float h_factor, float c, int max_iterations, float tolerance,
                                float adaptivity, double min_component_volume_fraction, bool project, py::object progress) {
    const Points p = points_from_array(points, "points");
    const Points n = points_from_array(normals, "normals");
    MeshFromSamplesOptions o;
    o.mls.h = h;
    o.mls.h_factor = h_factor;
    o.mls.c = c;
    o.mls.max_iterations = max_iterations;
    o.mls.tolerance = tolerance;
    o.grid.voxel_size = voxel_size;
    o.grid.voxel_factor = voxel_factor;
    o.grid.band_width = band_width;
    o.adaptivity = adaptivity;
    o.min_component_volume_fraction = min_component_volume_fraction;
    o.project = project;
    PyProgress prog(std::move(progress));
    MeshFromSamplesResult r;
    {
      py::gil_scoped_release nogil;
      r = mesh_from_samples(p, n, o, prog);
    }
    py::dict out;
    out["vertices"] = array_from_points(std::move(r.mesh.vertices));
    out["faces"] = array_from_faces(std::move(r.mesh.faces));
    out["h"] = r.h;
    out["spacing"] = r.spacing;
    out["voxel_size"] = r.voxel_size;
    out["active_voxels"] = r.active_voxels;
    out["components"] = r.components;
    out["components_removed"] = r.components_removed;
    py::dict t;
    t["projection"] = r.projection_seconds;
    t["grid"] = r.grid_seconds;
    t["meshing"] = r.meshing_seconds;
    t["cleanup"] = r.cleanup_seconds;
    t["total"] = r.total_seconds;
    out["seconds"] = t;
    return out;
  }, py::arg("points"), py::arg("normals"), py::arg("voxel_size") = dmesh.grid.voxel_size,
     py::arg("voxel_factor") = dmesh.grid.voxel_factor, py::arg("band_width") = dmesh.grid.band_width,
     py::arg("h") = dmesh.mls.h, py::arg("h_factor") = dmesh.mls.h_factor, py::arg("c") = dmesh.mls.c,
     py::arg("max_iterations") = dmesh.mls.max_iterations, py::arg("tolerance") = dmesh.mls.tolerance,
     py::arg("adaptivity") = dmesh.adaptivity, py::arg("min_component_volume_fraction") = dmesh.min_component_volume_fraction,
     py::arg("project") = dmesh.project, py::arg("progress") = py::none());
}

}  // namespace infermod::python
