#include "infermod/reconstruct/point_template.h"

#include "infermod/base/error.h"
#include "infermod/cloud/estimate_oriented_normals.h"
#include "infermod/surface/mesh_from_samples.h"

namespace infermod {

Mesh mesh_point_template(const std::string& name, PointCloud points, Progress& progress) {
  INFERMOD_CHECK(points.size() >= kMinTemplatePoints, "template " << name << " is a point cloud of " << points.size()
                                                                  << " points; at least " << kMinTemplatePoints
                                                                  << " are needed to mesh it (or give a mesh)");
  validate_point_cloud(points, ("template " + name).c_str());
  if (!points.has_normals()) estimate_oriented_normals(points, 16, progress);
  try {
    MeshFromSamplesResult r = mesh_from_samples(points.positions, points.normals, {}, progress);
    return std::move(r.mesh);
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    INFERMOD_CHECK(false, "template " << name << ": its points give no surface to recognize (" << e.what() << ")");
  }
  return {};
}

}  // namespace infermod
