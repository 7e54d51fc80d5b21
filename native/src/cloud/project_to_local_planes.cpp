#include "infermod/cloud/project_to_local_planes.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "cloud/detail/check_positions.h"
#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

Points project_to_local_planes(const Points& positions, const Points& normals, double radius, int max_neighbors,
                               Progress& progress) {
  detail::check_normals_match(positions, normals, "project_to_local_planes");
  detail::check_finite_positions(positions, "project_to_local_planes");
  INFERMOD_CHECK(radius > 0.0 && std::isfinite(radius), "project_to_local_planes: radius must be > 0, got " << radius);
  INFERMOD_CHECK(max_neighbors >= 1, "project_to_local_planes: max_neighbors must be >= 1, got " << max_neighbors);
  Points out = positions;
  if (positions.rows() == 0) return out;
  const KdTree tree(positions);
  // Chunks keep cancellation (Esc, the time limit) on the calling thread: with a full
  // neighborhood of max_neighbors a point costs a few hundred microseconds on a cloud that is
  // no surface, so the whole pass can take minutes.
  constexpr Eigen::Index kChunk = 16384;
  const Eigen::Index n = out.rows();
  for (Eigen::Index begin = 0; begin < n; begin += kChunk) {
    progress.step(static_cast<double>(begin) / static_cast<double>(n), "projecting points onto their local planes");
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(begin, std::min(begin + kChunk, n), 512), [&](const tbb::blocked_range<Eigen::Index>& r) {
      for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
        const Eigen::Vector3d p = positions.row(i).transpose().cast<double>();
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        const Indices nb = tree.radius(positions.row(i).transpose(), static_cast<float>(radius), max_neighbors);  // holds i itself
        for (const std::int32_t j : nb) mean += positions.row(j).transpose().cast<double>();
        mean /= static_cast<double>(nb.size());
        const Eigen::Vector3d nrm = normals.row(i).transpose().cast<double>();
        out.row(i) = (p - (p - mean).dot(nrm) * nrm).transpose().cast<float>();
      }
    });
  }
  return out;
}

}  // namespace infermod
