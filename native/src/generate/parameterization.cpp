#include "infermod/generate/parameterization.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "infermod/base/error.h"

namespace infermod {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d row(const PointsD& p, Eigen::Index i) { return p.row(i).transpose(); }

}  // namespace

/// Clamped closest points of the two segments (the classic closest-point-of-segments case split).
double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-300 && e <= 1e-300) return r.norm();
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-300 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

std::int32_t Parameterization::segment_at(double s) const {
  const auto it = std::upper_bound(arc.begin(), arc.end(), s);
  const auto seg = static_cast<std::int32_t>(it - arc.begin()) - 1;
  return std::clamp(seg, 0, segment_count() - 1);
}

void frame_at(const Parameterization& c, std::int32_t seg, double s, Eigen::Vector3d& origin, Eigen::Matrix3d& frame) {
  const Eigen::Vector3d t = row(c.tangents, seg);
  origin = row(c.points, seg) + (s - c.arc[seg]) * t;
  const double len = c.arc[seg + 1] - c.arc[seg];
  const double w = std::clamp((s - c.arc[seg]) / len, 0.0, 1.0);
  const double tilt = (1 - w) * c.tilt[seg] + w * c.tilt[seg + 1];
  const double ct = std::cos(tilt), st = std::sin(tilt);
  const Eigen::Vector3d n = row(c.normals, seg), b = row(c.binormals, seg);
  frame.col(0) = t;
  frame.col(1) = ct * n + st * b;
  frame.col(2) = -st * n + ct * b;
}

