// Binding of the generate module (Ch. IV): curve makers and generate_object. Docstrings live in
// addon/core/generate.py.
#include <pybind11/stl.h>

#include <cstring>

#include "bind_common.h"
#include "infermod/base/error.h"
#include "infermod/eval/mesh_quality.h"
#include "infermod/generate/generate_object.h"

namespace infermod::python {

namespace {

PointsD points_d_from_array(const py::array& a, const char* name) {
  INFERMOD_CHECK(a.dtype().is(py::dtype::of<double>()), name << " must be float64, got " << std::string(py::str(a.dtype())));
  INFERMOD_CHECK(a.ndim() == 2 && a.shape(1) == 3, name << " must have shape (N, 3)");
  INFERMOD_CHECK(a.flags() & py::array::c_style, name << " must be C-contiguous");
  PointsD out(a.shape(0), 3);
  if (a.shape(0) > 0) std::memcpy(out.data(), a.data(), static_cast<std::size_t>(a.shape(0)) * 3 * sizeof(double));
  return out;
}

py::array array_from_points_d(const PointsD& p) {
  py::array_t<double> a({static_cast<py::ssize_t>(p.rows()), static_cast<py::ssize_t>(3)});
  if (p.rows() > 0) std::memcpy(a.mutable_data(), p.data(), static_cast<std::size_t>(p.rows()) * 3 * sizeof(double));
  return std::move(a);
}

}  // namespace

void bind_generate(py::module_& m) {
  m.def("mesh_quality", [](const py::array& vertices, const py::array& faces, bool self_intersections) {
    Mesh mesh;
    mesh.vertices = points_from_array(vertices, "vertices");
    mesh.faces = faces_from_array(faces, "faces");
    MeshTopology t;
    std::size_t crossings = 0;
    {
      py::gil_scoped_release nogil;
      t = mesh_topology(mesh);
      if (self_intersections) crossings = count_self_intersections(mesh);
    }
    py::dict out;
    out["vertices"] = t.vertices;
    out["faces"] = t.faces;
    out["boundary_edges"] = t.boundary_edges;
    out["nonmanifold_edges"] = t.nonmanifold_edges;
    out["misoriented_edges"] = t.misoriented_edges;
    out["nonmanifold_vertices"] = t.nonmanifold_vertices;
    out["components"] = t.components;
    out["manifold"] = t.manifold;
    out["watertight"] = t.watertight;
    out["self_intersections"] = self_intersections ? py::int_(crossings) : py::object(py::none());
    return out;
  }, py::arg("vertices"), py::arg("faces"), py::arg("self_intersections") = true);
  m.def("hilbert_curve", [](int order, double step, bool three_d) { return array_from_points_d(hilbert_curve(order, step, three_d)); },
        py::arg("order"), py::arg("step"), py::arg("three_d") = false);
  m.def("turtle_walk", [](int steps, double step, bool three_d, std::uint64_t seed) {
    return array_from_points_d(turtle_walk(steps, step, three_d, seed));
  }, py::arg("steps"), py::arg("step"), py::arg("three_d") = false, py::arg("seed") = 1);
  const RandomWalkOptions rw;
  m.def("random_walk", [](int min_vertices, int max_vertices, std::array<double, 3> box, double min_segment, double clearance,
                          double max_turn_degrees, int attempts, std::uint64_t seed) {
    RandomWalkOptions o;
    o.min_vertices = min_vertices;
    o.max_vertices = max_vertices;
    o.box = Eigen::Vector3d(box[0], box[1], box[2]);
    o.min_segment = min_segment;
    o.clearance = clearance;
    o.max_turn_degrees = max_turn_degrees;
    o.attempts = attempts;
    return array_from_points_d(random_walk(o, seed));
  }, py::arg("min_vertices") = rw.min_vertices, py::arg("max_vertices") = rw.max_vertices,
     py::arg("box") = std::array<double, 3>{rw.box.x(), rw.box.y(), rw.box.z()}, py::arg("min_segment") = rw.min_segment,
     py::arg("clearance") = rw.clearance, py::arg("max_turn_degrees") = rw.max_turn_degrees,
     py::arg("attempts") = rw.attempts, py::arg("seed") = 1);
  m.def("check_curve", [](const py::array& points, std::vector<double> tilt) {
    const Parameterization c = make_parameterization(points_d_from_array(points, "points"), tilt);
    return c.length();
  }, py::arg("points"), py::arg("tilt") = std::vector<double>{});
  m.def("default_curve_step", [](const py::array& vertices, int axis) {
    Annotations a;
    a.axis = axis;
    return default_curve_step(points_from_array(vertices, "vertices"), a);
  }, py::arg("vertices"), py::arg("axis") = -1);

  const GenerateOptions d;
  m.def("generate_object", [](const py::array& vertices, const py::array& faces, const py::object& axis, const py::object& repeat,
                              const py::object& interchange,
                              const py::array& curve_points, std::vector<double> tilt, double node_spacing,
                              double sample_spacing, int relax_iterations, int support_required, double strip_width,
                              float voxel_size, std::uint64_t seed, bool build_mesh, const std::string& solid,
                              py::object progress) {
    const Points v = points_from_array(vertices, "vertices");
    const Faces f = faces_from_array(faces, "faces");
    // Ids are checked here, not by pybind11's conversion: 2**40 must be an InfermodError naming it.
    Annotations a;
    a.axis = int32_from(axis, "axis");
    a.repeat = int32_list_from(repeat, "annotations repeat");
    INFERMOD_CHECK(py::isinstance<py::sequence>(interchange), "annotations interchange must be a list of (name, parts)");
    for (const py::handle set : interchange) {
      const py::tuple t = set.cast<py::tuple>();
      INFERMOD_CHECK(t.size() == 2, "annotations interchange: each set must be (name, parts)");
      const std::string name = t[0].cast<std::string>();
      std::vector<std::vector<std::int32_t>> parts;
      const py::object listed = t[1];
      INFERMOD_CHECK(py::isinstance<py::sequence>(listed), "interchange set " << name << ": parts must be a list of id lists");
      for (const py::handle part : listed) parts.push_back(int32_list_from(part, "interchange set " + name + " part"));
      a.interchange.push_back({name, parts});
    }
    const Parameterization curve = make_parameterization(points_d_from_array(curve_points, "curve points"), tilt);
    GenerateOptions o;
    o.node_spacing = node_spacing;
    o.sample_spacing = sample_spacing;
    o.relax_iterations = relax_iterations;
    o.support_required = support_required;
    o.strip_width = strip_width;
    o.mesh.grid.voxel_size = voxel_size;
    o.seed = seed;
    o.build_mesh = build_mesh;
    INFERMOD_CHECK(solid == "samples" || solid == "faces", "solid must be 'samples' or 'faces', got '" << solid << "'");
    o.solid = solid == "faces" ? GenerateSolid::Faces : GenerateSolid::Samples;
    PyProgress prog(std::move(progress));
    GenerateResult r;
    {
      py::gil_scoped_release nogil;
      r = generate_object(v, f, a, curve, o, prog);
    }
    py::dict out;
    out["vertices"] = array_from_points(std::move(r.mesh.vertices));
    out["faces"] = array_from_faces(std::move(r.mesh.faces));
    out["samples"] = array_from_points(std::move(r.samples));
    out["normals"] = array_from_points(std::move(r.normals));
    const auto& c = r.counts;
    py::dict counts;
    counts["nodes"] = c.nodes;
    counts["edges"] = c.edges;
    counts["boundary_edges"] = c.boundary_edges;
    counts["anchor_nodes"] = c.anchor_nodes;
    counts["annotated_nodes"] = c.annotated_nodes;
    counts["template_samples"] = c.template_samples;
    counts["repetitions"] = c.repetitions;
    counts["fitted_patches"] = c.fitted_patches;
    counts["petri_steps"] = c.petri_steps;
    counts["trial_seeds"] = c.trial_seeds;
    counts["places"] = c.places;
    counts["transitions"] = c.transitions;
    counts["placed_samples"] = c.placed_samples;
    counts["removed_samples"] = c.removed_samples;
    counts["filler_samples"] = c.filler_samples;
    counts["joints"] = c.joints;
    counts["cut_triangles"] = c.cut_triangles;
    counts["split_edges"] = c.split_edges;
    out["counts"] = counts;
    py::dict t;
    t["sampling"] = r.timings.sampling;
    t["fitting"] = r.timings.fitting;
    t["articulation"] = r.timings.articulation;
    t["solid"] = r.timings.solid;
    t["total"] = r.timings.total;
    out["seconds"] = t;
    py::array_t<std::int32_t> picks({static_cast<py::ssize_t>(r.picks.size()), static_cast<py::ssize_t>(4)});
    for (std::size_t i = 0; i < r.picks.size(); ++i) {
      picks.mutable_at(i, 0) = r.picks[i].set;
      picks.mutable_at(i, 1) = r.picks[i].slot;
      picks.mutable_at(i, 2) = r.picks[i].repetition;
      picks.mutable_at(i, 3) = r.picks[i].part;
    }
    out["picks"] = picks;
    out["stretch"] = r.stretch;
    out["sample_spacing"] = r.sample_spacing;
    out["node_spacing"] = r.node_spacing;
    out["cross_section_radius"] = r.cross_section_radius;
    out["axis"] = r.axis;
    return out;
  }, py::arg("vertices"), py::arg("faces"), py::arg("axis") = -1, py::arg("repeat") = py::list(),
     py::arg("interchange") = py::list(), py::arg("curve_points"), py::arg("tilt") = std::vector<double>{}, py::arg("node_spacing") = d.node_spacing,
     py::arg("sample_spacing") = d.sample_spacing, py::arg("relax_iterations") = d.relax_iterations,
     py::arg("support_required") = d.support_required, py::arg("strip_width") = d.strip_width,
     py::arg("voxel_size") = d.mesh.grid.voxel_size, py::arg("seed") = d.seed, py::arg("build_mesh") = d.build_mesh,
     py::arg("solid") = std::string(d.solid == GenerateSolid::Faces ? "faces" : "samples"), py::arg("progress") = py::none());
}

}  // namespace infermod::python
