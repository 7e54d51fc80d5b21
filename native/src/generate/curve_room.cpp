#include "infermod/generate/curve_room.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "infermod/base/error.h"

namespace infermod {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// Relative slack of the run-length test for round-off in the arc lengths: a run that just
/// holds both overlaps passes.
constexpr double kRunLengthTolerance = 1e-9;
/// Relative slack of the clearance test for round-off: copies exactly 2r apart touch without
/// overlapping, and pass.
constexpr double kClearanceTolerance = 1e-6;

}  // namespace

double cross_section_radius(const PointsD& samples, const ResolvedAnnotations& ra) {
  double radius = 0;
  for (Eigen::Index i = 0; i < samples.rows(); ++i)
    radius = std::max(radius, std::hypot(samples(i, ra.axis_b) - ra.center.x(), samples(i, ra.axis_c) - ra.center.y()));
  return radius;
}

void check_curve_room(const Parameterization& c, double r) {
  const std::int32_t segs = c.segment_count();
  // Collinear vertices between two bending joints do not count as joints.
  std::vector<std::int32_t> stations{0};
  for (std::int32_t j = 1; j < segs; ++j)
    if (c.turn_angles[j] >= kJointAngle) stations.push_back(j);
  stations.push_back(segs);
  for (std::size_t k = 0; k + 1 < stations.size(); ++k) {
    const std::int32_t a = stations[k], b = stations[k + 1];
    const double len = c.arc[b] - c.arc[a];
    const double reach = r * (std::tan(0.5 * c.turn_angles[a]) + std::tan(0.5 * c.turn_angles[b]));
    INFERMOD_CHECK(reach <= len * (1 + kRunLengthTolerance),
                   "the curve bends too tightly for the template: the straight run from point "
                       << a << " to point " << b << " has length " << len << " but the bends at its ends need " << reach
                       << " for the template's cross-section (radius " << r << "); use longer runs or gentler bends");
  }
  for (std::int32_t i = 0; i < segs; ++i)
    for (std::int32_t k = i + 2; k < segs; ++k) {
      if (c.arc[k] - c.arc[i + 1] <= kPi * r) continue;
      const double d = segment_distance(c.points.row(i).transpose(), c.points.row(i + 1).transpose(),
                                        c.points.row(k).transpose(), c.points.row(k + 1).transpose());
      INFERMOD_CHECK(d >= 2 * r * (1 - kClearanceTolerance),
                     "the curve passes within " << d << " of itself (segments " << i << " and " << k
                                                << "); the template's cross-section (radius " << r << ") needs "
                                                << 2 * r << " there or the copies overlap");
    }
}

}  // namespace infermod
