#include "infermod/geometry/point_cloud.h"

#include "infermod/base/error.h"

namespace infermod {

PointCloud select_points(const PointCloud& cloud, const Indices& indices) {
  PointCloud out;
  out.viewpoint = cloud.viewpoint;
  const auto n = static_cast<Eigen::Index>(indices.size());
  out.positions.resize(n, 3);
  if (cloud.has_normals()) out.normals.resize(n, 3);
  if (cloud.has_colors()) out.colors.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto src = indices[static_cast<std::size_t>(i)];
    INFERMOD_CHECK(src >= 0 && src < cloud.positions.rows(),
                   "select_points: index " << src << " out of range for " << cloud.size() << " points");
    out.positions.row(i) = cloud.positions.row(src);
    if (cloud.has_normals()) out.normals.row(i) = cloud.normals.row(src);
    if (cloud.has_colors()) out.colors.row(i) = cloud.colors.row(src);
  }
  return out;
}

void validate_point_cloud(const PointCloud& cloud, const char* what) {
  const auto n = cloud.positions.rows();
  INFERMOD_CHECK(!cloud.has_normals() || cloud.normals.rows() == n,
                 what << ": " << cloud.normals.rows() << " normals for " << n << " points");
  INFERMOD_CHECK(!cloud.has_colors() || cloud.colors.rows() == n,
                 what << ": " << cloud.colors.rows() << " colors for " << n << " points");
  for (Eigen::Index i = 0; i < n; ++i) {
    INFERMOD_CHECK(cloud.positions.row(i).allFinite(), what << ": point " << i << " has a NaN or infinite coordinate");
  }
  if (cloud.has_normals()) {
    for (Eigen::Index i = 0; i < n; ++i)
      INFERMOD_CHECK(cloud.normals.row(i).allFinite(), what << ": normal " << i << " is NaN or infinite");
  }
}

}  // namespace infermod
