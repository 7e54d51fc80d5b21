#pragma once
// The parameterization of a generated object (Ch. IV B.3): a polyline with a rotation-minimizing
// frame on every segment and a joint at every interior vertex, plus the generators the
// dissertation experimented with (random walk, turtle walk, Hilbert curve).
#include <cstdint>
#include <vector>

#include "infermod/sampling/surface_mesh.h"

namespace infermod {

/// Turns below this angle (radians) are not joints: a straight piece given as several points
/// (a Bezier evaluated into a polyline, float32 coordinates) bends by round-off only.
constexpr double kJointAngle = 1e-4;

/// A polyline curve with frames. Segment i runs from points[i] to points[i + 1]; its frame
/// (tangent, normal, binormal) is constant along it (a polyline has straight pieces), carried
/// from segment to segment by the double-reflection rule (Wang et al. 2008), so the frame turns
/// only as much as the tangent does. Tilt (radians per vertex, Blender's convention) turns
/// normal and binormal about the tangent, linearly interpolated along each segment.
struct Parameterization {
  PointsD points;                ///< #V by 3 vertices (V >= 2)
  std::vector<double> tilt;      ///< #V tilt angles (radians), 0 when not given
  std::vector<double> arc;       ///< #V cumulative arc length at each vertex (arc[0] = 0)
  PointsD tangents;              ///< #V-1 unit segment directions
  PointsD normals;               ///< #V-1 frame normals (before tilt)
  PointsD binormals;             ///< #V-1 frame binormals = tangent x normal (before tilt)
  /// #V rows: row j (0 < j < V-1) is the unit normal of the bisection plane at joint j,
  /// (tangents[j-1] + tangents[j]) normalized; rows 0 and V-1 are the end tangents.
  PointsD joint_normals;
  std::vector<double> turn_angles;  ///< #V angles between adjacent segments (0 at the ends), radians

  double length() const { return arc.empty() ? 0.0 : arc.back(); }
  std::int32_t segment_count() const { return static_cast<std::int32_t>(points.rows()) - 1; }
  /// Segment holding arc length s (clamped to the curve).
  std::int32_t segment_at(double s) const;
};

/// Point and frame at arc length s on segment seg (s may lie outside the segment: the segment's
/// straight line is extended). Columns of frame: tangent, normal, binormal (tilt applied).
void frame_at(const Parameterization& curve, std::int32_t seg, double s, Eigen::Vector3d& origin,
              Eigen::Matrix3d& frame);

/// Builds the parameterization of a polyline. The first frame's binormal is the world up
/// (+z) made perpendicular to the first tangent (+y when the curve starts vertically), so a
/// curve in the xy plane keeps the template's up direction.
/// Throws Error for fewer than 2 points, a NaN/Inf coordinate, a tilt array of the wrong size,
/// a zero-length segment, a segment that doubles back on the previous one (turn > 175 deg), or
/// a self-overlapping curve (two non-adjacent segments closer than 1e-6 of the curve length).
Parameterization make_parameterization(const PointsD& points, const std::vector<double>& tilt = {});

/// Options of the random walk (Ch. IV B.3, the second approach).
struct RandomWalkOptions {
  int min_vertices = 4;        ///< vertex count drawn uniformly from [min_vertices, max_vertices]; >= 2
  int max_vertices = 8;
  Eigen::Vector3d box = Eigen::Vector3d(10, 10, 0);  ///< vertices uniform in [0, box] (0 = flat axis)
  double min_segment = 2.0;    ///< shortest segment accepted (length)
  double clearance = 1.0;      ///< least distance between non-adjacent segments (length)
  double max_turn_degrees = 120.0;  ///< sharpest turn accepted between segments
  int attempts = 200;          ///< candidate vertices tried per step before giving up
};
/// Random walk: vertices drawn at random in the box, joined in the order drawn; candidates
/// that would make a segment too short, a turn too sharp or the curve pass within clearance of
/// itself are redrawn. Seeded. Throws Error when no valid walk is found or options are invalid.
PointsD random_walk(const RandomWalkOptions& options, std::uint64_t seed);

/// Turtle walk (Ch. IV B.3, the third approach): steps of length step on a square grid (the xy
/// plane, or a cubic grid when three_d), starting at the origin, each step to a random
/// unvisited neighboring cell, never revisiting one; straight runs are merged into one segment.
/// A walk that gets boxed in is restarted (from the same seed stream, up to 1000 times).
/// Throws Error for steps < 1, step <= 0, or when no walk of that many steps was found.
PointsD turtle_walk(int steps, double step, bool three_d, std::uint64_t seed);

/// Hilbert curve of order k (Ch. IV B.3, the fourth approach): 2^k cells per side (2D in the xy
/// plane, or 3D), cell centers joined in Hilbert order, spaced step apart; straight runs merged.
/// Throws Error for order outside 1..6 (2D) / 1..4 (3D) or step <= 0.
PointsD hilbert_curve(int order, double step, bool three_d);

/// Shortest distance between the segments [p0, p1] and [q0, q1].
double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1);

/// Removes interior vertices where the curve goes straight on (turn below 1e-9 rad).
PointsD merge_collinear(const PointsD& points);

}  // namespace infermod
