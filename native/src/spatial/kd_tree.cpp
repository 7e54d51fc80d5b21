#include "infermod/spatial/kd_tree.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <utility>

#include "infermod/base/error.h"
#include "infermod/spatial/spatial_order.h"

namespace infermod {

namespace {

// nanoflann reads points through this adaptor. The tree owns its copy, stored in Morton order
// so that the points of one leaf (and of neighboring leaves) share cache lines; nanoflann
// indices are positions in that copy.
struct PointsAdaptor {
  Points points;

  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(points.rows()); }
  float kdtree_get_pt(std::size_t index, std::size_t dim) const {
    return points(static_cast<Eigen::Index>(index), static_cast<Eigen::Index>(dim));
  }
  // Returning false lets nanoflann compute the bounding box itself.
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

using Metric = nanoflann::L2_Simple_Adaptor<float, PointsAdaptor, float, std::uint32_t>;
using Tree = nanoflann::KDTreeSingleIndexAdaptor<Metric, PointsAdaptor, 3, std::uint32_t>;

// Small leaves favor queries over build time (docs/architecture.md has the measurement).
constexpr std::size_t kLeafSize = 12;

// nanoflann's RadiusResultSet keeps dist < radius; the contract is inclusive, and the tree only
// offers candidates with dist < worstDist(), so worstDist() is the next float above radius^2.
class InclusiveRadiusResult {
 public:
  InclusiveRadiusResult(float squared_radius, std::vector<std::pair<std::uint32_t, float>>& found)
      : squared_radius_(squared_radius),
        bound_(std::nextafter(squared_radius, std::numeric_limits<float>::infinity())),
        found_(found) {
    found_.clear();
  }
  std::size_t size() const { return found_.size(); }
  bool full() const { return true; }
  bool addPoint(float dist, std::uint32_t index) {
    if (dist <= squared_radius_) found_.emplace_back(index, dist);
    return true;
  }
  float worstDist() const { return bound_; }

 private:
  float squared_radius_;
  float bound_;
  std::vector<std::pair<std::uint32_t, float>>& found_;
};

// The max_count nearest within a radius, kept in a max-heap keyed by (distance, caller index):
// a replacement costs log(max_count) where nanoflann's KNNResultSet shifts up to max_count
// entries, and the key makes which of equally distant points stay independent of the tree layout.
class CappedRadiusResult {
 public:
  CappedRadiusResult(float squared_radius, std::size_t cap, const Indices& original,
                     std::vector<std::pair<float, std::int32_t>>& heap)
      : squared_radius_(squared_radius),
        bound_(std::nextafter(squared_radius, std::numeric_limits<float>::infinity())),
        cap_(cap),
        original_(original),
        heap_(heap) {
    heap_.clear();
  }
  std::size_t size() const { return heap_.size(); }
  bool full() const { return heap_.size() == cap_; }
  bool addPoint(float dist, std::uint32_t index) {
    if (dist > squared_radius_) return true;
    const std::pair<float, std::int32_t> entry(dist, original_[index]);
    if (heap_.size() < cap_) {
      heap_.push_back(entry);
      std::push_heap(heap_.begin(), heap_.end());
    } else if (entry < heap_.front()) {
      std::pop_heap(heap_.begin(), heap_.end());
      heap_.back() = entry;
      std::push_heap(heap_.begin(), heap_.end());
    }
    return true;
  }
  // Once full, only points at most as far as the farthest kept one can still enter (ties by index).
  float worstDist() const {
    return full() ? std::nextafter(heap_.front().first, std::numeric_limits<float>::infinity()) : bound_;
  }

 private:
  float squared_radius_;
  float bound_;
  std::size_t cap_;
  const Indices& original_;
  std::vector<std::pair<float, std::int32_t>>& heap_;
};

}  // namespace

struct KdTree::Impl {
  Indices original;  // original[s] = caller's index of stored point s
  PointsAdaptor data;
  Tree tree;

