#pragma once
// The faces solid of Generate: the template's own triangles carried along the curve (a second
// solid beside the samples + MLS + OpenVDB one of Ch. IV B.5), so sharp edges and flat faces
// survive the bend.
#include <cstdint>

#include "infermod/generate/annotations.h"
#include "infermod/generate/patch_mapping.h"
#include "infermod/generate/repetition.h"
#include "infermod/geometry/mesh.h"

namespace infermod {

/// What carry_faces did.
struct CarriedFaces {
  Mesh mesh;                        ///< one closed, manifold, consistently oriented mesh
  std::int32_t copies = 0;          ///< region copies laid along the axis (head, repeats, tail)
  std::int32_t pieces = 0;          ///< runs of the curve between bending joints that carry a piece of the object
  std::int32_t cut_triangles = 0;   ///< triangles split by a region, tilt or joint plane
  std::int32_t welded_vertices = 0; ///< vertices merged into a coincident one at a seam
  std::int32_t split_edges = 0;     ///< seam edges split at the other side's vertices (T-junctions)
};

/// Carries the template (vertices #V by 3, faces #F by 3, a closed mesh) along the curve as the
/// samples are carried (Algorithm 6, with the same layout and repetition plan):
/// 1. the template's triangles are cut at the repeat slab's planes and each copy (head, every
///    repetition of the slab with its offset, tail) is laid out in straightened (u, y, z);
/// 2. where the curve's tilt changes along a segment, the copies are cut at planes u = const
///    so no triangle spans more than a few degrees of twist (without tilt each segment maps
///    rigidly and needs no refinement: the bend is only at the joints);
/// 3. every run of the curve between two bending joints (Algorithm 7's joints; collinear
///    vertices do not cut) maps the triangles near it with its segments' frames, extended past
///    its ends, and keeps what lies between the bisection planes of its two end joints
///    (Algorithm 7's removal rule; the extension fills the opened outer side of a bend with a
///    miter, where the samples solid fills it with stretched lines);
/// 4. coincident vertices of neighboring pieces are welded and seam edges split at the other
///    side's vertices, so the two sides of a joint (and of a copy boundary) share one loop.
/// Throws Error for what check_carry_faces refuses, a template whose cross-sections at the
/// seams differ so the result is not closed (the error names the open edges' place), or bad
/// input.
CarriedFaces carry_faces(const Points& vertices, const Faces& faces, const ResolvedAnnotations& annotations,
                         const RepetitionPlan& plan, const AxisLayout& layout, const Parameterization& curve);

/// What carry_faces refuses before any work: a template with interchange parts (swapped parts'
/// faces would need their rims stitched to the hole they fill) and a curve whose tilt changes
/// along a segment (a twist the rigid per-segment mapping cannot follow). Throws Error naming
/// the set or the curve points, suggesting the samples solid.
void check_carry_faces(const ResolvedAnnotations& annotations, const Parameterization& curve);

}  // namespace infermod
