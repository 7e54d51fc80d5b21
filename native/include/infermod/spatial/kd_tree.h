#pragma once
// k-nearest-neighbor and radius queries over a fixed point set. Wraps nanoflann behind a
// PImpl so that no public header includes it.
#include <memory>
#include <vector>

#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// #P by k neighbor indices, row i sorted by increasing distance to point i.
using NeighborIndices = Eigen::Matrix<std::int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class KdTree {
 public:
  /// Builds the tree over a copy of positions. Throws Error when positions is empty.
  explicit KdTree(const Points& positions);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  std::size_t size() const;

  /// The min(k, size()) points nearest to query, nearest first; the query point itself is
  /// included when it is in the set.
  Indices knn(const Eigen::Vector3f& query, int k) const;
  /// Same, also returning squared distances.
  void knn(const Eigen::Vector3f& query, int k, Indices& indices, std::vector<float>& squared_distances) const;
  /// The up to k nearest points within max_distance (inclusive), nearest first. Much faster than
  /// knn for queries far from every point, which need not look at the whole neighborhood.
  void knn_within(const Eigen::Vector3f& query, int k, float max_distance, Indices& indices,
                  std::vector<float>& squared_distances) const;

  /// All points within radius of query (inclusive), nearest first.
  Indices radius(const Eigen::Vector3f& query, float radius) const;
  /// All points within radius of query (inclusive) into out (replaced), in no set order: for
  /// callers whose result does not depend on the order, which then skip radius()'s sort.
  void radius_unordered(const Eigen::Vector3f& query, float radius, Indices& out) const;
  /// The up to max_count points within radius of query (inclusive), nearest first, ties by
  /// index: the same list as radius() when that holds at most max_count points. Work grows with
  /// max_count rather than with the points in the ball, so a radius taken from a measured
  /// quantity (noise) stays bounded on clouds denser than it assumed. Throws Error when max_count < 1.
  Indices radius(const Eigen::Vector3f& query, float radius, int max_count) const;

  /// k nearest neighbors of every point of the set itself (each row starts with the point),
  /// computed in parallel. k is clamped to size(). Throws Error when k < 1.
  NeighborIndices knn_all(int k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace infermod
