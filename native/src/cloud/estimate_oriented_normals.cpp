#include "infermod/cloud/estimate_oriented_normals.h"

namespace infermod {

const char* to_string(NormalOrientation o) {
  return o == NormalOrientation::Viewpoint ? "towards the viewpoint" : "by propagation";
}

NormalOrientation estimate_oriented_normals(PointCloud& cloud, int k, Progress& progress) {
  NormalEstimationOptions opt;
  opt.k = k;
  const Points normals = estimate_normals(cloud.positions, opt, progress);
  if (cloud.viewpoint) {
    cloud.normals = orient_normals_towards(cloud.positions, normals, *cloud.viewpoint);
    return NormalOrientation::Viewpoint;
  }
  NormalPropagationOptions prop;
  prop.k = k;
  cloud.normals = orient_normals_by_propagation(cloud.positions, normals, prop, progress);
  return NormalOrientation::Propagation;
}

}  // namespace infermod
