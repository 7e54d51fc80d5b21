#pragma once
// Structure sampling of Generate (Ch. IV B.1): the template's surface samples, the patch
// samples (graph nodes) that own them, and the neighbor graph joining the patches.
#include <array>
#include <cstdint>
#include <vector>

#include "infermod/generate/annotations.h"
#include "infermod/sampling/area_weighted_sampling.h"
#include "infermod/sampling/surface_mesh.h"

namespace infermod {

struct PatchGraphOptions {
  double sample_spacing = 0.0;  ///< spacing of the surface samples (length, > 0)
  double node_spacing = 0.0;    ///< spacing of the patch samples (length, > 0); also the support radius
  int relax_iterations = 5;     ///< App. A relaxation passes for the surface samples (0 = random placement)
  std::uint64_t seed = 1;
};

/// Surface samples are capped: more would take minutes and gigabytes, and a spacing that small
/// is a unit mistake far more often than a wish.
constexpr double kMaxSurfaceSamples = 5e6;
/// Relaxation passes for the patch samples: few samples, so ten passes are cheap and leave the
/// patches evenly spread whatever relax_iterations says about the surface samples.
constexpr int kNodeRelaxIterations = 10;

struct PatchGraph {
  SurfaceSamples samples;  ///< surface samples (the points the patches carry)
  PointsD sample_normals;  ///< their face normals
  SampleLabels sample_labels;
  SurfaceSamples nodes;  ///< patch samples, one per graph node
  SampleLabels node_labels;
  std::vector<Indices> owned;                        ///< per node, the surface samples it carries
  std::vector<std::array<std::int32_t, 2>> edges;    ///< (i, j), i < j, ascending
  std::vector<std::vector<std::int32_t>> adjacency;  ///< per node, its neighbors ascending
};

/// Samples the template twice (area-weighted, App. A relaxation): surface samples at
/// sample_spacing and patch samples at node_spacing (at least 16 and 8, for tiny templates).
/// Every class of surface samples (head, repeat or tail slab outside the parts, or one part)
/// gets at least one node: where the sampling gave a class none, the surface sample nearest the
/// class centroid becomes one (a thin slab, a small part). Each surface sample belongs to the
/// nearest node of its own class, so patches never straddle a region boundary; nodes whose
/// support spheres (radius node_spacing) overlap are neighbors.
/// Throws Error when the spacing would give more than kMaxSurfaceSamples samples, when the
/// surface samples or the nodes include no anchor, or when a part got no node.
PatchGraph build_patch_graph(const SurfaceMesh& mesh, const ResolvedAnnotations& annotations,
                             const PatchGraphOptions& options);

}  // namespace infermod
