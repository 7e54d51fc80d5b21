#include "infermod/eval/chamfer_distance.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "eval/detail/surface_points.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

namespace {

// Mean and maximum of the distances from each row of from to its nearest point in tree.
std::pair<double, double> nearest_stats(const Points& from, const KdTree& tree) {
  std::vector<double> d(from.rows());
  tbb::parallel_for(Eigen::Index(0), from.rows(), [&](Eigen::Index i) {
    Indices idx;
    std::vector<float> sq;
    tree.knn(from.row(i).transpose(), 1, idx, sq);
    d[i] = std::sqrt(static_cast<double>(sq[0]));
  });
  double sum = 0, mx = 0;
  for (double v : d) sum += v, mx = std::max(mx, v);
  return {sum / static_cast<double>(d.size()), mx};
}

}  // namespace

ChamferResult chamfer_distance(const Mesh& a, const Mesh& b, int samples, std::uint64_t seed) {
  INFERMOD_CHECK(samples >= 10, "chamfer_distance: samples must be >= 10, got " << samples);
  INFERMOD_CHECK(a.faces.rows() > 0 && b.faces.rows() > 0, "chamfer_distance: a mesh has no faces");
  const Points pa = detail::surface_points(a, samples, seed);
  const Points pb = detail::surface_points(b, samples, seed + 1);
  const KdTree ta(pa), tb(pb);
  ChamferResult r;
  const auto ab = nearest_stats(pa, tb), ba = nearest_stats(pb, ta);
  r.a_to_b = ab.first;
  r.b_to_a = ba.first;
  r.chamfer = 0.5 * (r.a_to_b + r.b_to_a);
  r.hausdorff = std::max(ab.second, ba.second);
  return r;
}

}  // namespace infermod
