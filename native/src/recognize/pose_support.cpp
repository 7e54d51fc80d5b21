#include "infermod/recognize/pose_support.h"

#include <algorithm>

namespace infermod {

PoseSupport pose_support(const CloudView& cloud, const TemplateModel& model, const Similarity& pose, double distance,
                         int samples) {
  PoseSupport s;
  const Eigen::Index step = std::max<Eigen::Index>(1, model.dense.rows() / std::max(1, samples));
  const float d2max = static_cast<float>(distance * distance);
  Indices idx;
  std::vector<float> d2;
  for (Eigen::Index i = 0; i < model.dense.rows(); i += step) {
    ++s.tested;
    const Eigen::Vector3d y = pose.apply(model.dense.row(i).transpose());
    cloud.knn_candidates(y.cast<float>(), 4, static_cast<float>(distance), idx, d2);
    const Eigen::Vector3f n = pose.apply_normal(model.dense_normals.row(i).transpose()).cast<float>();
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
