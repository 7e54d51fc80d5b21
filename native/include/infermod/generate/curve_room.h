#pragma once
// Whether a curve leaves room for a template's cross-section (Ch. IV B.3-B.4): the bends and
// the curve's approaches to itself must not make the copies overlap.
#include "infermod/generate/annotations.h"
#include "infermod/generate/parameterization.h"

namespace infermod {

/// The largest distance of a template sample (#S by 3) from the primary axis line through the
/// cross-section's center.
double cross_section_radius(const PointsD& samples, const ResolvedAnnotations& annotations);

/// Checks that a template of cross-section radius r fits along the curve: at each joint of
/// turn theta the inner side overlaps over r tan(theta/2) along both segments, so the straight
/// run between two joints (or a joint and an end) must hold the overlaps of both; and parts of
/// the curve more than pi r apart along it (closer ones are one bend: a U-turn of radius r has
/// arc length pi r) must stay 2r apart in space. Throws Error naming the points or segments.
void check_curve_room(const Parameterization& curve, double r);

}  // namespace infermod
