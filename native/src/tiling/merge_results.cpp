#include "infermod/tiling/merge_results.h"

#include <algorithm>

#include "infermod/base/error.h"
#include "infermod/tiling/tile_cloud.h"

namespace infermod {

MergedResults merge_results(const AxisAlignedBox& box, const std::vector<AxisAlignedBox>& cores,
                            const std::vector<std::vector<FoundObject>>& finds, const std::map<std::string, TemplateExtent>& extents,
                            const MergeOptions& options) {
  INFERMOD_CHECK(cores.size() == finds.size(), "merge: " << cores.size() << " tile cores but " << finds.size() << " tile results");
  INFERMOD_CHECK(options.duplicate_distance >= 0.0, "merge: duplicate_distance must be 0 or more, got " << options.duplicate_distance);
  struct Candidate {
    MergedFind find;
    double diameter = 0.0, score = 0.0;
  };
  MergedResults out;
  std::vector<Candidate> owned;
  for (std::size_t t = 0; t < finds.size(); ++t) {
    for (std::size_t k = 0; k < finds[t].size(); ++k) {
      const FoundObject& o = finds[t][k];
      const auto e = extents.find(o.template_name);
      INFERMOD_CHECK(e != extents.end(), "merge: tile " << t << ", object " << k << " is a " << o.template_name
                                                        << ", a template none of the results lists with a mesh");
      Candidate c;
      c.find.center = o.pose.block<3, 3>(0, 0) * e->second.center + o.pose.block<3, 1>(0, 3);
      c.diameter = e->second.diameter * o.pose.block<3, 1>(0, 0).norm();  // the pose's uniform scale
      c.find.tile = static_cast<int>(t), c.find.object = static_cast<int>(k);
      c.score = o.score.value_or(0.0);
      // A tile sees an object near its edge cut off and may find it at a wrong pose; the tile
      // whose core holds the object's center saw all of it (docs/tiling.md).
      if (tile_owning(cores, box, c.find.center) != static_cast<int>(t)) {
        ++out.outside_core;
        continue;
      }
      owned.push_back(c);
    }
  }
  // An object whose center sits on a core's face can be owned twice: each tile's pose puts the
  // center a hair inside its own core.
  std::vector<std::size_t> order(owned.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return owned[a].score > owned[b].score; });
  std::vector<const Candidate*> kept;
  for (std::size_t i : order) {
    const Candidate& c = owned[i];
    const bool twice = std::any_of(kept.begin(), kept.end(), [&](const Candidate* k) {
      return (k->find.center - c.find.center).norm() < options.duplicate_distance * std::min(k->diameter, c.diameter);
    });
    if (twice) {
      ++out.duplicates;
      continue;
    }
    kept.push_back(&c);
  }
  std::sort(kept.begin(), kept.end(), [](const Candidate* a, const Candidate* b) {
    return a->find.tile != b->find.tile ? a->find.tile < b->find.tile : a->find.object < b->find.object;
  });
  for (const Candidate* c : kept) out.kept.push_back(c->find);
  return out;
}

}  // namespace infermod
