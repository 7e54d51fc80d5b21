#include "infermod/recognize/point_removal.h"

#include <cmath>

#include "infermod/base/error.h"

namespace infermod {

Indices points_to_remove(const CloudView& cloud, const TemplateModel& model, const Similarity& pose,
                         const RemovalOptions& o) {
  INFERMOD_CHECK(o.margin >= 0.0, "removal margin must be >= 0, got " << o.margin);
  INFERMOD_CHECK(o.mode == RemovalMode::BoundingBox || o.distance > 0.0, "surface removal needs a distance > 0");
  const Similarity inv = pose.inverse();
  const double m = o.margin / pose.scale;  // template units
  const Eigen::Vector3d lo = model.box_min.array() - m, hi = model.box_max.array() + m;
  const Eigen::Vector3d center = pose.apply(0.5 * (model.box_min + model.box_max));
  const double radius = 0.5 * model.diameter * pose.scale + o.margin * std::sqrt(3.0);
  Indices out, nn;
  std::vector<float> d2;
  for (const std::int32_t i : cloud.candidates_within(center.cast<float>(), static_cast<float>(radius))) {
    if (!cloud.active[static_cast<std::size_t>(i)]) continue;
    const Eigen::Vector3d q = inv.apply(cloud.positions.row(i).cast<double>().transpose());
    if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) continue;
    if (o.mode == RemovalMode::Surface) {
      model.dense_tree->knn(q.cast<float>(), 1, nn, d2);
      const Eigen::Vector3d diff = q - model.dense.row(nn[0]).transpose();
      const double along = diff.dot(model.dense_normals.row(nn[0]).transpose());
      const double side2 = std::max(0.0, diff.squaredNorm() - along * along - model.dense_spacing * model.dense_spacing);
      const double dist = std::sqrt(side2 + along * along) * pose.scale;
      if (dist > o.distance && along > 0.0) continue;  // outside and away from the surface: another object's
    }
    out.push_back(i);
  }
  return out;
}

}  // namespace infermod
