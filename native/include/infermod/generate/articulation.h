#pragma once
// Articulation (Algorithm 7, Ch. IV B.4.c): clean joints where the curve bends.
#include <cstddef>

#include "infermod/generate/patch_mapping.h"

namespace infermod {

struct ArticulationOptions {
  double spacing = 0.0;        ///< sample spacing of the patches (length, > 0): sets line sub-sampling
  double strip_width = 0.0;    ///< width of the strip on each side of a crease (length); 0 = 1.5 x spacing
  double stretch_tolerance = 0.5;  ///< a pair is "stretched" when its mapped distance exceeds its straight one by this many spacings
};

struct ArticulationResult {
  PointsD positions;               ///< kept points followed by the filler points
  PointsD normals;
  std::size_t removed = 0;         ///< points that crossed a joint's bisection plane
  std::size_t filled = 0;          ///< filler points added on stretched lines
  std::size_t stretched_pairs = 0; ///< nearest-neighbor pairs whose connecting line was sub-sampled
};

/// Algorithm 7 over all placed points. Each joint j of the curve (an interior vertex where it
/// bends; collinear vertices are not joints) has a crease at arc length arc[j] and a bisection
/// plane through points[j] with normal joint_normals[j]. (1) Removal: a point carried by
/// segment s that lies behind the bisection plane of the last joint at or before s's start or
/// beyond that of the first joint at or after its end crossed to the other side of the split
/// and is removed (the inner side of a bend, Fig. 47). (2) Stretching: the kept points with u within
/// strip_width before the crease (left strip) and after it (right strip) are paired with their
/// nearest neighbor in the opposite strip (in straightened (u, y, z) space, both directions);
/// where the mapped pair lies more than stretch_tolerance spacings farther apart than it does
/// straightened, the gap opened there (the outer side of a bend, Fig. 46) and the line between
/// the two mapped points is sub-sampled at spacing, normals interpolated.
/// Throws Error for spacing <= 0 or mismatched arrays.
ArticulationResult articulate(const Parameterization& curve, const MappedPatch& points, const ArticulationOptions& options);

}  // namespace infermod