  explicit Impl(const Points& positions)
      : original(spatial_order(positions)),
        data{reordered(positions, original)},
        tree(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {}

  static Points reordered(const Points& positions, const Indices& order) {
    Points out(positions.rows(), 3);
    for (std::size_t s = 0; s < order.size(); ++s) out.row(static_cast<Eigen::Index>(s)) = positions.row(order[s]);
    return out;
  }

  // Fills the first min(k, size) slots with caller indices; the buffers must hold k entries.
  // The result set's index type is independent of the tree's, so it writes int32 directly.
  std::size_t query(const float* point, std::size_t k, std::int32_t* indices, float* squared,
                    float bound = std::numeric_limits<float>::max()) const {
    nanoflann::KNNResultSet<float, std::int32_t> result(k);
    result.init(indices, squared);
    // The result set's worst distance starts at its last slot: a bound there prunes every
    // branch farther away, which keeps queries in empty space cheap.
    squared[k - 1] = bound;
    tree.findNeighbors(result, point, nanoflann::SearchParams());
    for (std::size_t j = 0; j < result.size(); ++j) indices[j] = original[static_cast<std::size_t>(indices[j])];
    return result.size();
  }
};

KdTree::KdTree(const Points& positions) {
  INFERMOD_CHECK(positions.rows() > 0, "KdTree: cannot build a tree over 0 points");
  INFERMOD_CHECK(positions.rows() < std::numeric_limits<std::int32_t>::max(),
                 "KdTree: " << positions.rows() << " points exceed the int32 index range");
  impl_ = std::make_unique<Impl>(positions);
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

std::size_t KdTree::size() const { return impl_->data.kdtree_get_point_count(); }

Indices KdTree::knn(const Eigen::Vector3f& query, int k) const {
  Indices indices;
  std::vector<float> squared;
  knn(query, k, indices, squared);
  return indices;
}

void KdTree::knn(const Eigen::Vector3f& query, int k, Indices& indices, std::vector<float>& squared_distances) const {
  INFERMOD_CHECK(k >= 1, "KdTree::knn: k must be >= 1, got " << k);
  // A NaN query would make nanoflann visit every leaf (all comparisons fail): refuse it.
  INFERMOD_CHECK(query.allFinite(), "KdTree::knn: the query point is not finite");
  const std::size_t wanted = std::min<std::size_t>(static_cast<std::size_t>(k), size());
  // resize() keeps capacity, so callers reusing their buffers allocate nothing per query.
  indices.resize(wanted);
  squared_distances.resize(wanted);
  const std::size_t found = impl_->query(query.data(), wanted, indices.data(), squared_distances.data());
  indices.resize(found);
  squared_distances.resize(found);
}

void KdTree::knn_within(const Eigen::Vector3f& query, int k, float max_distance, Indices& indices,
                        std::vector<float>& squared_distances) const {
  INFERMOD_CHECK(k >= 1, "KdTree::knn_within: k must be >= 1, got " << k);
  INFERMOD_CHECK(query.allFinite(), "KdTree::knn_within: the query point is not finite");
  INFERMOD_CHECK(max_distance >= 0.0f, "KdTree::knn_within: max_distance must be >= 0");
  const std::size_t wanted = std::min<std::size_t>(static_cast<std::size_t>(k), size());
  indices.resize(wanted);
  squared_distances.resize(wanted);
  const float bound = std::nextafter(max_distance * max_distance, std::numeric_limits<float>::infinity());
  const std::size_t found = impl_->query(query.data(), wanted, indices.data(), squared_distances.data(), bound);
  indices.resize(found);
  squared_distances.resize(found);
}

Indices KdTree::radius(const Eigen::Vector3f& query, float radius) const {
  INFERMOD_CHECK(std::isfinite(radius) && radius >= 0.0f,
                 "KdTree::radius: radius must be finite and >= 0, got " << radius);
  INFERMOD_CHECK(query.allFinite(), "KdTree::radius: the query point is not finite");
  std::vector<std::pair<std::uint32_t, float>> found;
  InclusiveRadiusResult result(radius * radius, found);
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  for (auto& hit : found) hit.first = static_cast<std::uint32_t>(impl_->original[hit.first]);
  // Ties broken by caller index so the order does not depend on the tree layout.
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first < b.first;
  });
  Indices out(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) out[i] = static_cast<std::int32_t>(found[i].first);
  return out;
}

void KdTree::radius_unordered(const Eigen::Vector3f& query, float radius, Indices& out) const {
  INFERMOD_CHECK(std::isfinite(radius) && radius >= 0.0f,
                 "KdTree::radius_unordered: radius must be finite and >= 0, got " << radius);
  INFERMOD_CHECK(query.allFinite(), "KdTree::radius_unordered: the query point is not finite");
  thread_local std::vector<std::pair<std::uint32_t, float>> found;
  found.clear();
  InclusiveRadiusResult result(radius * radius, found);
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  out.resize(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) out[i] = static_cast<std::int32_t>(impl_->original[found[i].first]);
}

Indices KdTree::radius(const Eigen::Vector3f& query, float radius, int max_count) const {
  INFERMOD_CHECK(max_count >= 1, "KdTree::radius: max_count must be >= 1, got " << max_count);
  INFERMOD_CHECK(std::isfinite(radius) && radius >= 0.0f,
                 "KdTree::radius: radius must be finite and >= 0, got " << radius);
  INFERMOD_CHECK(query.allFinite(), "KdTree::radius: the query point is not finite");
  std::vector<std::pair<float, std::int32_t>> heap;
  heap.reserve(static_cast<std::size_t>(std::min<std::size_t>(static_cast<std::size_t>(max_count), size())));
  CappedRadiusResult result(radius * radius, static_cast<std::size_t>(max_count), impl_->original, heap);
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  std::sort_heap(heap.begin(), heap.end());
  Indices out(heap.size());
  for (std::size_t i = 0; i < heap.size(); ++i) out[i] = heap[i].second;
  return out;
}

namespace {

// With duplicate points the query point may be listed after its twins, or (more than k twins)
// not at all; the contract promises it first. Everything before it is at distance 0 as well,
// so moving it to the front keeps the row sorted.
void put_self_first(std::int32_t self, std::int32_t* row, std::size_t count) {
  std::size_t at = 0;
  while (at < count && row[at] != self) ++at;
  if (at == count) at = count - 1;  // not found: drop the farthest to make room
  for (std::size_t j = at; j > 0; --j) row[j] = row[j - 1];
  row[0] = self;
}

}  // namespace

NeighborIndices KdTree::knn_all(int k) const {
  INFERMOD_CHECK(k >= 1, "KdTree::knn_all: k must be >= 1, got " << k);
  const auto n = static_cast<Eigen::Index>(size());
  const auto kk = std::min<Eigen::Index>(k, n);
  NeighborIndices out(n, kk);
  const Points& stored = impl_->data.points;
  // Queries run in storage (Morton) order: consecutive queries then walk the same tree nodes.
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, 1024), [&](const tbb::blocked_range<Eigen::Index>& r) {
    std::vector<float> squared(static_cast<std::size_t>(kk));
    for (Eigen::Index s = r.begin(); s != r.end(); ++s) {
      const std::int32_t self = impl_->original[static_cast<std::size_t>(s)];
      // Rows of the row-major result are contiguous and exactly kk long.
      std::int32_t* row = out.row(self).data();
      const std::size_t found = impl_->query(stored.row(s).data(), static_cast<std::size_t>(kk), row, squared.data());
      put_self_first(self, row, found);
    }
  });
  return out;
}

}  // namespace infermod
