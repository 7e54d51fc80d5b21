#include "infermod/cloud/estimate_normals.h"

#include <algorithm>
#include <cmath>

#include "cloud/detail/check_positions.h"
#include "cloud/detail/neighborhood_pass.h"
#include "cloud/detail/neighborhood_scatter.h"
#include "cloud/detail/plane_fit.h"
#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

namespace {

const char* const kStage = "estimating normals";

}  // namespace

Points estimate_normals(const Points& positions, const NormalEstimationOptions& options, Progress& progress) {
  INFERMOD_CHECK(options.k >= 3, "estimate_normals: k must be >= 3, got " << options.k);
  INFERMOD_CHECK(options.radius >= 0.0 && std::isfinite(options.radius), "estimate_normals: radius must be >= 0, got " << options.radius);
  INFERMOD_CHECK(options.max_neighbors >= options.k,
                 "estimate_normals: max_neighbors must be >= k (" << options.k << "), got " << options.max_neighbors);
  INFERMOD_CHECK(positions.rows() >= 3, "estimate_normals: need at least 3 points, got " << positions.rows());
  detail::check_finite_positions(positions, "estimate_normals");
  progress.step(0.0, kStage);

  // More neighbors than points would only repeat the whole cloud; KdTree clamps k anyway.
  const int k = static_cast<int>(std::min<Eigen::Index>(options.k, positions.rows()));
  const auto radius = static_cast<float>(options.radius);
  Points normals(positions.rows(), 3);
  detail::for_each_neighborhood(positions, k, progress, kStage,
                                 [&](std::int32_t i, const KdTree& tree, Indices& neighbors, const std::vector<float>& squared) {
                                   if (radius > 0.0f && squared.back() < radius * radius) neighbors = tree.radius(positions.row(i).transpose(), radius, options.max_neighbors);
                                   normals.row(i) = detail::scatter_plane(detail::neighborhood_scatter(positions, neighbors)).normal.transpose();
                                 });
  return normals;
}

}  // namespace infermod
