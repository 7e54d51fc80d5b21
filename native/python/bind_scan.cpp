#include <pybind11/stl.h>

#include "bind_common.h"
#include "infermod/base/error.h"
#include "infermod/scan/simulate_scan.h"

namespace infermod::python {

namespace {

Eigen::Vector3f vec3(const std::vector<float>& v, const char* name) {
  INFERMOD_CHECK(v.size() == 3, name << ": expected 3 numbers, got " << v.size());
  return {v[0], v[1], v[2]};
}

}  // namespace

void bind_scan(py::module_& m) {
  m.def(
      "simulate_scan",
      [](const std::vector<std::pair<py::array, py::array>>& objects, const std::string& sensor, int views,
         const std::vector<std::vector<float>>& viewpoints, const std::vector<std::vector<float>>& targets, int resolution,
         double noise, double keep, bool ground, double ground_z, double distance, double elevation, std::uint64_t seed) {
        std::vector<Mesh> meshes;
        for (std::size_t i = 0; i < objects.size(); ++i) {
          const std::string name = "objects[" + std::to_string(i) + "]";
          Mesh mesh;
          mesh.vertices = points_from_array(objects[i].first, (name + " vertices").c_str());
          mesh.faces = faces_from_array(objects[i].second, name + " faces");
          meshes.push_back(std::move(mesh));
        }
        ScanOptions o;
        o.sensor = default_sensor_model(parse_sensor(sensor));
        o.views = views, o.resolution = resolution, o.noise = noise, o.keep = keep, o.ground = ground, o.ground_z = ground_z;
        o.distance = distance, o.elevation_degrees = elevation, o.seed = seed;
        for (const auto& v : viewpoints) o.viewpoints.push_back(vec3(v, "viewpoints"));
        for (const auto& t : targets) o.targets.push_back(vec3(t, "targets"));
        ScanResult r;
        {
          py::gil_scoped_release release;
          r = simulate_scan(meshes, o);
        }
        py::dict d;
        d["positions"] = array_from_points(std::move(r.cloud.positions));
        d["normals"] = array_from_points(std::move(r.cloud.normals));
        d["instance"] = py::array_t<std::int32_t>(static_cast<py::ssize_t>(r.instance.size()), r.instance.data());
        d["view"] = py::array_t<std::int32_t>(static_cast<py::ssize_t>(r.view.size()), r.view.data());
        py::list vps, images;
        for (const auto& v : r.viewpoints) vps.append(py::make_tuple(v.x(), v.y(), v.z()));
        for (auto& v : r.images) {
          py::dict im;
          im["width"] = v.width, im["height"] = v.height, im["focal_px"] = v.focal_px;
          im["viewpoint"] = py::make_tuple(v.viewpoint.x(), v.viewpoint.y(), v.viewpoint.z());
          Points rot = v.rotation;
          im["rotation"] = array_from_points(std::move(rot));
          im["positions"] = array_from_points(std::move(v.positions));
          im["instance"] = py::array_t<std::int32_t>(static_cast<py::ssize_t>(v.instance.size()), v.instance.data());
          images.append(im);
        }
        d["viewpoints"] = vps;
        d["images"] = images;
        d["rays"] = r.rays;
        d["hits"] = r.hits;
        return d;
      },
      py::arg("objects"), py::arg("sensor"), py::arg("views"), py::arg("viewpoints"), py::arg("targets"), py::arg("resolution"),
      py::arg("noise"), py::arg("keep"), py::arg("ground"), py::arg("ground_z"), py::arg("distance"), py::arg("elevation"),
      py::arg("seed"));
}

}  // namespace infermod::python