Parameterization make_parameterization(const PointsD& points, const std::vector<double>& tilt) {
  const Eigen::Index v = points.rows();
  INFERMOD_CHECK(v >= 2, "curve: needs at least 2 points, got " << v);
  INFERMOD_CHECK(points.allFinite(), "curve: a coordinate is NaN or infinite");
  INFERMOD_CHECK(tilt.empty() || static_cast<Eigen::Index>(tilt.size()) == v,
                 "curve: tilt has " << tilt.size() << " values for " << v << " points");
  for (double a : tilt) INFERMOD_CHECK(std::isfinite(a), "curve: a tilt value is NaN or infinite");
  Parameterization c;
  c.points = points;
  c.tilt = tilt.empty() ? std::vector<double>(v, 0.0) : tilt;
  c.arc.assign(v, 0.0);
  c.tangents.resize(v - 1, 3);
  double extent = (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
  for (Eigen::Index i = 0; i + 1 < v; ++i) {
    const Eigen::Vector3d d = row(points, i + 1) - row(points, i);
    const double len = d.norm();
    INFERMOD_CHECK(len > 1e-9 * std::max(extent, 1e-300) && len > 0,
                   "curve: degenerate, segment " << i << " (points " << i << " and " << i + 1 << ") has zero length");
    c.arc[i + 1] = c.arc[i] + len;
    c.tangents.row(i) = (d / len).transpose();
  }
  c.turn_angles.assign(v, 0.0);
  c.joint_normals.resize(v, 3);
  c.joint_normals.row(0) = c.tangents.row(0);
  c.joint_normals.row(v - 1) = c.tangents.row(v - 2);
  for (Eigen::Index j = 1; j + 1 < v; ++j) {
    const Eigen::Vector3d a = row(c.tangents, j - 1), b = row(c.tangents, j);
    const double angle = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
    INFERMOD_CHECK(angle < 175.0 * kPi / 180.0, "curve: degenerate, it doubles back on itself at point "
                                                     << j << " (turn of " << angle * 180 / kPi << " degrees)");
    c.turn_angles[j] = angle;
    c.joint_normals.row(j) = (a + b).normalized().transpose();
  }
  const double length = c.length();
  for (Eigen::Index i = 0; i + 1 < v; ++i)
    for (Eigen::Index k = i + 2; k + 1 < v; ++k) {
      const double d = segment_distance(row(points, i), row(points, i + 1), row(points, k), row(points, k + 1));
      INFERMOD_CHECK(d > 1e-6 * length, "curve: self-overlapping, segments " << i << " and " << k << " touch");
    }
  // Frames: the first binormal is world up made perpendicular to the first tangent.
  c.normals.resize(v - 1, 3);
  c.binormals.resize(v - 1, 3);
  const Eigen::Vector3d t0 = row(c.tangents, 0);
  Eigen::Vector3d up(0, 0, 1);
  if (std::abs(t0.dot(up)) > 0.999) up = Eigen::Vector3d(0, 1, 0);
  Eigen::Vector3d b0 = (up - up.dot(t0) * t0).normalized();
  Eigen::Vector3d n0 = b0.cross(t0);
  c.normals.row(0) = n0.transpose();
  c.binormals.row(0) = b0.transpose();
  // Double reflection (Wang, Juettler, Zheng, Liu 2008) with the segment midpoints as the
  // frame stations and the segment directions as their tangents.
  for (Eigen::Index i = 0; i + 2 < v; ++i) {
    const Eigen::Vector3d xi = 0.5 * (row(points, i) + row(points, i + 1));
    const Eigen::Vector3d xj = 0.5 * (row(points, i + 1) + row(points, i + 2));
    const Eigen::Vector3d ti = row(c.tangents, i), tj = row(c.tangents, i + 1);
    const Eigen::Vector3d ri = row(c.normals, i);
    const Eigen::Vector3d v1 = xj - xi;
    const double c1 = v1.squaredNorm();
    Eigen::Vector3d rl = ri, tl = ti;
    if (c1 > 1e-300) {
      rl = ri - (2.0 / c1) * v1.dot(ri) * v1;
      tl = ti - (2.0 / c1) * v1.dot(ti) * v1;
    }
    const Eigen::Vector3d v2 = tj - tl;
    const double c2 = v2.squaredNorm();
    Eigen::Vector3d rj = c2 > 1e-300 ? Eigen::Vector3d(rl - (2.0 / c2) * v2.dot(rl) * v2) : rl;
    rj = (rj - rj.dot(tj) * tj).normalized();  // remove round-off drift
    c.normals.row(i + 1) = rj.transpose();
    c.binormals.row(i + 1) = tj.cross(rj).transpose();
  }
  return c;
}

PointsD merge_collinear(const PointsD& points) {
  if (points.rows() < 3) return points;
  std::vector<Eigen::Index> keep{0};
  for (Eigen::Index j = 1; j + 1 < points.rows(); ++j) {
    const Eigen::Vector3d a = (row(points, j) - row(points, keep.back())).normalized();
    const Eigen::Vector3d b = (row(points, j + 1) - row(points, j)).normalized();
    if (a.cross(b).norm() > 1e-9 || a.dot(b) < 0) keep.push_back(j);
  }
  keep.push_back(points.rows() - 1);
  PointsD out(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = points.row(keep[i]);
  return out;
}

PointsD random_walk(const RandomWalkOptions& o, std::uint64_t seed) {
  INFERMOD_CHECK(o.min_vertices >= 2 && o.max_vertices >= o.min_vertices,
                 "random walk: need 2 <= min_vertices <= max_vertices, got " << o.min_vertices << ", " << o.max_vertices);
  INFERMOD_CHECK(o.box.allFinite() && (o.box.array() >= 0).all() && o.box.maxCoeff() > 0,
                 "random walk: the box must have non-negative sizes, not all zero");
  INFERMOD_CHECK(o.min_segment > 0 && o.clearance >= 0 && o.attempts >= 1, "random walk: min_segment must be > 0, clearance >= 0, attempts >= 1");
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> count_d(o.min_vertices, o.max_vertices);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int count = count_d(rng);
  const double max_turn = o.max_turn_degrees * kPi / 180.0;
  std::vector<Eigen::Vector3d> pts;
  auto draw = [&]() { return Eigen::Vector3d(u(rng) * o.box.x(), u(rng) * o.box.y(), u(rng) * o.box.z()); };
  // A walk that paints itself into a corner is restarted (same seed stream), up to 100 times.
  for (int restart = 0; restart < 100 && static_cast<int>(pts.size()) < count; ++restart) {
    pts.assign(1, draw());
    while (static_cast<int>(pts.size()) < count) {
      bool found = false;
      for (int a = 0; a < o.attempts && !found; ++a) {
        const Eigen::Vector3d q = draw();
        const Eigen::Vector3d& p = pts.back();
        if ((q - p).norm() < o.min_segment) continue;
        if (pts.size() >= 2) {
          const Eigen::Vector3d d0 = (p - pts[pts.size() - 2]).normalized(), d1 = (q - p).normalized();
          if (std::acos(std::clamp(d0.dot(d1), -1.0, 1.0)) > max_turn) continue;
        }
        bool clear = true;
        for (std::size_t k = 0; k + 2 < pts.size() && clear; ++k)
          clear = segment_distance(pts[k], pts[k + 1], p, q) >= o.clearance;
        if (!clear) continue;
        pts.push_back(q);
        found = true;
      }
      if (!found) break;
    }
  }
  INFERMOD_CHECK(static_cast<int>(pts.size()) == count,
                 "random walk: no valid walk of " << count << " vertices found (100 restarts of " << o.attempts
                                                  << " attempts per vertex); enlarge the box or lower min_segment / clearance");
  PointsD out(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  return out;
}

PointsD turtle_walk(int steps, double step, bool three_d, std::uint64_t seed) {
  INFERMOD_CHECK(steps >= 1, "turtle walk: steps must be >= 1, got " << steps);
  INFERMOD_CHECK(step > 0 && std::isfinite(step), "turtle walk: step must be > 0, got " << step);
  std::mt19937_64 rng(seed);
  const int dirs = three_d ? 6 : 4;
  const int d[6][3] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int attempt = 0; attempt < 1000; ++attempt) {
    std::set<std::array<int, 3>> visited;
    std::vector<std::array<int, 3>> path{{0, 0, 0}};
    visited.insert(path[0]);
    bool stuck = false;
    while (static_cast<int>(path.size()) <= steps && !stuck) {
      std::vector<std::array<int, 3>> options;
      for (int k = 0; k < dirs; ++k) {
        const std::array<int, 3> n{path.back()[0] + d[k][0], path.back()[1] + d[k][1], path.back()[2] + d[k][2]};
        if (!visited.count(n)) options.push_back(n);
      }
      if (options.empty()) {
        stuck = true;
        break;
      }
      const auto pick = std::uniform_int_distribution<std::size_t>(0, options.size() - 1)(rng);
      path.push_back(options[pick]);
      visited.insert(options[pick]);
    }
    if (stuck) continue;
    PointsD out(static_cast<Eigen::Index>(path.size()), 3);
    for (std::size_t i = 0; i < path.size(); ++i)
      out.row(static_cast<Eigen::Index>(i)) = step * Eigen::RowVector3d(path[i][0], path[i][1], path[i][2]);
    return merge_collinear(out);
  }
  INFERMOD_CHECK(false, "turtle walk: no self-avoiding walk of " << steps << " steps found in 1000 attempts");
  return {};
}

PointsD hilbert_curve(int order, double step, bool three_d) {
  const int n = three_d ? 3 : 2;
  INFERMOD_CHECK(order >= 1 && order <= (three_d ? 4 : 6),
                 "Hilbert curve: order must be 1.." << (three_d ? 4 : 6) << (three_d ? " in 3D" : " in 2D") << ", got " << order);
  INFERMOD_CHECK(step > 0 && std::isfinite(step), "Hilbert curve: step must be > 0, got " << step);
  const std::uint32_t b = static_cast<std::uint32_t>(order);
  const std::uint64_t cells = std::uint64_t{1} << (b * n);
  PointsD out(static_cast<Eigen::Index>(cells), 3);
  out.setZero();
  for (std::uint64_t h = 0; h < cells; ++h) {
    // The index in "transposed" form: bit (k n + (n-1-i)) of h is bit k of X[i] ...
    std::uint32_t x[3] = {0, 0, 0};
    for (std::uint32_t k = 0; k < b; ++k)
      for (int i = 0; i < n; ++i)
        if ((h >> (k * n + (n - 1 - i))) & 1u) x[i] |= (1u << k);
    // ... then Skilling's (2004) transform from the transposed Hilbert index to coordinates:
    // Gray decode, then undo the per-level rotations and reflections.
    const std::uint32_t top = 2u << (b - 1);
    std::uint32_t t = x[n - 1] >> 1;
    for (int i = n - 1; i > 0; --i) x[i] ^= x[i - 1];
    x[0] ^= t;
    for (std::uint32_t q = 2; q != top; q <<= 1) {
      const std::uint32_t p = q - 1;
      for (int i = n - 1; i >= 0; --i) {
        if (x[i] & q) {
          x[0] ^= p;
        } else {
          t = (x[0] ^ x[i]) & p;
          x[0] ^= t;
          x[i] ^= t;
        }
      }
    }
    for (int i = 0; i < n; ++i) out(static_cast<Eigen::Index>(h), i) = step * x[i];
  }
  return merge_collinear(out);
}

}  // namespace infermod
