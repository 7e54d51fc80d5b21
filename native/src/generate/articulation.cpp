#include "infermod/generate/articulation.h"

#include <cmath>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

ArticulationResult articulate(const Parameterization& curve, const MappedPatch& m, const ArticulationOptions& o) {
  INFERMOD_CHECK(o.spacing > 0 && std::isfinite(o.spacing), "articulation: spacing must be > 0, got " << o.spacing);
  INFERMOD_CHECK(o.strip_width >= 0 && o.stretch_tolerance >= 0, "articulation: strip_width and stretch_tolerance must be >= 0");
  const Eigen::Index n = m.positions.rows();
  INFERMOD_CHECK(m.normals.rows() == n && m.straight.rows() == n && static_cast<Eigen::Index>(m.segments.size()) == n,
                 "articulation: mismatched point arrays");
  const std::int32_t segs = curve.segment_count();
  const double eps = 1e-9 * std::max(1.0, curve.length());
  // Joints that bend (collinear vertices, e.g. a straight Bezier piece evaluated into many
  // points, are no joints): for each segment the nearest bending joint before and after it.
  std::vector<std::int32_t> prev_joint(static_cast<std::size_t>(segs), -1), next_joint(static_cast<std::size_t>(segs), -1);
  for (std::int32_t s = 0, last = -1; s < segs; ++s) {
    if (s > 0 && curve.turn_angles[static_cast<std::size_t>(s)] >= kJointAngle) last = s;
    prev_joint[static_cast<std::size_t>(s)] = last;
  }
  for (std::int32_t s = segs - 1, next = -1; s >= 0; --s) {
    if (s + 1 < segs && curve.turn_angles[static_cast<std::size_t>(s + 1)] >= kJointAngle) next = s + 1;
    next_joint[static_cast<std::size_t>(s)] = next;
  }
  // (1) Removal by the bisection planes (lines 16-20 of Algorithm 7).
  std::vector<char> keep(static_cast<std::size_t>(n), 1);
  ArticulationResult r;
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::int32_t s = m.segments[static_cast<std::size_t>(i)];
    const Eigen::Vector3d x = m.positions.row(i).transpose();
    bool k = true;
    const std::int32_t a = prev_joint[static_cast<std::size_t>(s)], b = next_joint[static_cast<std::size_t>(s)];
    if (a >= 0) k = (x - curve.points.row(a).transpose()).dot(curve.joint_normals.row(a).transpose()) >= -eps;
    if (k && b >= 0) k = (x - curve.points.row(b).transpose()).dot(curve.joint_normals.row(b).transpose()) <= eps;
    keep[static_cast<std::size_t>(i)] = k ? 1 : 0;
    if (!k) ++r.removed;
  }
  // (2) Stretching across each crease (lines 1-14).
  const double w = o.strip_width > 0 ? o.strip_width : 1.5 * o.spacing;
  std::vector<Eigen::Vector3d> fill_p, fill_n;
  for (std::int32_t j = 1; j < segs; ++j) {
    if (curve.turn_angles[static_cast<std::size_t>(j)] < kJointAngle) continue;
    const double crease = curve.arc[static_cast<std::size_t>(j)];
    Indices left, right;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!keep[static_cast<std::size_t>(i)]) continue;
      const double u = m.straight(i, 0);
      const std::int32_t s = m.segments[static_cast<std::size_t>(i)];
      if (s < j && u >= crease - w && u < crease) left.push_back(static_cast<std::int32_t>(i));
      if (s >= j && u >= crease && u < crease + w) right.push_back(static_cast<std::int32_t>(i));
    }
    if (left.empty() || right.empty()) continue;
    auto stretch_from = [&](const Indices& from, const Indices& to) {
      Points tp(static_cast<Eigen::Index>(to.size()), 3);
      for (std::size_t k = 0; k < to.size(); ++k) tp.row(static_cast<Eigen::Index>(k)) = m.straight.row(to[k]).cast<float>();
      const KdTree tree(tp);
      for (const std::int32_t a : from) {
        const Eigen::Vector3f q = m.straight.row(a).transpose().cast<float>();
        const Indices nn = tree.knn(q, 1);
        const std::int32_t b = to[static_cast<std::size_t>(nn[0])];
        const double d0 = (m.straight.row(a) - m.straight.row(b)).norm();
        const Eigen::Vector3d pa = m.positions.row(a).transpose(), pb = m.positions.row(b).transpose();
        const double d1 = (pb - pa).norm();
        if (d1 <= d0 + o.stretch_tolerance * o.spacing) continue;
        ++r.stretched_pairs;
        const int count = static_cast<int>(std::floor(d1 / o.spacing));
        const Eigen::Vector3d na = m.normals.row(a).transpose(), nb = m.normals.row(b).transpose();
        for (int k = 1; k <= count; ++k) {
          const double t = static_cast<double>(k) / (count + 1);
          Eigen::Vector3d nrm = (1 - t) * na + t * nb;
          if (nrm.norm() < 1e-6) continue;
          fill_p.push_back((1 - t) * pa + t * pb);
          fill_n.push_back(nrm.normalized());
        }
      }
    };
    stretch_from(left, right);
    stretch_from(right, left);
  }
  const Eigen::Index kept = static_cast<Eigen::Index>(n - static_cast<Eigen::Index>(r.removed));
  r.filled = fill_p.size();
  r.positions.resize(kept + static_cast<Eigen::Index>(fill_p.size()), 3);
  r.normals.resize(r.positions.rows(), 3);
  Eigen::Index w_i = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    if (keep[static_cast<std::size_t>(i)]) {
      r.positions.row(w_i) = m.positions.row(i);
      r.normals.row(w_i) = m.normals.row(i);
      ++w_i;
    }
  for (std::size_t k = 0; k < fill_p.size(); ++k, ++w_i) {
    r.positions.row(w_i) = fill_p[k].transpose();
    r.normals.row(w_i) = fill_n[k].transpose();
  }
  return r;
}

}  // namespace infermod
