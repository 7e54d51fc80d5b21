#include "infermod/generate/patch_mapping.h"

#include "infermod/base/error.h"

namespace infermod {

MappedPatch map_patch(const Parameterization& curve, const AxisLayout& l, const PointsD& positions, const PointsD& normals,
                      const Eigen::Vector3d& translation, double offset) {
  INFERMOD_CHECK(positions.rows() == normals.rows(), "map_patch: " << positions.rows() << " positions but "
                                                                    << normals.rows() << " normals");
  INFERMOD_CHECK(l.stretch > 0, "map_patch: stretch must be > 0, got " << l.stretch);
  INFERMOD_CHECK(curve.segment_count() >= 1, "map_patch: the curve has no segment");
  const Eigen::Index n = positions.rows();
  MappedPatch m;
  m.straight.resize(n, 3);
  m.straight_normals.resize(n, 3);
  m.positions.resize(n, 3);
  m.normals.resize(n, 3);
  m.segments.resize(static_cast<std::size_t>(n));
  Eigen::Vector3d origin;
  Eigen::Matrix3d frame;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = positions.row(i).transpose() + translation;
    const double u = l.stretch * (p[l.axis] - l.axis_min + offset);
    const double y = p[l.axis_b] - l.center.x(), z = p[l.axis_c] - l.center.y();
    Eigen::Vector3d nn(normals(i, l.axis) / l.stretch, normals(i, l.axis_b), normals(i, l.axis_c));
    const double len = nn.norm();
    nn = len > 0 ? Eigen::Vector3d(nn / len) : Eigen::Vector3d::Zero();
    const std::int32_t seg = curve.segment_at(u);
    frame_at(curve, seg, u, origin, frame);
    m.straight.row(i) << u, y, z;
    m.straight_normals.row(i) = nn.transpose();
    m.positions.row(i) = (origin + y * frame.col(1) + z * frame.col(2)).transpose();
    m.normals.row(i) = (frame * nn).transpose();
    m.segments[static_cast<std::size_t>(i)] = seg;
  }
  return m;
}

void append_patch(MappedPatch& a, const MappedPatch& b) {
  auto cat = [](PointsD& x, const PointsD& y) {
    const Eigen::Index r = x.rows();
    x.conservativeResize(r + y.rows(), 3);
    x.bottomRows(y.rows()) = y;
  };
  cat(a.straight, b.straight);
  cat(a.straight_normals, b.straight_normals);
  cat(a.positions, b.positions);
  cat(a.normals, b.normals);
  a.segments.insert(a.segments.end(), b.segments.begin(), b.segments.end());
}

}  // namespace infermod
