#pragma once
// The finds of tile jobs made one result (docs/tiling.md): each find is kept only from the tile
// whose core holds its center, then finds of one object made twice (centers on both sides of a
// core's face) are made one by pose.
#include <map>
#include <string>
#include <vector>

#include "infermod/eval/result_json.h"
#include "infermod/geometry/bounds.h"

namespace infermod {

/// A template's bounding box in its own coordinates (as RESULT.json's poses take it): center and diagonal.
struct TemplateExtent {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double diameter = 0.0;
};

struct MergeOptions {
  double duplicate_distance = 0.25;  ///< two kept finds whose centers are closer than this fraction of the smaller diameter are one object
};

struct MergedFind {
  int tile = 0;                  ///< index into the tiles given
  int object = 0;                ///< index into that tile's finds
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< the posed template's box center, in the cloud
};

struct MergedResults {
  std::vector<MergedFind> kept;   ///< by tile, then by the tile's order
  std::size_t outside_core = 0;   ///< finds dropped because another tile's core holds their centers
  std::size_t duplicates = 0;     ///< finds dropped as a second find of a kept one (the lower score)
};

/// Merges the finds of tile jobs. cores: per tile, its core (tile_cloud); box: the cloud's box
/// they partition; finds: per tile, its RESULT.json objects; extents: every template named by
/// a find. A find is kept from tile i only when tile_owning puts its center in core i; of kept
/// finds closer than options.duplicate_distance (of either's diameter), the higher score stays.
/// Throws Error for a find of a template without an extent, or mismatched list lengths.
MergedResults merge_results(const AxisAlignedBox& box, const std::vector<AxisAlignedBox>& cores,
                            const std::vector<std::vector<FoundObject>>& finds, const std::map<std::string, TemplateExtent>& extents,
                            const MergeOptions& options = {});

}  // namespace infermod
