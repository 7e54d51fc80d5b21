#include "infermod/recognize/pose_support.h"

#include <algorithm>

#include "infermod/recognize/visibility_map.h"

namespace infermod {

PoseSupport pose_support(const CloudView& cloud, const TemplateModel& model, const Similarity& pose, double distance,
                         int samples) {
  PoseSupport s;
  const Eigen::Index step = std::max<Eigen::Index>(1, model.dense.rows() / std::max(1, samples));
  const float d2max = static_cast<float>(distance * distance);
  Indices idx;
  std::vector<float> d2;
  for (Eigen::Index i = 0; i < model.dense.rows(); i += step) {
    const Eigen::Vector3d y = pose.apply(model.dense.row(i).transpose());
    const Eigen::Vector3f n = pose.apply_normal(model.dense_normals.row(i).transpose()).cast<float>();
    // With a viewpoint, samples the scanner could not have seen (facing away, or hidden
    // behind observed points) neither support nor count against the pose.
    if (cloud.visibility) {
      const Visibility seen = cloud.visibility->classify_surface(y, n.cast<double>(), distance);
      if (seen == Visibility::Unknown || seen == Visibility::Hidden) continue;
    }
    ++s.tested;
    cloud.knn_candidates(y.cast<float>(), 4, static_cast<float>(distance), idx, d2);
    for (std::size_t k = 0; k < idx.size(); ++k) {
      if (d2[k] > d2max) break;
      if (!cloud.active[static_cast<std::size_t>(idx[k])]) continue;
      if (cloud.normals.row(idx[k]).dot(n) < 0.5f) continue;
      ++s.supported;
      break;
    }
  }
  return s;
}

}  // namespace infermod
