#include "infermod/cloud/estimate_normals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "cloud/detail/check_positions.h"
#include "cloud/detail/neighbourhood_scatter.h"
#include "infermod/core/error.h"
#include "infermod/spatial/kd_tree.h"
#include "spatial/detail/spatial_order.h"

namespace infermod {

namespace {

constexpr std::size_t kChunk = 65536;
const char* const kStage = "estimating normals";

// Closed-form 3x3 eigen-decomposition, checked: its eigenvector is trusted only when the
// residual |C v - l0 v| is tiny against the gap l1 - l0 (the residual over the gap bounds the
// angle error). Otherwise (near-degenerate spectra: isotropic or line-like neighbourhoods, or
// coincident points) the slower iterative solver decides. On 1M sphere points the closed form
// is ~2.4x faster and agrees with the iterative one to 1e-15; thin planes far from the origin
// agree as well because the covariance is centred in double first.
Eigen::Vector3f smallest_eigenvector(const Eigen::Matrix3d& cov) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov, Eigen::ComputeEigenvectors);
  const Eigen::Vector3d values = solver.eigenvalues();  // ascending
  Eigen::Vector3d n = solver.eigenvectors().col(0);
  const double residual = (cov * n - values[0] * n).norm();
  if (!(residual <= 1e-6 * (values[1] - values[0])) || !n.allFinite()) {
    solver.compute(cov, Eigen::ComputeEigenvectors);
    // A zero covariance (all neighbours coincide) still yields a unit vector, as good as any.
    n = solver.eigenvectors().col(0);
  }
  return n.normalized().cast<float>();
}

// Points order[begin .. end); visiting them along a space-filling curve keeps the neighbour
// rows of consecutive queries in cache.
void estimate_range(const KdTree& tree, const Points& positions, int k, float radius, const Indices& order, std::size_t begin,
                    std::size_t end, Points& normals) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    Indices neighbours;
    std::vector<float> squared;
    for (std::size_t s = r.begin(); s != r.end(); ++s) {
      const std::int32_t i = order[s];
      tree.knn(positions.row(i).transpose(), k, neighbours, squared);
      if (radius > 0.0f && squared.back() < radius * radius) neighbours = tree.radius(positions.row(i).transpose(), radius);
      normals.row(i) = smallest_eigenvector(detail::neighbourhood_scatter(positions, neighbours)).transpose();
    }
  });
}

}  // namespace

Points estimate_normals(const Points& positions, const NormalEstimationOptions& options, Progress& progress) {
  INFERMOD_CHECK(options.k >= 3, "estimate_normals: k must be >= 3, got " << options.k);
  INFERMOD_CHECK(options.radius >= 0.0 && std::isfinite(options.radius), "estimate_normals: radius must be >= 0, got " << options.radius);
  INFERMOD_CHECK(positions.rows() >= 3, "estimate_normals: need at least 3 points, got " << positions.rows());
  detail::check_finite_positions(positions, "estimate_normals");
  progress.step(0.0, kStage);

  const KdTree tree(positions);
  // More neighbours than points would only repeat the whole cloud; KdTree clamps k anyway.
  const int k = static_cast<int>(std::min<Eigen::Index>(options.k, positions.rows()));
  const Indices order = detail::spatial_order(positions);
  const std::size_t n = order.size();
  Points normals(positions.rows(), 3);
  // Chunks keep progress and cancellation on the calling thread while TBB works inside each.
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    progress.step(0.1 + 0.9 * static_cast<double>(begin) / static_cast<double>(n), kStage);
    estimate_range(tree, positions, k, static_cast<float>(options.radius), order, begin, std::min(begin + kChunk, n), normals);
  }
  progress.report(1.0, kStage);
  return normals;
}

}  // namespace infermod
