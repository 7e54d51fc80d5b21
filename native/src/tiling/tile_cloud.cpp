#include "infermod/tiling/tile_cloud.h"

#include <algorithm>

#include "infermod/base/error.h"

namespace infermod {
namespace {

// Half-open on the high side except on the cloud box's own high face, so that the cores of a
// split never share a point and the box's extreme points still have a core.
bool core_holds(const AxisAlignedBox& core, const AxisAlignedBox& box, const Eigen::Vector3f& p) {
  for (int a = 0; a < 3; ++a) {
    if (p[a] < core.min[a]) return false;
    if (p[a] > core.max[a] || (p[a] == core.max[a] && core.max[a] < box.max[a])) return false;
  }
  return true;
}

bool inside(const AxisAlignedBox& b, const Eigen::Vector3f& p) {
  return (p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all();
}

struct Node {
  AxisAlignedBox core;
  Indices points;  // in the core
};

}  // namespace

double safe_tile_overlap(double largest_template_diameter) {
  INFERMOD_CHECK(largest_template_diameter > 0.0, "tile overlap: the largest template diameter must be positive, got " << largest_template_diameter);
  return 1.5 * largest_template_diameter;
}

int tile_owning(const std::vector<AxisAlignedBox>& cores, const AxisAlignedBox& box, const Eigen::Vector3d& p) {
  const Eigen::Vector3f q = p.cast<float>().cwiseMax(box.min).cwiseMin(box.max);
  for (std::size_t i = 0; i < cores.size(); ++i)
    if (core_holds(cores[i], box, q)) return static_cast<int>(i);
  return -1;
}

TiledCloud tile_cloud(const Points& positions, const TileCloudOptions& options) {
  INFERMOD_CHECK(positions.rows() > 0, "tile: the cloud is empty");
  INFERMOD_CHECK(options.overlap > 0.0, "tile: the overlap must be positive (a length in the cloud's units), got " << options.overlap);
  INFERMOD_CHECK(options.tiles >= 0, "tile: the tile count must be 0 (split by max_points) or positive, got " << options.tiles);
  INFERMOD_CHECK(options.tiles > 0 || options.max_points > 0, "tile: max_points must be positive");
  TiledCloud out;
  out.box = bounding_box(positions);
  out.overlap = options.overlap;
  const AxisAlignedBox& box = out.box;

  Node root{box, Indices(static_cast<std::size_t>(positions.rows()))};
  for (std::size_t i = 0; i < root.points.size(); ++i) root.points[i] = static_cast<std::int32_t>(i);
  // A max-heap by core points: always the fullest first, so that with a tile count the work ends
  // up as even as halving allows.
  const auto fuller = [](const Node& a, const Node& b) { return a.points.size() < b.points.size(); };
  std::vector<Node> open, leaves;
  open.push_back(std::move(root));
  const auto enough = [&]() {
    const std::size_t count = open.size() + leaves.size();
    return options.tiles > 0 ? count >= static_cast<std::size_t>(options.tiles) : open.front().points.size() <= options.max_points;
  };
  while (!open.empty() && !enough()) {
    std::pop_heap(open.begin(), open.end(), fuller);
    Node n = std::move(open.back());
    open.pop_back();
    Eigen::Index axis = 0;
    const float longest = n.core.extent().maxCoeff(&axis);
    if (longest < options.overlap || n.points.size() < 2) {
      leaves.push_back(std::move(n));
      continue;
    }
    const float mid = 0.5f * (n.core.min[axis] + n.core.max[axis]);
    Node low{n.core, {}}, high{n.core, {}};
    low.core.max[axis] = mid;
    high.core.min[axis] = mid;
    for (std::int32_t i : n.points) (positions(i, axis) < mid ? low : high).points.push_back(i);
    // An empty half still belongs to the partition: an object's center may lie where no point does.
    for (Node* c : {&low, &high}) {
      open.push_back(std::move(*c));
      std::push_heap(open.begin(), open.end(), fuller);
    }
  }
  for (Node& n : open) leaves.push_back(std::move(n));
  std::sort(leaves.begin(), leaves.end(), [](const Node& a, const Node& b) {
    for (int k = 2; k >= 0; --k)
      if (a.core.min[k] != b.core.min[k]) return a.core.min[k] < b.core.min[k];
    return false;
  });

  const Eigen::Vector3f grow = Eigen::Vector3f::Constant(static_cast<float>(options.overlap));
  for (const Node& n : leaves) {
    Tile t;
    t.core = n.core;
    t.core_points = n.points.size();
    t.bounds.min = (n.core.min - grow).cwiseMax(box.min);
    t.bounds.max = (n.core.max + grow).cwiseMin(box.max);
    for (Eigen::Index i = 0; i < positions.rows(); ++i)
      if (inside(t.bounds, positions.row(i).transpose())) t.points.push_back(static_cast<std::int32_t>(i));
    // A tile without points cannot hold a find: no job is made for it.
    if (!t.points.empty()) out.tiles.push_back(std::move(t));
  }
  return out;
}

}  // namespace infermod
