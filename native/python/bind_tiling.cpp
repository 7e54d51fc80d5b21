// Tiling (docs/tiling.md): tile_cloud and merge_results over numpy arrays; typed and documented
// in addon/core/tiling.py.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bind_common.h"
#include "infermod/base/error.h"
#include "infermod/tiling/merge_results.h"
#include "infermod/tiling/tile_cloud.h"

namespace infermod::python {
namespace {

py::tuple box_tuple(const AxisAlignedBox& b) {
  return py::make_tuple(py::make_tuple(b.min.x(), b.min.y(), b.min.z()), py::make_tuple(b.max.x(), b.max.y(), b.max.z()));
}

AxisAlignedBox box_from(const py::handle& h, const std::string& name) {
  const auto pair = h.cast<std::pair<std::array<float, 3>, std::array<float, 3>>>();
  AxisAlignedBox b{Eigen::Vector3f(pair.first.data()), Eigen::Vector3f(pair.second.data())};
  INFERMOD_CHECK((b.min.array() <= b.max.array()).all(), name << ": min exceeds max");
  return b;
}

Pose pose_from(const py::handle& h, const std::string& name) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  INFERMOD_CHECK(a && a.size() == 16, name << ": expected a 4x4 pose (16 numbers)");
  Pose p;
  for (int i = 0; i < 16; ++i) p(i / 4, i % 4) = a.data()[i];
  return p;
}

}  // namespace

void bind_tiling(py::module_& m) {
  m.def("tile_cloud", [](const py::array& positions, double overlap, int tiles, std::size_t max_points) {
    const Points p = points_from_array(positions, "positions");
    TiledCloud t;
    {
      py::gil_scoped_release nogil;
      t = tile_cloud(p, TileCloudOptions{overlap, max_points, tiles});
    }
    py::list out;
    for (Tile& tile : t.tiles)
      out.append(py::dict(py::arg("core") = box_tuple(tile.core), py::arg("bounds") = box_tuple(tile.bounds),
                          py::arg("points") = array_from_indices(std::move(tile.points)), py::arg("core_points") = tile.core_points));
    return py::dict(py::arg("box") = box_tuple(t.box), py::arg("overlap") = t.overlap, py::arg("tiles") = out);
  });
  m.def("safe_tile_overlap", &safe_tile_overlap);
  m.def("merge_results", [](const py::handle& box, const py::list& cores, const py::list& finds, const py::dict& extents,
                            double duplicate_distance) {
    std::vector<AxisAlignedBox> c;
    for (std::size_t i = 0; i < cores.size(); ++i) c.push_back(box_from(cores[i], "cores[" + std::to_string(i) + "]"));
    std::vector<std::vector<FoundObject>> f(finds.size());
    for (std::size_t t = 0; t < finds.size(); ++t)
      for (const py::handle& o : finds[t].cast<py::list>()) {
        const auto obj = o.cast<py::tuple>();
        INFERMOD_CHECK(obj.size() == 3, "finds[" << t << "]: expected (template, pose, score) tuples");
        FoundObject fo;
        fo.template_name = obj[0].cast<std::string>();
        fo.pose = pose_from(obj[1], "finds[" + std::to_string(t) + "] pose");
        fo.score = obj[2].cast<double>();
        f[t].push_back(std::move(fo));
      }
    std::map<std::string, TemplateExtent> e;
    for (const auto& [name, value] : extents) {
      const auto pair = value.cast<std::pair<std::array<double, 3>, double>>();
      e[name.cast<std::string>()] = {Eigen::Vector3d(pair.first.data()), pair.second};
    }
    const MergedResults r = merge_results(box_from(box, "box"), c, f, e, MergeOptions{duplicate_distance});
    py::list kept;
    for (const MergedFind& k : r.kept) kept.append(py::make_tuple(k.tile, k.object));
    return py::dict(py::arg("kept") = kept, py::arg("outside_core") = r.outside_core, py::arg("duplicates") = r.duplicates);
  });
}

}  // namespace infermod::python
