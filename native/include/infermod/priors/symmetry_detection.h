#pragma once
// The rotational symmetries of a template mesh, discrete and continuous: the rotations about the
// template's center that carry its surface onto itself. A pose is only defined up to them, so
// pose scores (eval/pose_error.h) minimize over them (BOP's symmetry-aware errors, Hodan et al.
// 2018). Reflections are not rotations and never appear.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct SymmetryOptions {
  int samples = 2000;              ///< surface samples moved by each tested rotation; >= 100
  int reference_samples = 20000;   ///< samples whose faces stand for the surface in the closest-point search; >= 1000
  double mean_tolerance = 0.008;   ///< a symmetry moves the surface by a mean distance below this fraction of the extent (docs/symmetry.md)
  double tail_tolerance = 0.02;    ///< ... and its 90th-percentile distance below this fraction of the extent
  int max_order = 12;              ///< rotations by 2 pi / k are tried for k = 2 .. max_order; >= 2
  std::uint64_t seed = 1;          ///< seeds the surface samples
};

/// One rotation that was tried, with how far it moved the surface (for the record in docs/).
struct SymmetryTest {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit axis through the center
  double angle_deg = 0;            ///< rotation angle about it
  double mean = 0;                 ///< mean closest-point distance of the moved samples, fraction of the extent
  double tail = 0;                 ///< their 90th-percentile distance, fraction of the extent
  bool passed = false;
};

/// The symmetry set of a template: every rotation x -> center + D * Rz(theta) * (x - center),
/// where D runs over discrete and, when continuous, Rz(theta) is any rotation about axis (else
/// only the identity). discrete always holds the identity first.
struct Symmetries {
  std::vector<Eigen::Matrix3d> discrete;  ///< rotations about the center, identity first; with continuous, the ones not about the axis (the flips)
  bool continuous = false;         ///< every rotation about axis is a symmetry (a can, a bottle)
  bool spherical = false;          ///< every rotation about the center is a symmetry (a ball); discrete is then {identity}
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< the continuous axis (unit), or the axis of highest discrete order
  Eigen::Vector3d center = Eigen::Vector3d::Zero(); ///< area-weighted centroid of the surface, template coordinates
  double extent = 0;               ///< twice the largest distance of a vertex from the center (the length tolerances refer to)
  std::vector<SymmetryTest> tests; ///< every rotation tried, in order

  /// True when the template has no symmetry but the identity.
  bool none() const { return !continuous && !spherical && discrete.size() <= 1; }
};

/// Detects the symmetries of a closed or open triangle mesh. Candidate axes are the principal
/// axes of the surface's area-weighted second moments about its centroid and the dominant face
/// normal directions (the sides of a box); rotations by 2 pi / k (k = 2 .. max_order) about each
/// are tried, an axis is continuous when rotations by 5, 17, 45, 90 and 133 degrees all pass, and
/// half turns about axes perpendicular to the main axis are searched; the set found is closed
/// under composition (each product verified). A rotation passes when the mean and the
/// 90th-percentile distance of the moved surface samples to the original surface are below
/// mean_tolerance and tail_tolerance times the extent. Two continuous axes make the template
/// spherical. Throws Error for an empty mesh, a mesh without area, or bad options.
Symmetries detect_symmetries(const Points& vertices, const Faces& faces, const SymmetryOptions& options = {});

/// The principal axes of a mesh's surface about center (columns, unit, smallest second moment
/// first), from its area-weighted second moments, exact per triangle.
Eigen::Matrix3d surface_principal_axes(const Points& vertices, const Faces& faces, const Eigen::Vector3d& center);

/// Every element of the symmetry set as a rotation about the center, with continuous axes
/// sampled every 360 / steps degrees (steps >= 1; ignored without a continuous axis). A
/// spherical set gives its discrete part only.
std::vector<Eigen::Matrix3d> symmetry_rotations(const Symmetries& symmetries, int steps);

}  // namespace infermod
