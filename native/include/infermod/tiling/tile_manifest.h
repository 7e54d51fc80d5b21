#pragma once
// TILES.json: what `infermod tile` wrote and `infermod merge` reads back (docs/tiling.md): the
// cloud's box, the overlap, and per tile its cloud file, core and bounds.
#include <cstddef>
#include <string>
#include <vector>

#include "infermod/geometry/bounds.h"

namespace infermod {

struct TileEntry {
  std::string cloud;             ///< the tile's cloud file, relative to the manifest's folder
  AxisAlignedBox core, bounds;   ///< as tile_cloud made them
  std::size_t points = 0, core_points = 0;
};

struct TileManifest {
  std::string cloud;             ///< the cloud that was cut (absolute path, "" = given as arrays)
  std::size_t points = 0;        ///< its point count
  AxisAlignedBox box;            ///< its bounding box, the union of the cores
  double overlap = 0.0;
  double largest_diameter = 0.0; ///< of the templates the overlap came from (0 = overlap given)
  std::vector<TileEntry> tiles;
};

std::string tile_manifest_json(const TileManifest& manifest);
/// Throws Error naming the key for a malformed manifest or another format or version.
TileManifest parse_tile_manifest(const std::string& text, const std::string& what = "TILES.json");
TileManifest read_tile_manifest(const std::string& path);
void write_tile_manifest(const std::string& path, const TileManifest& manifest);

}  // namespace infermod
