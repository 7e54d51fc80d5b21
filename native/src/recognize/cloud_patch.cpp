#include "infermod/recognize/cloud_patch.h"

#include <cmath>

#include "infermod/priors/moment_signature.h"
#include "infermod/recognize/patch_descriptor.h"

namespace infermod {
namespace {
constexpr std::size_t kMaxSignaturePoints = 160;
}  // namespace

Indices CloudView::candidates_within(const Eigen::Vector3f& center, float radius) const {
  if (!active_tree) return tree.radius(center, radius);
  Indices out = active_tree->radius(center, radius);
  for (auto& i : out) i = (*active_ids)[static_cast<std::size_t>(i)];
  return out;
}

void CloudView::knn_candidates(const Eigen::Vector3f& q, int k, float max_distance, Indices& indices, std::vector<float>& d2) const {
  if (!active_tree) return tree.knn_within(q, k, max_distance, indices, d2);
  active_tree->knn_within(q, k, max_distance, indices, d2);
  for (auto& i : indices) i = (*active_ids)[static_cast<std::size_t>(i)];
}

std::int32_t CloudView::nearest_active(const Eigen::Vector3f& q, float max_distance, float& d2, int k) const {
  thread_local Indices idx;
  thread_local std::vector<float> dist;
  // The active tree is rebuilt as points leave, so its nearest point is almost always active.
  for (const int kk : {1, k}) {
    if (kk == 1 && !active_tree) continue;
    knn_candidates(q, kk, max_distance, idx, dist);
    for (std::size_t n = 0; n < idx.size(); ++n)
      if (active[static_cast<std::size_t>(idx[n])]) return d2 = dist[n], idx[n];
    if (idx.size() < static_cast<std::size_t>(kk)) break;  // nothing further within reach
  }
  return -1;
}

Indices cloud_patch_points(const CloudView& cloud, const Eigen::Vector3d& center, const Eigen::Vector3d& normal,
                           double radius, double alpha_degrees) {
  const double cos_alpha = std::cos(alpha_degrees * 3.14159265358979323846 / 180.0);
  const Eigen::Vector3f n = normal.cast<float>();
  Indices out;
  for (const std::int32_t i : cloud.candidates_within(center.cast<float>(), static_cast<float>(radius))) {
    if (!cloud.active[static_cast<std::size_t>(i)]) continue;
    if (cloud.normals.row(i).dot(n) < cos_alpha) continue;
    out.push_back(i);
  }
  return out;
}

CloudPatch construct_cloud_patch(const CloudView& cloud, const Eigen::Vector3d& center, const Eigen::Vector3d& normal,
                                 double radius, double alpha_degrees, int omega, int min_points) {
  CloudPatch patch;
  patch.points = cloud_patch_points(cloud, center, normal, radius, alpha_degrees);
  if (static_cast<int>(patch.points.size()) < min_points || patch.points.size() < 3) return patch;
  // A dense scan holds far more points per patch than the signature needs; every stride-th of
  // the points (sorted by distance, so the subset spreads like the whole) stands in for them.
  const std::size_t stride = (patch.points.size() + kMaxSignaturePoints - 1) / kMaxSignaturePoints;
  const auto count = static_cast<Eigen::Index>((patch.points.size() + stride - 1) / stride);
  PointsD p(count, 3), n(count, 3);
  for (Eigen::Index k = 0; k < count; ++k) {
    const std::int32_t i = patch.points[static_cast<std::size_t>(k) * stride];
    p.row(k) = cloud.positions.row(i).cast<double>();
    n.row(k) = cloud.normals.row(i).cast<double>();
  }
  patch.frame = canonical_frame(p);
  patch.signature = patch_descriptor(moment_signature(apply_frame(patch.frame, p), omega), patch.frame, n);
  return patch;
}

}  // namespace infermod
