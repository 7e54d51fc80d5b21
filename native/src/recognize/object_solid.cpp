#include "infermod/recognize/object_solid.h"

#include "infermod/cloud/voxel_downsample.h"
#include "infermod/base/error.h"
#include "infermod/eval/mesh_quality.h"

namespace infermod {
namespace {

Mesh posed(const Mesh& mesh, const Similarity& pose) {
  Mesh out = mesh;
  for (Eigen::Index v = 0; v < out.vertices.rows(); ++v)
    out.vertices.row(v) = pose.apply(out.vertices.row(v).cast<double>().transpose()).cast<float>().transpose();
  return out;
}

}  // namespace

std::string faces_solid_problem(const TemplateModel& model) {
  if (model.closed_mesh.faces.rows() == 0) return "template " + model.name + " has no faces";
  const MeshTopology t = mesh_topology(model.closed_mesh);
  if (t.watertight) return "";
  return "template " + model.name + ": its faces do not close (" + std::to_string(t.boundary_edges) + " boundary and " +
         std::to_string(t.nonmanifold_edges) + " non-manifold edges after capping its holes)";
}

ObjectSolid build_object_solid(const TemplateModel& model, const StructureResult& s, const Similarity& pose,
                               const ObjectSolidOptions& o, Progress& progress) {
  INFERMOD_CHECK(o.voxel_fraction > 0.0 && o.thin_fraction >= 0.0 && o.max_patch_offset_fraction >= 0.0,
                 "object solid: voxel_fraction must be > 0, thin_fraction and max_patch_offset_fraction >= 0");
  if (o.mesh == SolidMesh::Faces && faces_solid_problem(model).empty()) {
    ObjectSolid out;
    out.mesh = posed(model.closed_mesh, pose);
    out.from_template = true;
    return out;
  }
  const TemplatePriors& p = model.priors;
  const double radius = p.delta * pose.scale;
  PointCloud merged;
  merged.positions.resize(p.subsamples.rows() + model.cap_samples.rows(), 3);
  merged.normals.resize(merged.positions.rows(), 3);
  Eigen::Index row = 0;
  for (std::int32_t i = 0; i < p.size(); ++i) {
    const Similarity* t = &pose;
    const Similarity& own = s.transforms[static_cast<std::size_t>(i)];
    if (s.state[static_cast<std::size_t>(i)] == NodeState::Fitted) {
      const Eigen::Vector3d mu = p.samples.row(i).transpose();
      if ((own.apply(mu) - pose.apply(mu)).norm() <= o.max_patch_offset_fraction * radius) t = &own;
    }
    for (auto k = p.subsample_offsets[static_cast<std::size_t>(i)]; k < p.subsample_offsets[static_cast<std::size_t>(i) + 1]; ++k, ++row) {
      merged.positions.row(row) = t->apply(p.subsamples.row(k).transpose()).cast<float>().transpose();
      merged.normals.row(row) = t->apply_normal(p.subsample_normals.row(k).transpose()).cast<float>().transpose();
    }
  }
  for (Eigen::Index k = 0; k < model.cap_samples.rows(); ++k, ++row) {
    merged.positions.row(row) = pose.apply(model.cap_samples.row(k).transpose()).cast<float>().transpose();
    merged.normals.row(row) = pose.apply_normal(model.cap_normals.row(k).transpose()).cast<float>().transpose();
  }
  if (o.thin_fraction > 0.0) merged = voxel_downsample(merged, static_cast<float>(o.thin_fraction * radius));
  ObjectSolid out;
  out.samples = merged.size();
  MeshFromSamplesOptions mo = o.surface;
  if (mo.grid.voxel_size <= 0.0f) mo.grid.voxel_size = static_cast<float>(o.voxel_fraction * radius);
  out.surface = mesh_from_samples(merged.positions, merged.normals, mo, progress);
  out.mesh = out.surface.mesh;
  if (o.template_fallback && model.closed_mesh.faces.rows() > 0 && !mesh_topology(out.mesh).watertight &&
      mesh_topology(model.closed_mesh).watertight) {
    out.mesh = posed(model.closed_mesh, pose);
    out.from_template = true;
  }
  return out;
}

}  // namespace infermod
