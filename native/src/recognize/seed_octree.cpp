#include "infermod/recognize/seed_octree.h"

#include <algorithm>
#include <array>

#include "infermod/base/random.h"
#include "infermod/base/error.h"

namespace infermod {
namespace {

struct Builder {
  const Points& p;
  const SeedOctreeOptions& o;
  std::vector<std::int32_t>& order;
  std::vector<std::int64_t>& offsets;

  void split(std::vector<std::int32_t>& idx, Eigen::Vector3f lo, Eigen::Vector3f hi, int depth) {
    if (idx.empty()) return;
    const float side = (hi - lo).maxCoeff();
    if (depth >= o.max_depth || (side <= o.leaf_size && static_cast<std::int32_t>(idx.size()) <= o.leaf_points) ||
        idx.size() == 1) {
      order.insert(order.end(), idx.begin(), idx.end());
      offsets.push_back(static_cast<std::int64_t>(order.size()));
      return;
    }
    const Eigen::Vector3f mid = 0.5f * (lo + hi);
    std::array<std::vector<std::int32_t>, 8> child;
    for (const std::int32_t i : idx) {
      const auto r = p.row(i);
      const int c = (r(0) >= mid(0) ? 1 : 0) | (r(1) >= mid(1) ? 2 : 0) | (r(2) >= mid(2) ? 4 : 0);
      child[static_cast<std::size_t>(c)].push_back(i);
    }
    std::vector<std::int32_t>().swap(idx);
    for (int c = 0; c < 8; ++c) {
      Eigen::Vector3f clo = lo, chi = hi;
      for (int a = 0; a < 3; ++a) ((c >> a) & 1 ? clo(a) : chi(a)) = mid(a);
      split(child[static_cast<std::size_t>(c)], clo, chi, depth + 1);
    }
  }
};

}  // namespace

SeedOctree::SeedOctree(const Points& positions, const SeedOctreeOptions& options) {
  INFERMOD_CHECK(positions.rows() > 0, "seed octree over an empty cloud");
  INFERMOD_CHECK(options.leaf_size > 0.0, "seed octree leaf size must be > 0, got " << options.leaf_size);
  INFERMOD_CHECK(options.leaf_points >= 1 && options.max_depth >= 0, "seed octree: leaf_points must be >= 1 and max_depth >= 0");
  const auto n = static_cast<std::int32_t>(positions.rows());
  std::vector<std::int32_t> all(static_cast<std::size_t>(n));
  for (std::int32_t i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  Eigen::Vector3f lo = positions.colwise().minCoeff().transpose(), hi = positions.colwise().maxCoeff().transpose();
  const float side = std::max((hi - lo).maxCoeff(), 1e-9f);
  hi = lo + Eigen::Vector3f::Constant(side * 1.0001f);  // a cube, so cells stay cubes
  leaf_offsets_.push_back(0);
  Builder{positions, options, order_, leaf_offsets_}.split(all, lo, hi, 0);
  leaf_of_.assign(static_cast<std::size_t>(n), 0);
  untried_in_leaf_.assign(leaf_count(), 0);
  for (std::size_t l = 0; l < leaf_count(); ++l) {
    for (auto k = leaf_offsets_[l]; k < leaf_offsets_[l + 1]; ++k) leaf_of_[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])] = static_cast<std::int32_t>(l);
    untried_in_leaf_[l] = static_cast<std::int32_t>(leaf_offsets_[l + 1] - leaf_offsets_[l]);
  }
  state_.assign(static_cast<std::size_t>(n), kUntried);
  mask_.assign(static_cast<std::size_t>(n), 1);
  active_ = static_cast<std::size_t>(n);
}

Indices SeedOctree::next_round(std::uint64_t round_seed) {
  Indices seeds;
  for (std::size_t l = 0; l < leaf_count(); ++l) {
    const std::int32_t left = untried_in_leaf_[l];
    if (left <= 0) continue;
    Rng rng(derive_seed(round_seed, l));
    std::int32_t pick = static_cast<std::int32_t>(rng.uniform() * left);
    for (auto k = leaf_offsets_[l]; k < leaf_offsets_[l + 1]; ++k) {
      const std::int32_t i = order_[static_cast<std::size_t>(k)];
      if (state_[static_cast<std::size_t>(i)] != kUntried) continue;
      if (pick-- == 0) {
        state_[static_cast<std::size_t>(i)] = kTried;
        --untried_in_leaf_[l];
        ++tried_active_;
        seeds.push_back(i);
        break;
      }
    }
  }
  return seeds;
}

void SeedOctree::remove(const Indices& points) {
  for (const std::int32_t i : points) {
    INFERMOD_CHECK(i >= 0 && static_cast<std::size_t>(i) < state_.size(), "seed octree: point " << i << " out of range");
    auto& s = state_[static_cast<std::size_t>(i)];
    if (s == kRemoved) continue;
    if (s == kUntried) --untried_in_leaf_[static_cast<std::size_t>(leaf_of_[static_cast<std::size_t>(i)])];
    else --tried_active_;
    s = kRemoved;
    mask_[static_cast<std::size_t>(i)] = 0;
    --active_;
  }
}

void SeedOctree::mark_tried(const Indices& points) {
  for (const std::int32_t i : points) {
    auto& s = state_[static_cast<std::size_t>(i)];
    if (s != kUntried) continue;
    s = kTried;
    --untried_in_leaf_[static_cast<std::size_t>(leaf_of_[static_cast<std::size_t>(i)])];
    ++tried_active_;
  }
}

void SeedOctree::reset_tried() {
  for (std::size_t i = 0; i < state_.size(); ++i)
    if (state_[i] == kTried) {
      state_[i] = kUntried;
      ++untried_in_leaf_[static_cast<std::size_t>(leaf_of_[i])];
    }
  tried_active_ = 0;
}

}  // namespace infermod
