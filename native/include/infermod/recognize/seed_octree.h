#pragma once
// The seed search of Algorithm 2 (Fig. 19): an octree over the cloud whose leaves hand out
// untried points one round at a time, so seeds spread evenly over the scene instead of
// following the density of the scan.
#include <cstdint>
#include <vector>

#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct SeedOctreeOptions {
  double leaf_size = 0.0;        ///< largest side of a leaf cell (length); 0 = 2 x the smallest support radius given to the caller
  std::int32_t leaf_points = 64; ///< a cell holding at most this many points is a leaf even when larger than leaf_size
  int max_depth = 16;            ///< subdivision limit
};

class SeedOctree {
 public:
  /// Builds the octree over positions (#P by 3). Throws Error for an empty cloud or bad options.
  SeedOctree(const Points& positions, const SeedOctreeOptions& options);

  /// One round: for every leaf with an untried active point, one such point drawn uniformly at
  /// random (seeded by round_seed); the points are marked tried. Leaves come in a fixed
  /// (Morton-like) order, so a seed gives the same rounds on any thread count.
  Indices next_round(std::uint64_t round_seed);
  /// Points that leave the search (an object took them). Idempotent.
  void remove(const Indices& points);
  /// Marks active points as tried without handing them out (the neighborhood a seed's patch
  /// already examined). Idempotent.
  void mark_tried(const Indices& points);
  /// Every active point becomes untried again (after a tolerance step).
  void reset_tried();

  std::size_t active_count() const { return active_; }
  std::size_t tried_active_count() const { return tried_active_; }
  std::size_t leaf_count() const { return leaf_offsets_.size() - 1; }
  bool is_active(std::int32_t point) const { return state_[static_cast<std::size_t>(point)] != kRemoved; }
  /// Per point: 1 while active, 0 once removed.
  const std::vector<std::uint8_t>& active_mask() const { return mask_; }

 private:
  enum : std::uint8_t { kUntried = 0, kTried = 1, kRemoved = 2 };
  std::vector<std::int32_t> order_;        // points grouped by leaf
  std::vector<std::int64_t> leaf_offsets_; // leaf l holds order_[leaf_offsets_[l] .. leaf_offsets_[l+1])
  std::vector<std::int32_t> leaf_of_;      // per point, its leaf
  std::vector<std::int32_t> untried_in_leaf_;
  std::vector<std::uint8_t> state_;
  std::vector<std::uint8_t> mask_;
  std::size_t active_ = 0;
  std::size_t tried_active_ = 0;
};

}  // namespace infermod
