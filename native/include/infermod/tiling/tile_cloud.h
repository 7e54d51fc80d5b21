#pragma once
// A cloud too large for one job cut into overlapping tiles (docs/tiling.md): each tile is an
// independent Reconstruct job, and merge_results keeps each object from the one tile whose core
// holds its center. The cores partition the cloud's box; each tile gets the points of its core
// grown by the overlap, so an object whose center lies in a core is wholly inside its tile.
#include <cstddef>
#include <vector>

#include "infermod/geometry/bounds.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct TileCloudOptions {
  double overlap = 0.0;                ///< margin added around every core (length, > 0); safe_tile_overlap gives it from the templates
  std::size_t max_points = 2'000'000;  ///< split a tile whose core holds more points than this (when tiles is 0)
  int tiles = 0;                       ///< > 0: split the fullest tile until there are this many (max_points unused)
};

struct Tile {
  AxisAlignedBox core;          ///< what this tile answers for: the finds whose centers lie in it
  AxisAlignedBox bounds;        ///< the core grown by the overlap, clipped to the cloud's box
  Indices points;               ///< the cloud's points inside bounds, ascending
  std::size_t core_points = 0;  ///< of those, the points inside the core
};

struct TiledCloud {
  AxisAlignedBox box;        ///< the cloud's bounding box: the union of the cores
  double overlap = 0.0;
  std::vector<Tile> tiles;   ///< leaves of the split, each with at least one point
};

/// The overlap that keeps every find honest for templates up to this diameter (bounding-box
/// diagonal, in the cloud's units): 1.5 diameters. A find whose center lies in a core reaches
/// at most half a diameter beyond it, and so can only explain points of objects that lie
/// entirely within one diameter and a half of the core, which the tile holds whole (docs/tiling.md).
double safe_tile_overlap(double largest_template_diameter);

/// Cuts the cloud's box by halving the longest side of a tile at its middle (three halvings of
/// a cube are one octree split; a flat site becomes a quadtree) until every core holds at most
/// options.max_points points, or until there are options.tiles tiles (the fullest split first).
/// A tile whose longest side is shorter than the overlap is not split: its halves would hold
/// mostly each other's points. Cores are half-open at the split planes, so each point lies in
/// exactly one core (tile_owning). Throws Error for an empty cloud or a non-positive overlap.
TiledCloud tile_cloud(const Points& positions, const TileCloudOptions& options);

/// The index of the core (of cores, which partition box) that holds p; a point outside box is
/// first moved to the nearest point of box, so every point has exactly one owner. -1 when no
/// core holds it (cores that do not cover box: then the nearest core is not guessed).
int tile_owning(const std::vector<AxisAlignedBox>& cores, const AxisAlignedBox& box, const Eigen::Vector3d& p);

}  // namespace infermod
