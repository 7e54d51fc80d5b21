#pragma once
// Patch mapping (Algorithm 6, Ch. IV B.4.b): template points carried along the curve.
#include <cstdint>
#include <vector>

#include "infermod/generate/parameterization.h"

namespace infermod {

/// How template space is laid along the curve: a template point p gets the curve parameter
///   u = stretch * (p[axis] - axis_min + offset)        (arc length on the curve)
/// and keeps its cross-section offset (y, z) = (p[b] - center_b, p[c] - center_c), which the
/// curve's frame carries: x = C(u) + y N(u) + z B(u). offset is the axial shift a repetition
/// adds (Algorithm 8); stretch makes the repeated object end exactly at the curve's end.
struct AxisLayout {
  int axis = 0, axis_b = 1, axis_c = 2;
  double axis_min = 0.0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double stretch = 1.0;  ///< > 0
};

/// A patch in construction space: each point's straightened coordinates (u, y, z), and its
/// position and normal on the curve with the segment that carried it.
struct MappedPatch {
  PointsD straight;          ///< #P by 3 (u, y, z)
  PointsD straight_normals;  ///< #P by 3 normals in (u, y, z) coordinates (stretch applied)
  PointsD positions;         ///< #P by 3 construction-space positions
  PointsD normals;           ///< #P by 3 unit construction-space normals
  std::vector<std::int32_t> segments;  ///< #P curve segment per point
};

/// Algorithm 6: for each point of a patch (template positions and unit normals, #P by 3),
/// translated by translation (template space; interchange, Algorithm 9) and shifted by offset
/// along the axis (repetition), finds its t (FindRelativeTValue) and moves it to that place on
/// the curve, rotated so the template axes follow the curve's frame (the primary axis along
/// the tangent). Normals follow the axial stretch (scaled by 1/stretch along the axis, then
/// renormalized). Throws Error for mismatched arrays or stretch <= 0.
MappedPatch map_patch(const Parameterization& curve, const AxisLayout& layout, const PointsD& positions,
                      const PointsD& normals, const Eigen::Vector3d& translation = Eigen::Vector3d::Zero(),
                      double offset = 0.0);

/// Appends b to a (all arrays).
void append_patch(MappedPatch& a, const MappedPatch& b);

}  // namespace infermod
